//! Drape projector: hand-worked world points → texels for every origin, flip and extend
//! combination; the border rule; repeat's period; mirror's continuity; bad parameters.

use glam::{DVec2, DVec3};
use mottle::project::{
    DrapeConfig, DrapeProjector, Extend, Origin, ProjectorConfig, Texel, TexelFrame,
};
use proptest::prelude::*;

/// A world (or UV) point and the grid texel it must land on.
type Case = ((f64, f64), (i64, i64));
/// A grid index and the image index under repeat, mirror, clamp and none.
type AxisRow = (i64, [Option<usize>; 4]);

/// A 4 × 3 image of 30 m × 10 m texels with its origin corner at UTM-like (500 000, 4 200 000).
const W: usize = 4;
const H: usize = 3;
const X0: f64 = 500_000.0;
const Y0: f64 = 4_200_000.0;
const GX: f64 = 30.0;
const GY: f64 = 10.0;

/// (x, y) → grid texel (i, j) of the *unflipped, unbounded* grid, worked by hand from
/// col = (x − x₀)/gsd_x and row = (y₀ − y)/gsd_y (upper-left) or row = H − (y − y₀)/gsd_y
/// (lower-left). Points exactly on a border go right (+x) and below (−y).
const UPPER_LEFT: &[Case] = &[
    ((500_000.0, 4_200_000.0), (0, 0)),   // the insert corner itself
    ((500_029.9, 4_199_990.1), (0, 0)),   // col 0.997, row 0.99
    ((500_030.0, 4_199_990.0), (1, 1)),   // exactly on a texel corner → right-below
    ((500_030.0, 4_199_995.0), (1, 0)),   // on a vertical border only
    ((500_015.0, 4_199_990.0), (0, 1)),   // on a horizontal border only
    ((500_119.5, 4_199_970.5), (3, 2)),   // last texel
    ((500_120.0, 4_199_970.0), (4, 3)),   // the far corner: first texel of the next tile
    ((499_999.5, 4_200_000.5), (-1, -1)), // just above-left of the insert point
    ((499_880.0, 4_200_030.0), (-4, -3)), // exactly one tile up-left
    ((500_250.0, 4_199_905.0), (8, 9)),   // col 8.33, row 9.5
];

const LOWER_LEFT: &[Case] = &[
    ((500_000.0, 4_200_000.5), (0, 2)),  // row 3 − 0.05
    ((500_000.0, 4_200_000.0), (0, 3)),  // on the bottom edge: the texel below (next tile)
    ((500_030.0, 4_200_010.0), (1, 2)),  // a corner → right-below
    ((500_045.0, 4_200_030.0), (1, 0)),  // on the top edge: the texel below is row 0
    ((500_045.0, 4_200_030.5), (1, -1)), // just above the top edge
    ((499_999.0, 4_199_995.0), (-1, 3)), // row 3 + 0.5
    ((500_120.0, 4_199_970.0), (4, 6)),  // one tile below-right of the insert point
];

/// Grid index → image index on a 4-texel axis, by hand from the definitions in `Extend`.
fn axis4(e: Extend, i: i64) -> Option<usize> {
    let table: &[AxisRow] = &[
        //        repeat    mirror    clamp     none
        (-4, [Some(0), Some(3), Some(0), None]),
        (-1, [Some(3), Some(0), Some(0), None]),
        (0, [Some(0), Some(0), Some(0), Some(0)]),
        (1, [Some(1), Some(1), Some(1), Some(1)]),
        (3, [Some(3), Some(3), Some(3), Some(3)]),
        (4, [Some(0), Some(3), Some(3), None]),
        (8, [Some(0), Some(0), Some(3), None]),
    ];
    lookup(table, e, i)
}

/// The same for a 3-texel axis.
fn axis3(e: Extend, j: i64) -> Option<usize> {
    let table: &[AxisRow] = &[
        (-3, [Some(0), Some(2), Some(0), None]),
        (-1, [Some(2), Some(0), Some(0), None]),
        (0, [Some(0), Some(0), Some(0), Some(0)]),
        (1, [Some(1), Some(1), Some(1), Some(1)]),
        (2, [Some(2), Some(2), Some(2), Some(2)]),
        (3, [Some(0), Some(2), Some(2), None]),
        (6, [Some(0), Some(0), Some(2), None]),
        (9, [Some(0), Some(2), Some(2), None]),
    ];
    lookup(table, e, j)
}

fn lookup(table: &[AxisRow], e: Extend, k: i64) -> Option<usize> {
    let col = EXTENDS.iter().position(|&x| x == e).unwrap();
    table
        .iter()
        .find(|r| r.0 == k)
        .unwrap_or_else(|| panic!("no hand value for {k}"))
        .1[col]
}

const EXTENDS: [Extend; 4] = [Extend::Repeat, Extend::Mirror, Extend::Clamp, Extend::None];

#[test]
fn known_points_land_on_known_texels_for_every_origin_flip_and_extend() {
    let mut cases = 0;
    for (origin, table) in [
        (Origin::UpperLeft, UPPER_LEFT),
        (Origin::LowerLeft, LOWER_LEFT),
    ] {
        for flip_x in [false, true] {
            for flip_y in [false, true] {
                for ex in EXTENDS {
                    for ey in EXTENDS {
                        let frame = TexelFrame::new(W, H)
                            .with_flips(flip_x, flip_y)
                            .with_extend(ex, ey);
                        let d = DrapeProjector::new(
                            DVec2::new(X0, Y0),
                            DVec2::new(GX, GY),
                            origin,
                            frame,
                        )
                        .unwrap();
                        for &((x, y), (i, j)) in table {
                            let want = match (axis4(ex, i), axis3(ey, j)) {
                                (Some(c), Some(r)) => Some(Texel {
                                    col: if flip_x { W - 1 - c } else { c },
                                    row: if flip_y { H - 1 - r } else { r },
                                }),
                                _ => None,
                            };
                            for z in [0.0, -250.0, 8848.0] {
                                let got = d.texel(DVec3::new(x, y, z));
                                assert_eq!(
                                    got, want,
                                    "({x}, {y}, {z}) {origin:?} flip ({flip_x}, {flip_y}) extend \
                                     ({ex:?}, {ey:?})"
                                );
                            }
                            cases += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(cases, (UPPER_LEFT.len() + LOWER_LEFT.len()) * 4 * 16);
}

#[test]
fn config_builds_the_same_projector_and_axis_overrides_apply() {
    let toml = r#"
        type = "drape"
        insert = [500000.0, 4200000.0, 12.0]
        gsd_x = 30.0
        gsd_y = 10.0
        origin = "lower-left"
        flip_y = true
        extend = "mirror"
        extend_y = "none"
    "#;
    let config: ProjectorConfig = toml::from_str(toml).unwrap();
    let p = config.build(W, H).unwrap();
    let f = p.frame();
    assert_eq!(
        (f.extend_x, f.extend_y, f.flip_x, f.flip_y),
        (Extend::Mirror, Extend::None, false, true)
    );
    let mottle::project::Projector::Drape(d) = p else {
        panic!("a drape")
    };
    assert_eq!(
        (d.insert(), d.gsd(), d.origin()),
        (DVec2::new(X0, Y0), DVec2::new(GX, GY), Origin::LowerLeft)
    );
}

#[test]
fn bad_drape_parameters_are_refused_with_the_value() {
    let build = |toml: &str| {
        toml::from_str::<ProjectorConfig>(toml)
            .unwrap()
            .build(4, 4)
            .unwrap_err()
            .to_string()
    };
    for (gsd, shown) in [("0.0", "gsd_x = 0"), ("-2.5", "gsd_x = -2.5")] {
        let e = build(&format!("type = \"drape\"\ninsert = [0, 0]\ngsd = {gsd}"));
        assert!(e.contains(shown) && e.contains("> 0"), "{e}");
    }
    let e = build("type = \"drape\"\ninsert = [0, 0]\ngsd_x = 1.0\ngsd_y = -1.0");
    assert!(e.contains("gsd_y = -1"), "{e}");
    let e = build("type = \"drape\"\ninsert = [0, 0]\ngsd = nan");
    assert!(e.contains("gsd_x = NaN"), "{e}");
    let e = build("type = \"drape\"\ninsert = [0]\ngsd = 1.0");
    assert!(e.contains("insert = [0.0]") && e.contains("[x, y]"), "{e}");
    let e = build("type = \"drape\"\ninsert = [0, 0]");
    assert!(e.contains("no texel size"), "{e}");
    let e = build("type = \"drape\"\ninsert = [0, 0]\ngsd = 1.0\ngsd_x = 2.0");
    assert!(e.contains("either gsd alone"), "{e}");
    let e = toml::from_str::<ProjectorConfig>(
        "type = \"drape\"\ninsert = [0, 0]\ngsd = 1\nextend = \"wrap\"",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("wrap") && e.contains("repeat"), "{e}");
    let e =
        toml::from_str::<ProjectorConfig>("type = \"drape\"\ninsert = [0, 0]\ngsd = 1\ngds_x = 2")
            .unwrap_err()
            .to_string();
    assert!(e.contains("gds_x"), "{e}");
}

#[test]
fn mirror_is_continuous_across_every_edge() {
    // Walking across the image edge in small steps, the texel index changes by at most one and
    // the texels just either side of an edge are the same edge texel.
    let frame = TexelFrame::new(W, H).with_extend(Extend::Mirror, Extend::Mirror);
    let d = DrapeProjector::new(
        DVec2::new(X0, Y0),
        DVec2::new(GX, GY),
        Origin::UpperLeft,
        frame,
    )
    .unwrap();
    let eps = 1e-6;
    for k in -3..=3i64 {
        let edge = X0 + k as f64 * W as f64 * GX;
        let a = d.texel(DVec3::new(edge - eps, Y0 - 5.0, 0.0)).unwrap();
        let b = d.texel(DVec3::new(edge + eps, Y0 - 5.0, 0.0)).unwrap();
        assert_eq!(a.col, b.col, "x edge {k}");
        let edge = Y0 - k as f64 * H as f64 * GY;
        let a = d.texel(DVec3::new(X0 + 5.0, edge - eps, 0.0)).unwrap();
        let b = d.texel(DVec3::new(X0 + 5.0, edge + eps, 0.0)).unwrap();
        assert_eq!(a.row, b.row, "y edge {k}");
    }
    let mut prev = d.texel(DVec3::new(X0 - 1000.0, Y0, 0.0)).unwrap().col as i64;
    let mut x = X0 - 1000.0;
    while x < X0 + 1000.0 {
        let c = d.texel(DVec3::new(x, Y0, 0.0)).unwrap().col as i64;
        assert!((c - prev).abs() <= 1, "jump {prev} → {c} at x = {x}");
        prev = c;
        x += 0.7;
    }
}

#[test]
fn decimal_gsd_borders_follow_the_rounded_quotient() {
    // 0.1 is not exact in f64: the border at 3 × 0.1 is where (x − x₀)/0.1 reaches 3.
    let d = DrapeProjector::new(
        DVec2::ZERO,
        DVec2::splat(0.1),
        Origin::UpperLeft,
        TexelFrame::new(10, 10),
    )
    .unwrap();
    // In f64, 0.3 / 0.1 = 2.9999999999999996: the point is still in texel 2 (a multiplication
    // by 1/0.1 would give 3.0000000000000004 and texel 3).
    assert_eq!(d.texel(DVec3::new(0.3, -0.05, 0.0)).unwrap().col, 2);
    assert_eq!(
        d.texel(DVec3::new(0.30000000000000004, -0.05, 0.0))
            .unwrap()
            .col,
        3
    );
    assert_eq!(d.texel(DVec3::new(0.25, -0.05, 0.0)).unwrap().col, 2);
}

proptest! {
    #[test]
    fn repeat_has_period_w_gsd_and_h_gsd(
        x in -1.0e5f64..1.0e5, y in -1.0e5f64..1.0e5, kx in -50i64..50, ky in -50i64..50,
        flip_x: bool, flip_y: bool, lower: bool,
    ) {
        // gsd 0.25 and 2.5 m: tile sizes 1 m and 7.5 m are exact in f64, so shifted points
        // are exactly representable shifts (away from rounding at borders).
        let origin = if lower { Origin::LowerLeft } else { Origin::UpperLeft };
        let frame = TexelFrame::new(W, H).with_flips(flip_x, flip_y);
        let d = DrapeProjector::new(DVec2::new(X0, Y0), DVec2::new(0.25, 2.5), origin, frame).unwrap();
        let p = DVec3::new(X0 + x, Y0 + y, 0.0);
        let q = p + DVec3::new(kx as f64 * W as f64 * 0.25, ky as f64 * H as f64 * 2.5, 0.0);
        prop_assert_eq!(d.texel(p), d.texel(q));
    }

    #[test]
    fn extend_and_flip_commute(k in -1000i64..1000, n in 1usize..9) {
        for e in [Extend::Repeat, Extend::Mirror, Extend::Clamp] {
            let flip = |i: i64| n as i64 - 1 - i;
            let a = e.apply(k, n).map(|i| flip(i as i64));
            let b = e.apply(flip(k), n).map(|i| i as i64);
            prop_assert_eq!(a, b, "{:?}", e);
        }
    }

    #[test]
    fn drape_config_round_trips_through_toml(gsd in 0.001f64..100.0, x in -1e6f64..1e6) {
        let c = ProjectorConfig::Drape(DrapeConfig::new([x, -x], gsd));
        let text = toml::to_string(&c).unwrap();
        prop_assert_eq!(toml::from_str::<ProjectorConfig>(&text).unwrap(), c);
    }
}
