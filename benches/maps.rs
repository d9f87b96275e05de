//! Map evaluation speed: 10 million hits through drape projector → material map (the real
//! Landsat classification) → texture map (the grass photo over a measured marsh family, or the
//! random mode), on one core.
//!
//! The `+ bump` and `+ normal` cases add a bump map (the grass photo as heights) or a tangent-
//! space normal map (512 × 512, decoded from the same photo) at 0.5 m on the island, and ask
//! every hit for its shading normal as well: their difference to the plain scan is what a
//! relief map costs per hit.
//!
//! `cargo bench --bench maps`; criterion reports the time of 10 M hits and the throughput
//! (hits/s); ns per hit = time / 10⁷. Each case is measured twice: in wall-clock time
//! (`maps/…`) and in CPU time of the benchmark thread (`maps-cpu/…`, from the kernel's
//! `/proc/thread-self/schedstat`), which stays meaningful on a machine shared with other jobs.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

use criterion::measurement::Measurement;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec2, DVec3};
use mottle::geometry::MaterialId;
use mottle::io::curves::{ReadOptions, read_curves};
use mottle::io::raster::{BandSelection, Raster, Samples, read_raster};
use mottle::maps::*;
use mottle::project::{DrapeProjector, Origin, Projector, TexelFrame};
use mottle::select::splitmix64;
use mottle::select::{TextureBand, TextureSelector, material_key};
use mottle::trace::Hit;

#[path = "support/cpu_time.rs"]
mod cpu_time;
use cpu_time::CpuTime;

const HITS: u64 = 10_000_000;
const X0: f64 = 500_000.0;
const Y0: f64 = 4_200_000.0;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(rel)
}

/// Which relief map the island carries.
#[derive(Clone, Copy)]
enum Relief {
    None,
    Bump,
    Normal,
}

/// The chain: "island" → material map (30 m classification) → vegetation carries an image
/// texture map (grass photo, 0.5 m texels), bare soil a random-mode texture map.
fn chain(relief: Relief) -> (MapSet, MaterialId) {
    let family = Arc::new(
        read_curves(
            data("spectra/usgs_splib07/vegetation_marsh_canopy.csv"),
            &ReadOptions::default(),
        )
        .unwrap()
        .family,
    );
    let mut reg = MaterialRegistry::new();
    let island = reg.add("island", 1).unwrap();
    let water = reg.add("water", 1).unwrap();
    let veg = reg.add_family("vegetation", family.clone()).unwrap();
    let bare = reg.add("bare", 17).unwrap();
    let cloud = reg.add("cloud", 1).unwrap();

    let classes = read_raster(data("maps/bahamas_classes.png"), BandSelection::Single).unwrap();
    let lut = DcLut::new(
        [(0, water), (85, veg), (170, bare), (255, cloud)]
            .into_iter()
            .map(|(dc, m)| LutEntry::exact(dc, Target::Material(m)))
            .collect(),
        UnlistedRule::Nearest,
        8,
    )
    .unwrap();
    let frame = TexelFrame::new(classes.width(), classes.height());
    let p = DrapeProjector::new(
        DVec2::new(X0, Y0),
        DVec2::splat(30.0),
        Origin::UpperLeft,
        frame,
    )
    .unwrap();
    let mmap = MaterialMap::new("landcover", &classes, Projector::Drape(p), &lut).unwrap();

    let grass = read_raster(data("textures/grass.png"), BandSelection::Single).unwrap();
    let heights = grass.clone();
    let selector = TextureSelector::new(
        &family,
        &[TextureBand {
            raster: grass,
            bandpass: (0.4, 0.7),
        }],
    )
    .unwrap();
    let tp = DrapeProjector::new(
        DVec2::new(X0, Y0),
        DVec2::splat(0.5),
        Origin::UpperLeft,
        TexelFrame::new(512, 512),
    )
    .unwrap();
    let tmap =
        TextureMap::from_selector("grass", Projector::Drape(tp), selector, family.n_curves())
            .unwrap();
    let rp = DrapeProjector::new(
        DVec2::new(X0, Y0),
        DVec2::splat(1.0),
        Origin::UpperLeft,
        TexelFrame::new(1024, 1024),
    )
    .unwrap();
    let rmap = TextureMap::random("soil", Projector::Drape(rp), 9, material_key("bare"), 17);

    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(mmap, &[island]).unwrap();
    b.add_curve_level(tmap, veg).unwrap();
    b.add_curve_level(rmap, bare).unwrap();
    let relief_projector = Projector::Drape(tp);
    match relief {
        Relief::None => {}
        Relief::Bump => {
            let bump = BumpMap::new("bumps", &heights, 0.01, relief_projector);
            b.add_normal_level(bump, &[island]).unwrap();
        }
        Relief::Normal => {
            let normals = NormalMap::new(
                "normals",
                &normal_image(&heights),
                NormalSpace::Tangent,
                false,
                relief_projector,
            )
            .unwrap();
            b.add_normal_level(normals, &[island]).unwrap();
        }
    }
    (b.build().unwrap(), island)
}

/// An 8-bit RGB tangent-space normal image from a grey one: the DC and its neighbour's tilt
/// the normal by up to ±0.5 in x and y.
fn normal_image(grey: &Raster) -> Raster {
    let Samples::U8(dcs) = grey.samples() else {
        panic!("an 8-bit image")
    };
    let n = dcs.len();
    let mut rgb = vec![0u8; 3 * n];
    for i in 0..n {
        let x = (dcs[i] as f64 - 128.0) / 256.0;
        let y = (dcs[(i + 1) % n] as f64 - 128.0) / 256.0;
        let z = (1.0 - x * x - y * y).sqrt();
        for (k, v) in [x, y, z].into_iter().enumerate() {
            rgb[k * n + i] = ((v + 1.0) / 2.0 * 255.0).round() as u8;
        }
    }
    Raster::new(grey.width(), grey.height(), 3, Samples::U8(rgb), "normals").unwrap()
}

/// Sum of (material + curve) over the hits, so nothing is optimised away; with `normals`, the
/// shading normal of every hit too.
fn run(set: &MapSet, island: MaterialId, normals: bool, point: impl Fn(u64) -> DVec3) -> u64 {
    let mut acc = 0u64;
    for i in 0..HITS {
        let hit = Hit::at_point(point(i), island);
        let e = set.evaluate(&hit);
        for c in e.contributions() {
            acc = acc.wrapping_add(c.material.0 as u64 + c.curve as u64);
        }
        if normals {
            acc = acc.wrapping_add(set.shading_normal(&hit, &e).x.to_bits());
        }
    }
    acc
}

/// The scan of [`bench`]: 4000 hits per line, 1.3 m apart.
fn scan(i: u64) -> DVec3 {
    DVec3::new(
        X0 + (i % 4000) as f64 * 1.3,
        Y0 - (i / 4000) as f64 * 1.3,
        0.0,
    )
}

fn bench<M: Measurement>(c: &mut Criterion<M>, group: &str) {
    let (set, island) = chain(Relief::None);
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    g.throughput(Throughput::Elements(HITS));
    // A camera-like raster scan: 4000 hits per line, 1.3 m apart, over 2500 lines (beyond the
    // 7.68 km image, so tiling is exercised too).
    g.bench_function("drape+material+texture, 10M hits, scan", |b| {
        b.iter(|| run(&set, island, false, scan))
    });
    // The same scan with a relief map on the island, and the plain set asked for normals too
    // (no map: the hit's own), in turn with the plain scan: run the group more than once and
    // compare medians, as criterion measures one function after the other.
    let (bump, island_b) = chain(Relief::Bump);
    let (normal, island_n) = chain(Relief::Normal);
    g.bench_function("drape+material+texture, 10M hits, scan + bump", |b| {
        b.iter(|| run(&bump, island_b, true, scan))
    });
    g.bench_function(
        "drape+material+texture, 10M hits, scan, normals asked",
        |b| b.iter(|| run(&set, island, true, scan)),
    );
    g.bench_function("drape+material+texture, 10M hits, scan + normal", |b| {
        b.iter(|| run(&normal, island_n, true, scan))
    });
    // Incoherent hits: points scattered by a hash over a 20 km square.
    g.bench_function("drape+material+texture, 10M hits, scattered", |b| {
        b.iter(|| {
            run(&set, island, false, |i| {
                let h = splitmix64(i);
                let x = (h & 0xFFFF_FFFF) as f64 / 4294967296.0 * 20_000.0;
                let y = (h >> 32) as f64 / 4294967296.0 * 20_000.0;
                DVec3::new(X0 - 5000.0 + x, Y0 + 5000.0 - y, 0.0)
            })
        })
    });
    g.finish();
    black_box(&set);
}

fn wall(c: &mut Criterion) {
    bench(c, "maps");
}

fn cpu(c: &mut Criterion<CpuTime>) {
    bench(c, "maps-cpu");
}

criterion_group!(benches, wall);
criterion_group! {
    name = cpu_benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cpu
}
criterion_main!(benches, cpu_benches);
