//! Shared test code for the selection tests (`tests/it/select/`): real data, a family expanded
//! from real spectra, a naive reference implementation of docs/theory.md §3, and helpers to run
//! the binary and read its cubes.
#![allow(dead_code)]
// The reference code indexes on purpose: it reads like the equations.
#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mottle::io::curves::{ReadOptions, read_curves};
use mottle::io::raster::{BandSelection, Raster, read_raster};
use mottle::spectral::CurveFamily;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// A file of the repository's data subset.
pub fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(rel)
}

/// The real textures of the repository, plus those of `../shared/data/textures` if present
/// (a note is printed when it is not).
pub fn real_textures() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = [
        "aerial_landsat7_bahamas_gray.png",
        "brick.png",
        "grass.png",
        "gravel.png",
    ]
    .iter()
    .map(|n| data(&format!("textures/{n}")))
    .collect();
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/textures");
    match std::fs::read_dir(&shared) {
        Ok(dir) => {
            let mut extra: Vec<PathBuf> = dir
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "png"))
                .filter(|p| !v.iter().any(|q| q.file_name() == p.file_name()))
                .collect();
            extra.sort();
            v.extend(extra);
        }
        Err(_) => eprintln!(
            "note: {} not present; using the repository's textures only",
            shared.display()
        ),
    }
    v
}

pub fn texture(path: &Path) -> Raster {
    read_raster(path, BandSelection::Single).unwrap()
}

/// Measured curves of one class.
pub fn measured(rel: &str) -> CurveFamily {
    read_curves(data(rel), &ReadOptions::default())
        .unwrap()
        .family
}

/// `m` curves drawn by the docs/theory.md §2 recipe in the span of the measured curves: with the
/// thin SVD of the centred data, x = m + Σⱼ zⱼ √λⱼ eⱼ has the covariance of the data; the same
/// distribution is x = mean + Σₖ zₖ (xₖ − mean)/√(N−1) with zₖ ~ N(0, 1) over the N measured
/// curves. Negative values are set to 0 (eq. 7). Seeded ChaCha8, so the family is fixed.
pub fn expanded(measured: &CurveFamily, m: usize, seed: u64) -> CurveFamily {
    let (n, b) = (measured.n_curves(), measured.n_bands());
    let mean: Vec<f64> = (0..b)
        .map(|k| (0..n).map(|i| measured.curve(i)[k]).sum::<f64>() / n as f64)
        .collect();
    let scale = 1.0 / ((n - 1) as f64).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut values = Vec::with_capacity(m * b);
    for _ in 0..m {
        let z: Vec<f64> = (0..n)
            .map(|_| rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        for k in 0..b {
            let x = mean[k]
                + (0..n)
                    .map(|i| z[i] * (measured.curve(i)[k] - mean[k]) * scale)
                    .sum::<f64>();
            values.push(x.max(0.0));
        }
    }
    let names = (0..m).map(|i| format!("expanded_{i:03}")).collect();
    CurveFamily::new(measured.wavelengths().clone(), names, values).unwrap()
}

/// The 100-curve family of the tests: Santa Barbara bare soil (EarthLib, 17 field spectra).
pub fn soil_family() -> CurveFamily {
    expanded(
        &measured("spectra/earthlib/bare_soil_santa_barbara.csv"),
        100,
        2024,
    )
}

/// Population mean and standard deviation, the plain way.
pub fn naive_mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// docs/theory.md §3 written out directly: for every pixel, every curve, the sum over bands of
/// squared z differences; the first (lowest) curve with the least sum wins.
pub fn naive_select(family: &CurveFamily, bands: &[(&Raster, (f64, f64))]) -> Vec<u32> {
    let wl = family.wavelengths().as_slice();
    let (w, h) = (bands[0].0.width(), bands[0].0.height());
    let mut curve_z = Vec::new();
    let mut tex_z = Vec::new();
    for (r, (a, b)) in bands {
        let inside: Vec<usize> = (0..wl.len())
            .filter(|&k| wl[k] >= *a && wl[k] <= *b)
            .collect();
        assert!(!inside.is_empty());
        let means: Vec<f64> = (0..family.n_curves())
            .map(|i| inside.iter().map(|&k| family.curve(i)[k]).sum::<f64>() / inside.len() as f64)
            .collect();
        let (fm, fs) = naive_mean_std(&means);
        curve_z.push(
            means
                .iter()
                .map(|m| if fs > 0.0 { (m - fm) / fs } else { 0.0 })
                .collect::<Vec<_>>(),
        );
        let px: Vec<f64> = (0..h)
            .flat_map(|y| (0..w).map(move |x| r.value(0, x, y)))
            .collect();
        let (tm, ts) = naive_mean_std(&px);
        tex_z.push(
            px.iter()
                .map(|v| if ts > 0.0 { (v - tm) / ts } else { 0.0 })
                .collect::<Vec<_>>(),
        );
    }
    (0..w * h)
        .map(|p| {
            let mut best = (f64::INFINITY, 0u32);
            for i in 0..family.n_curves() {
                let d: f64 = (0..bands.len())
                    .map(|k| (curve_z[k][i] - tex_z[k][p]).powi(2))
                    .sum();
                if d < best.0 {
                    best = (d, i as u32);
                }
            }
            best.1
        })
        .collect()
}

/// Pearson correlation of two equally long series.
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let (mx, sx) = naive_mean_std(x);
    let (my, sy) = naive_mean_std(y);
    let cov = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - mx) * (b - my))
        .sum::<f64>()
        / x.len() as f64;
    cov / (sx * sy)
}

/// A scratch folder, in RAM (`/dev/shm`) when there is one: cubes of tens of MB stay off the
/// shared disk.
pub fn scratch() -> tempfile::TempDir {
    let shm = Path::new("/dev/shm");
    if shm.is_dir()
        && let Ok(d) = tempfile::Builder::new()
            .prefix("mottle-test-")
            .tempdir_in(shm)
    {
        return d;
    }
    tempfile::tempdir().unwrap()
}

/// Run `mottle` with `args` (and extra environment variables).
pub fn mottle(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mottle"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A raw little-endian f32 file.
pub fn read_f32(path: &Path) -> Vec<f32> {
    std::fs::read(path)
        .unwrap()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// A raw little-endian u16 file.
pub fn read_u16(path: &Path) -> Vec<u16> {
    std::fs::read(path)
        .unwrap()
        .chunks_exact(2)
        .map(|c| u16::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The files in a folder, sorted by name.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
