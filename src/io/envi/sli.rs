//! ENVI spectral libraries (`.sli` data + `.hdr` header).
//!
//! A library is a one-band ENVI image whose `samples` run along the spectrum and whose `lines` are
//! the spectra: `file type = ENVI Spectral Library`, `samples` = B bands of the curves,
//! `lines` = N spectra, `bands = 1`, with `spectra names` and `wavelength`. This is the layout
//! ENVI, Spectral Python (`SpectralLibrary.save`) and GDAL's ENVI driver use.
//!
//! Reading accepts data types 4 (f32) and 5 (f64) in either byte order and the header as
//! `name.hdr` or `name.sli.hdr`. Writing uses f32 little endian: the format's usual type (ENVI's
//! own libraries, USGS splib07 and earthlib ship f32), half the size of f64, and its 7 significant
//! digits are far finer than any measured reflectance (1e-4 at best).

use std::path::Path;

use super::header::{DataType, EnviHeader, Interleave};
use super::reader::{check_data_size, locate_envi_files};
use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::io::block_writer::{CurveBlocks, write_curve_blocks};
use crate::spectral::{CurveFamily, WavelengthUnit, Wavelengths};

/// Read an ENVI spectral library (the `.sli` path, or its header).
///
/// Wavelengths are converted to µm by `wavelength units`, or without it by the unit rule of
/// docs/theory.md §1 (all > 100 ⇒ nm). A `reflectance scale factor` key divides the values. Missing
/// `spectra names` become `spectrum 1`, `spectrum 2`, …
pub fn read_sli(path: &Path) -> Result<CurveFamily> {
    let (header_path, data_path) = locate_envi_files(path)?;
    let h = EnviHeader::read(&header_path)?;
    let bad = |msg: String| Error::parse(&header_path, None, msg);
    if !h
        .file_type
        .to_ascii_lowercase()
        .contains("spectral library")
    {
        return Err(bad(format!(
            "'file type = {}': expected 'ENVI Spectral Library' (an image cube is not a curve \
             file)",
            h.file_type
        )));
    }
    if h.bands != 1 {
        return Err(bad(format!(
            "'bands = {}': a spectral library has 1 band (samples = wavelengths, lines = spectra)",
            h.bands
        )));
    }
    if !matches!(h.data_type, DataType::F32 | DataType::F64) {
        return Err(bad(format!(
            "'data type = {}': a spectral library must be 4 (f32) or 5 (f64)",
            h.data_type.code()
        )));
    }
    let Some(raw_wl) = &h.wavelength else {
        return Err(bad(
            "no 'wavelength' list: a spectral library needs one value per sample".into(),
        ));
    };
    let unit = WavelengthUnit::resolve(h.wavelength_units, raw_wl)
        .map_err(|e| e.context(header_path.display()))?;
    let wavelengths = Wavelengths::from_unit(raw_wl.clone(), unit)
        .map_err(|e| e.context(header_path.display()))?;
    let scale = match h
        .extra
        .iter()
        .find(|(k, _)| k == "reflectance scale factor")
    {
        None => 1.0,
        Some((_, v)) => match v.trim().parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 => f,
            _ => {
                return Err(bad(format!(
                    "'reflectance scale factor = {v}': expected a finite positive number"
                )));
            }
        },
    };

    check_data_size(&h, &header_path, &data_path)?;
    // The size check bounds this read by the header's declaration.
    let bytes = std::fs::read(&data_path).map_err(|e| Error::io(&data_path, e))?;
    let data = &bytes[h.header_offset..];
    let big = h.byte_order == 1;
    let values: Vec<f64> = match h.data_type {
        DataType::F32 => data
            .chunks_exact(4)
            .map(|c| {
                let b = [c[0], c[1], c[2], c[3]];
                (if big {
                    f32::from_be_bytes(b)
                } else {
                    f32::from_le_bytes(b)
                }) as f64
            })
            .collect(),
        _ => data
            .chunks_exact(8)
            .map(|c| {
                let b: [u8; 8] = c.try_into().expect("8-byte chunk");
                if big {
                    f64::from_be_bytes(b)
                } else {
                    f64::from_le_bytes(b)
                }
            })
            .collect(),
    };
    let values = if scale == 1.0 {
        values
    } else {
        values.into_iter().map(|v| v / scale).collect()
    };
    let names = h
        .spectra_names
        .clone()
        .unwrap_or_else(|| (1..=h.lines).map(|i| format!("spectrum {i}")).collect());
    CurveFamily::new(wavelengths, names, values).map_err(|e| e.context(data_path.display()))
}

/// Write an ENVI spectral library: `path` (`.sli`) gets the f32 little-endian data, `name.hdr`
/// beside it the header with `spectra names`, `wavelength` (µm, `wavelength units =
/// Micrometers`) and `description`. Both files are written under temporary names and renamed,
/// data first, so no reader ever sees a header without its data.
///
/// Commas and braces in curve names would break the header's `{…}` list; they become `_`.
pub fn write_sli(path: &Path, family: &CurveFamily, description: Option<&str>) -> Result<()> {
    let b = family.n_bands();
    write_sli_blocks(
        path,
        family.wavelengths(),
        family.names(),
        description,
        family.n_curves(),
        &|first, block| {
            block.copy_from_slice(&family.values()[first * b..first * b + block.len()]);
            Ok(())
        },
    )
}

/// Curves per block of [`write_sli_blocks`]: 256 curves of 2151 bands are 2.2 MB of `f32`.
const BLOCK_CURVES: usize = 256;

/// [`write_sli`] without the family in memory: `fill(first, values)` writes curves `first,
/// first + 1, …` (curve after curve, `wavelengths.len()` values each), called from any thread
/// for a few curves at a time, and each curve is converted as soon as it is filled. A library is
/// curve-major (one curve's bands contiguous), so blocks of whole curves are written in order, by
/// a thread of their own ([`write_curve_blocks`]); memory is a few blocks whatever `n_curves`
/// is. The bytes are those of [`write_sli`] on the same values.
pub fn write_sli_blocks(
    path: &Path,
    wavelengths: &Wavelengths,
    names: &[String],
    description: Option<&str>,
    n_curves: usize,
    fill: &(dyn Fn(usize, &mut [f64]) -> Result<()> + Sync),
) -> Result<()> {
    let header_path = super::header_path_for(path);
    if header_path == path {
        return Err(Error::usage(format!(
            "{}: a spectral library's data file cannot end in .hdr; use .sli",
            path.display()
        )));
    }
    let b = wavelengths.len();
    if names.len() != n_curves {
        return Err(Error::invalid(format!(
            "{}: {} curve names for {n_curves} curves",
            path.display(),
            names.len()
        )));
    }
    let mut h = EnviHeader::new(b, n_curves, 1, DataType::F32, Interleave::Bsq);
    h.file_type = "ENVI Spectral Library".into();
    h.wavelength_units = Some(WavelengthUnit::Micrometers);
    h.wavelength = Some(wavelengths.as_slice().to_vec());
    h.spectra_names = Some(names.to_vec());
    h.description = description.map(str::to_string);

    let encode = |index: usize, curve: &[f64], piece: &mut LittleEndianF32| {
        piece.0.resize(curve.len(), 0.0);
        if piece.fill(curve) {
            return Ok(());
        }
        // The value is looked for only on failure.
        let k = curve
            .iter()
            .position(|v| v.abs() > f32::MAX as f64)
            .expect("a value beyond f32");
        Err(Error::invalid(format!(
            "{}: curve '{}' has {:e} at {} µm, which does not fit a float32 library",
            path.display(),
            names[index],
            curve[k],
            wavelengths.as_slice()[k]
        )))
    };
    let blocks = CurveBlocks {
        bands: b,
        curves: n_curves,
        per_block: BLOCK_CURVES,
        fill,
        encode: &encode,
    };
    let data = write_curve_blocks(AtomicFile::create(path)?, blocks)?;
    let mut hdr = AtomicFile::create(&header_path)?;
    hdr.write_all(h.to_text().as_bytes())?;
    data.commit()?;
    hdr.commit()
}

/// A curve's values as `f32` whose bytes in memory are little-endian (the library's byte
/// order) on any host.
#[derive(Default)]
struct LittleEndianF32(Vec<f32>);

impl LittleEndianF32 {
    /// Convert `curve` (as long as the buffer) in one pass without an early exit, so that it
    /// vectorises (compiled for AVX2 where the CPU has it: the same conversions); false if a
    /// value is too large for `f32`.
    fn fill(&mut self, curve: &[f64]) -> bool {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { convert_avx2(&mut self.0, curve) };
        }
        convert(&mut self.0, curve)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn convert_avx2(out: &mut [f32], curve: &[f64]) -> bool {
    convert(out, curve)
}

#[inline(always)]
fn convert(out: &mut [f32], curve: &[f64]) -> bool {
    let mut too_large = false;
    for (o, &v) in out.iter_mut().zip(curve) {
        too_large |= v.abs() > f32::MAX as f64;
        *o = f32::from_bits((v as f32).to_bits().to_le());
    }
    !too_large
}

impl AsRef<[u8]> for LittleEndianF32 {
    fn as_ref(&self) -> &[u8] {
        bytemuck::cast_slice(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_layout_matches_envi_convention() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("lib.sli");
        let wl = Wavelengths::new(vec![0.4, 0.5, 0.6]).unwrap();
        let f = CurveFamily::new(
            wl,
            vec!["a".into(), "b".into()],
            vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        )
        .unwrap();
        write_sli(&p, &f, Some("seed 1")).unwrap();
        let h = EnviHeader::read(&dir.path().join("lib.hdr")).unwrap();
        assert_eq!((h.samples, h.lines, h.bands), (3, 2, 1));
        assert_eq!(h.file_type, "ENVI Spectral Library");
        assert_eq!(
            h.spectra_names.as_deref(),
            Some(&["a".to_string(), "b".to_string()][..])
        );
        assert_eq!(std::fs::metadata(&p).unwrap().len(), 24);
        assert_eq!(h.description.as_deref(), Some("seed 1"));
    }

    /// The data file is each value as a little-endian `f32`, curve after curve: compared with
    /// that plain conversion for counts that cross the block and task boundaries.
    #[test]
    fn data_is_the_plain_f32_conversion_across_blocks() {
        let dir = tempfile::tempdir().unwrap();
        let b = 7;
        let wl = Wavelengths::new((0..b).map(|k| 0.4 + 0.1 * k as f64).collect()).unwrap();
        for n in [
            1,
            15,
            16,
            17,
            BLOCK_CURVES - 1,
            BLOCK_CURVES + 1,
            2 * BLOCK_CURVES + 33,
        ] {
            let values: Vec<f64> = (0..n * b).map(|i| (i as f64 * 0.618).sin() * 0.7).collect();
            let names = (0..n).map(|i| format!("c{i}")).collect();
            let f = CurveFamily::new(wl.clone(), names, values.clone()).unwrap();
            let p = dir.path().join(format!("lib{n}.sli"));
            write_sli(&p, &f, None).unwrap();
            let naive: Vec<u8> = values
                .iter()
                .flat_map(|&v| (v as f32).to_le_bytes())
                .collect();
            assert_eq!(std::fs::read(&p).unwrap(), naive, "{n} curves");
            let back = read_sli(&p).unwrap();
            assert_eq!(back.n_curves(), n);
        }
    }

    /// A value too large for `f32` is reported for the first curve that has one, in curve
    /// order (whichever thread meets it first), and nothing is written.
    #[test]
    fn a_value_beyond_f32_names_the_first_curve_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let b = 3;
        let n = 3 * BLOCK_CURVES;
        let wl = Wavelengths::new(vec![0.4, 0.5, 0.6]).unwrap();
        let mut values = vec![0.5; n * b];
        values[(BLOCK_CURVES + 40) * b + 1] = 1e300;
        values[(2 * BLOCK_CURVES + 2) * b] = -1e300;
        let names = (0..n).map(|i| format!("c{i}")).collect();
        let f = CurveFamily::new(wl, names, values).unwrap();
        let p = dir.path().join("lib.sli");
        let e = write_sli(&p, &f, None).unwrap_err().to_string();
        let first = format!("curve 'c{}' has 1e300 at 0.5 µm", BLOCK_CURVES + 40);
        assert!(e.contains(&first), "{e}");
        assert!(e.contains("does not fit a float32 library"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
