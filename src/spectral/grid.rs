//! The wavelength grid: strictly increasing, finite wavelengths in micrometres (docs/theory.md §1).

use crate::error::{Error, Result};

/// Unit of a wavelength axis as a file declares it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WavelengthUnit {
    Micrometers,
    Nanometers,
}

impl WavelengthUnit {
    /// Parse the unit names used by ENVI headers and CSV column titles
    /// (`Micrometers`, `um`, `µm`, `microns`, `Nanometers`, `nm`), case-insensitively.
    pub fn parse(text: &str) -> Option<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "micrometers" | "micrometres" | "micrometer" | "micrometre" | "microns" | "micron"
            | "um" | "µm" | "μm" => Some(WavelengthUnit::Micrometers),
            "nanometers" | "nanometres" | "nanometer" | "nanometre" | "nm" => {
                Some(WavelengthUnit::Nanometers)
            }
            _ => None,
        }
    }

    /// A value in this unit, in micrometres (nm are divided by 1000, which gives the double
    /// nearest the decimal value a user wrote).
    pub fn to_um(self, value: f64) -> f64 {
        match self {
            WavelengthUnit::Micrometers => value,
            WavelengthUnit::Nanometers => value / 1000.0,
        }
    }

    /// Decide the unit of `values` (docs/theory.md §1): the declared unit wins; without one, values
    /// that are all > 100 are nanometres, values that are all in (0, 100] are micrometres, and
    /// anything else is an error, not a guess.
    pub fn resolve(declared: Option<Self>, values: &[f64]) -> Result<Self> {
        if let Some(u) = declared {
            return Ok(u);
        }
        if !values.is_empty() && values.iter().all(|&v| v > 100.0) {
            Ok(WavelengthUnit::Nanometers)
        } else if values.iter().all(|&v| v > 0.0 && v <= 100.0) {
            Ok(WavelengthUnit::Micrometers)
        } else {
            let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            Err(Error::invalid(format!(
                "wavelengths from {lo} to {hi} are neither all micrometres (0 < λ ≤ 100) nor all \
                 nanometres (λ > 100); declare the unit"
            )))
        }
    }
}

/// A strictly increasing grid of finite wavelengths in micrometres.
#[derive(Debug, Clone, PartialEq)]
pub struct Wavelengths(Vec<f64>);

impl Wavelengths {
    /// Check and wrap a grid already in µm. The error names the first offending index and value.
    pub fn new(um: Vec<f64>) -> Result<Self> {
        if um.is_empty() {
            return Err(Error::invalid("the wavelength grid is empty"));
        }
        for (i, &w) in um.iter().enumerate() {
            if !w.is_finite() || w <= 0.0 {
                return Err(Error::invalid(format!(
                    "wavelength #{} is {w}: expected a finite positive number",
                    i + 1
                )));
            }
            if i > 0 && w <= um[i - 1] {
                return Err(Error::invalid(format!(
                    "wavelength #{} ({w}) is not greater than wavelength #{} ({}): the grid must \
                     be strictly increasing without duplicates",
                    i + 1,
                    i,
                    um[i - 1]
                )));
            }
        }
        Ok(Wavelengths(um))
    }

    /// Values in `unit`, converted to µm, then checked as [`Wavelengths::new`].
    pub fn from_unit(values: Vec<f64>, unit: WavelengthUnit) -> Result<Self> {
        Self::new(values.into_iter().map(|v| unit.to_um(v)).collect())
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.0
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    pub fn first(&self) -> f64 {
        self.0[0]
    }
    pub fn last(&self) -> f64 {
        self.0[self.0.len() - 1]
    }

    /// Indices `i` with `a ≤ λᵢ ≤ b`, as a half-open range (the grid is sorted).
    pub fn indices_within(&self, a: f64, b: f64) -> std::ops::Range<usize> {
        let lo = self.0.partition_point(|&w| w < a);
        let hi = self.0.partition_point(|&w| w <= b);
        lo..hi.max(lo)
    }

    /// Median spacing of the grid near `at` (used to explain empty bandpasses).
    pub fn spacing_near(&self, at: f64) -> f64 {
        if self.0.len() < 2 {
            return 0.0;
        }
        let i = self
            .0
            .partition_point(|&w| w < at)
            .clamp(1, self.0.len() - 1);
        self.0[i] - self.0[i - 1]
    }

    /// Range as text, for messages: `0.35–2.5 µm`.
    pub fn describe(&self) -> String {
        format!("{}–{} µm ({} bands)", self.first(), self.last(), self.len())
    }
}

/// Parse a wavelength argument in µm; a `nm` or `um`/`µm` suffix is accepted (`550nm`, `0.55um`).
pub fn parse_wavelength(text: &str) -> Result<f64> {
    let t = text.trim();
    let (num, factor) = if let Some(n) = t.strip_suffix("nm") {
        (n, 1e-3)
    } else if let Some(n) = t
        .strip_suffix("um")
        .or_else(|| t.strip_suffix("µm"))
        .or_else(|| t.strip_suffix("μm"))
    {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v * factor),
        _ => Err(Error::usage(format!(
            "'{text}' is not a wavelength: expected a positive number of µm, or a value with a \
             'nm' or 'um' suffix such as 550nm"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_rejects_duplicates_and_names_the_index() {
        let e = Wavelengths::new(vec![0.4, 0.5, 0.5])
            .unwrap_err()
            .to_string();
        assert!(e.contains("#3") && e.contains("strictly increasing"), "{e}");
    }

    #[test]
    fn unit_resolution_follows_spec() {
        assert_eq!(
            WavelengthUnit::resolve(None, &[350.0, 2500.0]).unwrap(),
            WavelengthUnit::Nanometers
        );
        assert_eq!(
            WavelengthUnit::resolve(None, &[0.35, 2.5]).unwrap(),
            WavelengthUnit::Micrometers
        );
        assert!(WavelengthUnit::resolve(None, &[50.0, 500.0]).is_err());
    }

    #[test]
    fn indices_within_is_inclusive() {
        let w = Wavelengths::new(vec![0.4, 0.5, 0.6, 0.7]).unwrap();
        assert_eq!(w.indices_within(0.5, 0.6), 1..3);
        assert_eq!(w.indices_within(0.51, 0.59), 2..2);
    }

    #[test]
    fn nanometres_convert_to_the_nearest_micrometre_value() {
        let w = Wavelengths::from_unit(vec![500.5, 2151.3], WavelengthUnit::Nanometers).unwrap();
        assert_eq!(w.as_slice(), &[0.5005, 2.1513]);
    }

    #[test]
    fn wavelength_suffixes() {
        assert!((parse_wavelength("550nm").unwrap() - 0.55).abs() < 1e-12);
        assert_eq!(parse_wavelength("0.7").unwrap(), 0.7);
        assert!(parse_wavelength("abc").is_err());
    }
}
