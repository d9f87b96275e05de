//! Sampling: nearest texel and bilinear interpolation, checked against a naive reference.

use glam::DVec2;
use mottle::project::{Extend, TexelFrame};
use proptest::prelude::*;

/// A 5 × 4 test image with distinct values.
fn image(c: usize, r: usize) -> f64 {
    ((c * 7 + r * 13) % 17) as f64 + 0.25 * c as f64
}

fn bilinear_value(f: &TexelFrame, g: DVec2) -> Option<f64> {
    let b = f.bilinear(g)?;
    Some(
        b.texels
            .iter()
            .zip(b.weights)
            .map(|(t, w)| w * image(t.col, t.row))
            .sum(),
    )
}

/// Naive reference: the tent-filter sum over every texel centre of the (extended) image within
/// reach, i.e. Σ max(0, 1 − |x − cᵢ|)·max(0, 1 − |y − cⱼ|)·I(extend(i), extend(j)).
fn naive(f: &TexelFrame, g: DVec2) -> f64 {
    let tent = |d: f64| (1.0 - d.abs()).max(0.0);
    let mut sum = 0.0;
    for j in (g.y.floor() as i64 - 2)..=(g.y.floor() as i64 + 2) {
        for i in (g.x.floor() as i64 - 2)..=(g.x.floor() as i64 + 2) {
            let w = tent(g.x - (i as f64 + 0.5)) * tent(g.y - (j as f64 + 0.5));
            if w > 0.0 {
                let t = f.texel(i, j).unwrap();
                sum += w * image(t.col, t.row);
            }
        }
    }
    sum
}

#[test]
fn bilinear_at_texel_centres_equals_the_texel() {
    for flip in [false, true] {
        let f = TexelFrame::new(5, 4).with_flips(flip, !flip);
        for r in 0..4 {
            for c in 0..5 {
                let g = DVec2::new(c as f64 + 0.5, r as f64 + 0.5);
                let t = f.nearest(g).unwrap();
                assert_eq!(
                    bilinear_value(&f, g),
                    Some(image(t.col, t.row)),
                    "centre ({c}, {r})"
                );
                assert_eq!(f.bilinear(g).unwrap().weights, [1.0, 0.0, 0.0, 0.0]);
            }
        }
    }
}

#[test]
fn bilinear_half_way_between_centres_is_the_mean() {
    let f = TexelFrame::new(5, 4);
    let v = bilinear_value(&f, DVec2::new(2.0, 1.5)).unwrap();
    assert_eq!(v, (image(1, 1) + image(2, 1)) / 2.0);
    let v = bilinear_value(&f, DVec2::new(2.0, 2.0)).unwrap();
    assert_eq!(
        v,
        (image(1, 1) + image(2, 1) + image(1, 2) + image(2, 2)) / 4.0
    );
    // Across the repeat seam: between the last and the first column.
    let v = bilinear_value(&f, DVec2::new(5.0, 0.5)).unwrap();
    assert_eq!(v, (image(4, 0) + image(0, 0)) / 2.0);
}

#[test]
fn bilinear_with_extend_none_clamps_inside_and_gives_nothing_outside() {
    let f = TexelFrame::new(5, 4).with_extend(Extend::None, Extend::None);
    // Within the first texel but left of its centre: only the edge column (clamped).
    assert_eq!(bilinear_value(&f, DVec2::new(0.1, 0.5)), Some(image(0, 0)));
    assert_eq!(bilinear_value(&f, DVec2::new(-0.1, 0.5)), None);
    assert_eq!(bilinear_value(&f, DVec2::new(4.9, 3.9)), Some(image(4, 3)));
    assert_eq!(bilinear_value(&f, DVec2::new(5.0, 1.0)), None);
}

#[test]
fn non_finite_grid_points_give_no_texel() {
    let f = TexelFrame::new(5, 4);
    assert_eq!(f.nearest(DVec2::new(f64::NAN, 0.0)), None);
    assert!(f.bilinear(DVec2::new(0.0, f64::INFINITY)).is_none());
}

proptest! {
    #[test]
    fn bilinear_equals_the_naive_tent_filter(
        x in -20.0f64..25.0, y in -20.0f64..25.0, e in 0usize..3, flip_x: bool, flip_y: bool,
    ) {
        let ext = [Extend::Repeat, Extend::Mirror, Extend::Clamp][e];
        let f = TexelFrame::new(5, 4).with_extend(ext, ext).with_flips(flip_x, flip_y);
        let g = DVec2::new(x, y);
        let got = bilinear_value(&f, g).unwrap();
        let want = naive(&f, g);
        prop_assert!((got - want).abs() < 1e-9, "{} vs {}", got, want);
        let w = f.bilinear(g).unwrap().weights;
        prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        prop_assert!(w.iter().all(|&w| w >= 0.0));
    }
}
