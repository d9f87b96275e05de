//! Map evaluation allocates nothing per hit: a counting global allocator watches this thread
//! while hits go through the benchmark's chain (drape → material map → image and random texture
//! maps) and through a chain that takes the general walk (`mix` rule, mixture map); and a whole
//! pixel of the renderer, truth included, allocates nothing either.

#[path = "it/support/maps.rs"]
mod maps_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use glam::{DVec2, DVec3};
use maps_support::*;
use mottle::geometry::MaterialId;
use mottle::maps::*;
use mottle::project::{DrapeProjector, Extend, Origin, Projector, Sampling, TexelFrame};
use mottle::select::{TextureBand, TextureSelector, material_key, splitmix64};
use mottle::trace::Hit;

/// The system allocator, counting the allocations made by each thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

const X0: f64 = 500_000.0;
const Y0: f64 = 4_200_000.0;

fn drape(gsd: f64, w: usize, h: usize, extend: Extend) -> Projector {
    let frame = TexelFrame::new(w, h).with_extend(extend, extend);
    let p = DrapeProjector::new(
        DVec2::new(X0, Y0),
        DVec2::splat(gsd),
        Origin::UpperLeft,
        frame,
    );
    Projector::Drape(p.unwrap())
}

/// The chain of `benches/maps.rs`, and a variant whose classification blends (`mix`) and
/// whose vegetation carries a mixture map.
fn chain(blending: bool) -> (MapSet, MaterialId) {
    let marsh = family("spectra/usgs_splib07/vegetation_marsh_canopy.csv");
    let mut reg = MaterialRegistry::new();
    let island = reg.add("island", 1).unwrap();
    let water = reg.add("water", 1).unwrap();
    let veg = reg.add_family("vegetation", marsh.clone()).unwrap();
    let bare = reg.add("bare", 17).unwrap();
    let reed = reg.add("reed", 3).unwrap();
    let classes = read_single(CLASSES_PNG);
    let listed: &[(u32, Target)] = if blending {
        &[
            (0, Target::Material(water)),
            (170, Target::Material(bare)),
            (255, Target::Hole),
        ]
    } else {
        &[
            (0, Target::Material(water)),
            (85, Target::Material(veg)),
            (170, Target::Material(bare)),
            (255, Target::Hole),
        ]
    };
    let rule = if blending {
        UnlistedRule::Mix
    } else {
        UnlistedRule::Nearest
    };
    let entries = listed
        .iter()
        .map(|&(dc, t)| LutEntry::exact(dc, t))
        .collect();
    let lut = DcLut::new(entries, rule, 8).unwrap();
    let p = drape(30.0, classes.width(), classes.height(), Extend::Repeat);
    let landcover = MaterialMap::new("landcover", &classes, p, &lut).unwrap();

    let grass = read_single("textures/grass.png");
    let (w, h) = (grass.width(), grass.height());
    let band = TextureBand {
        raster: grass,
        bandpass: (0.4, 0.7),
    };
    let selector = TextureSelector::new(&marsh, &[band]).unwrap();
    let p = drape(0.5, w, h, Extend::Mirror);
    let texture = TextureMap::from_selector("grass", p, selector, marsh.n_curves()).unwrap();
    let p = drape(1.0, 1024, 1024, Extend::Repeat);
    let soil = TextureMap::random("soil", p, 9, material_key("bare"), 17);

    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(landcover, &[island]).unwrap();
    b.add_curve_level(texture, veg).unwrap();
    b.add_curve_level(soil, bare).unwrap();
    if blending {
        let fractions = float(2, 2, 2, vec![1.0, 0.0, 2.0, 0.0, 1.0, 0.0, 2.0, 3.0]);
        let p = drape(7.0, 2, 2, Extend::None);
        let mixture = MixtureMap::new("reeds", &fractions, p, Sampling::Bilinear, vec![veg, reed]);
        b.add_material_level(mixture.unwrap(), &[water]).unwrap();
    }
    (b.build().unwrap(), island)
}

/// Evaluates `n` hits scattered over 20 km around the maps; returns how many were holes,
/// single entries and blends, and how many allocations this thread made meanwhile.
fn evaluate_many(set: &MapSet, island: MaterialId, n: u64) -> ([usize; 3], usize) {
    let mut kinds = [0; 3];
    let before = allocations();
    for i in 0..n {
        let h = splitmix64(i);
        let x = (h & 0xFFFF_FFFF) as f64 / 4294967296.0 * 20_000.0;
        let y = (h >> 32) as f64 / 4294967296.0 * 20_000.0;
        let hit = Hit::at_point(DVec3::new(X0 - 5000.0 + x, Y0 + 5000.0 - y, 0.0), island);
        let e = set.evaluate(&hit);
        kinds[e.contributions().len().min(2)] += 1;
    }
    (kinds, allocations() - before)
}

#[test]
fn evaluating_hits_allocates_nothing() {
    for blending in [false, true] {
        let (set, island) = chain(blending);
        let (kinds, allocated) = evaluate_many(&set, island, 200_000);
        assert_eq!(
            allocated, 0,
            "blending = {blending}: {allocated} allocations"
        );
        // Holes and single entries always occur; blends exactly when the chain blends.
        assert!(kinds[0] > 0 && kinds[1] > 0, "{kinds:?}");
        assert_eq!(kinds[2] > 0, blending, "{kinds:?}");
    }
}

#[test]
fn the_counter_sees_an_allocation() {
    // The watch itself works: a Vec on this thread is counted.
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 10]);
    assert!(allocations() > before);
    drop(v);
}

// And the set is shared by the render threads as it is.
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<MapSet>();
};

/// A whole pixel — camera rays, hole-aware hits, map evaluation, shadow rays and the truth
/// (abundance, shadow, object id) — allocates nothing once the worker's scratch has grown: the
/// demo scene (material, texture and UV maps, holes, a sun), every truth product on.
#[test]
fn shading_pixels_with_their_truth_allocates_nothing() {
    use mottle::render::{PixelScratch, PixelShader, ShadingMaterials};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("demo/demo.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("width = 512\nheight = 512", "width = 64\nheight = 64");
    let scene = mottle::scene::Scene::from_text(&text, &path).unwrap();
    let shading = ShadingMaterials::prepare(&scene);
    let shader = PixelShader::for_scene(&scene, &shading);
    assert!(shader.layout.abundance > 0 && shader.layout.shadow);
    let mut record = vec![0.0f32; shader.layout.values_per_pixel()];
    let mut scratch = PixelScratch::default();
    shader.shade(&mut scratch, 0, 0, &mut record); // the scratch grows here, once
    let before = allocations();
    for row in 0..64 {
        for col in 0..64 {
            shader.shade(&mut scratch, col, row, &mut record);
        }
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations while shading 4096 pixels"
    );
}
