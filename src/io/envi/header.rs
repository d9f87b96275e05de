//! ENVI header (`.hdr`) parsing and writing.
//!
//! Written by hand because no maintained crate reads ENVI headers with their spectral keys
//! (`wavelength`, `fwhm`, `band names`, `spectra names`).
//! Format: a first line `ENVI`, then `key = value` lines; a value in braces `{…}` may span lines.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};
use crate::spectral::WavelengthUnit;

/// ENVI `data type` codes mottle reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// 1: unsigned 8-bit.
    U8,
    /// 2: signed 16-bit.
    I16,
    /// 4: 32-bit float.
    F32,
    /// 5: 64-bit float.
    F64,
    /// 12: unsigned 16-bit.
    U16,
}

impl DataType {
    pub fn code(self) -> u32 {
        match self {
            DataType::U8 => 1,
            DataType::I16 => 2,
            DataType::F32 => 4,
            DataType::F64 => 5,
            DataType::U16 => 12,
        }
    }
    pub fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            1 => DataType::U8,
            2 => DataType::I16,
            4 => DataType::F32,
            5 => DataType::F64,
            12 => DataType::U16,
            _ => return None,
        })
    }
    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            DataType::U8 => 1,
            DataType::I16 | DataType::U16 => 2,
            DataType::F32 => 4,
            DataType::F64 => 8,
        }
    }
}

/// Sample order of an ENVI image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interleave {
    /// Band sequential: every band a whole image.
    Bsq,
    /// Band interleaved by line: for each line, every band's row of samples.
    #[default]
    Bil,
    /// Band interleaved by pixel: for each pixel, its whole spectrum.
    Bip,
}

impl Interleave {
    pub fn name(self) -> &'static str {
        match self {
            Interleave::Bsq => "bsq",
            Interleave::Bil => "bil",
            Interleave::Bip => "bip",
        }
    }
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "bsq" => Some(Interleave::Bsq),
            "bil" => Some(Interleave::Bil),
            "bip" => Some(Interleave::Bip),
            _ => None,
        }
    }
}

/// The keys of an ENVI header that mottle understands; anything else is kept in `extra`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnviHeader {
    pub samples: usize,
    pub lines: usize,
    pub bands: usize,
    pub header_offset: usize,
    /// `ENVI Standard` for images, `ENVI Spectral Library` for `.sli`.
    pub file_type: String,
    pub data_type: DataType,
    pub interleave: Interleave,
    /// 0 = little endian, 1 = big endian.
    pub byte_order: u8,
    pub wavelength_units: Option<WavelengthUnit>,
    /// Wavelengths as written (in `wavelength_units`).
    pub wavelength: Option<Vec<f64>>,
    pub fwhm: Option<Vec<f64>>,
    pub band_names: Option<Vec<String>>,
    pub spectra_names: Option<Vec<String>>,
    pub description: Option<String>,
    pub map_info: Option<String>,
    pub data_ignore_value: Option<f64>,
    /// Other `key = value` pairs, in file order, values as written (braces kept).
    pub extra: Vec<(String, String)>,
}

impl EnviHeader {
    /// A header for a little-endian image with no spectral metadata yet.
    pub fn new(
        samples: usize,
        lines: usize,
        bands: usize,
        data_type: DataType,
        interleave: Interleave,
    ) -> Self {
        EnviHeader {
            samples,
            lines,
            bands,
            header_offset: 0,
            file_type: "ENVI Standard".into(),
            data_type,
            interleave,
            byte_order: 0,
            wavelength_units: None,
            wavelength: None,
            fwhm: None,
            band_names: None,
            spectra_names: None,
            description: None,
            map_info: None,
            data_ignore_value: None,
            extra: Vec::new(),
        }
    }

    /// Register the image on the map: `map info` and `coordinate system string` (WKT) from
    /// `georef`, replacing any registration the header had.
    pub fn set_georef(&mut self, georef: &crate::io::georef::Georef) {
        let (info, wkt) = crate::io::georef::format_map_info(georef);
        self.map_info = Some(info);
        self.extra.retain(|(k, _)| k != "coordinate system string");
        self.extra
            .push(("coordinate system string".into(), format!("{{{wkt}}}")));
    }

    /// Bytes of the data part: samples × lines × bands × sample size (checked for overflow).
    pub fn data_bytes(&self) -> Option<u64> {
        (self.samples as u64)
            .checked_mul(self.lines as u64)?
            .checked_mul(self.bands as u64)?
            .checked_mul(self.data_type.size() as u64)
    }

    /// Wavelengths converted to µm (using the declared unit, else the unit rule of docs/theory.md
    /// §1).
    pub fn wavelengths_um(&self) -> Result<Option<Vec<f64>>> {
        match &self.wavelength {
            None => Ok(None),
            Some(w) => {
                let unit = WavelengthUnit::resolve(self.wavelength_units, w)?;
                Ok(Some(w.iter().map(|&v| unit.to_um(v)).collect()))
            }
        }
    }

    /// Parse header text; `path` names the file in messages (with line numbers).
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let err = |line: usize, msg: String| Error::parse(path, Some(line), msg);
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, first))
                if first
                    .trim_start_matches('\u{feff}')
                    .trim()
                    .starts_with("ENVI") => {}
            _ => {
                return Err(err(
                    1,
                    "an ENVI header must start with the line 'ENVI'".into(),
                ));
            }
        }
        // Collect (line number, key, value) with brace values joined across lines.
        let mut pairs: Vec<(usize, String, String)> = Vec::new();
        while let Some((i, raw)) = lines.next() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with(';') {
                continue;
            }
            let Some((k, v)) = line.split_once('=') else {
                return Err(err(
                    i + 1,
                    format!("expected 'key = value', found '{line}'"),
                ));
            };
            let key = k.trim().to_ascii_lowercase();
            let mut value = v.trim().to_string();
            if value.starts_with('{') {
                let start = i + 1;
                while !value.contains('}') {
                    match lines.next() {
                        Some((j, more)) => {
                            // A header key on a continuation line means the brace was never
                            // closed: joining on would swallow that key (and all after it).
                            if let Some(next_key) = starts_with_header_key(more) {
                                return Err(err(
                                    start,
                                    format!(
                                        "the value of '{key}' opens '{{' on line {start} but line {} \
                                         sets '{next_key}' before any '}}': close the brace",
                                        j + 1
                                    ),
                                ));
                            }
                            value.push('\n');
                            value.push_str(more.trim());
                        }
                        None => {
                            return Err(err(
                                start,
                                format!("the value of '{key}' opens '{{' but never closes it"),
                            ));
                        }
                    }
                }
            }
            pairs.push((i + 1, key, value));
        }

        let find = |key: &str| pairs.iter().find(|(_, k, _)| k == key);
        let required = |key: &str| {
            find(key)
                .ok_or_else(|| Error::parse(path, None, format!("required key '{key}' is missing")))
        };
        let int = |key: &str| -> Result<usize> {
            let (l, _, v) = required(key)?;
            v.trim().parse::<usize>().map_err(|_| {
                err(
                    *l,
                    format!("'{key} = {v}': expected a non-negative integer"),
                )
            })
        };
        let samples = int("samples")?;
        let lines_n = int("lines")?;
        let bands = int("bands")?;
        let header_offset = match find("header offset") {
            Some(_) => int("header offset")?,
            None => 0,
        };
        let (dl, _, dv) = required("data type")?;
        let data_type = dv
            .trim()
            .parse::<u32>()
            .ok()
            .and_then(DataType::from_code)
            .ok_or_else(|| {
                err(
                    *dl,
                    format!(
                        "'data type = {dv}': expected 1, 2, 4, 5 or 12 (u8, i16, f32, f64, u16)"
                    ),
                )
            })?;
        let interleave = match find("interleave") {
            Some((l, _, v)) => Interleave::parse(v)
                .ok_or_else(|| err(*l, format!("'interleave = {v}': expected bsq, bil or bip")))?,
            None => Interleave::Bsq,
        };
        let byte_order = match find("byte order") {
            Some((l, _, v)) => match v.trim() {
                "0" => 0,
                "1" => 1,
                _ => return Err(err(*l, format!("'byte order = {v}': expected 0 or 1"))),
            },
            None => 0,
        };
        let wavelength_units = match find("wavelength units") {
            Some((l, _, v)) => match WavelengthUnit::parse(v) {
                Some(u) => Some(u),
                None if v.trim().eq_ignore_ascii_case("unknown") => None,
                None => {
                    return Err(err(
                        *l,
                        format!("'wavelength units = {v}': expected Micrometers or Nanometers"),
                    ));
                }
            },
            None => None,
        };
        let numbers = |key: &str, count: usize| -> Result<Option<Vec<f64>>> {
            let Some((l, _, v)) = find(key) else {
                return Ok(None);
            };
            let items = brace_items(v).map_err(|m| err(*l, format!("'{key}': {m}")))?;
            let vals = items
                .iter()
                .map(|s| {
                    s.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| err(*l, format!("'{key}': '{s}' is not a finite number")))
                })
                .collect::<Result<Vec<f64>>>()?;
            if vals.len() != count {
                return Err(err(
                    *l,
                    format!(
                        "'{key}' has {} values, but the header declares {count}",
                        vals.len()
                    ),
                ));
            }
            Ok(Some(vals))
        };
        let names = |key: &str, count: usize| -> Result<Option<Vec<String>>> {
            let Some((l, _, v)) = find(key) else {
                return Ok(None);
            };
            let items = brace_items(v).map_err(|m| err(*l, format!("'{key}': {m}")))?;
            if items.len() != count {
                return Err(err(
                    *l,
                    format!(
                        "'{key}' has {} names, but the header declares {count}",
                        items.len()
                    ),
                ));
            }
            Ok(Some(items))
        };
        let file_type = find("file type")
            .map(|(_, _, v)| v.trim().to_string())
            .unwrap_or_else(|| "ENVI Standard".into());
        let is_library = file_type.to_ascii_lowercase().contains("spectral library");
        // In a spectral library the spectral axis runs along `samples`.
        let spectral_len = if is_library { samples } else { bands };
        let wavelength = numbers("wavelength", spectral_len)?;
        let fwhm = numbers("fwhm", spectral_len)?;
        let band_names = names("band names", bands)?;
        let spectra_names = if is_library {
            names("spectra names", lines_n)?
        } else {
            None
        };
        let data_ignore_value =
            match find("data ignore value") {
                Some((l, _, v)) => Some(v.trim().parse::<f64>().map_err(|_| {
                    err(*l, format!("'data ignore value = {v}': expected a number"))
                })?),
                None => None,
            };
        let text_of = |key: &str| {
            find(key).map(|(_, _, v)| {
                let t = v.trim();
                t.strip_prefix('{')
                    .and_then(|t| t.strip_suffix('}'))
                    .unwrap_or(t)
                    .trim()
                    .to_string()
            })
        };
        const KNOWN: &[&str] = &[
            "samples",
            "lines",
            "bands",
            "header offset",
            "file type",
            "data type",
            "interleave",
            "byte order",
            "wavelength units",
            "wavelength",
            "fwhm",
            "band names",
            "spectra names",
            "description",
            "map info",
            "data ignore value",
        ];
        let extra = pairs
            .iter()
            .filter(|(_, k, _)| !KNOWN.contains(&k.as_str()))
            .map(|(_, k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(EnviHeader {
            samples,
            lines: lines_n,
            bands,
            header_offset,
            file_type,
            data_type,
            interleave,
            byte_order,
            wavelength_units,
            wavelength,
            fwhm,
            band_names,
            spectra_names,
            description: text_of("description"),
            map_info: text_of("map info"),
            data_ignore_value,
            extra,
        })
    }

    /// Read and parse a header file.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        // A header is small text; refuse binary junk early instead of parsing megabytes.
        if bytes.len() > 64 << 20 {
            return Err(Error::parse(
                path,
                None,
                "file is over 64 MiB: not an ENVI header",
            ));
        }
        let text = String::from_utf8_lossy(&bytes);
        Self::parse(&text, path)
    }

    /// The header as ENVI text.
    pub fn to_text(&self) -> String {
        let mut s = String::from("ENVI\n");
        if let Some(d) = &self.description {
            let _ = writeln!(s, "description = {{{}}}", d.replace(['{', '}'], ""));
        }
        let _ = writeln!(s, "samples = {}", self.samples);
        let _ = writeln!(s, "lines = {}", self.lines);
        let _ = writeln!(s, "bands = {}", self.bands);
        let _ = writeln!(s, "header offset = {}", self.header_offset);
        let _ = writeln!(s, "file type = {}", self.file_type);
        let _ = writeln!(s, "data type = {}", self.data_type.code());
        let _ = writeln!(s, "interleave = {}", self.interleave.name());
        let _ = writeln!(s, "byte order = {}", self.byte_order);
        if let Some(m) = &self.map_info {
            let _ = writeln!(s, "map info = {{{m}}}");
        }
        if let Some(v) = self.data_ignore_value {
            let _ = writeln!(s, "data ignore value = {v}");
        }
        if let Some(u) = self.wavelength_units {
            let name = match u {
                WavelengthUnit::Micrometers => "Micrometers",
                WavelengthUnit::Nanometers => "Nanometers",
            };
            let _ = writeln!(s, "wavelength units = {name}");
        }
        if let Some(w) = &self.wavelength {
            let _ = writeln!(s, "wavelength = {{{}}}", join_numbers(w));
        }
        if let Some(w) = &self.fwhm {
            let _ = writeln!(s, "fwhm = {{{}}}", join_numbers(w));
        }
        if let Some(n) = &self.band_names {
            let _ = writeln!(s, "band names = {{{}}}", join_names(n));
        }
        if let Some(n) = &self.spectra_names {
            let _ = writeln!(s, "spectra names = {{{}}}", join_names(n));
        }
        for (k, v) in &self.extra {
            let _ = writeln!(s, "{k} = {v}");
        }
        s
    }
}

/// The keys of ENVI's header format (its documentation's list, lower case).
const HEADER_KEYS: &[&str] = &[
    "acquisition time",
    "band names",
    "bands",
    "bbl",
    "byte order",
    "class lookup",
    "class names",
    "classes",
    "cloud cover",
    "complex function",
    "coordinate system string",
    "data gain values",
    "data ignore value",
    "data offset values",
    "data reflectance gain values",
    "data reflectance offset values",
    "data type",
    "default bands",
    "default stretch",
    "dem band",
    "dem file",
    "description",
    "file type",
    "fwhm",
    "geo points",
    "header offset",
    "interleave",
    "lines",
    "map info",
    "pixel size",
    "projection info",
    "read procedures",
    "reflectance scale factor",
    "rpc info",
    "samples",
    "security tag",
    "sensor type",
    "solar irradiance",
    "spectra names",
    "sun azimuth",
    "sun elevation",
    "wavelength",
    "wavelength units",
    "x start",
    "y start",
    "z plot average",
    "z plot range",
    "z plot titles",
];

/// The ENVI key that `line` assigns (`key = …`), if it is one of [`HEADER_KEYS`].
fn starts_with_header_key(line: &str) -> Option<&'static str> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim().to_ascii_lowercase();
    HEADER_KEYS.iter().copied().find(|&h| h == k)
}

/// Split a `{a, b, c}` value into trimmed items (a bare value is one item).
fn brace_items(value: &str) -> std::result::Result<Vec<String>, String> {
    let v = value.trim();
    let inner = match v.strip_prefix('{') {
        Some(rest) => rest
            .strip_suffix('}')
            .ok_or_else(|| "value opens '{' but does not end with '}'".to_string())?,
        None => v,
    };
    if inner.trim().is_empty() {
        return Ok(Vec::new());
    }
    Ok(inner.split(',').map(|s| s.trim().to_string()).collect())
}

/// Numbers joined for a brace list, in shortest round-trip form.
fn join_numbers(v: &[f64]) -> String {
    let mut s = String::with_capacity(v.len() * 10);
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push_str(if i % 8 == 0 { ",\n " } else { ", " });
        }
        let _ = write!(s, "{x}");
    }
    s
}

/// Names joined for a brace list; commas and braces inside names would break the list, so they
/// are replaced by `_`.
fn join_names(v: &[String]) -> String {
    v.iter()
        .map(|n| n.replace([',', '{', '}', '\n'], "_"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_every_key() {
        let mut h = EnviHeader::new(3, 2, 4, DataType::F32, Interleave::Bil);
        h.wavelength_units = Some(WavelengthUnit::Micrometers);
        h.wavelength = Some(vec![0.4, 0.5, 0.6, 0.7]);
        h.fwhm = Some(vec![0.01; 4]);
        h.band_names = Some(vec!["a".into(), "b".into(), "c".into(), "d".into()]);
        h.description = Some("seed 7".into());
        h.map_info = Some("Arbitrary, 1, 1, 0, 0, 1, 1, 0".into());
        h.data_ignore_value = Some(-9999.0);
        let text = h.to_text();
        let back = EnviHeader::parse(&text, Path::new("x.hdr")).unwrap();
        assert_eq!(back, h);
    }

    #[test]
    fn missing_key_and_bad_type_are_named() {
        let p = Path::new("cube.hdr");
        let e = EnviHeader::parse("ENVI\nsamples = 2\nlines = 2\ndata type = 4\n", p).unwrap_err();
        assert!(e.to_string().contains("'bands'"), "{e}");
        let e = EnviHeader::parse(
            "ENVI\nsamples = 2\nlines = 2\nbands = 1\ndata type = 9\n",
            p,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("cube.hdr:5") && e.to_string().contains("data type"),
            "{e}"
        );
    }

    #[test]
    fn wavelength_count_must_match_bands() {
        let t = "ENVI\nsamples = 1\nlines = 1\nbands = 2\ndata type = 4\nwavelength = {0.4,\n0.5, 0.6}\n";
        let e = EnviHeader::parse(t, Path::new("h.hdr"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("h.hdr:6") && e.contains("3 values"), "{e}");
    }

    #[test]
    fn an_unclosed_brace_does_not_swallow_the_next_key() {
        let t = "ENVI\nsamples = 1\nlines = 1\nbands = 1\ndata type = 4\ndescription = {made by hand\n\
                 byte order = 1\nband names = {b1}\n";
        let e = EnviHeader::parse(t, Path::new("h.hdr"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "h.hdr:6: the value of 'description' opens '{' on line 6 but line 7 sets 'byte order' \
             before any '}': close the brace"
        );
        // A brace value may span lines that hold other text, even an '='.
        let t =
            "ENVI\nsamples = 1\nlines = 1\nbands = 1\ndata type = 4\ndescription = {a\nx = y\n}\n";
        assert!(EnviHeader::parse(t, Path::new("h.hdr")).is_ok());
    }
}
