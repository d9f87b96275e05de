//! The sensor's PSF streamed by rows (docs/theory.md eq. 50–51): equal to a naive whole-image
//! convolution (edges and nodata renormalised), energy conserving inside the image, and an
//! edge spread as wide as the asked FWHM.

use mottle::render::PsfStream;
use mottle::scene::{FWHM_PER_SIGMA, Psf};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Stream a `w × h` image of `b` bands (BIP) through `psf`, row by row.
fn streamed(psf: &Psf, w: usize, h: usize, b: usize, img: &[f32], valid: &[bool]) -> Vec<f32> {
    let mut s = PsfStream::new(psf, w, h, b);
    let mut out = vec![f32::NAN; w * h * b];
    let mut next = 0;
    let mut emit = |r: usize, v: &[f32], _: &[bool]| {
        assert_eq!(r, next, "rows come out in order");
        next += 1;
        out[r * w * b..(r + 1) * w * b].copy_from_slice(v);
        Ok(())
    };
    for r in 0..h {
        s.push_row(
            &img[r * w * b..(r + 1) * w * b],
            &valid[r * w..(r + 1) * w],
            &mut emit,
        )
        .unwrap();
    }
    s.finish(&mut emit).unwrap();
    assert_eq!(next, h);
    out
}

/// Eq. 41 over the whole image in f64: out(r, c) = Σ k(j, i)·v(r − j + ry, c − i + rx) over
/// the neighbours inside the image with data, divided by the sum of their weights (pixels
/// without data are not compared).
fn naive(psf: &Psf, w: usize, h: usize, b: usize, img: &[f32], valid: &[bool]) -> Vec<f64> {
    let (kw, kh) = (psf.width() as i64, psf.height() as i64);
    let (rx, ry) = (psf.radius_x() as i64, psf.radius_y() as i64);
    let k = psf.weights();
    let mut out = vec![0.0; w * h * b];
    for r in 0..h as i64 {
        for c in 0..w as i64 {
            let p = (r as usize * w + c as usize) * b;
            if !valid[r as usize * w + c as usize] {
                for q in 0..b {
                    out[p + q] = img[p + q] as f64;
                }
                continue;
            }
            let mut sum = 0.0;
            let mut acc = vec![0.0f64; b];
            for j in 0..kh {
                for i in 0..kw {
                    let (sr, sc) = (r - (j - ry), c - (i - rx));
                    if sr < 0 || sc < 0 || sr >= h as i64 || sc >= w as i64 {
                        continue;
                    }
                    let s = sr as usize * w + sc as usize;
                    if !valid[s] {
                        continue;
                    }
                    let wt = k[(j * kw + i) as usize] as f64;
                    sum += wt;
                    for q in 0..b {
                        acc[q] += wt * img[s * b + q] as f64;
                    }
                }
            }
            for q in 0..b {
                out[p + q] = acc[q] / sum;
            }
        }
    }
    out
}

fn random_image(w: usize, h: usize, b: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let img: Vec<f32> = (0..w * h * b).map(|_| rng.random::<f32>()).collect();
    // A nodata hole and a nodata corner.
    let valid = (0..w * h)
        .map(|k| {
            let (x, y) = (k % w, k / w);
            let hole = (10..14).contains(&x) && (5..9).contains(&y);
            !hole && x + y >= 3
        })
        .collect();
    (img, valid)
}

#[test]
fn the_streamed_psf_equals_a_naive_whole_image_convolution() {
    let (w, h, b) = (37, 23, 3);
    let (img, valid) = random_image(w, h, b, 1);
    // An asymmetric kernel shows that it is a convolution (not a correlation) both ways.
    let kernel: Vec<f64> = (0..15).map(|k| 1.0 + (k * k % 7) as f64).collect();
    let psfs = [
        Psf::gaussian(1.5).unwrap(),
        Psf::gaussian(4.0).unwrap(),
        Psf::from_weights(5, 3, &kernel, "k").unwrap(),
        Psf::from_weights(1, 1, &[2.0], "k").unwrap(),
    ];
    for psf in &psfs {
        let s = streamed(psf, w, h, b, &img, &valid);
        let n = naive(psf, w, h, b, &img, &valid);
        for (k, (a, e)) in s.iter().zip(&n).enumerate() {
            if !valid[k / b] {
                continue; // the caller writes its nodata there
            }
            assert!(
                (*a as f64 - e).abs() <= 2e-6 * e.abs().max(1.0),
                "{}: value {k}: streamed {a}, naive {e}",
                psf.description
            );
        }
    }
}

#[test]
fn an_impulse_spreads_into_the_kernel_itself() {
    let (w, h) = (9, 7);
    let kernel: Vec<f64> = (0..15).map(|k| k as f64).collect();
    let psf = Psf::from_weights(5, 3, &kernel, "k").unwrap();
    let mut img = vec![0.0f32; w * h];
    img[3 * w + 4] = 1.0;
    let out = streamed(&psf, w, h, 1, &img, &vec![true; w * h]);
    // The point at (col 4, row 3) lands as the kernel image centred on it, not flipped.
    for j in 0..3 {
        for i in 0..5 {
            let got = out[(2 + j) * w + 2 + i];
            let want = psf.weights()[j * 5 + i];
            assert!((got - want).abs() < 1e-7, "({i}, {j}): {got} vs {want}");
        }
    }
}

#[test]
fn energy_is_conserved_inside_the_image() {
    // Signal in the middle, zeros (with data) around it, farther from the edges than the
    // kernel reaches: the blurred image holds the same energy.
    let (w, h, b) = (96, 96, 2);
    let (mut img, _) = random_image(w, h, b, 2);
    for y in 0..h {
        for x in 0..w {
            if !(32..64).contains(&x) || !(32..64).contains(&y) {
                img[(y * w + x) * b..(y * w + x + 1) * b].fill(0.0);
            }
        }
    }
    let valid = vec![true; w * h];
    let kernel: Vec<f64> = (0..49).map(|k| ((k * 13) % 11) as f64).collect();
    for psf in [
        Psf::gaussian(3.0).unwrap(),
        Psf::from_weights(7, 7, &kernel, "k").unwrap(),
    ] {
        let out = streamed(&psf, w, h, b, &img, &valid);
        for q in 0..b {
            let sum_in: f64 = img.iter().skip(q).step_by(b).map(|&v| v as f64).sum();
            let sum_out: f64 = out.iter().skip(q).step_by(b).map(|&v| v as f64).sum();
            let rel = (sum_out / sum_in - 1.0).abs();
            assert!(
                rel < 1e-6,
                "{}: band {q}: relative change {rel}",
                psf.description
            );
        }
    }
}

/// The blurred profile across a vertical step edge (0 left of column `w/2`, 1 from it).
fn edge_profile(fwhm: f64, w: usize) -> Vec<f64> {
    let h = 31;
    let img: Vec<f32> = (0..w * h).map(|k| f32::from(k % w >= w / 2)).collect();
    let psf = Psf::gaussian(fwhm).unwrap();
    let out = streamed(&psf, w, h, 1, &img, &vec![true; w * h]);
    out[15 * w..16 * w].iter().map(|&v| v as f64).collect()
}

#[test]
fn an_edge_spreads_as_wide_as_the_fwhm() {
    for fwhm in [1.5, 2.5, 6.0] {
        let sigma = fwhm / FWHM_PER_SIGMA;
        let e = edge_profile(fwhm, 64);
        // σ fit: the line spread function (the edge's differences) has variance σ².
        let lsf: Vec<f64> = e.windows(2).map(|p| p[1] - p[0]).collect();
        let total: f64 = lsf.iter().sum();
        let mean: f64 = lsf
            .iter()
            .enumerate()
            .map(|(k, v)| k as f64 * v)
            .sum::<f64>()
            / total;
        let var: f64 = lsf
            .iter()
            .enumerate()
            .map(|(k, v)| (k as f64 - mean).powi(2) * v)
            .sum::<f64>()
            / total;
        assert!((total - 1.0).abs() < 1e-6, "the edge rises by 1");
        assert!(
            (var.sqrt() / sigma - 1.0).abs() < 1e-3,
            "fwhm {fwhm}: σ fit {} vs {sigma}",
            var.sqrt()
        );
    }
    // 10–90 % rise = 2·1.2816·σ for a Gaussian (linear interpolation between pixels).
    let fwhm = 6.0;
    let e = edge_profile(fwhm, 64);
    let at = |level: f64| {
        let k = e.iter().position(|&v| v >= level).unwrap();
        k as f64 - 1.0 + (level - e[k - 1]) / (e[k] - e[k - 1])
    };
    let rise = at(0.9) - at(0.1);
    let want = 2.0 * 1.281_551_565_5 * fwhm / FWHM_PER_SIGMA;
    assert!(
        (rise / want - 1.0).abs() < 0.02,
        "10–90 % rise {rise} vs {want}"
    );
}
