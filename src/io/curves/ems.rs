//! DIRSIG `.ems` emissivity files (docs/formats-curves.md).
//!
//! ```text
//! 2                      curve count
//! 1.0                    ┐
//! …                      │ 91 angular weights, 0°…90°
//! 1.0                    ┘
//! CURVE_BEGIN            new format: one marker per curve (an optional CURVE_END closes it),
//! 0.35<TAB>0.98          then `wavelength_um emissivity` rows, increasing wavelength
//! …
//! CURVE_BEGIN
//! …
//! ```
//!
//! The old format has, instead of each `CURVE_BEGIN`, a line with the curve index (0, 1, …)
//! followed by `wavenumber_cm⁻¹ emissivity` rows in decreasing wavenumber (39850 → 350 in steps
//! of 100, 396 rows). Reading returns reflectance ρ = 1 − ε on an increasing µm grid
//! (λ = 10⁴/ν for wavenumbers), curves named `<file stem>_<k>` with k from 0 (DIRSIG's own curve
//! numbering). Writing produces the `CURVE_BEGIN` format with weights 1.0.
//!
//! Exactness: the complement is taken on the decimal text ([`super::decimal::complement`]), so
//! `write_ems` then `read_ems` gives back every reflectance bit for bit, and
//! `.ems → CSV → .ems → CSV` is byte-identical. Wavelengths are printed with Rust's shortest
//! round-trip formatting, which is exact too.

use std::path::Path;

use super::CurveFile;
use super::decimal::complement;
#[cfg(target_arch = "x86_64")]
use super::numerals::eight_digits_of_x4;
use super::numerals::seven_digits;
use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::io::block_writer::{CurveBlocks, write_curve_blocks};
use crate::spectral::{CurveFamily, Wavelengths};

/// Number of angular weights after the curve count (0° to 90° inclusive).
pub const ANGULAR_WEIGHTS: usize = 91;

/// Read a `.ems` file (either format) as reflectance = 1 − emissivity on an increasing µm grid.
pub fn read_ems(path: &Path) -> Result<CurveFile> {
    let text = crate::io::text::read_text(path)?;
    parse_ems(&text, path)
}

/// Which of the two curve layouts a file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// `CURVE_BEGIN` markers, `wavelength_um emissivity` rows.
    CurveBegin,
    /// Curve-index lines, `wavenumber emissivity` rows in decreasing wavenumber.
    Wavenumber,
}

/// One curve as read: the grid as written in the file, reflectance text already complemented.
struct RawCurve {
    /// Line of the `CURVE_BEGIN` or index line.
    line: usize,
    /// Spectral coordinate as written (µm or cm⁻¹) and the line it is on.
    grid: Vec<(f64, usize)>,
    reflectance: Vec<f64>,
}

/// Parse `.ems` text; `path` names the source in messages and gives the curve names.
pub fn parse_ems(text: &str, path: &Path) -> Result<CurveFile> {
    let err = |line: usize, msg: String| Error::parse(path, Some(line), msg);
    // Non-blank lines with their 1-based numbers; blank lines carry no meaning in either layout.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());

    let (count_line, count_text) = lines
        .next()
        .ok_or_else(|| Error::parse(path, None, "the file is empty: expected a curve count"))?;
    let declared: usize = count_text.parse().map_err(|_| {
        err(
            count_line,
            format!("'{count_text}' is not a curve count: expected a whole number of curves"),
        )
    })?;

    let mut weights = Vec::with_capacity(ANGULAR_WEIGHTS);
    while weights.len() < ANGULAR_WEIGHTS {
        let Some((n, l)) = lines.next() else {
            return Err(Error::parse(
                path,
                None,
                format!(
                    "the file ends after {} of the {ANGULAR_WEIGHTS} angular weights that follow \
                     the curve count",
                    weights.len()
                ),
            ));
        };
        match l.parse::<f64>() {
            Ok(w) if w.is_finite() => weights.push(w),
            _ => {
                return Err(err(
                    n,
                    format!(
                        "'{l}' is not an angular weight: expected {ANGULAR_WEIGHTS} numbers (one a \
                         line, 0° to 90°) after the curve count, this is number {}",
                        weights.len() + 1
                    ),
                ));
            }
        }
    }

    let mut layout = None;
    let mut curves: Vec<RawCurve> = Vec::new();
    let mut open = false; // inside a curve (after its marker, before CURVE_END)
    for (n, l) in lines {
        let mut tokens = l.split_whitespace();
        let first = tokens.next().unwrap_or_default();
        let second = tokens.next();
        if tokens.next().is_some() {
            return Err(err(
                n,
                format!("'{l}' has more than two values: expected 'wavelength emissivity'"),
            ));
        }
        match (first, second, layout) {
            ("CURVE_BEGIN", None, None | Some(Layout::CurveBegin)) => {
                layout = Some(Layout::CurveBegin);
                close_curve(&curves, path, Some(n))?;
                curves.push(RawCurve::new(n));
                open = true;
            }
            ("CURVE_END", None, Some(Layout::CurveBegin)) if open => {
                close_curve(&curves, path, Some(n))?;
                open = false;
            }
            (index, None, None | Some(Layout::Wavenumber)) if index.parse::<u64>().is_ok() => {
                layout = Some(Layout::Wavenumber);
                close_curve(&curves, path, Some(n))?;
                curves.push(RawCurve::new(n));
                open = true;
            }
            (x, Some(e), Some(lay)) if open => {
                let coord = match x.parse::<f64>() {
                    Ok(v) if v.is_finite() && v > 0.0 => v,
                    _ => {
                        let what = match lay {
                            Layout::CurveBegin => "a wavelength in µm",
                            Layout::Wavenumber => "a wavenumber in cm⁻¹",
                        };
                        return Err(err(
                            n,
                            format!("'{x}' is not {what}: expected a positive number"),
                        ));
                    }
                };
                let rho = reflectance_of(e).ok_or_else(|| {
                    err(
                        n,
                        format!("emissivity '{e}' is not a number: expected a finite decimal"),
                    )
                })?;
                // ρ = 1 − ε is a reflectance (docs/theory.md §1) only for 0 ≤ ε ≤ 1; outside, the
                // curve would go negative (or above 1) without any later check noticing.
                if !(0.0..=1.0).contains(&rho) {
                    let side = if rho < 0.0 { "> 1" } else { "< 0" };
                    return Err(err(
                        n,
                        format!("emissivity {e} {side} on line {n}: expected 0 ≤ ε ≤ 1"),
                    ));
                }
                let curve = curves.last_mut().expect("open implies a curve");
                if let Some(&(prev, _)) = curve.grid.last() {
                    let ordered = match lay {
                        Layout::CurveBegin => coord > prev,
                        Layout::Wavenumber => coord < prev,
                    };
                    if !ordered {
                        let (what, order) = match lay {
                            Layout::CurveBegin => ("wavelength", "strictly increasing"),
                            Layout::Wavenumber => ("wavenumber", "strictly decreasing"),
                        };
                        return Err(err(
                            n,
                            format!(
                                "{what} {x} does not follow {prev} on the line before: {what}s \
                                 must be {order} within a curve"
                            ),
                        ));
                    }
                }
                curve.grid.push((coord, n));
                curve.reflectance.push(rho);
            }
            (_, Some(_), _) => {
                return Err(err(
                    n,
                    format!(
                        "data row '{l}' is outside a curve: expected CURVE_BEGIN or a curve index \
                         line before it"
                    ),
                ));
            }
            _ => {
                let expected = match layout {
                    None => "CURVE_BEGIN (new format) or a curve index such as 0 (old format)",
                    Some(Layout::CurveBegin) => {
                        "CURVE_BEGIN, CURVE_END or a 'wavelength emissivity' row"
                    }
                    Some(Layout::Wavenumber) => {
                        "a curve index line or a 'wavenumber emissivity' row"
                    }
                };
                return Err(err(
                    n,
                    format!("unexpected line '{l}': expected {expected}"),
                ));
            }
        }
    }
    close_curve(&curves, path, None)?;

    let layout = layout.ok_or_else(|| {
        Error::parse(
            path,
            None,
            format!(
                "no curve follows the {ANGULAR_WEIGHTS} angular weights: expected CURVE_BEGIN or \
                 a curve index line"
            ),
        )
    })?;
    if curves.len() != declared {
        return Err(Error::parse(
            path,
            Some(count_line),
            format!(
                "the curve count says {declared} curves, but the file holds {} (counting {} \
                 markers)",
                curves.len(),
                match layout {
                    Layout::CurveBegin => "CURVE_BEGIN",
                    Layout::Wavenumber => "curve index",
                }
            ),
        ));
    }
    check_shared_grid(&curves, path)?;
    build_family(curves, layout, &weights, path)
}

impl RawCurve {
    fn new(line: usize) -> Self {
        RawCurve {
            line,
            grid: Vec::new(),
            reflectance: Vec::new(),
        }
    }
}

/// Reflectance 1 − ε from emissivity text, complemented exactly in decimal (see module docs).
fn reflectance_of(emissivity: &str) -> Option<f64> {
    let rho: f64 = complement(emissivity)?.parse().ok()?;
    rho.is_finite().then_some(rho)
}

/// The last curve must have at least one row before the next marker (on line `next`) or, with
/// `None`, before the end of the file.
fn close_curve(curves: &[RawCurve], path: &Path, next: Option<usize>) -> Result<()> {
    match curves.last() {
        Some(c) if c.grid.is_empty() => Err(Error::parse(
            path,
            Some(c.line),
            format!(
                "curve {} has no data rows before {}",
                curves.len() - 1,
                next.map_or("the end of the file".to_string(), |n| format!("line {n}"))
            ),
        )),
        _ => Ok(()),
    }
}

/// Every curve must be on the first curve's grid (same points, same values).
fn check_shared_grid(curves: &[RawCurve], path: &Path) -> Result<()> {
    let first = &curves[0].grid;
    for (k, c) in curves.iter().enumerate().skip(1) {
        if c.grid.len() != first.len() {
            return Err(Error::parse(
                path,
                Some(c.line),
                format!(
                    "curve {k} has {} points, but curve 0 has {}: every curve of an .ems file \
                     must share one grid",
                    c.grid.len(),
                    first.len()
                ),
            ));
        }
        if let Some((&(x, line), &(x0, _))) =
            c.grid.iter().zip(first).find(|((x, _), (x0, _))| x != x0)
        {
            return Err(Error::parse(
                path,
                Some(line),
                format!(
                    "curve {k} has {x} where curve 0 has {x0}: every curve of an .ems file must \
                     share one grid"
                ),
            ));
        }
    }
    Ok(())
}

fn build_family(
    curves: Vec<RawCurve>,
    layout: Layout,
    weights: &[f64],
    path: &Path,
) -> Result<CurveFile> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "ems".into());
    let b = curves[0].grid.len();
    let mut notes = Vec::new();
    let grid = match layout {
        Layout::CurveBegin => curves[0].grid.iter().map(|&(x, _)| x).collect(),
        Layout::Wavenumber => {
            let (hi, lo) = (curves[0].grid[0].0, curves[0].grid[b - 1].0);
            // λ[µm] = 10⁴ / ν[cm⁻¹]: decreasing wavenumbers are increasing wavelengths already.
            let wl: Vec<f64> = curves[0].grid.iter().map(|&(v, _)| 1e4 / v).collect();
            notes.push(format!(
                "{}: old wavenumber format, {b} points {hi}–{lo} cm⁻¹ read as λ = 10⁴/ν \
                 ({:.4}–{:.4} µm)",
                path.display(),
                wl[0],
                wl[b - 1]
            ));
            wl
        }
    };
    if weights.iter().any(|&w| w != 1.0) {
        let lo = weights.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = weights.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        notes.push(format!(
            "{}: the angular weights range from {lo} to {hi}, not all 1.0; mottle keeps the \
             spectral curves only (an .ems it writes has weights 1.0)",
            path.display()
        ));
    }
    let grid = Wavelengths::new(grid).map_err(|e| e.context(path.display()))?;
    let names = (0..curves.len()).map(|k| format!("{stem}_{k}")).collect();
    let mut values = Vec::with_capacity(curves.len() * b);
    for c in curves {
        values.extend(c.reflectance);
    }
    let family = CurveFamily::new(grid, names, values).map_err(|e| e.context(path.display()))?;
    Ok(CurveFile { family, notes })
}

/// The `CURVE_BEGIN` text of a family: count, 91 weights of 1.0, then per curve `CURVE_BEGIN`
/// and `wavelength_um<TAB>emissivity` rows. Emissivity is the exact decimal complement of the
/// shortest text of each reflectance, so [`parse_ems`] gives the family's values back exactly.
pub fn format_ems(family: &CurveFamily) -> String {
    let rows = RowPrefixes::new(family.wavelengths());
    let mut s = Vec::with_capacity(family.values().len() * 16 + 512);
    push_header(&mut s, family.n_curves());
    let mut text = CurveText::default();
    for i in 0..family.n_curves() {
        text.format(&rows, family.curve(i));
        s.extend_from_slice(text.as_ref());
    }
    String::from_utf8(s).expect("an .ems text is ASCII")
}

/// Write a family as a `CURVE_BEGIN` `.ems` file (emissivity = 1 − reflectance), atomically.
pub fn write_ems(path: &Path, family: &CurveFamily) -> Result<()> {
    let b = family.n_bands();
    write_ems_blocks(
        path,
        family.wavelengths(),
        family.n_curves(),
        &|first, block| {
            block.copy_from_slice(&family.values()[first * b..first * b + block.len()]);
            Ok(())
        },
    )
}

/// Curves per block of [`write_ems_blocks`]: 64 curves of 2151 bands are about 2.2 MB of text
/// (in buffers of 7 MB, with room for fixed-size copies), and a few blocks are in memory at once.
const BLOCK_CURVES: usize = 64;

/// [`write_ems`] without the family in memory: `fill(first, values)` writes curves `first,
/// first + 1, …` (curve after curve, `wavelengths.len()` values each), called from any thread
/// for a few curves at a time, and each curve is formatted as soon as it is filled; memory is a
/// few blocks of text whatever `n_curves` is. The bytes are those of [`format_ems`] on the same
/// values.
///
/// Curves are filled and formatted in parallel, each into a text buffer of its own that is
/// reused from block to block, and a second thread writes block k while block k + 1 is filled
/// and formatted ([`write_curve_blocks`]).
pub fn write_ems_blocks(
    path: &Path,
    wavelengths: &Wavelengths,
    n_curves: usize,
    fill: &(dyn Fn(usize, &mut [f64]) -> Result<()> + Sync),
) -> Result<()> {
    let rows = RowPrefixes::new(wavelengths);
    let mut header = Vec::new();
    let mut f = AtomicFile::create(path)?;
    push_header(&mut header, n_curves);
    f.write_all(&header)?;
    let encode = |_: usize, curve: &[f64], text: &mut CurveText| {
        // A loop without an early exit (it vectorises); the value is looked for only on failure.
        if !curve.iter().fold(true, |all, v| all & v.is_finite()) {
            let v = curve
                .iter()
                .find(|v| !v.is_finite())
                .expect("a value is not finite");
            return Err(Error::invalid(format!(
                "{}: reflectance {v} cannot be written as an emissivity: expected finite values",
                path.display()
            )));
        }
        text.format(&rows, curve);
        Ok(())
    };
    let blocks = CurveBlocks {
        bands: wavelengths.len(),
        curves: n_curves,
        per_block: BLOCK_CURVES,
        fill,
        encode: &encode,
    };
    write_curve_blocks(f, blocks)?.commit()
}

/// Bytes of a row prefix copied at once (a wavelength's shortest text and the tab).
const PREFIX: usize = 32;
/// Bytes of an emissivity on the integer path, copied at once (at most 18 are used).
const DIGITS: usize = 24;

/// `"{wavelength}\t"` of every band, formatted once for all curves; each also padded to
/// [`PREFIX`] bytes, so a row starts with one fixed-size copy instead of a call to `memmove`.
struct RowPrefixes {
    texts: Vec<String>,
    /// The padded prefixes, when every one fits [`PREFIX`] bytes (any wavelength of fewer than
    /// 31 characters, that is every grid that occurs).
    padded: Option<Vec<Prefix>>,
}

/// A row prefix padded to [`PREFIX`] bytes, and how many of them are its text.
struct Prefix {
    bytes: [u8; PREFIX],
    len: usize,
}

impl RowPrefixes {
    fn new(wavelengths: &Wavelengths) -> Self {
        let texts: Vec<String> = wavelengths
            .as_slice()
            .iter()
            .map(|w| format!("{w}\t"))
            .collect();
        let padded = texts
            .iter()
            .map(|t| {
                let mut bytes = [0u8; PREFIX];
                bytes.get_mut(..t.len())?.copy_from_slice(t.as_bytes());
                Some(Prefix {
                    bytes,
                    len: t.len(),
                })
            })
            .collect();
        RowPrefixes { texts, padded }
    }
}

/// The text of one `CURVE_BEGIN` section, built in a buffer that keeps its size from curve to
/// curve (only `len` bytes are the text; the rest is room for fixed-size copies).
#[derive(Default)]
struct CurveText {
    bytes: Vec<u8>,
    len: usize,
}

impl AsRef<[u8]> for CurveText {
    fn as_ref(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

/// Bytes a row with a padded prefix may touch: the wavelength text (shorter than [`PREFIX`]), a
/// sign, a 16-byte store of the emissivity's digits and its newline, or the [`PREFIX`] copy.
const ROW_ROOM: usize = PREFIX + 18;

impl CurveText {
    /// `CURVE_BEGIN`, then a row per band: the wavelength prefix and the emissivity of each
    /// reflectance (the complement of its shortest text, [`CurveText::push_emissivity`]).
    fn format(&mut self, rows: &RowPrefixes, curve: &[f64]) {
        const BEGIN: &[u8] = b"CURVE_BEGIN\n";
        self.len = 0;
        self.push_slice(BEGIN);
        match &rows.padded {
            Some(padded) => {
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("lzcnt")
                {
                    // SAFETY: the CPU supports AVX2 and LZCNT, checked just above.
                    unsafe { self.push_rows_avx2(padded, curve) };
                    return;
                }
                self.push_rows(padded, curve);
            }
            None => {
                for (text, &r) in rows.texts.iter().zip(curve) {
                    self.push_slice(text.as_bytes());
                    self.push_emissivity(r);
                }
            }
        }
    }

    /// The rows of `curve` after padded prefixes, one value at a time (the reference for
    /// [`CurveText::push_rows_avx2`]).
    fn push_rows(&mut self, padded: &[Prefix], curve: &[f64]) {
        for (prefix, &r) in padded.iter().zip(curve) {
            self.room(ROW_ROOM);
            let n = self.len;
            self.bytes[n..n + PREFIX].copy_from_slice(&prefix.bytes);
            self.len = n + prefix.len;
            self.push_emissivity(r);
        }
    }

    /// [`CurveText::push_rows`] for CPUs with AVX2, the same bytes: the emissivity digits of 4
    /// values at a time ([`emissivity_digits_x4`]), [`CHUNK`] values computed before any is
    /// written so that their multiply chains overlap, then the chunk's rows written into a
    /// window of the buffer with room for all of them. A chunk with a value off the integer
    /// path or outside 0 ≤ ε < 10, and the last values that do not fill a chunk, go one at a
    /// time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,lzcnt")]
    fn push_rows_avx2(&mut self, padded: &[Prefix], curve: &[f64]) {
        for (prefixes, chunk) in padded.chunks(CHUNK).zip(curve.chunks(CHUNK)) {
            let Some(words) = chunk.try_into().ok().and_then(|c| chunk_digits(c)) else {
                self.push_rows(prefixes, chunk);
                continue;
            };
            self.room(CHUNK * ROW_ROOM);
            let start = self.len;
            let window = &mut self.bytes[start..start + CHUNK * ROW_ROOM];
            let mut used = 0;
            for (prefix, w) in prefixes.iter().zip(words.into_iter().flatten()) {
                window[used..used + PREFIX].copy_from_slice(&prefix.bytes);
                used += prefix.len;
                // A '-' that the next store overwrites unless ε < 0 (bit 7 of the word).
                window[used] = b'-';
                used += (w >> 7 & 1) as usize;
                // Byte 0 is the whole digit, bytes 1–7 the fraction digits (values 0–9): the
                // zero bytes at the top are the trailing zero digits (at most 7, as byte 0 is
                // kept out of the count).
                let trailing_zeros = ((w | 0xFF).leading_zeros() / 8) as usize;
                let ascii = (w & !0x80) + 0x3030_3030_3030_3030;
                used += put_units(window, used, (w & 0x0F) as u32, ascii >> 8, trailing_zeros);
            }
            self.len = start + used;
        }
    }

    /// Make room for `extra` more bytes after `len`.
    #[inline(always)]
    fn room(&mut self, extra: usize) {
        if self.len + extra > self.bytes.len() {
            self.grow(extra);
        }
    }

    #[inline(never)]
    fn grow(&mut self, extra: usize) {
        let want = (self.len + extra).max(2 * self.bytes.len()).max(4096);
        self.bytes.resize(want, 0);
    }

    fn push_slice(&mut self, s: &[u8]) {
        self.room(s.len());
        self.bytes[self.len..self.len + s.len()].copy_from_slice(s);
        self.len += s.len();
    }

    /// Append `complement(shortest text of r)` and the newline (see [`complement`]). On the
    /// integer path ([`integer_path`]) the complement is e·10⁻⁷ with e = 10⁷ − k, printed from
    /// the integer as [`complement`] prints it; every other value takes the text path. `tests`
    /// check both paths agree.
    #[inline]
    fn push_emissivity(&mut self, r: f64) {
        let k = integer_path(r);
        if k.is_nan() {
            let e = complement(&format!("{r}")).expect("Rust prints finite f64 as a numeral");
            self.push_slice(e.as_bytes());
            self.push_slice(b"\n");
            return;
        }
        self.room(DIGITS + 1);
        let n = self.len;
        let e = SEVEN - k as i64;
        self.len += if e.unsigned_abs() < 10 * SEVEN as u64 {
            // |ε| < 10: the sign, one whole digit and seven fraction digits, from the table.
            let m = e.unsigned_abs();
            let (whole, frac) = ((m / SEVEN as u64) as u32, (m % SEVEN as u64) as u32);
            let (digits, trailing_zeros) = seven_digits(frac);
            let sign = usize::from(e < 0);
            self.bytes[n] = b'-';
            sign + put_units(&mut self.bytes, n + sign, whole, digits, trailing_zeros)
        } else {
            let slot: &mut [u8; DIGITS] = (&mut self.bytes[n..n + DIGITS])
                .try_into()
                .expect("DIGITS bytes");
            let len = scaled_digits(slot, e);
            self.bytes[n + len] = b'\n';
            len + 1
        };
    }
}

/// Write `i.ddddddd` and the newline at `out[at..]` — `whole` = i < 10, `digits` the seven
/// ASCII fraction digits in bytes 0–6 of a little-endian word, `trailing_zeros` how many of them
/// are '0' — as two word stores, the text then cut after its last non-zero digit (and before
/// the point when there is no fraction): what [`scaled_digits`] prints for 0 ≤ e < 10⁸. Writes
/// 16 bytes; returns the length of the text with its newline.
#[inline(always)]
fn put_units(out: &mut [u8], at: usize, whole: u32, digits: u64, trailing_zeros: usize) -> usize {
    let head = u64::from(b'0' + whole as u8) | 0x2E00 | digits << 16;
    out[at..at + 8].copy_from_slice(&head.to_le_bytes());
    out[at + 8..at + 16].copy_from_slice(&(digits >> 48).to_le_bytes());
    let len = 9 - trailing_zeros - usize::from(trailing_zeros == 7);
    out[at + len] = b'\n';
    len + 1
}

/// Values per chunk of [`CurveText::push_rows_avx2`].
#[cfg(target_arch = "x86_64")]
const CHUNK: usize = 32;

/// [`emissivity_digits_x4`] for the `CHUNK / 4` blocks of `chunk`, or `None` if any block has a
/// value off the fast path.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn chunk_digits(chunk: &[f64; CHUNK]) -> Option<[[u64; 4]; CHUNK / 4]> {
    let mut words = [[0; 4]; CHUNK / 4];
    for (block, w) in chunk.as_chunks::<4>().0.iter().zip(&mut words) {
        *w = emissivity_digits_x4(block)?;
    }
    Some(words)
}

/// The 8 digits of |e|, e = 10⁷ − k, for the 4 reflectances r of `block`, where k is
/// [`integer_path`]`(r)` — lane j's digit values in the bytes of word j, the whole digit first
/// ([`eight_digits_of_x4`]), bit 7 of byte 0 set when e < 0 — or `None` unless every r is on
/// the integer path with |e| < 10⁸ (|ε| < 10, that is −9 < r < 11).
///
/// k comes as in [`integer_path`], r·10⁷ rounded by the [`MAGIC`] sum; as an integer it is the
/// bits of r·10⁷ + 1.5·2⁵² minus those of 1.5·2⁵², which for |r·10⁷| ≥ 2⁵¹, infinities and NaN
/// gives a difference ≥ 2⁵¹ or a negative one of magnitude ≥ 2⁵¹ (in wrapping 64-bit
/// arithmetic), so the range check on e refuses them. Within the range k is exact, and the
/// test k / 10⁷ = r is [`integer_path`]'s.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn emissivity_digits_x4(block: &[f64; 4]) -> Option<[u64; 4]> {
    use std::arch::x86_64::*;
    // SAFETY: `block` is 4 readable f64 (32 bytes); the load has no alignment requirement.
    let r = unsafe { _mm256_loadu_pd(block.as_ptr()) };
    let seven = SEVEN as f64;
    let sum = _mm256_add_pd(
        _mm256_mul_pd(r, _mm256_set1_pd(seven)),
        _mm256_set1_pd(MAGIC),
    );
    let k = _mm256_sub_epi64(
        _mm256_castpd_si256(sum),
        _mm256_set1_epi64x(MAGIC.to_bits() as i64),
    );
    let exact = _mm256_cmp_pd::<_CMP_EQ_OQ>(
        _mm256_div_pd(
            _mm256_sub_pd(sum, _mm256_set1_pd(MAGIC)),
            _mm256_set1_pd(seven),
        ),
        r,
    );
    let e = _mm256_sub_epi64(_mm256_set1_epi64x(SEVEN), k);
    // |e| = (e ^ s) − s with s = −1 where e < 0 (AVX2 has no 64-bit absolute value); for e =
    // −2⁶³ it stays negative, and the range check refuses it.
    let negative = _mm256_cmpgt_epi64(_mm256_setzero_si256(), e);
    let magnitude = _mm256_sub_epi64(_mm256_xor_si256(e, negative), negative);
    let in_range = _mm256_and_si256(
        _mm256_cmpgt_epi64(_mm256_set1_epi64x(10 * SEVEN), magnitude),
        _mm256_cmpgt_epi64(magnitude, _mm256_set1_epi64x(-1)),
    );
    let fast = _mm256_and_pd(exact, _mm256_castsi256_pd(in_range));
    if _mm256_movemask_pd(fast) != 0b1111 {
        return None;
    }
    let sign = _mm256_and_si256(negative, _mm256_set1_epi64x(0x80));
    let mut words = [0u64; 4];
    let digits = _mm256_or_si256(eight_digits_of_x4(magnitude), sign);
    // SAFETY: `words` is 32 writable bytes; the store has no alignment requirement.
    unsafe { _mm256_storeu_si256(words.as_mut_ptr().cast(), digits) };
    Some(words)
}

/// 1.5·2⁵²: (x + M) − M rounds x to an integer (ties to even) for |x| < 2⁵¹.
const MAGIC: f64 = 6_755_399_441_055_744.0;

/// k (an integer-valued `f64`) when r is the `f64` nearest to k·10⁻⁷ for an integer |k| < 10¹⁵,
/// NaN otherwise — the values `mottle expand` writes (rounded to at most 7 decimals) and many
/// others. For such r its shortest text is the decimal k·10⁻⁷ itself: any other numeral of at
/// most 15 significant digits lies at least 10⁻⁷·|r|/10¹⁵ away, far beyond half an ulp.
///
/// k is r·10⁷ rounded; r·10⁷ is then within 0.45 of k (two roundings of at most 2⁻⁵³ relative
/// error each), never a tie, so rounding ties to even (the [`MAGIC`] sum, which vectorises) picks
/// the same k as any other rounding. Branch-free, so a loop over a curve vectorises.
#[inline(always)]
fn integer_path(r: f64) -> f64 {
    let x = r * SEVEN as f64;
    let k = (x + MAGIC) - MAGIC;
    if x.abs() < 1e15 && k / SEVEN as f64 == r {
        k
    } else {
        f64::NAN
    }
}

fn push_header(s: &mut Vec<u8>, n_curves: usize) {
    s.extend_from_slice(format!("{n_curves}\n").as_bytes());
    for _ in 0..ANGULAR_WEIGHTS {
        s.extend_from_slice(b"1.0\n");
    }
}

/// 10⁷: values with at most 7 decimals (mottle's default `--decimals`) take the integer path.
const SEVEN: i64 = 10_000_000;

/// "00" "01" … "99": two digits a lookup.
const PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Write e·10⁻⁷ (|e| < 10¹⁵ + 10⁷) as `[-]int[.frac]` at the start of `out`, `frac` without
/// trailing zeros, `0` for zero; returns its length (at most 18). Digits are made by hand, two
/// at a time for the fraction: `write!` costs more than the rest of a row.
#[inline]
fn scaled_digits(out: &mut [u8; DIGITS], e: i64) -> usize {
    let mut n = 0;
    if e < 0 {
        out[n] = b'-';
        n += 1;
    }
    let m = e.unsigned_abs();
    let (int, frac) = (m / SEVEN as u64, (m % SEVEN as u64) as u32);
    if int < 10 {
        out[n] = b'0' + int as u8;
        n += 1;
    } else {
        let mut digits = [0u8; 20];
        let mut k = digits.len();
        let mut i = int;
        while i > 0 {
            k -= 1;
            digits[k] = b'0' + (i % 10) as u8;
            i /= 10;
        }
        let len = digits.len() - k;
        out[n..n + len].copy_from_slice(&digits[k..]);
        n += len;
    }
    if frac != 0 {
        // '.', then the 7 digits d₀ d₁d₂ d₃d₄ d₅d₆ of frac.
        let pair = |p: u32| [PAIRS[2 * p as usize], PAIRS[2 * p as usize + 1]];
        let (d0, rest) = (frac / 1_000_000, frac % 1_000_000);
        let (p1, rest) = (rest / 10_000, rest % 10_000);
        let (p2, p3) = (rest / 100, rest % 100);
        let mut d = [0u8; 8];
        d[0] = b'.';
        d[1] = b'0' + d0 as u8;
        d[2..4].copy_from_slice(&pair(p1));
        d[4..6].copy_from_slice(&pair(p2));
        d[6..8].copy_from_slice(&pair(p3));
        let mut len = 8;
        while d[len - 1] == b'0' {
            len -= 1;
        }
        out[n..n + 8].copy_from_slice(&d);
        n += len;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(count: &str) -> String {
        format!("{count}\n{}", "1.0\n".repeat(ANGULAR_WEIGHTS))
    }

    #[test]
    fn the_integer_path_prints_what_the_text_path_prints() {
        let slow = |r: f64| complement(&format!("{r}")).unwrap();
        let fast = |r: f64| {
            let mut t = CurveText::default();
            t.push_emissivity(r);
            let s = String::from_utf8(t.as_ref().to_vec()).unwrap();
            s.strip_suffix('\n').unwrap().to_string()
        };
        // Every 7-decimal value in [−0.01, 1.01], and rounded values at 1 to 6 decimals.
        for k in -100_000i64..=10_100_000 {
            let r = k as f64 / 1e7;
            assert_eq!(fast(r), slow(r), "k = {k}");
        }
        for d in 1..7 {
            let scale = 10f64.powi(d);
            for k in -1000i64..=(scale as i64 + 1000).min(1_000_000) {
                let r = k as f64 / scale;
                assert_eq!(fast(r), slow(r), "{k} / 10^{d}");
            }
        }
        // Far values, full-precision values and signed zero.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let r = (x >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.0;
            assert_eq!(fast(r), slow(r), "{r}");
            let big = r * 1e9;
            assert_eq!(fast(big), slow(big), "{big}");
            let rounded = (r * 1e7).round() / 1e7;
            assert_eq!(fast(rounded), slow(rounded), "{rounded}");
        }
        // Every 997th 7-decimal value where the table path ends (|ε| < 10: −9 < r < 11) and
        // the values on both sides of its ends.
        for k in (-90_000_100i64..=110_000_100).step_by(997) {
            let r = k as f64 / 1e7;
            assert_eq!(fast(r), slow(r), "k = {k}");
        }
        for k in [
            -90_000_001i64,
            -90_000_000,
            -89_999_999,
            109_999_999,
            110_000_000,
        ] {
            let r = k as f64 / 1e7;
            assert_eq!(fast(r), slow(r), "k = {k}");
        }
        for r in [0.0, -0.0, 1.0, 2.0, -1.0, 1e-7, 5e-8, 123456.7654321] {
            assert_eq!(fast(r), slow(r), "{r}");
        }
    }

    /// The text of `curve`'s rows after `rows`' padded prefixes, from the portable row writer
    /// and (where the CPU has AVX2) from the vector one.
    fn both_row_writers(rows: &RowPrefixes, curve: &[f64]) -> (Vec<u8>, Option<Vec<u8>>) {
        let padded = rows.padded.as_ref().expect("short prefixes");
        let mut portable = CurveText::default();
        portable.push_rows(padded, curve);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("lzcnt")
        {
            let mut simd = CurveText::default();
            // SAFETY: the CPU supports AVX2 and LZCNT, checked just above.
            unsafe { simd.push_rows_avx2(padded, curve) };
            return (portable.as_ref().to_vec(), Some(simd.as_ref().to_vec()));
        }
        (portable.as_ref().to_vec(), None)
    }

    /// The AVX2 row writer gives the portable one's bytes for every 7-decimal reflectance from
    /// −1 to 2 (k·10⁻⁷ for every k in that range) and for every one within 0.1 of the ends of
    /// its vector path (|10⁷ − k| < 10⁸, k·10⁻⁷ from −9 to 11), in rows of a million. (Its
    /// digits are those of every k < 10⁸, tested in `numerals`.)
    #[test]
    fn simd_rows_equal_portable_rows_for_seven_decimal_values() {
        let len = 1_000_000;
        let rows = RowPrefixes::new(
            &Wavelengths::new((0..len).map(|i| 0.3 + 1e-6 * i as f64).collect()).unwrap(),
        );
        let mut curve = vec![0.0; len];
        let starts = (-10_000_000i64..20_000_000)
            .chain(-91_000_000..-89_000_000)
            .chain(109_000_000..111_000_000)
            .step_by(len);
        for k0 in starts {
            for (i, r) in curve.iter_mut().enumerate() {
                *r = (k0 + i as i64) as f64 / 1e7;
            }
            let (portable, simd) = both_row_writers(&rows, &curve);
            if let Some(simd) = simd {
                assert!(simd == portable, "rows from k = {k0}");
            }
        }
    }

    /// Rows where values off the vector path (far, full-precision, non-finite-free extremes,
    /// the ends of the range) fall at every position of a chunk: the AVX2 writer, the portable
    /// one and the plain formatting of every row agree.
    #[test]
    fn simd_rows_equal_portable_rows_for_mixed_values() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let grid: Vec<f64> = (0..300).map(|i| 0.35 + 0.01 * i as f64).collect();
        let rows = RowPrefixes::new(&Wavelengths::new(grid.clone()).unwrap());
        for _ in 0..3000 {
            let len = rng.random_range(0..300);
            let curve: Vec<f64> = (0..len)
                .map(|_| match rng.random_range(0..12) {
                    0 => rng.random::<f64>() * 20.0 - 9.5,
                    1 => (rng.random_range(-1000..1000) as f64 - 9e7) / 1e7,
                    2 => (rng.random_range(-1000..1000) as f64 + 1.1e8) / 1e7,
                    3 => 10f64.powi(rng.random_range(-30..20)),
                    4 => -(rng.random_range(0..1_000_000_000) as f64) / 1e7,
                    5 => [0.0, -0.0, 1.0, -1.0, 11.0, -9.0][rng.random_range(0..6)],
                    _ => (rng.random::<f64>() * 1.2e7).round() / 1e7,
                })
                .collect();
            let (portable, simd) = both_row_writers(&rows, &curve);
            let plain: String = grid
                .iter()
                .zip(&curve)
                .map(|(w, r)| format!("{w}\t{}\n", complement(&format!("{r}")).unwrap()))
                .collect();
            assert!(portable == plain.as_bytes(), "{curve:?}");
            if let Some(simd) = simd {
                assert!(simd == portable, "{curve:?}");
            }
        }
    }

    #[test]
    fn blocks_write_the_bytes_of_format_ems() {
        let wl = Wavelengths::new((0..300).map(|i| 0.4 + 0.005 * i as f64).collect()).unwrap();
        let n = 1000; // several blocks of 436 curves
        let values: Vec<f64> = (0..n * 300)
            .map(|i| ((i * 7919 % 10_000_019) as f64 / 1e7 * 1e7).round() / 1e7)
            .collect();
        let names = (0..n).map(|i| format!("c{i}")).collect();
        let family = CurveFamily::new(wl, names, values).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.ems");
        write_ems(&path, &family).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), format_ems(&family));
    }

    /// The text of the module docs, built the plain way: every row `format!`ed, every
    /// emissivity the complement of the reflectance's shortest text.
    fn naive_format_ems(family: &CurveFamily) -> String {
        let mut s = header(&family.n_curves().to_string());
        for i in 0..family.n_curves() {
            s += "CURVE_BEGIN\n";
            for (w, r) in family.wavelengths().as_slice().iter().zip(family.curve(i)) {
                s += &format!("{w}\t{}\n", complement(&format!("{r}")).unwrap());
            }
        }
        s
    }

    #[test]
    fn fixed_size_copies_write_what_plain_formatting_writes() {
        // A usual grid (padded prefixes) and one with a wavelength of 30+ characters (the
        // unpadded path), each with values on the integer path, far values, full-precision
        // values and negative ones, over several blocks of the streamed writer.
        let usual: Vec<f64> = (0..700).map(|i| 0.35 + 0.001 * i as f64).collect();
        let mut long = usual.clone();
        long[0] = 1.234567890123456e-20;
        for grid in [usual, long] {
            let b = grid.len();
            let wl = Wavelengths::new(grid).unwrap();
            let n = 400;
            let mut x = 0x2545_f491_4f6c_dd1du64;
            let values: Vec<f64> = (0..n * b)
                .map(|i| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                    match i % 5 {
                        0 | 1 => (u * 1.2e7).round() / 1e7,
                        2 => u * 1.1 - 0.05,
                        3 => (u * 1e3).round() / 1e3 * 1e9,
                        _ => -(u * 1e4).round() / 1e7,
                    }
                })
                .collect();
            let names = (0..n).map(|i| format!("c{i}")).collect();
            let family = CurveFamily::new(wl, names, values).unwrap();
            let expected = naive_format_ems(&family);
            assert_eq!(format_ems(&family), expected);
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("f.ems");
            write_ems(&path, &family).unwrap();
            assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
        }
    }

    #[test]
    fn new_format_with_two_curves_and_curve_end() {
        let t = header("2")
            + "CURVE_BEGIN\n0.4\t0.9\n0.5\t0.75\nCURVE_END\n\nCURVE_BEGIN\n0.4 1.0\n0.5 0.0\n";
        let f = parse_ems(&t, Path::new("dir/soil.ems")).unwrap();
        assert_eq!(f.family.names(), &["soil_0", "soil_1"]);
        assert_eq!(f.family.wavelengths().as_slice(), &[0.4, 0.5]);
        assert_eq!(f.family.curve(0), &[0.1, 0.25]);
        assert_eq!(f.family.curve(1), &[0.0, 1.0]);
        assert!(f.notes.is_empty(), "{:?}", f.notes);
    }

    #[test]
    fn old_format_converts_wavenumbers() {
        let t = header("1") + "0\n20000 0.9\n10000 0.8\n5000 0.7\n";
        let f = parse_ems(&t, Path::new("w.ems")).unwrap();
        assert_eq!(f.family.wavelengths().as_slice(), &[0.5, 1.0, 2.0]);
        assert_eq!(f.family.curve(0), &[0.1, 0.2, 0.3]);
        assert!(
            f.notes[0].contains("old wavenumber format"),
            "{:?}",
            f.notes
        );
    }

    #[test]
    fn count_mismatch_names_both_counts() {
        let t = header("3") + "CURVE_BEGIN\n0.4 0.9\nCURVE_BEGIN\n0.4 0.8\n";
        let e = parse_ems(&t, Path::new("x.ems")).unwrap_err().to_string();
        assert!(
            e.starts_with("x.ems:1:") && e.contains("says 3") && e.contains("holds 2"),
            "{e}"
        );
    }

    #[test]
    fn differing_grid_is_refused_at_its_line() {
        let t = header("2") + "CURVE_BEGIN\n0.4 0.9\n0.5 0.9\nCURVE_BEGIN\n0.4 0.8\n0.6 0.8\n";
        let e = parse_ems(&t, Path::new("x.ems")).unwrap_err().to_string();
        assert!(
            e.starts_with("x.ems:98:") && e.contains("curve 1 has 0.6"),
            "{e}"
        );
        let t = header("2") + "CURVE_BEGIN\n0.4 0.9\n0.5 0.9\nCURVE_BEGIN\n0.4 0.8\n";
        let e = parse_ems(&t, Path::new("x.ems")).unwrap_err().to_string();
        assert!(e.contains("curve 1 has 1 points, but curve 0 has 2"), "{e}");
    }

    #[test]
    fn malformed_files_name_the_line() {
        let cases = [
            ("", "empty"),
            ("two\n", "x.ems:1: 'two' is not a curve count"),
            (&header("1")[..20], "ends after"),
            (
                &(header("1") + "CURVE_BEGIN\n0.4 abc\n"),
                "x.ems:94: emissivity 'abc'",
            ),
            (
                &(header("1") + "CURVE_BEGIN\n0.5 0.9\n0.4 0.9\n"),
                "x.ems:95: wavelength 0.4",
            ),
            (
                &(header("1") + "0\n350 0.9\n450 0.9\n"),
                "x.ems:95: wavenumber 450",
            ),
            (&(header("1") + "0.4 0.9\n"), "x.ems:93: data row"),
            (
                &(header("1") + "CURVE_BEGIN\nCURVE_BEGIN\n0.4 0.9\n"),
                "x.ems:93: curve 0 has no",
            ),
            (
                &(header("1") + "CURVE_BEGIN\n0.4 0.9 7\n"),
                "x.ems:94: '0.4 0.9 7' has more",
            ),
            (
                &(header("1") + "CURVE_BEGIN\n0.4 nan\n"),
                "x.ems:94: emissivity 'nan'",
            ),
            (&header("1"), "no curve follows"),
            (
                &(header("1") + "CURVE_BEGIN\n0.4 0.9\n0.5 1.2\n"),
                "x.ems:95: emissivity 1.2 > 1 on line 95: expected 0 ≤ ε ≤ 1",
            ),
            (
                &(header("1") + "CURVE_BEGIN\n0.4 -0.01\n"),
                "x.ems:94: emissivity -0.01 < 0 on line 94",
            ),
        ];
        for (text, expected) in cases {
            let e = parse_ems(text, Path::new("x.ems")).unwrap_err().to_string();
            assert!(e.contains(expected), "expected {expected:?} in {e:?}");
        }
    }

    #[test]
    fn write_then_read_is_exact_for_awkward_values() {
        let wl = Wavelengths::new(vec![0.1, 0.3, 2.5008]).unwrap();
        // 0.1 is the classic case where 1 − (1 − ρ) ≠ ρ in binary floating point.
        let v = vec![0.1, 1e-20, 0.9999999999999999, 0.0, 1.0, 0.123456789012345];
        let fam = CurveFamily::new(wl, vec!["a".into(), "b".into()], v).unwrap();
        let text = format_ems(&fam);
        assert!(text.starts_with("2\n1.0\n") && text.contains("CURVE_BEGIN\n0.1\t0.9\n"));
        let back = parse_ems(&text, Path::new("a.ems")).unwrap().family;
        assert_eq!(back.values(), fam.values());
        assert_eq!(back.wavelengths(), fam.wavelengths());
    }
}
