//! Helpers shared by the expansion tests (`tests/it/stats/`).
// Reference loops are written with indices on purpose: they mirror the formulas.
#![allow(dead_code, clippy::needless_range_loop)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mottle::io::curves::{ReadOptions, read_curves};
use mottle::spectral::CurveFamily;

/// A file of the repository's `data/` folder.
pub fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(rel)
}

/// Read a curve file of the repository's `data/spectra/` folder.
pub fn spectra(rel: &str) -> CurveFamily {
    read_curves(data(&format!("spectra/{rel}")), &ReadOptions::default())
        .unwrap()
        .family
}

/// Per-band mean and standard deviation (1/(N−1)), written out plainly as the reference.
pub fn band_mean_std(f: &CurveFamily) -> (Vec<f64>, Vec<f64>) {
    let (n, b) = (f.n_curves(), f.n_bands());
    let mut mean = vec![0.0; b];
    for i in 0..n {
        for k in 0..b {
            mean[k] += f.curve(i)[k] / n as f64;
        }
    }
    let mut var = vec![0.0; b];
    for i in 0..n {
        for k in 0..b {
            var[k] += (f.curve(i)[k] - mean[k]).powi(2) / (n - 1) as f64;
        }
    }
    (mean, var.into_iter().map(f64::sqrt).collect())
}

/// Run the `mottle` binary with `args` (and extra environment variables).
pub fn mottle(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mottle"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("mottle runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Names of the files in a folder (to prove nothing, not even a temporary file, was left).
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
