//! How CSV curve files print numbers: the shortest decimal that reads back as the same `f64`
//! ([`push_shortest`]), or a value rounded to a number of decimals ([`push_rounded`]), printed
//! straight from the integer round(v·10ᵈ) — several times faster than `format!`, and the same
//! bytes (tested against `{}`).
//!
//! Hand-written rather than `ryu`/`itoa` alone: the common case here (values with at most 7
//! decimals) is cheaper to print from the scaled integer than through any shortest-float
//! algorithm, and `zmij` covers the general case. Rows of values in 0 ≤ v < 10 get their digits
//! 4 at a time in AVX2 registers where the CPU has it ([`Precision::push_row`] dispatches, as
//! `src/stats/synthesis.rs` does), with the portable table path as the reference.

/// How the values of a CSV table are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// Every value as the shortest decimal that reads back as the same `f64`.
    Shortest,
    /// Every value rounded to this many decimals (1–15), to nearest with ties to even, and then
    /// printed shortest: the text of [`round_to_decimals`]`(v, d)`.
    Decimals(u32),
}

impl Precision {
    /// Append `,v` for every value `v` of `row` (a CSV row after its first cell).
    pub fn push_row(self, out: &mut Vec<u8>, row: &[f64], buf: &mut zmij::Buffer) {
        match self {
            Precision::Decimals(d) if d <= 7 => {
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("lzcnt")
                {
                    // SAFETY: the CPU supports AVX2 and LZCNT, checked just above.
                    unsafe { push_row_rounded_avx2(out, row, d, buf) };
                    return;
                }
                push_row_rounded(out, row, d, buf)
            }
            _ => {
                out.reserve(row.len() * 11);
                for &v in row {
                    out.push(b',');
                    self.push(out, v, buf);
                }
            }
        }
    }

    /// Append `v` as this precision prints it.
    #[inline]
    pub fn push(self, out: &mut Vec<u8>, v: f64, buf: &mut zmij::Buffer) {
        match self {
            Precision::Shortest => push_shortest(out, v, buf),
            Precision::Decimals(d) => push_rounded(out, v, d, buf),
        }
    }
}

/// 1.5·2⁵²: adding and subtracting it rounds a double of magnitude < 2⁵¹ to an integer, to
/// nearest with ties to even (the current rounding mode), without a libm call.
const MAGIC: f64 = 6_755_399_441_055_744.0;
/// 2⁵¹: the largest magnitude the [`MAGIC`] rounding is exact for.
const MAGIC_LIMIT: f64 = 2_251_799_813_685_248.0;

/// 10ᵈ for d ≤ 15 (exactly what `10f64.powi(d)` gives: products of integers below 2⁵³), without
/// a libm call per value.
#[inline]
fn pow10(d: u32) -> f64 {
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    match POW10.get(d as usize) {
        Some(&p) => p,
        None => 10f64.powi(d as i32),
    }
}

/// `v` rounded to `d` decimals, to nearest with ties to even: round(v·10ᵈ)/10ᵈ, the double
/// nearest to that decimal, which [`push_shortest`] then prints with at most `d` decimals.
/// −0 becomes 0. Values with |v·10ᵈ| ≥ 2⁵¹ (far outside reflectance) are returned as they are.
#[inline]
pub fn round_to_decimals(v: f64, d: u32) -> f64 {
    let scale = pow10(d);
    let x = v * scale;
    if x.abs() < MAGIC_LIMIT {
        ((x + MAGIC) - MAGIC) / scale + 0.0
    } else {
        v
    }
}

/// [`round_to_decimals`] of every value of `values`, in place. Compiled for AVX2 where the CPU
/// has it: the same IEEE operations on 4 values at a time, so the same bits.
pub fn round_all_to_decimals(values: &mut [f64], d: u32) {
    #[cfg(target_arch = "x86_64")]
    if d <= 15
        && std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
    {
        // The division-free quotient is exact for d ≤ 15 only (NO_DIVISION_LIMIT's note).
        // SAFETY: the CPU supports AVX2 and FMA, checked just above.
        unsafe { round_all_avx2_fma(values, d) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { round_all_avx2(values, d) };
        return;
    }
    values
        .iter_mut()
        .for_each(|v| *v = round_to_decimals(*v, d));
}

/// 2²⁵: for integers K with |K| ≤ 2²⁵ and d ≤ 15, [`quotient_without_division`] is K/10ᵈ
/// correctly rounded (tested for every such K at d = 7, the default, and on a sample of them
/// for other d).
const NO_DIVISION_LIMIT: f64 = 33_554_432.0;

/// K/y correctly rounded, from `inv` = 1/y rounded, without a division: q₀ = K·inv, then the
/// exact residual r = K − q₀·y (one fused multiply-add) corrects it, q = q₀ + r·inv (Markstein's
/// correction). Exact for the integers below [`NO_DIVISION_LIMIT`] (see there); a division costs
/// several times as much as these three operations.
#[inline(always)]
fn quotient_without_division(k: f64, y: f64, inv: f64) -> f64 {
    let q0 = k * inv;
    let r = (-q0).mul_add(y, k);
    r.mul_add(inv, q0)
}

/// [`round_all_avx2`] with the division replaced by [`quotient_without_division`] for the values
/// whose K is below [`NO_DIVISION_LIMIT`] (every reflectance at 7 decimals): the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn round_all_avx2_fma(values: &mut [f64], d: u32) {
    let scale = pow10(d);
    let inv = 1.0 / scale;
    let (blocks, rest) = values.as_chunks_mut::<4>();
    for block in blocks {
        let x = block.map(|v| v * scale);
        if x.iter()
            .fold(true, |all, x| all & (x.abs() < NO_DIVISION_LIMIT))
        {
            *block = x.map(|x| quotient_without_division((x + MAGIC) - MAGIC, scale, inv) + 0.0);
        } else {
            block.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
        }
    }
    rest.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn round_all_avx2(values: &mut [f64], d: u32) {
    // 4 values at a time, all stored when all are in the rounding's range (always, for
    // reflectance): a loop of the plain `round_to_decimals`, which keeps values outside that
    // range, compiles to masked stores, which are microcoded and slow on some CPUs.
    let scale = pow10(d);
    let (blocks, rest) = values.as_chunks_mut::<4>();
    for block in blocks {
        let x = block.map(|v| v * scale);
        if x.iter().fold(true, |all, x| all & (x.abs() < MAGIC_LIMIT)) {
            *block = x.map(|x| ((x + MAGIC) - MAGIC) / scale + 0.0);
        } else {
            block.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
        }
    }
    rest.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
}

/// 10⁷⁻ᵈ: K·10⁷⁻ᵈ is a value with d decimals in units of 10⁻⁷.
const TO_SEVEN: [i64; 8] = [10_000_000, 1_000_000, 100_000, 10_000, 1_000, 100, 10, 1];
/// 10ᵈ: 0 < K < 10ᵈ is a value with d decimals strictly between 0 and 1.
const ONE: [i64; 8] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000];

/// K = round(v·10ᵈ) (d ≤ 7, `scale` = 10ᵈ), to nearest with ties to even as in
/// [`round_to_decimals`], or `None` when |v·10ᵈ| ≥ 2⁵¹. v·10ᵈ + 1.5·2⁵² lies in [2⁵², 2⁵³],
/// where the doubles are the integers: its bits are those of 1.5·2⁵² plus K (no conversion
/// instruction, no range checks).
#[inline(always)]
fn scaled_integer(v: f64, scale: f64) -> Option<i64> {
    let x = v * scale;
    (x.abs() < MAGIC_LIMIT).then(|| (x + MAGIC).to_bits() as i64 - MAGIC.to_bits() as i64)
}

/// Append the text of [`round_to_decimals`]`(v, d)` as [`push_shortest`] prints it — the same
/// bytes — but for d ≤ 7 straight from the integer K = round(v·10ᵈ): with k = K·10⁷⁻ᵈ and
/// |k| < 10¹⁵, the rounded value is the double nearest to k/10⁷, whose shortest text is k/10⁷
/// with trailing zeros removed (see [`push_seven_decimals`]), so no division and no second
/// rounding are needed. Other cases go the long way.
#[inline]
pub fn push_rounded(out: &mut Vec<u8>, v: f64, d: u32, buf: &mut zmij::Buffer) {
    if d <= 7
        && let Some(big) = scaled_integer(v, pow10(d))
        && (1..ONE[d as usize]).contains(&big)
    {
        // 0 < value < 1: reflectance, nearly every value of an expanded family.
        push_fraction(out, (big * TO_SEVEN[d as usize]) as u32);
    } else {
        push_rounded_other(out, v, d, buf);
    }
}

/// [`push_rounded`] for values outside 0 < v < 1 (zeros, values ≥ 1, negatives) and for more
/// than 7 decimals.
#[inline(never)]
fn push_rounded_other(out: &mut Vec<u8>, v: f64, d: u32, buf: &mut zmij::Buffer) {
    if d <= 7
        && let Some(big) = scaled_integer(v, pow10(d))
    {
        let one = ONE[d as usize];
        if big == 0 {
            out.push(b'0');
            return;
        }
        // |k| < 10¹⁵ ⇔ |K| < 10⁸·10ᵈ (checked before multiplying, so nothing overflows).
        if big.unsigned_abs() < 100_000_000 * one as u64 {
            push_seven_decimals(out, big * TO_SEVEN[d as usize]);
            return;
        }
    }
    push_shortest(out, round_to_decimals(v, d), buf);
}

/// [`Precision::push_row`] for d ≤ 7 decimals: values from 0 up to (not including) 10 are
/// written as `,i.ddddddd` straight into the buffer's spare capacity (two word stores, then the
/// position moves on by the length without the trailing zeros, and without the point when
/// there is no fraction), the position kept in a register; any other value goes through
/// [`push_rounded_other`].
fn push_row_rounded(out: &mut Vec<u8>, row: &[f64], d: u32, buf: &mut zmij::Buffer) {
    let (scale, ten, to_seven) = (pow10(d), 10 * ONE[d as usize], TO_SEVEN[d as usize]);
    // k = value in units of 10⁻⁷, for 0 ≤ value < 10.
    let units = |v: f64| match scaled_integer(v, scale) {
        Some(big) if (0..ten).contains(&big) => Some((big * to_seven) as u32),
        _ => None,
    };
    let mut i = 0;
    while i < row.len() {
        // Room for every remaining value at its longest fast text (10 bytes) and for the 6
        // bytes the last word store runs past it — reserved, not zero-filled (a memset of the
        // whole row cost 8 % of `mottle expand`).
        out.reserve((row.len() - i) * 10 + 6);
        let start = out.len();
        let spare = out.spare_capacity_mut();
        let mut used = 0;
        while let Some(k) = row.get(i).and_then(|&v| units(v)) {
            let (whole, frac) = (k / 10_000_000, k % 10_000_000);
            let (digits, trailing_zeros) = seven_digits(frac);
            used += put_units(spare, used, whole, digits, trailing_zeros);
            i += 1;
        }
        // SAFETY: the first `used` bytes of the spare capacity were written just above.
        unsafe { out.set_len(start + used) };
        if let Some(&v) = row.get(i) {
            out.push(b',');
            push_rounded_other(out, v, d, buf);
            i += 1;
        }
    }
}

/// Write `,i.ddddddd` at `spare[used..]` — `whole` = i < 10, `digits` the seven ASCII fraction
/// digits in bytes 0–6 of a little-endian word, `trailing_zeros` how many of them are '0' —
/// as two word stores (16 bytes, so 6 past the text), and return the length of the text without
/// the trailing zeros, and without the point when there is no fraction.
#[inline(always)]
fn put_units(
    spare: &mut [std::mem::MaybeUninit<u8>],
    used: usize,
    whole: u32,
    digits: u64,
    trailing_zeros: usize,
) -> usize {
    use std::mem::MaybeUninit;
    // ",i." then the seven digits.
    let head = 0x2E_00_2C | u64::from(b'0' + whole as u8) << 8;
    let words = [head | digits << 24, digits >> 40];
    for (w, word) in words.iter().enumerate() {
        let bytes = word.to_le_bytes().map(MaybeUninit::new);
        spare[used + 8 * w..used + 8 * w + 8].copy_from_slice(&bytes);
    }
    // A whole number keeps only ",i" (its seven zero digits and the point go).
    10 - trailing_zeros - usize::from(trailing_zeros == 7)
}

/// [`push_row_rounded`] for CPUs with AVX2, the same bytes: blocks of 4 values are scaled,
/// rounded and range-checked together, and the 8 decimal digits of each k = value·10⁷ < 10⁸
/// (the whole digit and 7 fraction digits) are computed in the 4 lanes at once by
/// [`eight_digits_x4`] instead of from the 40 kB table, a [`CHUNK`] of values at a time. A
/// chunk with a value outside 0 ≤ v < 10, and the last values of a row that do not fill a
/// chunk, go through [`push_row_rounded`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,lzcnt")]
fn push_row_rounded_avx2(out: &mut Vec<u8>, row: &[f64], d: u32, buf: &mut zmij::Buffer) {
    let (scale, ten, to_seven) = (pow10(d), 10 * ONE[d as usize], TO_SEVEN[d as usize]);
    let mut i = 0;
    while i < row.len() {
        // As in `push_row_rounded`: room for every remaining value at its longest fast text.
        out.reserve((row.len() - i) * 10 + 6);
        let start = out.len();
        let spare = out.spare_capacity_mut();
        let mut used = 0;
        while let Some(chunk) = row.get(i..i + CHUNK)
            && let Some(words) = chunk_digits(chunk.try_into().unwrap(), scale, ten, to_seven)
        {
            for w in words.into_iter().flatten() {
                // Byte 0 is the whole digit, bytes 1–7 the fraction digits (values 0–9): the
                // zero bytes at the top are the trailing zero digits (at most 7, as byte 0 is
                // kept out of the count).
                let trailing_zeros = ((w | 0xFF).leading_zeros() / 8) as usize;
                let ascii = w + 0x3030_3030_3030_3030;
                used += put_units(spare, used, (w & 0xFF) as u32, ascii >> 8, trailing_zeros);
            }
            i += CHUNK;
        }
        // SAFETY: the first `used` bytes of the spare capacity were written just above.
        unsafe { out.set_len(start + used) };
        let end = (i + CHUNK).min(row.len());
        push_row_rounded(out, &row[i..end], d, buf);
        i = end;
    }
}

/// Values per chunk of [`push_row_rounded_avx2`]: the digits of several blocks of 4 are
/// computed before any is written, so that their long multiply chains overlap (1 block at a
/// time was no faster than the table; 2, 4, 8 and 16 blocks took 0.76, 0.61, 0.57 and 0.61
/// of its CPU time).
const CHUNK: usize = 32;

/// [`eight_digits_x4`] for the `CHUNK / 4` blocks of `chunk`, or `None` if any block has a value
/// outside the range.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn chunk_digits(
    chunk: &[f64; CHUNK],
    scale: f64,
    ten: i64,
    to_seven: i64,
) -> Option<[[u64; 4]; CHUNK / 4]> {
    let mut words = [[0; 4]; CHUNK / 4];
    for (block, w) in chunk.as_chunks::<4>().0.iter().zip(&mut words) {
        *w = eight_digits_x4(block, scale, ten, to_seven)?;
    }
    Some(words)
}

/// The digits of k = round(v·10ᵈ)·10⁷⁻ᵈ for the 4 values of `block` (`scale` = 10ᵈ, `ten` =
/// 10ᵈ⁺¹, `to_seven` = 10⁷⁻ᵈ), or `None` unless every value has 0 ≤ round(v·10ᵈ) < 10ᵈ⁺¹ (0 ≤
/// v < 10 after rounding). Lane j holds the 8 digit values of k (< 10⁸) in its bytes, most
/// significant in byte 0 — the byte order of the text.
///
/// The rounding is [`scaled_integer`]'s: the bits of v·10ᵈ + 1.5·2⁵² minus those of 1.5·2⁵².
/// Its |v·10ᵈ| < 2⁵¹ check is not needed here: any larger magnitude, infinity or NaN gives a
/// difference ≥ 2⁵¹ or a negative one (in wrapping 64-bit arithmetic), which the range check
/// rejects. The digits come by division by constants as multiply-high and shifts (the "itoa
/// with SIMD" scheme): k = hi·10⁴ + lo in the two 32-bit halves of each lane, each half to two
/// digit pairs in 16-bit lanes, each pair to two digits in bytes. Exact for these ranges:
/// n/10⁴ = n·3518437209 >> 45 for n < 2³², n/100 = (n·5243 >> 16) >> 3 for n < 43 699,
/// n/10 = n·6554 >> 16 for n < 100 (tested on every k < 10⁸ against the table).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn eight_digits_x4(block: &[f64; 4], scale: f64, ten: i64, to_seven: i64) -> Option<[u64; 4]> {
    use std::arch::x86_64::*;
    // SAFETY: `block` is 4 readable f64 (32 bytes); the load has no alignment requirement.
    let v = unsafe { _mm256_loadu_pd(block.as_ptr()) };
    let x = _mm256_add_pd(
        _mm256_mul_pd(v, _mm256_set1_pd(scale)),
        _mm256_set1_pd(MAGIC),
    );
    let big = _mm256_sub_epi64(
        _mm256_castpd_si256(x),
        _mm256_set1_epi64x(MAGIC.to_bits() as i64),
    );
    let in_range = _mm256_and_si256(
        _mm256_cmpgt_epi64(_mm256_set1_epi64x(ten), big),
        _mm256_cmpgt_epi64(big, _mm256_set1_epi64x(-1)),
    );
    if _mm256_movemask_pd(_mm256_castsi256_pd(in_range)) != 0b1111 {
        return None;
    }
    // (At 7 decimals, the default, k is K: no multiplication.)
    let k = match to_seven {
        1 => big,
        _ => _mm256_mul_epu32(big, _mm256_set1_epi64x(to_seven)),
    };
    let mut words = [0u64; 4];
    // SAFETY: `words` is 32 writable bytes; the store has no alignment requirement.
    unsafe { _mm256_storeu_si256(words.as_mut_ptr().cast(), eight_digits_of_x4(k)) };
    Some(words)
}

/// The 8 decimal digits of each of the 4 integers k < 10⁸ in the 64-bit lanes of `k`: lane j's
/// digit values (0–9) in its bytes, most significant in byte 0 (see [`eight_digits_x4`] for the
/// scheme). The `.ems` writer prints its emissivities with it too.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn eight_digits_of_x4(k: std::arch::x86_64::__m256i) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let hi = _mm256_srli_epi64(_mm256_mul_epu32(k, _mm256_set1_epi64x(3_518_437_209)), 45);
    let lo = _mm256_sub_epi64(k, _mm256_mul_epu32(hi, _mm256_set1_epi64x(10_000)));
    // 16-bit lanes: hi, 0, lo, 0.
    let quads = _mm256_or_si256(hi, _mm256_slli_epi64(lo, 32));
    let hundreds = _mm256_srli_epi16(_mm256_mulhi_epu16(quads, _mm256_set1_epi16(5243)), 3);
    let rest = _mm256_sub_epi16(quads, _mm256_mullo_epi16(hundreds, _mm256_set1_epi16(100)));
    // 16-bit lanes: hi / 100, hi % 100, lo / 100, lo % 100.
    let pairs = _mm256_or_si256(hundreds, _mm256_slli_epi32(rest, 16));
    let tens = _mm256_mulhi_epu16(pairs, _mm256_set1_epi16(6554));
    let units = _mm256_sub_epi16(pairs, _mm256_mullo_epi16(tens, _mm256_set1_epi16(10)));
    // Bytes: tens then units of each pair.
    _mm256_or_si256(tens, _mm256_slli_epi16(units, 8))
}

/// Append `0.ddddddd` (k·10⁻⁷, 0 < k < 10⁷) with trailing zeros removed — the text
/// [`push_seven_decimals`] gives — as two word stores cut to length.
#[inline(always)]
fn push_fraction(out: &mut Vec<u8>, k: u32) {
    let (digits, trailing_zeros) = seven_digits(k);
    let start = out.len();
    out.extend_from_slice(&(0x2E30 | digits << 16).to_le_bytes());
    out.extend_from_slice(&(digits >> 48).to_le_bytes());
    out.truncate(start + 9 - trailing_zeros);
}

/// The seven decimal digits of k < 10⁷ as ASCII in bytes 0–6 of a little-endian word (most
/// significant first; byte 7 is 0), and how many of them are trailing zeros (7 for k = 0). Two
/// lookups in a table of the 10⁴ four-digit groups (40 kB, like the `itoa` crate's digit-pair
/// table but one level up): k = hi·10⁴ + lo with hi < 1000, whose group starts with a '0'.
#[inline(always)]
pub(super) fn seven_digits(k: u32) -> (u64, usize) {
    let (hi, lo) = (k / 10_000, k % 10_000);
    let digits =
        u64::from(FOUR_DIGITS[hi as usize] >> 8) | u64::from(FOUR_DIGITS[lo as usize]) << 24;
    // Digit values in bytes 0–6, 0 in byte 7: the zero bytes at the top are byte 7 and the
    // trailing zero digits (all 7, a word of zeros, for k = 0). (A 200-byte table of digit
    // pairs, four lookups, measured 35 % slower than two lookups here.)
    let zero_bytes = (digits ^ 0x0030_3030_3030_3030).leading_zeros() / 8;
    (digits, zero_bytes as usize - 1)
}

/// "0000" … "9999" as little-endian words (first digit in the low byte).
static FOUR_DIGITS: [u32; 10_000] = four_digit_table();

const fn four_digit_table() -> [u32; 10_000] {
    let mut t = [0u32; 10_000];
    let mut n = 0;
    while n < 10_000 {
        let d = [n / 1000, n / 100 % 10, n / 10 % 10, n % 10];
        t[n] = (b'0' as u32 + d[0] as u32)
            | (b'0' as u32 + d[1] as u32) << 8
            | (b'0' as u32 + d[2] as u32) << 16
            | (b'0' as u32 + d[3] as u32) << 24;
        n += 1;
    }
    t
}

/// Append `v` as the shortest decimal that reads back as the same `f64`, in plain (never
/// exponent) notation — what `format!("{v}")` prints — several times faster than `fmt`:
///
/// - values with at most 7 decimals (measured spectra, and everything `mottle expand` writes by
///   default) are printed from the integer v·10⁷ (see [`push_seven_decimals`]);
/// - other values with 1e-5 ≤ |v| < 1e16 go through `zmij` (Schubfach), minus the `.0` it puts
///   after whole numbers;
/// - the rest (where zmij would use exponent notation) through `fmt`.
///
/// (When two shortest decimals are equally close — only for values with a short exact binary
/// expansion, in practice above 10⁶ — zmij and `fmt` may pick different ones; both read back to
/// the same `f64`.)
pub fn push_shortest(out: &mut Vec<u8>, v: f64, buf: &mut zmij::Buffer) {
    if v != 0.0 && v.abs() < 1e8 {
        // Truncating v·10⁷ ± 0.5 rounds to nearest (up to the last bit, which the check covers).
        let k = (v * 1e7 + 0.5f64.copysign(v)) as i64;
        if k as f64 / 1e7 == v {
            push_seven_decimals(out, k);
            return;
        }
    }
    let s = buf.format_finite(v);
    if !s.as_bytes().contains(&b'e') {
        out.extend_from_slice(s.strip_suffix(".0").unwrap_or(s).as_bytes());
    } else {
        use std::io::Write as _;
        let _ = write!(out, "{v}");
    }
}

/// Print k·10⁻⁷ with trailing zeros removed. When v = k/10⁷ exactly in floating point (the
/// caller checks), v is the double nearest to that decimal, and that decimal is v's unique
/// shortest representation: any other decimal with ≤ 7 decimals differs by ≥ 10⁻⁷, more than
/// the spacing of doubles below 10⁸, so it reads back as another double. |k| < 10¹⁵.
fn push_seven_decimals(out: &mut Vec<u8>, k: i64) {
    // Room for the longest number is appended first (a fixed-size copy, inlined), the digits are
    // written in place — pairs from a table, as in the `itoa` crate — and the rest is cut off.
    // (Building the text in a stack array and copying it out would stall on store forwarding.)
    let start = out.len();
    out.extend_from_slice(&[b'0'; 24]);
    let text = &mut out[start..start + 24];
    let mut len = 0;
    if k < 0 {
        text[0] = b'-';
        len = 1;
    }
    let k = k.unsigned_abs();
    let (int, frac) = (k / 10_000_000, (k % 10_000_000) as u32);
    if int < 10 {
        text[len] = b'0' + int as u8;
        len += 1;
    } else {
        let digits = int.ilog10() as usize + 1;
        let mut x = int;
        for j in (0..digits).rev() {
            text[len + j] = b'0' + (x % 10) as u8;
            x /= 10;
        }
        len += digits;
    }
    if frac != 0 {
        text[len] = b'.';
        let f = &mut text[len + 1..len + 8];
        f[0] = b'0' + (frac / 1_000_000) as u8;
        f[1..3].copy_from_slice(pair(frac / 10_000 % 100));
        f[3..5].copy_from_slice(pair(frac / 100 % 100));
        f[5..7].copy_from_slice(pair(frac % 100));
        let mut digits = 7;
        while f[digits - 1] == b'0' {
            digits -= 1;
        }
        len += 1 + digits;
    }
    out.truncate(start + len);
}

/// The two decimal digits of `n` < 100.
fn pair(n: u32) -> &'static [u8] {
    const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
        2021222324252627282930313233343536373839\
        4041424344454647484950515253545556575859\
        6061626364656667686970717273747576777879\
        8081828384858687888990919293949596979899";
    let i = 2 * n as usize;
    &PAIRS[i..i + 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Printing from the integer gives the bytes of rounding first and printing the shortest
    /// text: every decimal count, values around every digit position, ties, negatives, values
    /// where the fast path gives up (≥ 10⁸, ≥ 2⁵¹/10ᵈ), random bit patterns.
    #[test]
    fn rounded_text_equals_rounding_then_shortest() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(2);
        let mut cases = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            0.25,
            0.125,
            0.00000005,
            -0.00000005,
            0.00000015,
            0.99999995,
            99999999.99999995,
            1e8,
            -1e8,
            2.5e8,
            1e15,
            3e15,
            1e300,
            5e-324,
            f64::MAX,
            0.0427576,
            2.151,
            0.123456789,
            -0.000000049,
        ];
        for _ in 0..100_000 {
            cases.push(rng.random::<f64>());
            cases.push(rng.random::<f64>() * 2.0 - 1.0);
            cases.push(rng.random::<f64>() * 10f64.powi(rng.random_range(-9..17)));
            cases.push(f64::from_bits(rng.random::<u64>()));
            // Exact ties at the rounding digit: k + 0.5 units of the last decimal.
            let d = rng.random_range(1..=7);
            cases.push((rng.random_range(0..10_000_000i64) as f64 + 0.5) / 10f64.powi(d));
        }
        let mut buf = zmij::Buffer::new();
        cases.retain(|v| v.is_finite());
        for d in 0..=15 {
            let mut row = Vec::new();
            for &v in &cases {
                let (mut fast, mut slow) = (Vec::new(), Vec::new());
                push_rounded(&mut fast, v, d, &mut buf);
                push_shortest(&mut slow, round_to_decimals(v, d), &mut buf);
                assert_eq!(fast, slow, "{v} to {d} decimals");
                row.push(b',');
                row.extend_from_slice(&slow);
            }
            // The same values as one row.
            let mut fast_row = Vec::new();
            Precision::Decimals(d).push_row(&mut fast_row, &cases, &mut buf);
            assert!(fast_row == row, "row of {d} decimals");
        }
    }

    /// A row is its values printed one by one, each after a comma — with values of every kind
    /// mixed in (the row printer switches between its fast and general paths).
    #[test]
    fn rows_are_their_values_after_commas() {
        let row = [
            0.5, 0.0, 0.1234567, 1.5, -0.25, 0.99999999, 1e300, 0.00000004, 0.3, 250.0, 1e-9,
        ];
        let mut buf = zmij::Buffer::new();
        for p in [
            Precision::Decimals(7),
            Precision::Decimals(3),
            Precision::Decimals(12),
            Precision::Shortest,
        ] {
            for n in [0, 1, 2, row.len()] {
                let mut got = b"x".to_vec();
                p.push_row(&mut got, &row[..n], &mut buf);
                let mut expected = b"x".to_vec();
                for &v in &row[..n] {
                    expected.push(b',');
                    p.push(&mut expected, v, &mut buf);
                }
                assert_eq!(got, expected, "{p:?}, {n} values");
            }
        }
    }

    /// The AVX2 digits of every k < 10⁸ (values 0 ≤ v < 10 at 7 decimals) are those of the
    /// table, byte for byte.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn simd_digits_equal_the_table_for_every_k() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        for k0 in (0..100_000_000u32).step_by(4) {
            let block: [f64; 4] = std::array::from_fn(|j| f64::from(k0 + j as u32));
            // SAFETY: the CPU supports AVX2, checked above.
            let words = unsafe { eight_digits_x4(&block, 1.0, 100_000_000, 1) }.unwrap();
            for (j, w) in words.into_iter().enumerate() {
                let k = k0 + j as u32;
                let (digits, _) = seven_digits(k % 10_000_000);
                let expected = u64::from(k / 10_000_000) | (digits - 0x0030_3030_3030_3030) << 8;
                assert_eq!(w, expected, "{k}");
            }
        }
    }

    /// The AVX2 row printer gives the portable one's bytes: every k < 10⁷ as k·10⁻⁷ (and a
    /// dense sample of 1 ≤ v < 10), at every decimal count up to 7; and random rows of mixed
    /// lengths where values outside 0 ≤ v < 10 (negatives, ≥ 10, huge, tiny) and exact whole
    /// numbers fall at every position of a 4-value block.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn simd_rows_equal_portable_rows() {
        use rand::{RngExt, SeedableRng};
        if !std::arch::is_x86_feature_detected!("avx2")
            || !std::arch::is_x86_feature_detected!("lzcnt")
        {
            return;
        }
        let mut buf = zmij::Buffer::new();
        let mut check = |row: &[f64], d: u32, what: &str| {
            let (mut simd, mut portable) = (b"x".to_vec(), b"x".to_vec());
            // SAFETY: the CPU supports AVX2 and LZCNT, checked above.
            unsafe { push_row_rounded_avx2(&mut simd, row, d, &mut buf) };
            push_row_rounded(&mut portable, row, d, &mut buf);
            assert!(simd == portable, "{what}, {d} decimals");
        };
        let chunk = 1_000_000;
        for k0 in (0..10_000_000).step_by(chunk) {
            let row: Vec<f64> = (k0..k0 + chunk).map(|k| k as f64 / 1e7).collect();
            check(&row, 7, "k·10⁻⁷");
        }
        let dense: Vec<f64> = (0..10_000_000)
            .map(|k| 1.0 + 9.0 * k as f64 / 1e7)
            .collect();
        for d in 0..=7 {
            check(&dense, d, "1 ≤ v < 10");
        }
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(4);
        for _ in 0..2000 {
            let len = rng.random_range(0..40);
            let row: Vec<f64> = (0..len)
                .map(|_| match rng.random_range(0..10) {
                    0 => -rng.random::<f64>(),
                    1 => rng.random::<f64>() * 1e3,
                    2 => f64::from(rng.random_range(0..12)),
                    3 => 10f64.powi(rng.random_range(-320..309)),
                    4 => 9.99999995 + rng.random::<f64>() * 1e-7,
                    5 => -0.00000004,
                    _ => rng.random::<f64>() * 10.0,
                })
                .collect();
            for d in 0..=7 {
                check(&row, d, &format!("{row:?}"));
            }
        }
    }

    #[test]
    fn fractions_print_like_seven_decimals() {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for k in 1..10_000_000u32 {
            a.clear();
            b.clear();
            push_fraction(&mut a, k);
            push_seven_decimals(&mut b, i64::from(k));
            assert_eq!(a, b, "{k}");
        }
    }

    /// Rounding a slice (4 values at a time) gives the bits of rounding each value, also when a
    /// block holds a value outside the rounding's range.
    #[test]
    fn rounding_a_slice_equals_rounding_each_value() {
        let pool = [
            0.123_456_789_5,
            -0.0,
            1e300,
            -3e9,
            f64::NAN,
            0.000_000_05,
            -0.000_000_05,
            2.5e8,
        ];
        for d in [1, 3, 7, 9] {
            for len in [0, 3, 4, 5, 13] {
                let raw: Vec<f64> = (0..len)
                    .map(|i| match i % 3 {
                        0 => pool[(i + d as usize) % pool.len()],
                        _ => (i as f64 * 0.618_033_988_7).fract(),
                    })
                    .collect();
                let mut all = raw.clone();
                round_all_to_decimals(&mut all, d);
                for (a, &v) in all.iter().zip(&raw) {
                    assert_eq!(a.to_bits(), round_to_decimals(v, d).to_bits(), "{v} d={d}");
                }
            }
        }
    }

    /// The quotient without a division is the division's for every integer K with |K| ≤ 2²⁵ at
    /// 7 decimals, and for a sample of them at every other number of decimals.
    #[test]
    fn quotients_without_division_are_correctly_rounded() {
        let limit = NO_DIVISION_LIMIT as i64;
        for d in 1..=15 {
            let y = pow10(d);
            let inv = 1.0 / y;
            let step = if d == 7 { 1 } else { 997 };
            for k in (-limit..=limit).step_by(step) {
                let k = k as f64;
                assert_eq!(
                    quotient_without_division(k, y, inv).to_bits(),
                    (k / y).to_bits(),
                    "K = {k}, d = {d}"
                );
            }
        }
    }

    #[test]
    fn rounding_is_to_nearest_with_ties_to_even() {
        for d in 0..=20 {
            assert_eq!(pow10(d), 10f64.powi(d as i32), "10^{d}");
        }
        assert_eq!(round_to_decimals(0.125, 2), 0.12);
        assert_eq!(round_to_decimals(0.375, 2), 0.38);
        assert_eq!(
            round_to_decimals(-0.0000000001, 7).to_bits(),
            0.0f64.to_bits()
        );
        assert_eq!(round_to_decimals(1e300, 7), 1e300);
        let mut out = Vec::new();
        push_rounded(&mut out, 0.12345678, 7, &mut zmij::Buffer::new());
        assert_eq!(out, b"0.1234568");
    }

    /// The fast number formatting reads back bit for bit, is as short as `{}` (both shortest),
    /// never uses exponent notation, and equals `{}` outside exact ties: whole numbers, both
    /// sides of the exponent-notation thresholds, signed zeros, random bit patterns.
    #[test]
    fn fast_numbers_round_trip_like_display() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
        let mut cases = vec![
            0.0,
            -0.0,
            1.0,
            -3.0,
            0.5,
            1e-5,
            9.999999e-6,
            1.00000001e-5,
            1e15,
            9.999999999999998e15,
            1e16,
            1e22,
            123456789012.0,
            0.1 + 0.2,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            2.5e-7,
            0.0427576,
            2.151,
        ];
        for _ in 0..200_000 {
            cases.push(f64::from_bits(rng.random::<u64>()));
            cases.push(rng.random::<f64>());
            cases.push((rng.random::<f64>() * 1e7).round() / 1e7);
            cases.push(rng.random::<f64>() * 10f64.powi(rng.random_range(-8..18)));
        }
        let mut buf = zmij::Buffer::new();
        let mut differ = 0;
        for v in cases.iter().copied().filter(|v| v.is_finite()) {
            let mut out = Vec::new();
            push_shortest(&mut out, v, &mut buf);
            let text = String::from_utf8(out).unwrap();
            let display = format!("{v}");
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{text}"
            );
            assert_eq!(text.len(), display.len(), "{text} vs {display}");
            assert!(!text.contains('e'), "{text}");
            if v.abs() < 1e6 {
                differ += usize::from(text != display);
            }
        }
        // Ties need a short exact binary expansion; among random doubles below 10⁶ (with 20 or
        // more fractional bits) there are none. Above, e.g. 725395297810742.25 prints as …742.2
        // (zmij) or …742.3 (fmt).
        assert_eq!(differ, 0);
        for v in [
            0.0,
            -0.0,
            1.0,
            0.0427576,
            2.151,
            1e15,
            3e-7,
            -0.25,
            12.5,
            99999999.9999999,
            1e-7,
        ] {
            let mut out = Vec::new();
            push_shortest(&mut out, v, &mut buf);
            assert_eq!(String::from_utf8(out).unwrap(), format!("{v}"));
        }
    }
}
