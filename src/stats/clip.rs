//! What happens to synthetic values outside the physical range of reflectance
//! (docs/theory.md eq. 7).

use crate::error::{Error, Result};

/// The clipping rule applied to every synthetic value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Clip {
    /// Negative values are set to 0 (docs/theory.md eq. 7, the default).
    #[default]
    Zero,
    /// Values are kept as drawn (for analysing the raw distribution).
    None,
    /// Values are clamped to [0, 1].
    Unit,
}

impl Clip {
    /// Parse `zero`, `none` or `unit`.
    pub fn parse(text: &str) -> Result<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "zero" => Ok(Clip::Zero),
            "none" => Ok(Clip::None),
            "unit" => Ok(Clip::Unit),
            _ => Err(Error::usage(format!(
                "'{text}' is not a clipping rule: expected zero (negatives set to 0), unit \
                 (clamped to 0..1) or none (raw draws)"
            ))),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Clip::Zero => "zero",
            Clip::None => "none",
            Clip::Unit => "unit",
        }
    }

    /// Apply the rule to one curve in place and count what it changed.
    pub fn apply(self, values: &mut [f64]) -> ClipCounts {
        let mut counts = ClipCounts {
            values: values.len() as u64,
            ..ClipCounts::default()
        };
        match self {
            Clip::None => {}
            Clip::Zero => {
                for v in values.iter_mut().filter(|v| **v < 0.0) {
                    *v = 0.0;
                    counts.raised_to_zero += 1;
                }
            }
            Clip::Unit => {
                for v in values.iter_mut() {
                    if *v < 0.0 {
                        *v = 0.0;
                        counts.raised_to_zero += 1;
                    } else if *v > 1.0 {
                        *v = 1.0;
                        counts.lowered_to_one += 1;
                    }
                }
            }
        }
        counts
    }
}

/// How many values a clipping rule changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct ClipCounts {
    /// Values seen.
    pub values: u64,
    /// Negative values set to 0.
    pub raised_to_zero: u64,
    /// Values above 1 set to 1 (`Clip::Unit` only).
    pub lowered_to_one: u64,
}

/// Counts of separate curves add up.
impl std::ops::Add for ClipCounts {
    type Output = ClipCounts;
    fn add(self, o: ClipCounts) -> ClipCounts {
        ClipCounts {
            values: self.values + o.values,
            raised_to_zero: self.raised_to_zero + o.raised_to_zero,
            lowered_to_one: self.lowered_to_one + o.lowered_to_one,
        }
    }
}

impl ClipCounts {
    /// Fraction of values changed by the rule (0 when no value was seen).
    pub fn fraction(&self) -> f64 {
        if self.values == 0 {
            0.0
        } else {
            (self.raised_to_zero + self.lowered_to_one) as f64 / self.values as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_and_counts() {
        let raw = [-0.5, 0.2, 1.3, -0.0, 0.0];
        let mut v = raw;
        assert_eq!(Clip::None.apply(&mut v).fraction(), 0.0);
        assert_eq!(v, raw);
        let c = Clip::Zero.apply(&mut v);
        assert_eq!(v, [0.0, 0.2, 1.3, -0.0, 0.0]);
        assert_eq!((c.raised_to_zero, c.lowered_to_one, c.values), (1, 0, 5));
        let mut v = raw;
        let c = Clip::Unit.apply(&mut v);
        assert_eq!(v, [0.0, 0.2, 1.0, -0.0, 0.0]);
        assert_eq!((c.raised_to_zero, c.lowered_to_one), (1, 1));
        assert!((c.fraction() - 0.4).abs() < 1e-15);
    }

    #[test]
    fn parse_names_the_choices() {
        assert_eq!(Clip::parse("Unit").unwrap(), Clip::Unit);
        let e = Clip::parse("half").unwrap_err().to_string();
        assert!(
            e.contains("half") && e.contains("zero") && e.contains("none"),
            "{e}"
        );
    }
}
