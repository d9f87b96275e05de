//! Selection on real data: real textures and a 100-curve family expanded from real field
//! spectra. The optimised selector must equal the naive per-pixel argmin on every pixel, follow
//! the texture (Pearson ≥ 0.98), and `mottle select` must write a cube whose every pixel is its
//! chosen curve, the same on 1 and 2 threads.

use crate::support::select::*;
use mottle::io::envi::EnviHeader;
use mottle::io::raster::{BandSelection, Samples, read_raster};
use mottle::select::{SelectionReport, TextureBand, TextureSelector};

const RED: (f64, f64) = (0.6, 0.7);
const NIR: (f64, f64) = (0.8, 0.9);

#[test]
fn lut_selection_equals_naive_argmin_on_every_real_texture() {
    let family = soil_family();
    for path in real_textures() {
        let r = texture(&path);
        let sel = TextureSelector::new(
            &family,
            &[TextureBand {
                raster: r.clone(),
                bandpass: RED,
            }],
        )
        .unwrap();
        let naive = naive_select(&family, &[(&r, RED)]);
        let diff = sel
            .index_map()
            .iter()
            .zip(&naive)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            diff,
            0,
            "{}: {diff} pixels differ from the naive argmin",
            path.display()
        );
        // select(dc) answers exactly as the map.
        for row in (0..r.height()).step_by(7) {
            for col in (0..r.width()).step_by(5) {
                assert_eq!(sel.select(r.value(0, col, row)), sel.index_at(col, row));
            }
        }
        // The bandpass-mean image of the chosen curves follows the texture.
        let x: Vec<f64> = (0..r.height())
            .flat_map(|y| (0..r.width()).map(move |c| (c, y)))
            .map(|(c, y)| r.value(0, c, y))
            .collect();
        let y: Vec<f64> = sel
            .index_map()
            .iter()
            .map(|&i| sel.curve_means()[0][i as usize])
            .collect();
        let rho = pearson(&x, &y);
        println!("{}: Pearson {rho:.4}", path.display());
        assert!(rho >= 0.98, "{}: Pearson {rho}", path.display());
        let rep = SelectionReport::for_texture(
            &sel,
            &[TextureBand {
                raster: r,
                bandpass: RED,
            }],
            &family,
        );
        assert!((rep.bands[0].correlation.unwrap() - rho).abs() < 1e-9);
        assert_eq!(rep.pixels_per_curve.iter().sum::<u64>() as usize, x.len());
    }
}

#[test]
fn float_and_16_bit_textures_equal_the_naive_argmin() {
    let family = soil_family();
    let g = texture(&data("textures/gravel.png"));
    let Samples::U8(v) = g.samples() else {
        panic!("8-bit")
    };
    // 16-bit: spread the DCs and break their regularity; float: a smooth non-linear transform.
    let v16: Vec<u16> = v
        .iter()
        .enumerate()
        .map(|(i, &d)| d as u16 * 251 + (i % 97) as u16)
        .collect();
    let vf: Vec<f32> = v
        .iter()
        .enumerate()
        .map(|(i, &d)| (d as f32 / 40.0).exp() + (i % 13) as f32 * 0.01)
        .collect();
    for (name, s) in [("u16", Samples::U16(v16)), ("f32", Samples::F32(vf))] {
        let r = mottle::io::raster::Raster::new(g.width(), g.height(), 1, s, name).unwrap();
        let sel = TextureSelector::new(
            &family,
            &[TextureBand {
                raster: r.clone(),
                bandpass: RED,
            }],
        )
        .unwrap();
        assert_eq!(
            sel.index_map(),
            naive_select(&family, &[(&r, RED)]).as_slice(),
            "{name}"
        );
    }
}

#[test]
fn two_band_selection_equals_the_naive_argmin() {
    // Two real textures as a visible and a near-infrared band of one material: the 8-bit pair
    // goes through the joint table, a 16-bit pair through the per-pixel argmin.
    let family = soil_family();
    let a = texture(&data("textures/grass.png"));
    let b = texture(&data("textures/gravel.png"));
    let bands = [
        TextureBand {
            raster: a.clone(),
            bandpass: RED,
        },
        TextureBand {
            raster: b.clone(),
            bandpass: NIR,
        },
    ];
    let sel = TextureSelector::new(&family, &bands).unwrap();
    assert_eq!(
        sel.index_map(),
        naive_select(&family, &[(&a, RED), (&b, NIR)]).as_slice()
    );
    assert_eq!(
        sel.select_bands(&[a.value(0, 3, 4), b.value(0, 3, 4)]),
        sel.index_at(3, 4)
    );

    let wide = |r: &mottle::io::raster::Raster| {
        let Samples::U8(v) = r.samples() else {
            panic!()
        };
        let s = Samples::U16(v.iter().map(|&d| d as u16 * 3).collect());
        mottle::io::raster::Raster::new(r.width(), r.height(), 1, s, "wide").unwrap()
    };
    let (a16, b16) = (wide(&a), wide(&b));
    let bands = [
        TextureBand {
            raster: a16.clone(),
            bandpass: RED,
        },
        TextureBand {
            raster: b16.clone(),
            bandpass: NIR,
        },
    ];
    let sel = TextureSelector::new(&family, &bands).unwrap();
    assert_eq!(
        sel.index_map(),
        naive_select(&family, &[(&a16, RED), (&b16, NIR)]).as_slice()
    );
}

#[test]
fn cli_cube_holds_the_chosen_curves_and_follows_the_texture() {
    let family = soil_family();
    let dir = scratch();
    let fam_path = dir.path().join("soil100.csv");
    mottle::io::curves::write_curves(&fam_path, &family, &Default::default()).unwrap();
    // The family as the binary reads it back from CSV (the values it will write).
    let family = mottle::io::curves::read_curves(&fam_path, &Default::default())
        .unwrap()
        .family;
    let tex = data("textures/aerial_landsat7_bahamas_gray.png");
    let run = |cube: &str, idx: &str, threads: &str| {
        let o = mottle(
            &[
                "select",
                "--family",
                fam_path.to_str().unwrap(),
                "--texture",
                tex.to_str().unwrap(),
                "--bandpass",
                "600nm:0.7",
                "-o",
                dir.path().join(cube).to_str().unwrap(),
                "--index-map",
                dir.path().join(idx).to_str().unwrap(),
                "--json",
            ],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let report = run("c1.bil", "i1.png", "1");
    run("c2.bil", "i2.png", "2");

    // Same bytes on 1 and 2 threads.
    let c1 = std::fs::read(dir.path().join("c1.bil")).unwrap();
    assert!(
        c1 == std::fs::read(dir.path().join("c2.bil")).unwrap(),
        "cube differs between thread counts"
    );
    assert_eq!(
        std::fs::read(dir.path().join("i1.png")).unwrap(),
        std::fs::read(dir.path().join("i2.png")).unwrap()
    );
    drop(c1);

    // The index map equals the naive argmin for every pixel.
    let r = texture(&tex);
    let (w, h, nb) = (r.width(), r.height(), family.n_bands());
    let naive = naive_select(&family, &[(&r, (0.6, 0.7))]);
    let idx = read_raster(dir.path().join("i1.png"), BandSelection::Single).unwrap();
    let Samples::U16(idx) = idx.samples().clone() else {
        panic!("16-bit index map")
    };
    assert_eq!(idx.iter().map(|&i| i as u32).collect::<Vec<_>>(), naive);

    // The header describes the cube; every pixel's spectrum is its chosen curve, in f32.
    let hdr = EnviHeader::read(&dir.path().join("c1.hdr")).unwrap();
    assert_eq!((hdr.samples, hdr.lines, hdr.bands), (w, h, nb));
    assert_eq!(
        hdr.wavelength.as_deref(),
        Some(family.wavelengths().as_slice())
    );
    assert_eq!(hdr.band_names.as_ref().map(Vec::len), Some(nb));
    let cube = read_f32(&dir.path().join("c1.bil"));
    assert_eq!(cube.len(), w * h * nb);
    let inside = family.wavelengths().indices_within(0.6, 0.7);
    let mut mean_img = Vec::with_capacity(w * h);
    for row in 0..h {
        for col in 0..w {
            let c = family.curve(naive[row * w + col] as usize);
            let at = |k: usize| cube[(row * nb + k) * w + col];
            for (k, &v) in c.iter().enumerate() {
                assert_eq!(at(k), v as f32, "pixel ({col}, {row}) band {k}");
            }
            mean_img.push(inside.clone().map(|k| at(k) as f64).sum::<f64>() / inside.len() as f64);
        }
    }
    let x: Vec<f64> = (0..h)
        .flat_map(|y| (0..w).map(move |c| (c, y)))
        .map(|(c, y)| r.value(0, c, y))
        .collect();
    let rho = pearson(&x, &mean_img);
    println!("cube bandpass-mean image vs texture: Pearson {rho:.4}");
    assert!(rho >= 0.98, "Pearson {rho}");

    // The §6 report.
    let band = &report["bands"][0];
    assert!(
        (band["correlation"].as_f64().unwrap() - rho).abs() < 1e-4,
        "{band}"
    );
    assert_eq!(band["bandpass_um"][0].as_f64(), Some(0.6));
    let counts: Vec<u64> = report["pixels_per_curve"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(counts.len(), 100);
    assert_eq!(counts.iter().sum::<u64>() as usize, w * h);
    for (i, &c) in counts.iter().enumerate() {
        assert_eq!(
            c as usize,
            naive.iter().filter(|&&n| n as usize == i).count()
        );
    }
    assert_eq!(
        report["curves_used"].as_u64().unwrap() as usize,
        counts.iter().filter(|&&c| c > 0).count()
    );
    let (tm, ts) = naive_mean_std(&x);
    assert!((band["texture_mean"].as_f64().unwrap() - tm).abs() < 1e-9);
    assert!((band["texture_std"].as_f64().unwrap() - ts).abs() < 1e-9);
}

#[test]
fn bsq_and_bip_cubes_hold_the_same_values_as_bil() {
    let dir = scratch();
    let fam = data("spectra/earthlib/bare_soil_santa_barbara.csv");
    let tex = data("textures/aerial_landsat7_bahamas_gray.png");
    let mut cubes = Vec::new();
    for il in ["bil", "bsq", "bip"] {
        let out = dir.path().join(format!("c.{il}"));
        let o = mottle(
            &[
                "select",
                "-q",
                "--family",
                fam.to_str().unwrap(),
                "--texture",
                tex.to_str().unwrap(),
                "--bandpass",
                "0.6:0.7",
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let hdr = std::fs::read_to_string(dir.path().join("c.hdr")).unwrap();
        assert!(hdr.contains(&format!("interleave = {il}")), "{hdr}");
        cubes.push(read_f32(&out));
    }
    let (w, h, b) = (256, 256, 180);
    for row in 0..h {
        for col in 0..w {
            for k in 0..b {
                let bil = cubes[0][(row * b + k) * w + col];
                assert_eq!(cubes[1][(k * h + row) * w + col], bil);
                assert_eq!(cubes[2][(row * w + col) * b + k], bil);
            }
        }
    }
}
