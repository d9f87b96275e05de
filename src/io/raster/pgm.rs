//! PGM rasters (Netpbm graymap): P2 (ASCII) and P5 (binary), 8- or 16-bit.
//!
//! `maxval ≤ 255` gives `U8` samples, larger gives `U16`; binary 16-bit samples are big endian
//! (Netpbm). Sample values are kept exactly as stored (no rescaling to the maxval), so a material
//! map keeps its digital counts; a value above the maxval is an error.
//!
//! Hand-written rather than through the `image` crate: the format is a few lines of header, and
//! owning the parser lets us check the declared size against the file before allocating and name
//! the line of a bad ASCII value in the message. Only the first image of a multi-image file is
//! read.

use std::path::Path;

use super::{Raster, Samples};
use crate::error::{Error, Result};

/// Read a PGM image (one band).
pub fn read_pgm(path: &Path) -> Result<Raster> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_pgm(&bytes, path)
}

/// Parse the bytes of a PGM file; `path` names it in messages.
pub fn parse_pgm(bytes: &[u8], path: &Path) -> Result<Raster> {
    let mut cur = Cursor {
        bytes,
        pos: 0,
        line: 1,
        path,
    };
    let binary = match bytes.get(..2) {
        Some(b"P5") => true,
        Some(b"P2") => false,
        _ => {
            return Err(Error::parse(
                path,
                Some(1),
                "not a PGM image: expected the magic number P2 (ASCII) or P5 (binary)",
            ));
        }
    };
    cur.pos = 2;
    let width = cur.header_number("width")?;
    let height = cur.header_number("height")?;
    let maxval = cur.header_number("maxval")?;
    if width == 0 || height == 0 {
        return Err(Error::parse(
            path,
            Some(cur.line),
            format!("image is {width}×{height}: expected a non-empty image"),
        ));
    }
    if maxval == 0 || maxval > 65535 {
        return Err(Error::parse(
            path,
            Some(cur.line),
            format!("maxval {maxval}: expected 1 to 65535"),
        ));
    }
    let n = width
        .checked_mul(height)
        .ok_or_else(|| Error::parse(path, None, format!("{width}×{height} pixels overflow")))?;
    let wide = maxval > 255;
    // Exactly one whitespace byte separates the header from the raster.
    match bytes.get(cur.pos) {
        Some(c) if c.is_ascii_whitespace() => {
            if *c == b'\n' {
                cur.line += 1;
            }
            cur.pos += 1;
        }
        _ => {
            return Err(truncated(
                path,
                width,
                height,
                maxval,
                "no pixel data follows the header",
            ));
        }
    }
    let rest = bytes.len() - cur.pos;
    let samples = if binary {
        let need = n.saturating_mul(if wide { 2 } else { 1 });
        if rest < need {
            return Err(truncated(
                path,
                width,
                height,
                maxval,
                &format!("{need} bytes of pixel data are needed, the file has {rest}"),
            ));
        }
        let raster = &bytes[cur.pos..cur.pos + need];
        if wide {
            Samples::U16(
                raster
                    .chunks_exact(2)
                    .map(|c| u16::from_be_bytes([c[0], c[1]]))
                    .collect(),
            )
        } else {
            Samples::U8(raster.to_vec())
        }
    } else {
        // Every ASCII value takes at least one digit and one separator (the last one none).
        if n.saturating_mul(2) - 1 > rest {
            return Err(truncated(
                path,
                width,
                height,
                maxval,
                &format!("{n} values are needed, but {rest} bytes cannot hold them"),
            ));
        }
        let mut vals = Vec::with_capacity(n);
        for i in 0..n {
            let (v, line) = cur.ascii_value().ok_or_else(|| {
                truncated(
                    path,
                    width,
                    height,
                    maxval,
                    &format!("found only {i} of {n} values"),
                )
            })??;
            if v > maxval {
                return Err(Error::parse(
                    path,
                    Some(line),
                    format!(
                        "pixel {i} (col {}, row {}) is {v}, above the maxval {maxval}",
                        i % width,
                        i / width
                    ),
                ));
            }
            vals.push(v as u16);
        }
        if wide {
            Samples::U16(vals)
        } else {
            Samples::U8(vals.into_iter().map(|v| v as u8).collect())
        }
    };
    if binary {
        check_maxval(&samples, maxval, width, path)?;
    }
    Raster::new(width, height, 1, samples, path)
}

fn truncated(path: &Path, w: usize, h: usize, maxval: usize, what: &str) -> Error {
    Error::parse(
        path,
        None,
        format!("PGM {w}×{h} (maxval {maxval}) is truncated: {what}"),
    )
}

/// Binary samples above the maxval mean a corrupt file.
fn check_maxval(samples: &Samples, maxval: usize, width: usize, path: &Path) -> Result<()> {
    let found = match samples {
        Samples::U8(v) => v
            .iter()
            .position(|&x| x as usize > maxval)
            .map(|i| (i, v[i] as usize)),
        Samples::U16(v) => v
            .iter()
            .position(|&x| x as usize > maxval)
            .map(|i| (i, v[i] as usize)),
        Samples::F32(_) => None,
    };
    match found {
        Some((i, v)) => Err(Error::parse(
            path,
            None,
            format!(
                "pixel (col {}, row {}) is {v}, above the maxval {maxval}",
                i % width,
                i / width
            ),
        )),
        None => Ok(()),
    }
}

/// A position in the file, with the 1-based line number for messages.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    path: &'a Path,
}

impl Cursor<'_> {
    /// Skip whitespace and `#` comments (to the end of their line).
    fn skip_blank(&mut self) {
        while let Some(&c) = self.bytes.get(self.pos) {
            if c == b'#' {
                while let Some(&c) = self.bytes.get(self.pos) {
                    if c == b'\n' {
                        break;
                    }
                    self.pos += 1;
                }
            } else if c.is_ascii_whitespace() {
                if c == b'\n' {
                    self.line += 1;
                }
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    /// The next run of digits (None at the end of the file), and the line it is on.
    fn digits(&mut self) -> Option<(&[u8], usize)> {
        self.skip_blank();
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|c| !c.is_ascii_whitespace() && *c != b'#')
        {
            self.pos += 1;
        }
        (self.pos > start).then(|| (&self.bytes[start..self.pos], self.line))
    }

    fn header_number(&mut self, what: &str) -> Result<usize> {
        let path = self.path;
        let line = self.line;
        let Some((tok, line)) = self.digits() else {
            return Err(Error::parse(
                path,
                Some(line),
                format!("the header ends before the {what}"),
            ));
        };
        parse_number(tok).ok_or_else(|| {
            Error::parse(
                path,
                Some(line),
                format!(
                    "{what} '{}': expected a non-negative integer",
                    String::from_utf8_lossy(tok)
                ),
            )
        })
    }

    /// Next ASCII raster value: None at the end of the file, an error for a non-number.
    fn ascii_value(&mut self) -> Option<Result<(usize, usize)>> {
        let path = self.path;
        let (tok, line) = self.digits()?;
        Some(match parse_number(tok) {
            Some(v) => Ok((v, line)),
            None => Err(Error::parse(
                path,
                Some(line),
                format!(
                    "'{}' is not a pixel value: expected a non-negative integer",
                    String::from_utf8_lossy(tok)
                ),
            )),
        })
    }
}

fn parse_number(tok: &[u8]) -> Option<usize> {
    if tok.is_empty() || tok.len() > 12 || !tok.iter().all(u8::is_ascii_digit) {
        return None;
    }
    std::str::from_utf8(tok).ok()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_with_comments_reads_exact_counts() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.pgm");
        std::fs::write(
            &p,
            "P2\n# a comment\n3 2\n# another\n1000\n0 1 2\n999 1000 7\n",
        )
        .unwrap();
        let r = read_pgm(&p).unwrap();
        assert_eq!(r.bit_depth(), Some(16));
        assert_eq!(r.samples(), &Samples::U16(vec![0, 1, 2, 999, 1000, 7]));
    }

    #[test]
    fn ascii_value_above_maxval_names_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.pgm");
        std::fs::write(&p, "P2\n2 1\n255\n0\n300\n").unwrap();
        let e = read_pgm(&p).unwrap_err().to_string();
        assert!(
            e.contains("a.pgm:5") && e.contains("300") && e.contains("maxval 255"),
            "{e}"
        );
    }
}
