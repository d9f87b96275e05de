//! `CurveFamily`: N named reflectance curves on one wavelength grid (docs/theory.md §1).

use super::Wavelengths;
use crate::error::{Error, Result};

/// N named curves × B bands, stored row-major (curve after curve) as reflectance fractions.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFamily {
    wavelengths: Wavelengths,
    names: Vec<String>,
    /// `values[i * B + b]` is curve `i` at band `b`.
    values: Vec<f64>,
}

impl CurveFamily {
    /// Build a family; every value must be finite and there must be one name per curve.
    pub fn new(wavelengths: Wavelengths, names: Vec<String>, values: Vec<f64>) -> Result<Self> {
        let b = wavelengths.len();
        if names.is_empty() {
            return Err(Error::invalid("a curve family needs at least one curve"));
        }
        if values.len() != names.len() * b {
            return Err(Error::invalid(format!(
                "{} curves × {b} bands need {} values, got {}",
                names.len(),
                names.len() * b,
                values.len()
            )));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::invalid(format!(
                "curve '{}' has a non-finite value ({}) at {} µm",
                names[k / b],
                values[k],
                wavelengths.as_slice()[k % b]
            )));
        }
        Ok(CurveFamily {
            wavelengths,
            names,
            values,
        })
    }

    pub fn wavelengths(&self) -> &Wavelengths {
        &self.wavelengths
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Number of curves N.
    pub fn n_curves(&self) -> usize {
        self.names.len()
    }
    /// Number of bands B.
    pub fn n_bands(&self) -> usize {
        self.wavelengths.len()
    }
    /// Curve `i` as a slice of B values.
    pub fn curve(&self, i: usize) -> &[f64] {
        let b = self.n_bands();
        &self.values[i * b..(i + 1) * b]
    }
    /// All values, row-major N×B.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Refuse values that look like percent (max > 1.5) unless a `scale` is given (docs/theory.md
    /// §1); with a scale, multiply every value by it. `source` names the file in the message.
    pub fn apply_scale(mut self, scale: Option<f64>, source: &str) -> Result<Self> {
        match scale {
            Some(s) => {
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::usage(format!(
                        "--scale {s}: expected a finite positive factor"
                    )));
                }
                self.values.iter_mut().for_each(|v| *v *= s);
                Ok(self)
            }
            None => {
                let max = self
                    .values
                    .iter()
                    .cloned()
                    .fold(f64::NEG_INFINITY, f64::max);
                if max > 1.5 {
                    Err(Error::invalid(format!(
                        "{source}: reflectance reaches {max}, which looks like percent; \
                         reflectance must be a fraction 0..1 (pass --scale 0.01 to convert)"
                    )))
                } else {
                    Ok(self)
                }
            }
        }
    }

    /// Resample every curve onto `target` by linear interpolation. The target must lie inside
    /// this family's range: extrapolation is refused with both ranges in the message.
    pub fn resample(&self, target: &Wavelengths) -> Result<CurveFamily> {
        let src = self.wavelengths.as_slice();
        let (lo, hi) = (src[0], src[src.len() - 1]);
        // A relative tolerance absorbs the round-off of nm → µm conversions at the ends.
        let tol = 1e-9 * hi.abs().max(1.0);
        if target.first() < lo - tol || target.last() > hi + tol {
            return Err(Error::invalid(format!(
                "cannot resample curves defined on {} onto {}: that would extrapolate",
                self.wavelengths.describe(),
                target.describe()
            )));
        }
        // For each target band: left source index and weight of the right neighbour.
        let stencil: Vec<(usize, f64)> = target
            .as_slice()
            .iter()
            .map(|&w| {
                let w = w.clamp(lo, hi);
                let j = src
                    .partition_point(|&s| s <= w)
                    .clamp(1, src.len().max(2) - 1);
                if src.len() == 1 {
                    (0, 0.0)
                } else {
                    let t = (w - src[j - 1]) / (src[j] - src[j - 1]);
                    (j - 1, t)
                }
            })
            .collect();
        let mut values = Vec::with_capacity(self.n_curves() * target.len());
        for i in 0..self.n_curves() {
            let c = self.curve(i);
            for &(j, t) in &stencil {
                let v = if t == 0.0 {
                    c[j]
                } else {
                    c[j] * (1.0 - t) + c[j + 1] * t
                };
                values.push(v);
            }
        }
        CurveFamily::new(target.clone(), self.names.clone(), values)
    }

    /// The sub-family of this family's bands that fall in `[a, b]`.
    pub fn restrict(&self, a: f64, b: f64) -> Result<CurveFamily> {
        let r = self.wavelengths.indices_within(a, b);
        if r.is_empty() {
            return Err(Error::invalid(format!(
                "no band of {} lies within {a}–{b} µm",
                self.wavelengths.describe()
            )));
        }
        let wl = Wavelengths::new(self.wavelengths.as_slice()[r.clone()].to_vec())?;
        let mut values = Vec::with_capacity(self.n_curves() * r.len());
        for i in 0..self.n_curves() {
            values.extend_from_slice(&self.curve(i)[r.clone()]);
        }
        CurveFamily::new(wl, self.names.clone(), values)
    }

    /// Append the curves of `other` (which must be on the same grid).
    pub fn concat(mut self, other: CurveFamily) -> Result<CurveFamily> {
        if other.wavelengths != self.wavelengths {
            return Err(Error::invalid(
                "cannot join curve families on different wavelength grids: resample first",
            ));
        }
        self.names.extend(other.names);
        self.values.extend(other.values);
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fam() -> CurveFamily {
        let wl = Wavelengths::new(vec![0.4, 0.5, 0.6]).unwrap();
        CurveFamily::new(
            wl,
            vec!["a".into(), "b".into()],
            vec![0.1, 0.2, 0.3, 0.5, 0.5, 0.7],
        )
        .unwrap()
    }

    #[test]
    fn resample_interpolates_linearly() {
        let t = Wavelengths::new(vec![0.45, 0.6]).unwrap();
        let r = fam().resample(&t).unwrap();
        assert!((r.curve(0)[0] - 0.15).abs() < 1e-12);
        assert!((r.curve(0)[1] - 0.3).abs() < 1e-12);
        assert!((r.curve(1)[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn resample_refuses_to_extrapolate_and_names_both_ranges() {
        let t = Wavelengths::new(vec![0.3, 0.5]).unwrap();
        let e = fam().resample(&t).unwrap_err().to_string();
        assert!(e.contains("0.4–0.6 µm") && e.contains("0.3–0.5 µm"), "{e}");
    }

    #[test]
    fn percent_values_are_refused_without_scale() {
        let wl = Wavelengths::new(vec![0.4]).unwrap();
        let f = CurveFamily::new(wl, vec!["p".into()], vec![45.0]).unwrap();
        assert!(f.clone().apply_scale(None, "x.csv").is_err());
        assert!((f.apply_scale(Some(0.01), "x.csv").unwrap().curve(0)[0] - 0.45).abs() < 1e-12);
    }

    #[test]
    fn nan_is_rejected_with_curve_name() {
        let wl = Wavelengths::new(vec![0.4, 0.5]).unwrap();
        let e = CurveFamily::new(wl, vec!["x".into()], vec![0.1, f64::NAN]).unwrap_err();
        assert!(e.to_string().contains("'x'") && e.to_string().contains("0.5"));
    }
}
