//! Exact decimal complement `1 − x` of a decimal numeral, for `.ems` files.
//!
//! DIRSIG `.ems` files hold emissivity ε; mottle works in reflectance ρ = 1 − ε. Doing that
//! subtraction in binary floating point loses information: `1 − (1 − ρ)` is not always `ρ`
//! (ρ = 0.1 gives 0.09999999999999998), so a CSV → `.ems` → CSV trip would drift. Instead the
//! complement is taken on the *decimal text*, where it is exact: reading parses
//! `complement("0.950167") = "0.049833"`, and writing prints the shortest text of ρ that reads
//! back as ρ (Rust's `{}`) and complements that. Since `complement(complement(s))` equals `s` as
//! a number, a value written and read again is bit-identical, for every finite ρ.
//!
//! Hand-written (about 80 lines) rather than pulling a big-decimal crate into the dependency
//! tree for one subtraction of two digit strings.

/// Largest mantissa length and exponent magnitude accepted; every `f64` printed by Rust's `{}`
/// (at most 17 significant digits, ≤ 309 integer or ≤ 324 fractional digits) is far inside.
const MAX_DIGITS: usize = 1000;
const MAX_EXPONENT: i64 = 1000;

/// `1 − x` for the decimal numeral `text` (`[+-]digits[.digits][e[+-]digits]`), computed exactly
/// and printed without exponent, leading or trailing zeros (`"0.98"` → `"0.02"`, `"1.000000"` →
/// `"0"`, `"-0.5"` → `"1.5"`). `None` when `text` is not such a numeral (including `nan`, `inf`).
pub fn complement(text: &str) -> Option<String> {
    let Numeral {
        negative,
        digits,
        scale,
    } = Numeral::parse(text.trim())?;
    // x = ±digits / 10^scale (digits little-endian); 1 = 10^scale / 10^scale.
    let mut one = vec![0u8; scale + 1];
    one[scale] = 1;
    let (result_negative, magnitude) = if negative {
        (false, add(&one, &digits))
    } else if compare(&digits, &one) != std::cmp::Ordering::Greater {
        (false, subtract(&one, &digits))
    } else {
        (true, subtract(&digits, &one))
    };
    Some(format_fixed(result_negative, &magnitude, scale))
}

/// A parsed numeral: `value = ±digits × 10^(−scale)`, `digits` little-endian base 10.
struct Numeral {
    negative: bool,
    digits: Vec<u8>,
    scale: usize,
}

impl Numeral {
    fn parse(t: &str) -> Option<Numeral> {
        let (negative, rest) = match t.as_bytes().first()? {
            b'-' => (true, &t[1..]),
            b'+' => (false, &t[1..]),
            _ => (false, t),
        };
        let (mantissa, exponent) = match rest.find(['e', 'E']) {
            Some(i) => (&rest[..i], parse_exponent(&rest[i + 1..])?),
            None => (rest, 0),
        };
        let (int_part, frac_part) = match mantissa.split_once('.') {
            Some((a, b)) => (a, b),
            None => (mantissa, ""),
        };
        let all = || int_part.bytes().chain(frac_part.bytes());
        if int_part.len() + frac_part.len() == 0
            || int_part.len() + frac_part.len() > MAX_DIGITS
            || !all().all(|c| c.is_ascii_digit())
        {
            return None;
        }
        // value = int_frac_digits × 10^(exponent − frac_len); shift to a non-negative scale.
        let power = exponent - frac_part.len() as i64;
        let mut digits: Vec<u8> = all().rev().map(|c| c - b'0').collect();
        let scale = if power >= 0 {
            let mut shifted = vec![0u8; power as usize];
            shifted.append(&mut digits);
            digits = shifted;
            0
        } else {
            (-power) as usize
        };
        Some(Numeral {
            negative,
            digits: trim(digits),
            scale,
        })
    }
}

fn parse_exponent(t: &str) -> Option<i64> {
    let (sign, digits) = match t.as_bytes().first()? {
        b'-' => (-1, &t[1..]),
        b'+' => (1, &t[1..]),
        _ => (1, t),
    };
    if digits.is_empty() || digits.len() > 6 || !digits.bytes().all(|c| c.is_ascii_digit()) {
        return None;
    }
    let e: i64 = digits.parse().ok()?;
    (e <= MAX_EXPONENT).then_some(sign * e)
}

/// Drop high-order zeros (keeping at least one digit).
fn trim(mut d: Vec<u8>) -> Vec<u8> {
    while d.len() > 1 && d[d.len() - 1] == 0 {
        d.pop();
    }
    if d.is_empty() {
        d.push(0);
    }
    d
}

fn compare(a: &[u8], b: &[u8]) -> std::cmp::Ordering {
    let (a, b) = (trim(a.to_vec()), trim(b.to_vec()));
    a.len()
        .cmp(&b.len())
        .then_with(|| a.iter().rev().cmp(b.iter().rev()))
}

fn add(a: &[u8], b: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(a.len().max(b.len()) + 1);
    let mut carry = 0;
    for i in 0..a.len().max(b.len()) {
        let s = a.get(i).copied().unwrap_or(0) + b.get(i).copied().unwrap_or(0) + carry;
        out.push(s % 10);
        carry = s / 10;
    }
    out.push(carry);
    trim(out)
}

/// `a − b` for `a ≥ b`.
fn subtract(a: &[u8], b: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(a.len());
    let mut borrow = 0i8;
    for (i, &ai) in a.iter().enumerate() {
        let mut d = ai as i8 - b.get(i).copied().unwrap_or(0) as i8 - borrow;
        borrow = i8::from(d < 0);
        if d < 0 {
            d += 10;
        }
        out.push(d as u8);
    }
    trim(out)
}

/// Print `±magnitude / 10^scale` in plain fixed notation.
fn format_fixed(negative: bool, magnitude: &[u8], scale: usize) -> String {
    let mut d = magnitude.to_vec();
    d.resize(d.len().max(scale + 1), 0);
    let frac: String = d[..scale]
        .iter()
        .rev()
        .map(|&c| char::from(b'0' + c))
        .collect();
    let frac = frac.trim_end_matches('0');
    let int: String = d[scale..]
        .iter()
        .rev()
        .map(|&c| char::from(b'0' + c))
        .collect();
    let int = int.trim_start_matches('0');
    let int = if int.is_empty() { "0" } else { int };
    let zero = int == "0" && frac.is_empty();
    let mut s = String::with_capacity(int.len() + frac.len() + 2);
    if negative && !zero {
        s.push('-');
    }
    s.push_str(int);
    if !frac.is_empty() {
        s.push('.');
        s.push_str(frac);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn hand_worked_complements() {
        assert_eq!(complement("0.950167").unwrap(), "0.049833");
        assert_eq!(complement("1.000000").unwrap(), "0");
        assert_eq!(complement("0.000000").unwrap(), "1");
        assert_eq!(complement("0.98").unwrap(), "0.02");
        assert_eq!(complement("0").unwrap(), "1");
        assert_eq!(complement("-0").unwrap(), "1");
        assert_eq!(complement("1").unwrap(), "0");
        assert_eq!(complement("1.25").unwrap(), "-0.25");
        assert_eq!(complement("-0.5").unwrap(), "1.5");
        assert_eq!(complement("+.5").unwrap(), "0.5");
        assert_eq!(complement("5.").unwrap(), "-4");
        assert_eq!(complement("9.5e-1").unwrap(), "0.05");
        assert_eq!(complement("1E2").unwrap(), "-99");
        assert_eq!(complement("1e-20").unwrap(), "0.99999999999999999999");
        assert_eq!(complement(" 0.1 ").unwrap(), "0.9");
    }

    #[test]
    fn non_numerals_are_refused() {
        for t in [
            "",
            "-",
            ".",
            "e5",
            "1e",
            "1e+",
            "nan",
            "inf",
            "0x1",
            "1.2.3",
            "1,5",
            "1e99999999",
        ] {
            assert!(complement(t).is_none(), "{t:?}");
        }
    }

    proptest! {
        /// Equality with a naive reference: integer arithmetic on i128 for short numerals.
        #[test]
        fn matches_integer_reference(m in 0i64..1_000_000_000_000_000, scale in 0u32..19) {
            let text = format!("{}", m as i128);
            let text = if scale == 0 {
                text
            } else {
                let padded = format!("{:0>w$}", text, w = scale as usize + 1);
                let (a, b) = padded.split_at(padded.len() - scale as usize);
                format!("{a}.{b}")
            };
            let expected = 10i128.pow(scale) - m as i128; // (1 − x)·10^scale
            let got = complement(&text).unwrap();
            let (neg, body) = match got.strip_prefix('-') { Some(b) => (true, b), None => (false, got.as_str()) };
            let (i, f) = body.split_once('.').unwrap_or((body, ""));
            prop_assert!(f.len() <= scale as usize);
            let v: i128 = format!("{i}{f:0<w$}", w = scale as usize).parse().unwrap();
            prop_assert_eq!(if neg { -v } else { v }, expected, "{} -> {}", text, got);
        }

        /// The property `.ems` writing relies on: complementing twice the shortest text of any
        /// finite f64 reads back as the same bits.
        #[test]
        fn double_complement_of_any_f64_is_exact(bits in any::<u64>()) {
            let r = f64::from_bits(bits);
            prop_assume!(r.is_finite());
            let twice = complement(&complement(&format!("{r}")).unwrap()).unwrap();
            let back: f64 = twice.parse().unwrap();
            prop_assert!(back == r, "{} -> {}", r, twice); // -0.0 reads back as 0.0
        }
    }
}
