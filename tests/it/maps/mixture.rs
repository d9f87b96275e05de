//! Mixture maps: normalised abundances, zero texels, bilinear blending, chaining, and the weights
//! of every evaluation summing to 1.

use crate::support::maps::*;
use glam::{DVec2, DVec3};
use mottle::geometry::MaterialId;
use mottle::maps::*;
use mottle::project::{DrapeProjector, Origin, Projector, Sampling, TexelFrame};
use mottle::select::{material_key, random_curve};
use mottle::trace::Hit;
use proptest::prelude::*;

/// A 3 × 1 strip of 3-band abundances (band-sequential): texel 0 = (2, 1, 1), texel 1 = (0, 0, 0),
/// texel 2 = (0, 0, 5).
fn strip() -> mottle::io::raster::Raster {
    float(3, 1, 3, vec![2.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 5.0])
}

fn set_with(sampling: Sampling) -> (MapSet, [MaterialId; 4]) {
    let mut reg = MaterialRegistry::new();
    let ids = ["field", "grass", "soil", "rock"].map(|n| reg.add(n, 1).unwrap());
    let p = DrapeProjector::new(
        DVec2::ZERO,
        DVec2::ONE,
        Origin::UpperLeft,
        TexelFrame::new(3, 1),
    )
    .unwrap();
    let map = MixtureMap::new(
        "fractions",
        &strip(),
        Projector::Drape(p),
        sampling,
        ids[1..].to_vec(),
    )
    .unwrap();
    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(map, &[ids[0]]).unwrap();
    (b.build().unwrap(), ids)
}

fn at(x: f64, m: MaterialId) -> Hit {
    Hit::at_point(DVec3::new(x, -0.5, 0.0), m)
}

fn weights(e: &Evaluation) -> Vec<(MaterialId, f64)> {
    e.contributions()
        .iter()
        .map(|c| (c.material, c.weight as f64))
        .collect()
}

fn assert_weights(got: Vec<(MaterialId, f64)>, want: &[(MaterialId, f64)]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for ((gm, gw), (wm, ww)) in got.iter().zip(want) {
        assert_eq!(gm, wm);
        assert!((gw - ww).abs() < 1e-6, "{got:?} vs {want:?}");
    }
}

#[test]
fn nearest_abundances_are_normalised_and_zero_texels_keep_the_surface() {
    let (set, [field, grass, soil, rock]) = set_with(Sampling::Nearest);
    assert_weights(
        weights(&set.evaluate(&at(0.5, field))),
        &[(grass, 0.5), (soil, 0.25), (rock, 0.25)],
    );
    assert_weights(weights(&set.evaluate(&at(1.5, field))), &[(field, 1.0)]);
    assert_weights(weights(&set.evaluate(&at(2.5, field))), &[(rock, 1.0)]);
}

#[test]
fn bilinear_blends_the_normalised_texels() {
    let (set, [field, grass, soil, rock]) = set_with(Sampling::Bilinear);
    // Half-way between texel 0 and 1 centres: ½·(½, ¼, ¼) + ½·(surface).
    assert_weights(
        weights(&set.evaluate(&at(1.0, field))),
        &[(grass, 0.25), (soil, 0.125), (rock, 0.125), (field, 0.5)],
    );
    // A quarter of the way from texel 1 to texel 2: ¾ surface, ¼ rock.
    assert_weights(
        weights(&set.evaluate(&at(1.75, field))),
        &[(rock, 0.25), (field, 0.75)],
    );
    // Across the repeat seam, between texel 2 and texel 0.
    assert_weights(
        weights(&set.evaluate(&at(3.0, field))),
        &[(grass, 0.25), (soil, 0.125), (rock, 0.625)],
    );
}

#[test]
fn negative_abundances_and_too_many_materials_are_refused() {
    let mut reg = MaterialRegistry::new();
    let ids: Vec<MaterialId> = (0..10)
        .map(|i| reg.add(&format!("m{i}"), 1).unwrap())
        .collect();
    let p = |w| {
        Projector::Drape(
            DrapeProjector::new(
                DVec2::ZERO,
                DVec2::ONE,
                Origin::UpperLeft,
                TexelFrame::new(w, 1),
            )
            .unwrap(),
        )
    };
    let r = float(2, 1, 2, vec![0.5, 0.2, 0.5, -0.01]);
    let e = MixtureMap::new("unmixed", &r, p(2), Sampling::Nearest, ids[..2].to_vec())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'unmixed'")
            && e.contains("-0.01")
            && e.contains("band 2")
            && e.contains("(col 1, row 0)"),
        "{e}"
    );
    let r = float(1, 1, 9, vec![1.0; 9]);
    let e = MixtureMap::new("wide", &r, p(1), Sampling::Nearest, ids[..9].to_vec())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'wide'") && e.contains("9 materials") && e.contains("1 to 8"),
        "{e}"
    );
}

#[test]
fn mixture_materials_carry_their_own_curve_maps() {
    let mut reg = MaterialRegistry::new();
    let field = reg.add("field", 1).unwrap();
    let grass = reg.add("grass", 43).unwrap();
    let soil = reg.add("soil", 1).unwrap();
    let p = DrapeProjector::new(
        DVec2::ZERO,
        DVec2::ONE,
        Origin::UpperLeft,
        TexelFrame::new(1, 1),
    )
    .unwrap();
    let r = float(1, 1, 2, vec![3.0, 1.0]);
    let mix = MixtureMap::new(
        "fractions",
        &r,
        Projector::Drape(p),
        Sampling::Nearest,
        vec![grass, soil],
    )
    .unwrap();
    let rp = DrapeProjector::new(
        DVec2::ZERO,
        DVec2::splat(0.1),
        Origin::UpperLeft,
        TexelFrame::new(100, 100),
    )
    .unwrap();
    let tex = TextureMap::random(
        "grass random",
        Projector::Drape(rp),
        5,
        material_key("grass"),
        43,
    );
    let mut b = MapSetBuilder::new(&reg);
    b.add_material_level(mix, &[field]).unwrap();
    b.add_curve_level(tex, grass).unwrap();
    let set = b.build().unwrap();
    let e = set.evaluate(&Hit::at_point(DVec3::new(0.35, -0.72, 0.0), field));
    let c = e.contributions();
    assert_eq!(c.len(), 2);
    assert_eq!(
        (c[0].material, c[0].curve),
        (grass, random_curve(5, material_key("grass"), 3, 7, 43))
    );
    assert!((c[0].weight - 0.75).abs() < 1e-7);
    assert_eq!((c[1].material, c[1].curve), (soil, 0));
}

proptest! {
    /// Whatever the abundances, an evaluation is a hole or a list of positive weights summing
    /// to 1 within the capacity.
    #[test]
    fn weights_are_positive_and_sum_to_one(
        a in proptest::collection::vec(0.0f32..10.0, 12), x in -5.0f64..5.0, y in -5.0f64..5.0,
        bilinear: bool, zero in 0usize..4,
    ) {
        let mut reg = MaterialRegistry::new();
        let ids = ["s", "a", "b", "c"].map(|n| reg.add(n, 1).unwrap());
        let mut a = a;
        for k in 0..3 { a[k * 4 + zero] = 0.0; } // texel `zero` has no abundance
        let r = float(2, 2, 3, a);
        let sampling = if bilinear { Sampling::Bilinear } else { Sampling::Nearest };
        let p = DrapeProjector::new(DVec2::ZERO, DVec2::ONE, Origin::UpperLeft, TexelFrame::new(2, 2)).unwrap();
        let map = MixtureMap::new("m", &r, Projector::Drape(p), sampling, ids[1..].to_vec()).unwrap();
        let mut b = MapSetBuilder::new(&reg);
        b.add_material_level(map, &[ids[0]]).unwrap();
        let set = b.build().unwrap();
        let e = set.evaluate(&Hit::at_point(DVec3::new(x, y, 0.0), ids[0]));
        let c = e.contributions();
        prop_assert!(!e.is_hole() && !c.is_empty() && c.len() <= MAX_CONTRIBUTIONS);
        prop_assert!(c.iter().all(|c| c.weight > 0.0));
        prop_assert!((c.iter().map(|c| c.weight as f64).sum::<f64>() - 1.0).abs() < 1e-6);
    }
}
