//! Hand-worked selections (docs/theory.md §3): three curves, 4×4 textures, exact expected index
//! maps, ties included. Every z-score below is worked out in the comments; values are dyadic
//! fractions so the arithmetic that decides the ties is exact.

use mottle::io::raster::{Raster, Samples};
use mottle::select::{TextureBand, TextureSelector, bandpass_mean};
use mottle::spectral::{CurveFamily, Wavelengths};

/// Grid 0.5, 0.6, 0.7, 0.8 µm.
fn family(curves: &[[f64; 4]]) -> CurveFamily {
    let wl = Wavelengths::new(vec![0.5, 0.6, 0.7, 0.8]).unwrap();
    let names = (0..curves.len()).map(|i| format!("c{i}")).collect();
    CurveFamily::new(wl, names, curves.concat()).unwrap()
}

fn raster(dcs: &[u8]) -> Raster {
    Raster::new(4, 4, 1, Samples::U8(dcs.to_vec()), "hand.png").unwrap()
}

fn select(f: &CurveFamily, bands: &[(Raster, (f64, f64))]) -> Vec<u32> {
    let bands: Vec<TextureBand> = bands
        .iter()
        .map(|(r, bp)| TextureBand {
            raster: r.clone(),
            bandpass: *bp,
        })
        .collect();
    TextureSelector::new(f, &bands)
        .unwrap()
        .index_map()
        .to_vec()
}

/// DCs 0, 10, …, 150 in a shuffled order: μ_t = 75, σ_t = 10·√((16² − 1)/12) = 46.0977.
const SHUFFLED: [u8; 16] = [
    150, 0, 70, 40, 10, 110, 50, 140, 100, 20, 130, 60, 30, 90, 120, 80,
];

/// Bandpass 0.55–0.75 µm: the points 0.6 and 0.7 (0.5 and 0.8 lie outside and must not count).
const VIS: (f64, f64) = (0.55, 0.75);

#[test]
fn three_curves_distinct_z() {
    // Bandpass means: c0 = (0.5 + 0.5)/2 = 0.5, c1 = (0.125 + 0.375)/2 = 0.25,
    // c2 = (0.625 + 0.875)/2 = 0.75. μ_r = 0.5, σ_r = 0.25·√(2/3) = 0.2041;
    // Z = (0, −1.2247, +1.2247). Decision edges at Z = ±0.6124, i.e. DC = 75 ± 28.23:
    // DC ≤ 40 → c1, 50…100 → c0, DC ≥ 110 → c2.
    let f = family(&[
        [0.9, 0.5, 0.5, 0.0],
        [0.0, 0.125, 0.375, 0.9],
        [0.1, 0.625, 0.875, 0.0],
    ]);
    assert_eq!(
        bandpass_mean(&f, VIS.0, VIS.1).unwrap(),
        vec![0.5, 0.25, 0.75]
    );
    let expected = vec![2, 1, 0, 1, 1, 2, 0, 2, 0, 1, 2, 0, 1, 0, 2, 0];
    assert_eq!(select(&f, &[(raster(&SHUFFLED), VIS)]), expected);

    // The same texture as 16-bit and as float (binary search, no table) gives the same map.
    let as16 = Raster::new(
        4,
        4,
        1,
        Samples::U16(SHUFFLED.iter().map(|&v| v as u16).collect()),
        "t16",
    )
    .unwrap();
    let asf = Raster::new(
        4,
        4,
        1,
        Samples::F32(SHUFFLED.iter().map(|&v| v as f32).collect()),
        "tf",
    )
    .unwrap();
    assert_eq!(select(&f, &[(as16, VIS)]), expected);
    assert_eq!(select(&f, &[(asf, VIS)]), expected);

    // select(dc) also answers DCs the texture does not contain: 255 → Z = 3.9 → c2; 44 → c1;
    // 47 → Z = −0.607 → c0.
    let sel = TextureSelector::new(
        &f,
        &[TextureBand {
            raster: raster(&SHUFFLED),
            bandpass: VIS,
        }],
    )
    .unwrap();
    assert_eq!(
        (
            sel.select(255.0),
            sel.select(44.0),
            sel.select(47.0),
            sel.select(46.5)
        ),
        (2, 1, 0, 1)
    );
    let m = sel.moments()[0];
    assert_eq!(m.texture_mean, 75.0);
    assert!((m.texture_std - 46.097722286464).abs() < 1e-9);
    assert_eq!(m.family_mean, 0.5);
    assert!((m.family_std - 0.204124145231932).abs() < 1e-12);
}

#[test]
fn duplicate_curves_tie_to_the_lowest_index() {
    // Bandpass means: c0 = 0.25, c1 = 0.75, c2 = 0.75 (c2 differs from c1 only outside the
    // bandpass). μ_r = 7/12, σ_r = √(1/18) = 0.2357; Z = (−1.4142, 0.7071, 0.7071). Edge at
    // Z = −0.3536, DC = 58.7: DC ≤ 50 → c0; DC ≥ 60 → c1 and c2 tie exactly → c1, never c2.
    let f = family(&[
        [0.5, 0.25, 0.25, 0.5],
        [0.0, 0.75, 0.75, 0.0],
        [0.9, 0.75, 0.75, 0.9],
    ]);
    let expected = vec![1, 0, 1, 0, 0, 1, 0, 1, 1, 0, 1, 1, 0, 1, 1, 1];
    assert_eq!(select(&f, &[(raster(&SHUFFLED), VIS)]), expected);
}

#[test]
fn constant_texture_takes_the_curve_nearest_the_family_mean() {
    // σ_t = 0, so Z = 0 everywhere. With Z = (−1.4142, 0.7071, 0.7071) the nearest is 0.7071,
    // held by c1 and c2: the tie goes to c1.
    let f = family(&[
        [0.5, 0.25, 0.25, 0.5],
        [0.0, 0.75, 0.75, 0.0],
        [0.9, 0.75, 0.75, 0.9],
    ]);
    let flat = raster(&[77; 16]);
    assert_eq!(select(&f, &[(flat.clone(), VIS)]), vec![1; 16]);
    let sel = TextureSelector::new(
        &f,
        &[TextureBand {
            raster: flat,
            bandpass: VIS,
        }],
    )
    .unwrap();
    assert_eq!(sel.moments()[0].texture_std, 0.0);
    assert_eq!(sel.select(0.0), 1); // any DC: Z is 0
}

#[test]
fn a_pixel_exactly_between_two_curves_takes_the_lower_index() {
    // 4 curves with means 0.625, 0.375, 0.875, 0.125: μ_r = 0.5, Z = (b, −b, 3b, −3b) with
    // b = 0.4472. The texture is 4 × DC 0, 8 × DC 1, 4 × DC 2: μ_t = 1, σ_t = √0.5, so DC 1 has
    // Z = 0 exactly, at the same distance from c0 (+b) and c1 (−b): c0 wins. DC 0 (Z = −1.414)
    // → c3 (−1.342); DC 2 → c2.
    let f = family(&[
        [0.0, 0.625, 0.625, 0.0],
        [0.0, 0.375, 0.375, 0.0],
        [0.0, 0.875, 0.875, 0.0],
        [0.0, 0.125, 0.125, 0.0],
    ]);
    let tex = [1, 0, 1, 2, 1, 1, 0, 2, 2, 1, 1, 0, 1, 2, 0, 1];
    let expected = vec![0, 3, 0, 2, 0, 0, 3, 2, 2, 0, 0, 3, 0, 2, 3, 0];
    assert_eq!(select(&f, &[(raster(&tex), VIS)]), expected);
}

#[test]
fn two_bands_take_the_least_sum_of_squared_z_differences() {
    // Band A = 0.55–0.65 µm (point 0.6), band B = 0.75–0.85 µm (point 0.8).
    // Means A: (0.25, 0.75, 0.5) → Z_A = (−1.2247, 1.2247, 0);
    // means B: (0.25, 0.25, 1.0) → Z_B = (−0.7071, −0.7071, 1.4142).
    // Texture A: 4 × 0, 8 × 1, 4 × 2 → Z_A ∈ {−√2, 0, √2}; texture B: 8 × 0, 8 × 3 → Z_B = ∓1.
    // Squared distances (c0, c1, c2):
    //   (−√2, −1): 0.12, 7.05, 7.83 → c0      (−√2, +1): 2.95, 9.87, 2.17 → c2
    //   ( 0,  −1): 1.59, 1.59, 5.83 → c0 (exact tie with c1)
    //   ( 0,  +1): 4.41, 4.41, 0.17 → c2
    //   (+√2, −1): 7.05, 0.12, 7.83 → c1      (+√2, +1): 9.87, 2.95, 2.17 → c2
    let f = family(&[
        [0.0, 0.25, 0.0, 0.25],
        [0.0, 0.75, 0.0, 0.25],
        [0.0, 0.5, 0.0, 1.0],
    ]);
    let ta = [0, 1, 2, 1, 0, 1, 2, 1, 0, 1, 2, 1, 0, 1, 2, 1];
    let tb = [0, 0, 0, 0, 3, 3, 3, 3, 0, 3, 0, 3, 3, 0, 3, 0];
    let expected = vec![0, 0, 1, 0, 2, 2, 2, 2, 0, 2, 1, 2, 2, 0, 2, 0];
    let (a, b) = ((0.55, 0.65), (0.75, 0.85));
    // 8-bit pair: joint DC table.
    assert_eq!(select(&f, &[(raster(&ta), a), (raster(&tb), b)]), expected);
    // 16-bit pair: too many combinations for a table, per-pixel argmin.
    let wide = |t: &[u8]| {
        Raster::new(
            4,
            4,
            1,
            Samples::U16(t.iter().map(|&v| v as u16 * 1000).collect()),
            "w",
        )
        .unwrap()
    };
    assert_eq!(select(&f, &[(wide(&ta), a), (wide(&tb), b)]), expected);
    // One band alone reduces to the nearest-z rule: band A picks c0, c2, c1 for DC 0, 1, 2.
    assert_eq!(
        select(&f, &[(raster(&ta), a)]),
        ta.iter()
            .map(|&d| [0, 2, 1][d as usize])
            .collect::<Vec<u32>>()
    );
}

#[test]
fn identical_curves_in_the_bandpass_send_every_pixel_to_curve_0() {
    // σ_r = 0: every Zᵢ is 0, every pixel ties, curve 0 wins.
    let f = family(&[
        [0.0, 0.5, 0.5, 0.0],
        [0.9, 0.5, 0.5, 0.9],
        [0.3, 0.5, 0.5, 0.3],
    ]);
    assert_eq!(select(&f, &[(raster(&SHUFFLED), VIS)]), vec![0; 16]);
}

#[test]
fn bad_bandpasses_and_textures_are_refused_with_their_values() {
    let f = family(&[[0.1, 0.2, 0.3, 0.4], [0.2, 0.3, 0.4, 0.5]]);
    let t = raster(&SHUFFLED);
    let err = |bands: Vec<TextureBand>| TextureSelector::new(&f, &bands).unwrap_err().to_string();
    let band = |bp| TextureBand {
        raster: t.clone(),
        bandpass: bp,
    };

    let e = err(vec![band((0.61, 0.69))]);
    assert!(
        e.contains("0.61–0.69 µm contains no grid point") && e.contains("0.1000 µm"),
        "{e}"
    );
    assert!(e.contains("hand.png"), "{e}");
    let e = err(vec![band((0.7, 0.6))]);
    assert!(
        e.contains("0.7:0.6") && e.contains("lower edge must be below"),
        "{e}"
    );
    let e = err(vec![band((1.2, 1.4))]);
    assert!(
        e.contains("1.2–1.4 µm reaches outside") && e.contains("0.5–0.8 µm"),
        "{e}"
    );
    // Within one grid spacing of the edge is accepted: 0.45 is one spacing below 0.5.
    assert!(TextureSelector::new(&f, &[band((0.45, 0.55))]).is_ok());

    let small = Raster::new(2, 2, 1, Samples::U8(vec![1, 2, 3, 4]), "small.png").unwrap();
    let e = err(vec![
        band(VIS),
        TextureBand {
            raster: small,
            bandpass: VIS,
        },
    ]);
    assert!(e.contains("small.png is 2×2 but hand.png is 4×4"), "{e}");

    let rgb = Raster::new(4, 4, 3, Samples::U8(vec![0; 48]), "rgb.png").unwrap();
    let e = err(vec![TextureBand {
        raster: rgb,
        bandpass: VIS,
    }]);
    assert!(
        e.contains("rgb.png has 3 bands") && e.contains("--texture-band"),
        "{e}"
    );
    assert!(err(vec![]).contains("at least one texture band"));
}
