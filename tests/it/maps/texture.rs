//! Texture maps: image-driven selection through a projector, and the random mode keyed by texel.

use crate::support::maps::*;
use glam::{DVec2, DVec3};
use mottle::geometry::MaterialId;
use mottle::maps::*;
use mottle::project::{DrapeProjector, Origin, Projector, TexelFrame};
use mottle::select::{TextureBand, TextureSelector, material_key, random_curve};
use mottle::trace::Hit;

fn random_map(seed: u64, key: u64, n: usize, w: usize, h: usize, gsd: f64) -> TextureMap {
    let p = DrapeProjector::new(
        DVec2::new(0.0, 0.0),
        DVec2::splat(gsd),
        Origin::UpperLeft,
        TexelFrame::new(w, h),
    )
    .unwrap();
    TextureMap::random("random", Projector::Drape(p), seed, key, n)
}

#[test]
fn random_mode_is_uniform_over_the_family_within_a_chi_square_bound() {
    let n = 43; // the size of the real DIRSIG grass_texture.ems family
    let (w, h) = (256, 256);
    let map = random_map(7, material_key("grass"), n, w, h, 1.0);
    let mut counts = vec![0u64; n];
    let mut equal_neighbours = 0u64;
    for row in 0..h {
        for col in 0..w {
            let c = map.curve_at_texel(mottle::project::Texel { col, row }) as usize;
            counts[c] += 1;
            if col > 0
                && map.curve_at_texel(mottle::project::Texel { col: col - 1, row }) as usize == c
            {
                equal_neighbours += 1;
            }
        }
    }
    let total = (w * h) as f64;
    let expect = total / n as f64;
    let chi2: f64 = counts
        .iter()
        .map(|&c| (c as f64 - expect).powi(2) / expect)
        .sum();
    // χ² with n − 1 = 42 degrees of freedom: mean 42, sd √84 ≈ 9.2; allow 6 sd.
    let dof = (n - 1) as f64;
    let bound = dof + 6.0 * (2.0 * dof).sqrt();
    assert!(
        chi2 < bound,
        "χ² = {chi2:.1} ≥ {bound:.1}: counts {counts:?}"
    );
    // Neighbouring texels are independent: P(equal) = 1/n, binomial over (w − 1)·h pairs.
    let pairs = ((w - 1) * h) as f64;
    let p = 1.0 / n as f64;
    let sd = (pairs * p * (1.0 - p)).sqrt();
    assert!(
        (equal_neighbours as f64 - pairs * p).abs() < 6.0 * sd,
        "{equal_neighbours} equal neighbours of {pairs}"
    );
}

#[test]
fn every_ray_in_one_texel_gets_the_same_curve_and_the_pattern_is_keyed_by_seed_and_material() {
    let key = material_key("grass");
    let map = random_map(7, key, 43, 64, 64, 0.5);
    // 16 points inside texel (3, 5) of 0.5 m: x in [1.5, 2), y in (−3, −2.5].
    let want = random_curve(7, key, 3, 5, 43);
    for i in 0..4 {
        for j in 0..4 {
            let p = DVec3::new(1.5 + i as f64 * 0.12, -2.5 - j as f64 * 0.12, j as f64);
            assert_eq!(map.curve_at(&Hit::at_point(p, MaterialId(0))), Some(want));
        }
    }
    let pattern = |seed: u64, key: u64| -> Vec<u32> {
        (0..256)
            .map(|i| random_curve(seed, key, i % 16, i / 16, 43))
            .collect()
    };
    assert_eq!(pattern(7, key), pattern(7, key));
    assert_ne!(pattern(7, key), pattern(8, key));
    assert_ne!(pattern(7, key), pattern(7, material_key("soil")));
    assert_ne!(material_key("grass"), material_key("grasss"));
}

#[test]
fn random_mode_tiles_with_the_virtual_image() {
    let map = random_map(3, 11, 10, 8, 4, 2.0);
    for (x, y) in [(0.5, -0.5), (5.0, -3.0), (15.9, -7.9)] {
        let a = map.curve_at(&Hit::at_point(DVec3::new(x, y, 0.0), MaterialId(0)));
        let b = map.curve_at(&Hit::at_point(
            DVec3::new(x + 16.0, y - 8.0, 0.0),
            MaterialId(0),
        ));
        let c = map.curve_at(&Hit::at_point(
            DVec3::new(x - 32.0, y + 16.0, 0.0),
            MaterialId(0),
        ));
        assert_eq!(a, b);
        assert_eq!(a, c);
    }
}

#[test]
fn image_mode_reads_the_selector_at_the_projected_texel_with_two_bands() {
    let fam = family("spectra/usgs_splib07/vegetation_chaparral_shrub_canopy.csv");
    let vis = read_single("textures/grass.png");
    let nir = read_single("textures/gravel.png");
    let bands = vec![
        TextureBand {
            raster: vis,
            bandpass: (0.45, 0.68),
        },
        TextureBand {
            raster: nir,
            bandpass: (0.78, 0.9),
        },
    ];
    let selector = TextureSelector::new(&fam, &bands).unwrap();
    let reference = selector.clone();
    let p = DrapeProjector::new(
        DVec2::new(100.0, 200.0),
        DVec2::splat(0.5),
        Origin::LowerLeft,
        TexelFrame::new(512, 512).with_flips(true, false),
    )
    .unwrap();
    let map =
        TextureMap::from_selector("shrubs", Projector::Drape(p), selector, fam.n_curves()).unwrap();
    for (row, col) in [(0, 0), (511, 511), (100, 400), (300, 7)] {
        // Lower-left origin: texel row r spans y in (200 + (511 − r)·0.5, 200 + (512 − r)·0.5];
        // flip_x: grid column c reads image column 511 − c.
        let x = 100.0 + (511 - col) as f64 * 0.5 + 0.25;
        let y = 200.0 + (511 - row) as f64 * 0.5 + 0.25;
        let got = map.curve_at(&Hit::at_point(DVec3::new(x, y, 0.0), MaterialId(0)));
        assert_eq!(
            got,
            Some(reference.index_at(col, row)),
            "texel ({col}, {row})"
        );
    }
    let small = TexelFrame::new(4, 4);
    let p = DrapeProjector::new(DVec2::ZERO, DVec2::ONE, Origin::UpperLeft, small).unwrap();
    let e = TextureMap::from_selector("shrubs", Projector::Drape(p), reference, fam.n_curves())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'shrubs'") && e.contains("4×4") && e.contains("512×512"),
        "{e}"
    );
}

#[test]
fn evaluation_is_the_same_on_one_or_many_threads() {
    use rayon::prelude::*;
    let mut reg = MaterialRegistry::new();
    let ground = reg.add("ground", 43).unwrap();
    let map = random_map(11, material_key("ground"), 43, 300, 200, 0.25);
    let mut b = MapSetBuilder::new(&reg);
    b.add_curve_level(map, ground).unwrap();
    let set = b.build().unwrap();
    let point = |i: usize| {
        DVec3::new(
            (i % 1000) as f64 * 0.37 - 50.0,
            (i / 1000) as f64 * -0.41 + 20.0,
            0.0,
        )
    };
    let one: Vec<_> = (0..200_000)
        .map(|i| set.evaluate(&Hit::at_point(point(i), ground)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let many: Vec<_> = pool.install(|| {
        (0..200_000)
            .into_par_iter()
            .map(|i| set.evaluate(&Hit::at_point(point(i), ground)))
            .collect()
    });
    assert_eq!(one, many);
}
