//! Material maps: the LUT rules, holes, chaining into texture maps, and a real classification
//! image reproduced exactly through a drape projector.

use crate::support::maps::*;
use glam::{DVec2, DVec3};
use mottle::geometry::MaterialId;
use mottle::io::raster::Samples;
use mottle::maps::*;
use mottle::project::{DrapeProjector, Origin, Projector, TexelFrame};
use mottle::select::{TextureBand, TextureSelector, material_key, random_curve};
use mottle::trace::Hit;

/// The classification PNG in `data/maps/` is exactly the thresholded Landsat image, so its
/// derivation (documented in `data/SOURCES.md`) can be checked and repeated.
#[test]
fn classification_png_is_the_thresholded_landsat_image() {
    let gray = read_single(LANDSAT_GRAY);
    let classes = read_single(CLASSES_PNG);
    assert_eq!(
        (classes.width(), classes.height()),
        (gray.width(), gray.height())
    );
    let (Samples::U8(g), Samples::U8(c)) = (gray.samples(), classes.samples()) else {
        panic!("both images are 8-bit")
    };
    let expect: Vec<u8> = g.iter().map(|&v| classify(v)).collect();
    assert!(
        expect == *c,
        "data/maps/bahamas_classes.png differs from the thresholded source"
    );
    // Every class is present in the real image.
    for (name, dc, _) in CLASSES {
        assert!(c.contains(&dc), "class {name} (DC {dc}) missing");
    }
}

/// Regenerate `data/maps/bahamas_classes.png` (run with `--ignored` after changing CLASSES).
#[test]
#[ignore]
fn regenerate_classification_png() {
    let gray = read_single(LANDSAT_GRAY);
    let Samples::U8(g) = gray.samples() else {
        panic!()
    };
    let c: Vec<u8> = g.iter().map(|&v| classify(v)).collect();
    write_gray_png(&data(CLASSES_PNG), gray.width(), gray.height(), &c);
}

fn registry(names: &[&str]) -> (MaterialRegistry, Vec<MaterialId>) {
    let mut r = MaterialRegistry::new();
    let ids = names.iter().map(|n| r.add(n, 1).unwrap()).collect();
    (r, ids)
}

/// UTM-like insert point: the upper-left corner of the classification at (500 000, 4 200 000).
const X0: f64 = 500_000.0;
const Y0: f64 = 4_200_000.0;
const GSD: f64 = 30.0;

#[test]
fn draped_classification_reproduces_its_labels_on_a_pixel_grid_including_tiled_copies() {
    let classes = read_single(CLASSES_PNG);
    let (w, h) = (classes.width(), classes.height());
    let names = ["island", "water", "vegetation", "bare", "cloud"];
    let (reg, ids) = registry(&names);
    let lut = DcLut::new(
        CLASSES
            .iter()
            .enumerate()
            .map(|(k, c)| LutEntry::exact(c.1 as u32, Target::Material(ids[k + 1])))
            .collect(),
        UnlistedRule::Error,
        8,
    )
    .unwrap();
    let frame = TexelFrame::new(w, h);
    let drape = DrapeProjector::new(
        DVec2::new(X0, Y0),
        DVec2::splat(GSD),
        Origin::UpperLeft,
        frame,
    )
    .unwrap();
    let map = MaterialMap::new("landcover", &classes, Projector::Drape(drape), &lut).unwrap();
    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(map, &[ids[0]]).unwrap();
    let set = b.build().unwrap();
    let label = |dc: f64| ids[1 + CLASSES.iter().position(|c| c.1 as f64 == dc).unwrap()];

    // Pixel centres and pixel upper-left corners (exactly on borders: they belong to the pixel
    // right-below), over a 3 × 3 block of tiles centred on the image.
    let mut checked = 0;
    for gr in -(h as i64)..2 * h as i64 {
        for gc in -(w as i64)..2 * w as i64 {
            let (c, r) = (
                gc.rem_euclid(w as i64) as usize,
                gr.rem_euclid(h as i64) as usize,
            );
            let want = label(classes.value(0, c, r));
            for offset in [0.5, 0.0] {
                let p = DVec3::new(
                    X0 + (gc as f64 + offset) * GSD,
                    Y0 - (gr as f64 + offset) * GSD,
                    12.5,
                );
                let got = set.evaluate(&Hit::at_point(p, ids[0])).single();
                assert_eq!(
                    got,
                    Some((want, 0)),
                    "grid texel ({gc}, {gr}), offset {offset}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 2 * 9 * w * h);
}

/// A 1 × 6 image with DCs 10, 13, 15, 20, 26, 30 and a LUT listing 10, 20 and 30.
fn lut_strip(rule: UnlistedRule) -> (MapSet, Vec<MaterialId>) {
    let (reg, ids) = registry(&["surface", "a", "b", "c"]);
    let raster = gray8(6, 1, vec![10, 13, 15, 20, 26, 30]);
    let entries = vec![
        LutEntry::exact(10, Target::Material(ids[1])),
        LutEntry::exact(20, Target::Material(ids[2])),
        LutEntry::exact(30, Target::Material(ids[3])),
    ];
    let lut = DcLut::new(entries, rule, 8).unwrap();
    let set = one_map_set(&reg, ids[0], &raster, &lut);
    (set, ids)
}

fn one_map_set(
    reg: &MaterialRegistry,
    on: MaterialId,
    raster: &mottle::io::raster::Raster,
    lut: &DcLut,
) -> MapSet {
    let frame = TexelFrame::new(raster.width(), raster.height());
    let p = DrapeProjector::new(DVec2::ZERO, DVec2::ONE, Origin::UpperLeft, frame).unwrap();
    let map = MaterialMap::new("strip", raster, Projector::Drape(p), lut).unwrap();
    let mut b = MapSetBuilder::new(reg);
    b.add_material_level(map, &[on]).unwrap();
    b.build().unwrap()
}

/// The hit on column `col` of a 1-row strip (gsd 1, insert at the origin).
fn at_col(col: usize, m: MaterialId) -> Hit {
    Hit::at_point(DVec3::new(col as f64 + 0.5, -0.5, 0.0), m)
}

fn weights(e: &Evaluation) -> Vec<(MaterialId, f64)> {
    e.contributions()
        .iter()
        .map(|c| (c.material, c.weight as f64))
        .collect()
}

#[test]
fn nearest_rule_takes_the_nearest_listed_dc_and_ties_go_low() {
    let (set, ids) = lut_strip(UnlistedRule::Nearest);
    let (a, b, c) = (ids[1], ids[2], ids[3]);
    // DCs 10, 13 (→10), 15 (half-way: →10), 20, 26 (→30), 30.
    let want = [a, a, a, b, c, c];
    for (col, m) in want.into_iter().enumerate() {
        assert_eq!(
            set.evaluate(&at_col(col, ids[0])).single(),
            Some((m, 0)),
            "col {col}"
        );
    }
}

#[test]
fn mix_rule_blends_the_bracketing_entries_by_dc_distance() {
    let (set, ids) = lut_strip(UnlistedRule::Mix);
    let (a, b, c) = (ids[1], ids[2], ids[3]);
    let want: [Vec<(MaterialId, f64)>; 6] = [
        vec![(a, 1.0)],
        vec![(a, 0.7), (b, 0.3)], // 13: (20 − 13)/10 of a, (13 − 10)/10 of b
        vec![(a, 0.5), (b, 0.5)],
        vec![(b, 1.0)],
        vec![(b, 0.4), (c, 0.6)], // 26: (30 − 26)/10 of b, (26 − 20)/10 of c
        vec![(c, 1.0)],
    ];
    for (col, w) in want.iter().enumerate() {
        let got = weights(&set.evaluate(&at_col(col, ids[0])));
        assert_eq!(got.len(), w.len(), "col {col}: {got:?}");
        for ((gm, gw), (wm, ww)) in got.iter().zip(w) {
            assert_eq!(gm, wm, "col {col}");
            // Weights are f32: equal to the hand value within f32 rounding.
            assert!(
                (gw - ww).abs() < 1e-7,
                "col {col}: weight {gw}, expected {ww}"
            );
        }
    }
}

#[test]
fn mix_rule_outside_the_listed_range_uses_the_single_neighbour() {
    let (reg, ids) = registry(&["surface", "a", "b"]);
    let raster = gray8(3, 1, vec![0, 50, 255]);
    let lut = DcLut::new(
        vec![
            LutEntry::range(10, 19, Target::Material(ids[1])),
            LutEntry::exact(100, Target::Material(ids[2])),
        ],
        UnlistedRule::Mix,
        8,
    )
    .unwrap();
    let set = one_map_set(&reg, ids[0], &raster, &lut);
    assert_eq!(set.evaluate(&at_col(0, ids[0])).single(), Some((ids[1], 0)));
    // 50 lies between the range's top (19) and 100: weight of b = (50 − 19)/(100 − 19).
    let w = weights(&set.evaluate(&at_col(1, ids[0])));
    assert_eq!(w[0].0, ids[1]);
    assert!((w[1].1 - 31.0 / 81.0).abs() < 1e-7, "{w:?}");
    assert_eq!(set.evaluate(&at_col(2, ids[0])).single(), Some((ids[2], 0)));
}

#[test]
fn keep_rule_and_dc_ranges() {
    let (reg, ids) = registry(&["surface", "a"]);
    let raster = gray8(4, 1, vec![5, 9, 10, 11]);
    let lut = DcLut::new(
        vec![LutEntry::range(5, 10, Target::Material(ids[1]))],
        UnlistedRule::Keep,
        8,
    )
    .unwrap();
    let set = one_map_set(&reg, ids[0], &raster, &lut);
    let got: Vec<_> = (0..4)
        .map(|c| set.evaluate(&at_col(c, ids[0])).single())
        .collect();
    assert_eq!(
        got,
        [
            Some((ids[1], 0)),
            Some((ids[1], 0)),
            Some((ids[1], 0)),
            Some((ids[0], 0))
        ]
    );
}

#[test]
fn null_material_cuts_a_hole_and_partial_holes_follow_the_majority() {
    let (reg, ids) = registry(&["surface", "a"]);
    // DC 0 → a, DC 10 → null; under `mix`, 3 is 30 % hole (kept, renormalised), 6 is 60 % (hole).
    let raster = gray8(4, 1, vec![10, 0, 3, 6]);
    let lut = DcLut::new(
        vec![
            LutEntry::exact(0, Target::Material(ids[1])),
            LutEntry::exact(10, Target::Hole),
        ],
        UnlistedRule::Mix,
        8,
    )
    .unwrap();
    let set = one_map_set(&reg, ids[0], &raster, &lut);
    assert!(set.evaluate(&at_col(0, ids[0])).is_hole());
    assert_eq!(set.evaluate(&at_col(1, ids[0])).single(), Some((ids[1], 0)));
    let e = set.evaluate(&at_col(2, ids[0]));
    assert_eq!(weights(&e), [(ids[1], 1.0)]);
    assert!(set.evaluate(&at_col(3, ids[0])).is_hole());
}

#[test]
fn off_the_image_with_extend_none_keeps_the_surface_material() {
    let (reg, ids) = registry(&["surface", "a"]);
    let raster = gray8(2, 1, vec![1, 1]);
    let lut = DcLut::new(
        vec![LutEntry::exact(1, Target::Material(ids[1]))],
        UnlistedRule::Error,
        8,
    )
    .unwrap();
    let frame = TexelFrame::new(2, 1).with_extend(
        mottle::project::Extend::None,
        mottle::project::Extend::Repeat,
    );
    let p = DrapeProjector::new(DVec2::ZERO, DVec2::ONE, Origin::UpperLeft, frame).unwrap();
    let map = MaterialMap::new("strip", &raster, Projector::Drape(p), &lut).unwrap();
    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(map, &[ids[0]]).unwrap();
    let set = b.build().unwrap();
    assert_eq!(set.evaluate(&at_col(1, ids[0])).single(), Some((ids[1], 0)));
    assert_eq!(set.evaluate(&at_col(2, ids[0])).single(), Some((ids[0], 0)));
    let left = Hit::at_point(DVec3::new(-0.25, -0.5, 0.0), ids[0]);
    assert_eq!(set.evaluate(&left).single(), Some((ids[0], 0)));
}

/// A material map on "terrain" assigns "grass" (DC 1) or "soil" (DC 2); grass carries a texture
/// map driven by the real grass photo, soil a random-mode texture map. The chain must give
/// exactly the texture selector's index (or the random hash) at every texel.
#[test]
fn chained_material_map_then_texture_map_yields_the_texture_curve_indices() {
    let grass_family = family("spectra/usgs_splib07/vegetation_marsh_canopy.csv");
    let mut reg = MaterialRegistry::new();
    let terrain = reg.add("terrain", 1).unwrap();
    let grass = reg.add_family("grass", grass_family.clone()).unwrap();
    let soil = reg.add("soil", 17).unwrap();

    // Material map: 8 × 8 texels of 4 m, left half grass, right half soil.
    let dcs: Vec<u8> = (0..64).map(|i| if i % 8 < 4 { 1 } else { 2 }).collect();
    let classes = gray8(8, 8, dcs);
    let lut = DcLut::new(
        vec![
            LutEntry::exact(1, Target::Material(grass)),
            LutEntry::exact(2, Target::Material(soil)),
        ],
        UnlistedRule::Error,
        8,
    )
    .unwrap();
    let mp = DrapeProjector::new(
        DVec2::new(0.0, 32.0),
        DVec2::splat(4.0),
        Origin::UpperLeft,
        TexelFrame::new(8, 8),
    )
    .unwrap();
    let mmap = MaterialMap::new("classes", &classes, Projector::Drape(mp), &lut).unwrap();

    // Texture map: the 512 × 512 grass photo at 1/16 m per texel, 0.4–0.7 µm.
    let texture = read_single("textures/grass.png");
    let band = TextureBand {
        raster: texture.clone(),
        bandpass: (0.4, 0.7),
    };
    let selector = TextureSelector::new(&grass_family, std::slice::from_ref(&band)).unwrap();
    let reference = TextureSelector::new(&grass_family, &[band]).unwrap();
    let tp = DrapeProjector::new(
        DVec2::new(0.0, 32.0),
        DVec2::splat(0.0625),
        Origin::UpperLeft,
        TexelFrame::new(512, 512),
    )
    .unwrap();
    let tmap = TextureMap::from_selector(
        "grass texture",
        Projector::Drape(tp),
        selector,
        grass_family.n_curves(),
    )
    .unwrap();
    let rp = DrapeProjector::new(
        DVec2::new(0.0, 32.0),
        DVec2::splat(0.5),
        Origin::UpperLeft,
        TexelFrame::new(64, 64),
    )
    .unwrap();
    let key = material_key("soil");
    let rmap = TextureMap::random("soil random", Projector::Drape(rp), 42, key, 17);

    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(mmap, &[terrain]).unwrap();
    b.add_curve_level(tmap, grass).unwrap();
    b.add_curve_level(rmap, soil).unwrap();
    let set = b.build().unwrap();

    let mut distinct = std::collections::BTreeSet::new();
    // The grass half (x < 16 m) covers texture columns 0..256; the same points shifted 16 m
    // east fall on soil.
    for row in 0..512 {
        for col in 0..256 {
            // The centre of texture texel (col, row), then a point of the soil's random grid.
            let p = DVec3::new(
                (col as f64 + 0.5) * 0.0625,
                32.0 - (row as f64 + 0.5) * 0.0625,
                0.0,
            );
            let got = set.evaluate(&Hit::at_point(p, terrain)).single().unwrap();
            assert_eq!(
                got,
                (grass, reference.index_at(col, row)),
                "texel ({col}, {row})"
            );
            distinct.insert(got.1);
            let q = p + DVec3::new(16.0, 0.0, 0.0);
            let (rc, rr) = (
                (q.x / 0.5).floor() as u64,
                ((32.0 - q.y) / 0.5).floor() as u64,
            );
            let got = set.evaluate(&Hit::at_point(q, terrain)).single().unwrap();
            assert_eq!(got, (soil, random_curve(42, key, rc, rr, 17)));
        }
    }
    assert!(
        distinct.len() > 5,
        "the texture should drive several curves: {distinct:?}"
    );
}
