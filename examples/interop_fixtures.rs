//! Fixtures for the ENVI interop check (`tests/interop/check_envi.py`), written with mottle's own
//! library:
//!
//! - image cubes whose values follow a known formula, in every interleave (BIL, BSQ, BIP as
//!   float32) and every data type mottle writes (u8, i16, u16, f64), each with `wavelength`,
//!   `fwhm`, `band names` and `wavelength units = Micrometers`;
//! - a spectral library (`asphalt.sli` + `asphalt.hdr`) from the real earthlib asphalt spectra;
//! - `expected.json` (shapes, metadata and every cube value) and `asphalt_expected.csv` (the
//!   spectra as read from the CSV, before the library's f32 rounding).
//!
//! Run: `cargo run --release --example interop_fixtures -- OUTDIR`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use mottle::io::atomic::write_atomic;
use mottle::io::curves::{ReadOptions, read_curves};
use mottle::io::envi::{CubeWriter, DataType, EnviHeader, Interleave, write_sli};
use mottle::spectral::WavelengthUnit;
use serde_json::json;

const SAMPLES: usize = 7;
const LINES: usize = 5;
const WAVELENGTHS: [f64; 4] = [0.45, 0.55, 0.65, 0.86];
const FWHM: [f64; 4] = [0.02, 0.025, 0.03, 0.04];
const BAND_NAMES: [&str; 4] = ["blue", "green", "red", "nir"];

/// The value of (line, sample, band) in the cube of data type `dt`: distinct for every position,
/// exact in the type (integers) or rounded once to f32.
fn formula(dt: DataType, line: usize, sample: usize, band: usize) -> f32 {
    let (l, x, k) = (line as f32, sample as f32, band as f32);
    match dt {
        DataType::U8 => 50.0 * k + 7.0 * x + l,
        DataType::I16 => 1000.0 * k - 100.0 * x - l - 3000.0,
        DataType::U16 => 15000.0 * k + 100.0 * x + l + 1.0,
        DataType::F32 | DataType::F64 => 0.1 * (k + 1.0) + 0.01 * x + 0.001 * l + 1e-5 * (l * x),
    }
}

fn dtype_name(dt: DataType) -> &'static str {
    match dt {
        DataType::U8 => "uint8",
        DataType::I16 => "int16",
        DataType::U16 => "uint16",
        DataType::F32 => "float32",
        DataType::F64 => "float64",
    }
}

fn write_cube(
    dir: &Path,
    name: &str,
    dt: DataType,
    il: Interleave,
) -> mottle::Result<serde_json::Value> {
    let data = dir.join(name);
    let mut h = EnviHeader::new(SAMPLES, LINES, WAVELENGTHS.len(), dt, il);
    h.description = Some(format!("mottle interop fixture {name}"));
    h.wavelength_units = Some(WavelengthUnit::Micrometers);
    h.wavelength = Some(WAVELENGTHS.to_vec());
    h.fwhm = Some(FWHM.to_vec());
    h.band_names = Some(BAND_NAMES.iter().map(|s| s.to_string()).collect());
    let mut w = CubeWriter::create(&data, h)?;
    // values[line][sample][band], as the check indexes them.
    let mut values = Vec::new();
    for l in 0..LINES {
        let line: Vec<f32> = (0..SAMPLES)
            .flat_map(|x| (0..WAVELENGTHS.len()).map(move |k| formula(dt, l, x, k)))
            .collect();
        w.write_lines(&line)?;
        values.push(
            line.chunks(WAVELENGTHS.len())
                .map(|px| px.iter().map(|&v| v as f64).collect::<Vec<f64>>())
                .collect::<Vec<_>>(),
        );
    }
    w.finish()?;
    Ok(json!({
        "data": name,
        "header": mottle::io::envi::header_path_for(&data).file_name().unwrap().to_string_lossy(),
        "interleave": il.name(),
        "dtype": dtype_name(dt),
        "data_type": dt.code(),
        "samples": SAMPLES,
        "lines": LINES,
        "bands": WAVELENGTHS.len(),
        "wavelength": WAVELENGTHS,
        "wavelength_units": "Micrometers",
        "fwhm": FWHM,
        "band_names": BAND_NAMES,
        "values": values,
    }))
}

fn run(out: &Path) -> mottle::Result<()> {
    std::fs::create_dir_all(out).map_err(|e| mottle::Error::io(out, e))?;
    let mut cubes = Vec::new();
    for (name, dt, il) in [
        ("cube_bil.bil", DataType::F32, Interleave::Bil),
        ("cube_bsq.bsq", DataType::F32, Interleave::Bsq),
        ("cube_bip.bip", DataType::F32, Interleave::Bip),
        ("cube_u8.bil", DataType::U8, Interleave::Bil),
        ("cube_i16.bsq", DataType::I16, Interleave::Bsq),
        ("cube_u16.bip", DataType::U16, Interleave::Bip),
        ("cube_f64.img", DataType::F64, Interleave::Bil),
    ] {
        cubes.push(write_cube(out, name, dt, il)?);
    }

    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/spectra/earthlib/built_asphalt.csv");
    let family = read_curves(&csv, &ReadOptions::default())?.family;
    write_sli(
        &out.join("asphalt.sli"),
        &family,
        Some("earthlib built_asphalt, written by mottle"),
    )?;
    // The expected spectra in the CSV layout: wavelength column, one column per spectrum.
    let mut text = String::from("wavelength_um");
    for n in family.names() {
        text.push(',');
        text.push_str(n);
    }
    text.push('\n');
    for (b, w) in family.wavelengths().as_slice().iter().enumerate() {
        text.push_str(&w.to_string());
        for i in 0..family.n_curves() {
            text.push(',');
            text.push_str(&family.curve(i)[b].to_string());
        }
        text.push('\n');
    }
    write_atomic(out.join("asphalt_expected.csv"), text.as_bytes())?;

    let expected = json!({
        "cubes": cubes,
        "sli": {
            "data": "asphalt.sli",
            "header": "asphalt.hdr",
            "source": csv.display().to_string(),
            "names": family.names(),
            "wavelength": family.wavelengths().as_slice(),
            "wavelength_units": "Micrometers",
            "values_csv": "asphalt_expected.csv",
        },
        "tolerance": 1e-6,
    });
    let json = serde_json::to_string_pretty(&expected).expect("JSON of plain values");
    write_atomic(out.join("expected.json"), json.as_bytes())?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out] = args.as_slice() else {
        eprintln!("usage: interop_fixtures OUTDIR");
        return ExitCode::from(2);
    };
    match run(&PathBuf::from(out)) {
        Ok(()) => {
            println!("fixtures written to {out}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
