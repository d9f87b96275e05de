//! Whole-render benchmark: the 1000×1000-cell heightfield of `benches/trace.rs`
//! (2 M triangles, the same terrain and the same 4.19 M camera rays that `bench/embree/` traces)
//! with a material map and two texture maps (real classification and texture photos over
//! expanded real spectra), 1024×1024 pixels, 4 rays per pixel, 224 bands, written under
//! `/dev/shm` and deleted afterwards.
//!
//! `cargo bench --bench render` prints: load, BVH build, map preparation, trace alone (the
//! camera rays through `Tracer::closest_hit` in the renderer's tiles, no shading), the whole
//! trace + shade (map evaluation and spectral accumulation, plus one centre ray per pixel for the
//! labels), write, and Mrays/s. `MOTTLE_RENDER_BENCH_DIR` overrides the scratch folder;
//! `MOTTLE_RENDER_BENCH_SCENE_ONLY=1` writes the scene and its DEM there and stops (for
//! `bench/terrain_render.sh`, which renders it with `mottle render`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use mottle::io::envi::{CubeWriter, DataType, EnviHeader, Interleave};
use mottle::render::{RenderOptions, render_scene};
use mottle::scene::Scene;
use mottle::trace::{Ray, TileOrder, render_strips, thread_pool};

const CELLS: usize = 1000;
const PIXELS: u32 = 1024;

/// The terrain of benches/trace.rs: 0–60 m relief on 1 m cells.
fn write_dem(path: &Path) {
    let n = CELLS + 1;
    let mut z = Vec::with_capacity(n * n);
    for row in 0..n {
        for col in 0..n {
            let (x, y) = (col as f32, row as f32);
            z.push(
                30.0 + 14.0 * (x / 97.0).sin() * (y / 131.0).cos()
                    + 9.0 * ((x + 2.0 * y) / 41.0).sin()
                    + 5.0 * ((3.0 * x - y) / 13.0).cos()
                    + 2.0 * (x / 3.1).sin() * (y / 4.3).sin(),
            );
        }
    }
    let mut w = CubeWriter::create(
        path,
        EnviHeader::new(n, n, 1, DataType::F32, Interleave::Bsq),
    )
    .unwrap();
    w.write_lines(&z).unwrap();
    w.finish().unwrap();
}

fn scene_text(data: &Path, max_z: f64) -> String {
    let d = data.display();
    format!(
        r#"
[sensor]
start = 0.40
stop = 2.407
step = 0.009

[camera]
kind = "orthographic"
centre = [500.0, 500.0]
gsd = {gsd}
width = {PIXELS}
height = {PIXELS}
altitude = {alt}

[render]
rays_per_pixel = 4
seed = 1

[[material]]
name = "terrain"
curves = "{d}/spectra/earthlib/bare_soil_santa_barbara.csv"
maps = ["landcover"]

[[material]]
name = "water"
curves = "{d}/dirsig/muddy_water.ems"

[[material]]
name = "vegetation"
curves = "{d}/spectra/usgs_splib07/vegetation_marsh_canopy.csv"
expand = 100
maps = ["grass"]

[[material]]
name = "bare"
curves = "{d}/spectra/earthlib/bare_sand.csv"
expand = 100
maps = ["gravel"]

[[material]]
name = "built"
curves = "{d}/spectra/earthlib/built_sidewalk.csv"

[[map]]
name = "landcover"
type = "material"
image = "{d}/maps/bahamas_classes.png"
projector = {{ type = "drape", insert = [0.0, 1000.0], gsd = 4.0 }}
lut = [
  {{ dc = 0, material = "water" }},
  {{ dc = 85, material = "vegetation" }},
  {{ dc = 170, material = "bare" }},
  {{ dc = 255, material = "built" }},
]

[[map]]
name = "grass"
type = "texture"
projector = {{ type = "drape", insert = [0.0, 1000.0], gsd = 0.5 }}
bands = [{{ image = "{d}/textures/grass.png", bandpass = ["420nm", "700nm"] }}]

[[map]]
name = "gravel"
type = "texture"
projector = {{ type = "drape", insert = [0.0, 1000.0], gsd = 0.5 }}
bands = [{{ image = "{d}/textures/gravel.png", bandpass = ["420nm", "700nm"] }}]

[[object]]
kind = "heightfield"
name = "terrain"
dem = "dem.hdr"
cell_size = 1.0
material = "terrain"
"#,
        gsd = CELLS as f64 / PIXELS as f64,
        alt = max_z + 10.0,
    )
}

/// Trace alone: the camera rays of every pixel through the renderer's tiles, closest hit only.
fn trace_only(scene: &Scene, threads: usize) -> f64 {
    let pool = thread_pool(threads).unwrap();
    let cam = &scene.camera;
    let start = Instant::now();
    let mut hits = 0.0f64;
    render_strips(
        &pool,
        cam.width(),
        cam.height(),
        1,
        TileOrder::for_image(cam.width(), 1, 4),
        Vec::new,
        |rays: &mut Vec<Ray>, col, row, out: &mut [f32]| {
            cam.pixel_rays(col, row, rays);
            out[0] = rays
                .iter()
                .filter(|r| scene.tracer.closest_hit(r).is_some())
                .count() as f32;
            Ok(())
        },
        |_, _, strip: &[f32]| {
            hits += strip.iter().map(|&v| v as f64).sum::<f64>();
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(
        hits as u64,
        (PIXELS * PIXELS * 4) as u64,
        "every ray hits the terrain"
    );
    start.elapsed().as_secs_f64()
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo test --benches` asks for the list of benchmarks
    }
    let root = PathBuf::from(
        std::env::var("MOTTLE_RENDER_BENCH_DIR").unwrap_or("/dev/shm/mottle-render-bench".into()),
    );
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    write_dem(&root.join("dem.img"));
    // The terrain's top (≤ 60 m) + margin; exactness does not matter for an orthographic camera.
    std::fs::write(root.join("scene.toml"), scene_text(&data, 60.0)).unwrap();
    if std::env::var_os("MOTTLE_RENDER_BENCH_SCENE_ONLY").is_some() {
        // For `bench/terrain_render.sh`: the scene and its DEM, left in place for `mottle render`.
        println!("wrote {}", root.join("scene.toml").display());
        return;
    }
    let threads = 2;

    let t = Instant::now();
    let scene = Scene::load(root.join("scene.toml")).unwrap();
    let load = t.elapsed().as_secs_f64();
    let trace: Vec<f64> = (0..3).map(|_| trace_only(&scene, threads)).collect();
    let mut trace_sorted = trace.clone();
    trace_sorted.sort_by(f64::total_cmp);
    let trace_median = trace_sorted[1];
    let report = render_scene(
        &scene,
        &RenderOptions {
            out_dir: root.join("out"),
            threads: Some(threads),
            load_seconds: load,
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let ts = &report.timings_s;
    let camera_rays = report.rays.camera as f64;
    let render_rays = (report.rays.camera + report.rays.centre) as f64;
    println!(
        "render benchmark: {} triangles, {PIXELS}×{PIXELS} px, 4 rays/px, {} bands, {threads} threads",
        report.triangles, report.bands
    );
    println!("  load (files, resampling)  {:8.3} s", ts.load);
    println!("  BVH build                 {:8.3} s", ts.bvh_build);
    println!("  prepare (expand, maps)    {:8.3} s", ts.prepare);
    println!(
        "  trace alone (camera rays) {:8.3} s  {:6.2} Mrays/s  (runs: {:.3?})",
        trace_median,
        camera_rays / trace_median / 1e6,
        trace
    );
    println!(
        "  trace + shade             {:8.3} s  {:6.2} Mrays/s  ({} camera + {} centre rays)",
        ts.trace_and_shade,
        render_rays / ts.trace_and_shade / 1e6,
        report.rays.camera,
        report.rays.centre
    );
    println!(
        "  shade (difference, scaled to the same rays) ≈ {:.3} s",
        ts.trace_and_shade - trace_median * render_rays / camera_rays
    );
    println!(
        "  write ({:.0} MB cube + labels) {:8.3} s",
        (PIXELS as f64 * PIXELS as f64 * report.bands as f64 * 4.0) / 1e6,
        ts.write
    );
    println!("  total                     {:8.3} s", ts.total);
    std::fs::remove_dir_all(&root).unwrap();
}
