//! Tracing benchmark: a 1000×1000-cell heightfield (2 M triangles) seen by a
//! 1024×1024 orthographic nadir camera with 4 stratified rays per pixel (4.19 M rays).
//!
//! - `cargo bench --bench trace` runs criterion: BVH build, and tracing on 1 and 2 threads, both
//!   of the precomputed rays (what the Embree harness does) and through the renderer's path
//!   (`render_strips` + `Camera::pixel_rays` + `Tracer::closest_hits`, a packet a pixel), and
//!   the precomputed rays in packets of eight (`Tracer::closest_hits`);
//! - `MOTTLE_TRACE_SUMMARY=1 cargo bench --bench trace` prints a plain table instead (median of
//!   5 runs each), the figures quoted in docs/scene-format.md;
//! - `MOTTLE_TRACE_EXPORT=/tmp/terrain.bin cargo bench --bench trace` writes the triangles and
//!   rays for `bench/embree/` (`make run` there does it) and exits;
//! - `MOTTLE_TRACE_SCENE=mesh` traces a 1 M-triangle mesh instead of the terrain (a bumpy
//!   sphere of 450 m radius, seen by the pinhole of `oblique`: the BVH path of OBJ meshes),
//! - `MOTTLE_TRACE_VIEW=oblique` puts the camera 30° off nadir (a pinhole at 1.5 km),
//!   `MOTTLE_TRACE_VIEW=tilted` tilts the orthographic camera 30° off nadir (its grid on the
//!   plane z = 30 m, the relief's middle),
//!   `MOTTLE_TRACE_RUNS=N` takes medians of N runs, `MOTTLE_TRACE_THREADS=1` one thread only,
//!   `MOTTLE_TRACE_MODE=grid` (or `triangles`) one of the two heightfield intersectors only,
//!   `MOTTLE_TRACE_MODE=parallel` the grid with the camera's direction on a parallel-ray grid
//!   (`Tracer::add_parallel_rays`, an orthographic view only).
//!
//! The summary measures the heightfield both on its grid and as triangles in the BVH.

use std::hint::black_box;
use std::io::Write;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput};
use glam::{DVec2, DVec3};
use mottle::geometry::{Geometry, Mesh, MeshTriangle, ObjectKind, Transform};
use mottle::scene::Camera;
use mottle::trace::{HeightfieldTracing, Ray, TileOrder, Tracer, render_strips, thread_pool};
use rayon::prelude::*;

#[path = "support/terrain.rs"]
mod terrain;

const CELLS: usize = 1000;
const PIXELS: u32 = 1024;
const RAYS_PER_PIXEL: u32 = 4;

/// A smooth synthetic terrain with 0–60 m relief on 1 m cells (the setup of the BVH crate comparison).
fn terrain_geometry() -> Geometry {
    let mut g = Geometry::new();
    terrain::add_terrain(&mut g, CELLS, CELLS, &Transform::IDENTITY, |_, _| false);
    g
}

/// Whether `MOTTLE_TRACE_SCENE=mesh` asks for the mesh instead of the terrain.
fn mesh_scene() -> bool {
    std::env::var("MOTTLE_TRACE_SCENE").as_deref() == Ok("mesh")
}

/// The benchmark's geometry: the terrain, or with `MOTTLE_TRACE_SCENE=mesh` a 1 M-triangle
/// mesh ([`bumpy_sphere`]).
fn bench_geometry() -> Geometry {
    if !mesh_scene() {
        return terrain_geometry();
    }
    let mut g = Geometry::new();
    g.add_object(
        "sphere",
        ObjectKind::Mesh,
        &bumpy_sphere(),
        &Transform::IDENTITY,
        &[],
        Some(0),
    )
    .unwrap();
    g
}

/// A closed mesh of exactly 1 M triangles, as an OBJ of a scanned object would be: a sphere of
/// radius 450 m around the terrain's centre (z = 30 m) with ±6 % of relief on it, 500 rings of
/// 1000 vertices between two poles, each ring's quads as pairs of triangles sharing an edge and
/// fans at the poles.
fn bumpy_sphere() -> Mesh {
    const RINGS: usize = 500;
    const AROUND: usize = 1000;
    let centre = DVec3::new(CELLS as f64 / 2.0, CELLS as f64 / 2.0, 30.0);
    let point = |polar: f64, azimuth: f64| {
        let r = 450.0
            * (1.0
                + 0.04 * (7.0 * polar).sin() * (11.0 * azimuth).cos()
                + 0.02 * (23.0 * polar + 5.0 * azimuth).sin());
        centre
            + r * DVec3::new(
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            )
    };
    let mut positions = vec![point(0.0, 0.0)];
    for i in 1..=RINGS {
        let polar = std::f64::consts::PI * i as f64 / (RINGS + 1) as f64;
        for j in 0..AROUND {
            positions.push(point(
                polar,
                std::f64::consts::TAU * j as f64 / AROUND as f64,
            ));
        }
    }
    positions.push(point(std::f64::consts::PI, 0.0));
    let south = (positions.len() - 1) as u32;
    let at = |ring: usize, j: usize| (1 + ring * AROUND + j % AROUND) as u32;
    let tri = |v: [u32; 3]| MeshTriangle {
        v,
        uv: None,
        group: None,
    };
    let mut triangles = Vec::with_capacity(2 * AROUND * RINGS);
    for j in 0..AROUND {
        triangles.push(tri([0, at(0, j), at(0, j + 1)]));
    }
    for ring in 0..RINGS - 1 {
        for j in 0..AROUND {
            let (a, b) = (at(ring, j), at(ring, j + 1));
            let (c, d) = (at(ring + 1, j), at(ring + 1, j + 1));
            triangles.push(tri([a, c, b]));
            triangles.push(tri([b, c, d]));
        }
    }
    for j in 0..AROUND {
        triangles.push(tri([at(RINGS - 1, j), south, at(RINGS - 1, j + 1)]));
    }
    assert_eq!(triangles.len(), 1_000_000);
    Mesh {
        positions,
        triangles,
        ..Mesh::default()
    }
}

/// The benchmark camera: nadir orthographic, or with `MOTTLE_TRACE_VIEW=oblique` a pinhole 30°
/// off nadir looking at the terrain's centre from 1.5 km, or with `=tilted` the orthographic
/// camera 30° off nadir, seen from the south as the pinhole is.
fn camera(tracer: &Tracer) -> Camera {
    let b = tracer.bounds();
    let side = CELLS as f64;
    let view = std::env::var("MOTTLE_TRACE_VIEW");
    if view.as_deref() == Ok("oblique") || mesh_scene() {
        let centre = glam::DVec3::new(side / 2.0, side / 2.0, 30.0);
        let off = 30f64.to_radians();
        let position = centre + 1500.0 * glam::DVec3::new(0.0, -off.sin(), off.cos());
        return Camera::pinhole(position, centre, None, 40.0, PIXELS, PIXELS)
            .unwrap()
            .with_sampling(RAYS_PER_PIXEL, 1)
            .unwrap();
    }
    let ortho = Camera::orthographic(
        DVec2::new(side / 2.0, side / 2.0),
        DVec2::splat(side / PIXELS as f64),
        0.0,
        b.max.z + 10.0,
        PIXELS,
        PIXELS,
    )
    .unwrap();
    let tilt = if view.as_deref() == Ok("tilted") {
        30.0
    } else {
        0.0
    };
    ortho
        .viewed_from(tilt, 180.0, 30.0)
        .unwrap()
        .with_sampling(RAYS_PER_PIXEL, 1)
        .unwrap()
}

/// Every ray of the image in the order the renderer traces them: the tiles of
/// `TileOrder::for_image`, strip after strip, pixels row by row inside a tile.
fn all_rays(camera: &Camera) -> Vec<Ray> {
    let (w, h) = (camera.width(), camera.height());
    let order = TileOrder::for_image(w, 1, 4);
    let mut rays = Vec::with_capacity((w * h * camera.rays_per_pixel()) as usize);
    let mut buf = Vec::new();
    for first_row in (0..h).step_by(order.rows_per_strip as usize) {
        let rows = order.rows_per_strip.min(h - first_row);
        for (col0, row0, tw, th) in order.tiles(w, first_row, rows) {
            for row in row0..row0 + th {
                for col in col0..col0 + tw {
                    camera.pixel_rays(col, row, &mut buf);
                    rays.extend_from_slice(&buf);
                }
            }
        }
    }
    rays
}

/// Closest hits of precomputed rays in order, in chunks across the pool: (hits, Σ t).
fn trace_rays(pool: &rayon::ThreadPool, tracer: &Tracer, rays: &[Ray]) -> (usize, f64) {
    pool.install(|| {
        rays.par_chunks(4096)
            .map(|chunk| {
                chunk
                    .iter()
                    .fold((0usize, 0.0f64), |(n, s), r| match tracer.closest_hit(r) {
                        Some(h) => (n + 1, s + h.t),
                        None => (n, s),
                    })
            })
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    })
}

/// [`trace_rays`] in packets of eight consecutive rays (two pixels' worth; `Tracer::closest_hits`).
fn trace_rays_packets(pool: &rayon::ThreadPool, tracer: &Tracer, rays: &[Ray]) -> (usize, f64) {
    pool.install(|| {
        rays.par_chunks(4096)
            .map(|chunk| {
                let mut hits = Vec::with_capacity(chunk.len());
                tracer.closest_hits(chunk, &mut hits);
                hits.iter()
                    .flatten()
                    .fold((0usize, 0.0f64), |(n, s), h| (n + 1, s + h.t))
            })
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    })
}

/// The renderer's path: rays generated per pixel inside the tiles and traced together (a
/// packet of the pixel's four), one value (mean t) a pixel.
fn trace_image(pool: &rayon::ThreadPool, tracer: &Tracer, camera: &Camera) -> f64 {
    let order = TileOrder::for_image(camera.width(), 1, 4);
    let mut total = 0.0f64;
    render_strips(
        pool,
        camera.width(),
        camera.height(),
        1,
        order,
        <(Vec<Ray>, Vec<_>)>::default,
        |(rays, hits): &mut (Vec<Ray>, Vec<_>), col, row, out: &mut [f32]| {
            camera.pixel_rays(col, row, rays);
            tracer.closest_hits(rays, hits);
            let s: f64 = hits.iter().flatten().map(|h| h.t).sum();
            out[0] = (s / rays.len() as f64) as f32;
            Ok(())
        },
        |_, _, strip: &[f32]| {
            total += strip.iter().map(|&v| v as f64).sum::<f64>();
            Ok(())
        },
    )
    .unwrap();
    total
}

/// CPU time of this process (all threads), from /proc/self/stat (10 ms resolution; Linux only,
/// zero elsewhere). The benchmark machine is shared, so CPU time per ray is reported beside wall
/// time: it is what contention disturbs least.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}

/// Runs a figure is the median of: `MOTTLE_TRACE_RUNS` (default 5).
fn runs() -> usize {
    std::env::var("MOTTLE_TRACE_RUNS")
        .ok()
        .and_then(|r| r.parse().ok())
        .filter(|&r| r > 0)
        .unwrap_or(5)
}

/// Median wall and CPU seconds of `runs` runs.
fn time<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, f64) {
    let mut wall = Vec::with_capacity(runs);
    let mut cpu = Vec::with_capacity(runs);
    for _ in 0..runs {
        let (t, c) = (Instant::now(), cpu_seconds());
        black_box(f());
        wall.push(t.elapsed().as_secs_f64());
        cpu.push(cpu_seconds() - c);
    }
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[runs / 2], cpu[runs / 2])
}

fn summary() {
    let geometry = bench_geometry();
    let n_tri = geometry.n_triangles();
    // MOTTLE_TRACE_THREADS=1 measures one thread only (a shared machine's second core is noise).
    let max_threads = match std::env::var("MOTTLE_TRACE_THREADS").as_deref() {
        Ok("1") => 1,
        _ => 2,
    };
    let pools: Vec<_> = (1..=max_threads).map(|k| thread_pool(k).unwrap()).collect();
    println!(
        "{}: {n_tri} triangles; camera {PIXELS}×{PIXELS}, {RAYS_PER_PIXEL} rays a pixel; medians of {} runs",
        if mesh_scene() { "mesh" } else { "terrain" },
        runs()
    );
    // MOTTLE_TRACE_MODE=grid, =triangles or =parallel measures one of the three only.
    let grid = (HeightfieldTracing::Grid, false);
    let triangles = (HeightfieldTracing::Triangles, false);
    let parallel = (HeightfieldTracing::Grid, true);
    let modes = match std::env::var("MOTTLE_TRACE_MODE").as_deref() {
        Ok("grid") => vec![grid],
        Ok("triangles") => vec![triangles],
        Ok("parallel") => vec![parallel],
        _ => vec![parallel, grid, triangles],
    };
    for (mode, parallel) in modes {
        if parallel {
            println!("--- heightfield as {mode:?}, the camera's parallel rays on their own grid");
        } else {
            println!("--- heightfield as {mode:?}");
        }
        summary_of(&pools, &geometry, mode, parallel);
    }
}

/// The benchmark's tracer: heightfields traced as `mode`, and with `parallel` the orthographic
/// camera's direction on a parallel-ray grid (`Tracer::add_parallel_rays`; a pinhole has none).
fn tracer_of(geometry: &Geometry, mode: HeightfieldTracing, parallel: bool) -> Tracer {
    let mut tracer = Tracer::with_heightfields(geometry.clone(), mode).unwrap();
    if parallel && let Some(d) = camera(&tracer).parallel_direction() {
        tracer.add_parallel_rays(d);
    }
    tracer
}

fn summary_of(
    pools: &[rayon::ThreadPool],
    geometry: &Geometry,
    mode: HeightfieldTracing,
    parallel: bool,
) {
    for (k, pool) in pools.iter().enumerate() {
        let (wall, cpu) = time(runs(), || {
            pool.install(|| tracer_of(geometry, mode, parallel))
        });
        println!(
            "build, {} thread(s): wall {wall:.3} s, cpu {cpu:.3} s (includes copying the geometry)",
            k + 1
        );
    }
    let last = pools.last().expect("a pool");
    let tracer = last.install(|| tracer_of(geometry, mode, parallel));
    let (bvh_bytes, grid_bytes) = tracer.memory_bytes();
    let parallel_bytes = tracer.parallel_memory_bytes();
    println!(
        "memory: BVH and its triangles {bvh_bytes} bytes, grid pyramid {grid_bytes} bytes, \
         parallel-ray grid {parallel_bytes} bytes"
    );
    let cam = camera(&tracer);
    let rays = all_rays(&cam);
    let n = rays.len() as f64 / 1e6;
    type Trace = fn(&rayon::ThreadPool, &Tracer, &[Ray]) -> (usize, f64);
    let precomputed: [(&str, Trace); 2] = [
        ("closest_hit", trace_rays),
        ("closest_hits (packets of 8)", trace_rays_packets),
    ];
    for (name, trace) in precomputed {
        for (k, pool) in pools.iter().enumerate() {
            let (hits, sum_t) = trace(pool, &tracer, &rays);
            let (wall, cpu) = time(runs(), || trace(pool, &tracer, &rays));
            println!(
                "{name} of the precomputed rays, {} thread(s): wall {wall:.3} s = {:.2} Mrays/s; cpu {cpu:.3} s = {:.2} Mrays per cpu-s; {hits} hits, sum t = {sum_t:.3}",
                k + 1,
                n / wall,
                n / cpu
            );
        }
    }
    for (k, pool) in pools.iter().enumerate() {
        let (wall, cpu) = time(runs(), || trace_image(pool, &tracer, &cam));
        println!(
            "render path (render_strips + pixel_rays + closest_hits), {} thread(s): wall {wall:.3} s = {:.2} Mrays/s; cpu {cpu:.3} s = {:.2} Mrays per cpu-s",
            k + 1,
            n / wall,
            n / cpu
        );
    }
}

/// Binary layout for bench/embree (little endian): u32 n_vertices, u32 n_triangles, u32 n_rays,
/// then n_vertices × 3 f32 (tracer frame), n_triangles × 3 u32, n_rays × 6 f32 (origin, direction).
fn export(path: &str) {
    let geometry = bench_geometry();
    let tracer = Tracer::new(geometry.clone()).unwrap();
    let frame = tracer.frame();
    let cam = camera(&tracer);
    let rays = all_rays(&cam);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let put = |out: &mut std::io::BufWriter<std::fs::File>, v: u32| {
        out.write_all(&v.to_le_bytes()).unwrap()
    };
    put(&mut out, geometry.positions().len() as u32);
    put(&mut out, geometry.n_triangles() as u32);
    put(&mut out, rays.len() as u32);
    for p in geometry.positions() {
        for c in (*p - frame).as_vec3().to_array() {
            out.write_all(&c.to_le_bytes()).unwrap();
        }
    }
    for t in geometry.triangles() {
        for i in t.v {
            put(&mut out, i);
        }
    }
    for r in &rays {
        let o = (r.origin - frame).as_vec3().to_array();
        let d = r.direction.as_vec3().to_array();
        for c in o.into_iter().chain(d) {
            out.write_all(&c.to_le_bytes()).unwrap();
        }
    }
    out.flush().unwrap();
    let (hits, sum_t) = trace_rays(&thread_pool(0).unwrap(), &tracer, &rays);
    println!(
        "wrote {path}: {} vertices, {} triangles, {} rays; mottle: {hits} hits, Σt = {sum_t:.3}",
        geometry.positions().len(),
        geometry.n_triangles(),
        rays.len()
    );
}

fn criterion_benches(c: &mut Criterion) {
    let geometry = terrain_geometry();
    let pools = [thread_pool(1).unwrap(), thread_pool(2).unwrap()];
    let mut g = c.benchmark_group("bvh_build_2M_triangles");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for (k, pool) in pools.iter().enumerate() {
        g.bench_function(format!("{}_threads", k + 1), |b| {
            b.iter_batched(
                || geometry.clone(),
                |geo| pool.install(|| Tracer::new(geo).unwrap()),
                criterion::BatchSize::LargeInput,
            )
        });
    }
    g.finish();
    let tracer = pools[1].install(|| Tracer::new(geometry).unwrap());
    let cam = camera(&tracer);
    let rays = all_rays(&cam);
    let mut g = c.benchmark_group("trace_nadir_4M_rays");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(30))
        .throughput(Throughput::Elements(rays.len() as u64));
    for (k, pool) in pools.iter().enumerate() {
        g.bench_function(format!("precomputed_{}_threads", k + 1), |b| {
            b.iter(|| trace_rays(pool, &tracer, &rays))
        });
        g.bench_function(format!("precomputed_packets_{}_threads", k + 1), |b| {
            b.iter(|| trace_rays_packets(pool, &tracer, &rays))
        });
        g.bench_function(format!("render_path_{}_threads", k + 1), |b| {
            b.iter(|| trace_image(pool, &tracer, &cam))
        });
    }
    g.finish();
}

fn main() {
    if let Ok(path) = std::env::var("MOTTLE_TRACE_EXPORT") {
        export(&path);
        return;
    }
    if std::env::var_os("MOTTLE_TRACE_SUMMARY").is_some() {
        summary();
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    criterion_benches(&mut c);
    c.final_summary();
}
