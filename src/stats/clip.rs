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
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { apply_avx2(self, values) };
        }
        apply_body(self, values)
    }
}

/// [`Clip::apply`] compiled for AVX2 (the same comparisons, so the same values).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn apply_avx2(clip: Clip, values: &mut [f64]) -> ClipCounts {
    apply_body(clip, values)
}

/// Values a block of [`apply_body`] checks at once.
const BLOCK: usize = 8;

/// The rule value by value: a value below 0 becomes 0, with `Unit` one above 1 becomes 1; −0 and
/// NaN are kept as they are. Values are checked a block at a time without branches (which
/// vectorises) and only a block with a value to change is written: most blocks of a family have
/// none, and a loop that stores "only where below 0" compiles to masked stores, which are
/// microcoded and slow on some CPUs.
#[inline(always)]
fn apply_body(clip: Clip, values: &mut [f64]) -> ClipCounts {
    let mut counts = ClipCounts {
        values: values.len() as u64,
        ..ClipCounts::default()
    };
    let (low, high) = match clip {
        Clip::None => return counts,
        Clip::Zero => (0.0, f64::INFINITY),
        Clip::Unit => (0.0, 1.0),
    };
    let outside = |v: f64| v < low || v > high;
    let (blocks, rest) = values.as_chunks_mut::<BLOCK>();
    for block in blocks {
        if block.iter().fold(false, |any, &v| any | outside(v)) {
            clip_each(block, low, high, &mut counts);
        }
    }
    clip_each(rest, low, high, &mut counts);
    counts
}

/// Each value below `low` becomes `low`, each above `high` becomes `high`, counted.
#[inline(always)]
fn clip_each(values: &mut [f64], low: f64, high: f64, counts: &mut ClipCounts) {
    for v in values {
        if *v < low {
            *v = low;
            counts.raised_to_zero += 1;
        } else if *v > high {
            *v = high;
            counts.lowered_to_one += 1;
        }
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

    /// The block-wise rule equals the plain value-by-value rule, bit for bit (−0 and NaN kept),
    /// wherever in a block the values to change fall and whatever the length.
    #[test]
    fn blocks_equal_the_plain_rule() {
        let plain = |clip: Clip, v: &mut [f64]| {
            let mut c = ClipCounts {
                values: v.len() as u64,
                ..ClipCounts::default()
            };
            for x in v.iter_mut() {
                if clip != Clip::None && *x < 0.0 {
                    *x = 0.0;
                    c.raised_to_zero += 1;
                } else if clip == Clip::Unit && *x > 1.0 {
                    *x = 1.0;
                    c.lowered_to_one += 1;
                }
            }
            c
        };
        let pool = [
            0.3,
            -0.2,
            1.7,
            -0.0,
            f64::NAN,
            0.0,
            1.0,
            -1e-300,
            f64::INFINITY,
        ];
        for len in [0, 1, 7, 8, 9, 16, 29] {
            for seed in 0..40usize {
                let raw: Vec<f64> = (0..len)
                    .map(|i| match (i * 7 + seed * 13) % 5 {
                        0 | 1 => 0.5 + 0.01 * i as f64,
                        _ => pool[(i * 3 + seed) % pool.len()],
                    })
                    .collect();
                for clip in [Clip::Zero, Clip::None, Clip::Unit] {
                    let (mut a, mut b) = (raw.clone(), raw.clone());
                    assert_eq!(clip.apply(&mut a), plain(clip, &mut b), "{clip:?} {raw:?}");
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&a), bits(&b), "{clip:?} {raw:?}");
                }
            }
        }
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
