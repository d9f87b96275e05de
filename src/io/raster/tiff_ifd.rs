//! A check of a TIFF's first image directory (IFD) against the file's size, done before the
//! `tiff` crate reads it.
//!
//! The crate reads a tag's values into a vector sized by the tag's own count (`count × type
//! size` bytes), bounded only by its `decoding_buffer_size` limit — which must stay large, since
//! it also bounds the decoded image, and which [`Decoder::new`](::tiff::decoder::Decoder::new)
//! applies at its default (256 MiB) before any limit can be set. So a 200-byte file whose
//! `StripOffsets` tag claims 2²⁴ values made the crate allocate 64 MiB or more. Every value a tag
//! has is stored in the file (inline in the entry, or at its offset), so no honest count can
//! exceed what the file holds: this walk of the directory's entries (TIFF 6.0 §2, BigTIFF) refuses
//! any entry whose values lie beyond the file's end, naming the tag, before anything is
//! allocated. Hand-written because the crate exposes no entry before reading its values.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use crate::error::{Error, Result};

/// Bytes of one value of TIFF field type `t`; `None` for types the specification does not
/// define (the crate skips those entries without reading them).
fn type_size(t: u16) -> Option<u64> {
    Some(match t {
        1 | 2 | 6 | 7 => 1,   // BYTE, ASCII, SBYTE, UNDEFINED
        3 | 8 => 2,           // SHORT, SSHORT
        4 | 9 | 11 | 13 => 4, // LONG, SLONG, FLOAT, IFD
        5 | 10 | 12 => 8,     // RATIONAL, SRATIONAL, DOUBLE
        16..=18 => 8,         // LONG8, SLONG8, IFD8 (BigTIFF)
        _ => return None,
    })
}

/// Check every entry of the first IFD of the TIFF in `source` (`file_len` bytes): the directory
/// lies inside the file, and so do the values of each entry. Leaves `source` at its start.
///
/// Files too short or without a TIFF signature pass unchecked: the crate refuses them with its
/// own message.
pub fn check_first_ifd<R: Read + Seek>(source: &mut R, file_len: u64, path: &Path) -> Result<()> {
    let result = walk(source, file_len, path);
    source
        .seek(SeekFrom::Start(0))
        .map_err(|e| Error::io(path, e))?;
    result
}

fn walk<R: Read + Seek>(r: &mut R, file_len: u64, path: &Path) -> Result<()> {
    let io = |e: std::io::Error| Error::io(path, e);
    let mut head = [0u8; 16];
    let n = read_up_to(r, &mut head).map_err(io)?;
    let little = match &head[..2] {
        b"II" => true,
        b"MM" => false,
        _ => return Ok(()),
    };
    let u16_at = |b: &[u8]| {
        let a = [b[0], b[1]];
        if little {
            u16::from_le_bytes(a)
        } else {
            u16::from_be_bytes(a)
        }
    };
    let u32_at = |b: &[u8]| {
        let a = [b[0], b[1], b[2], b[3]];
        if little {
            u32::from_le_bytes(a)
        } else {
            u32::from_be_bytes(a)
        }
    };
    let u64_at = |b: &[u8]| {
        let a: [u8; 8] = b[..8].try_into().expect("8 bytes");
        if little {
            u64::from_le_bytes(a)
        } else {
            u64::from_be_bytes(a)
        }
    };
    // Classic TIFF: 2-byte entry count, 12-byte entries with a 4-byte count and value field;
    // BigTIFF: 8-byte entry count, 20-byte entries with 8-byte count and value fields.
    let (big, ifd_offset) = match (n, u16_at(&head[2..4])) {
        (8.., 42) => (false, u32_at(&head[4..8]) as u64),
        (16.., 43) => (true, u64_at(&head[8..16])),
        _ => return Ok(()),
    };
    let (count_bytes, entry_bytes, field_bytes) = if big { (8, 20, 8) } else { (2, 12, 4) };
    let beyond = |what: String, end: Option<u64>| {
        Error::parse(
            path,
            None,
            format!(
                "{what} {}, but the file has {file_len} bytes: truncated or corrupt TIFF",
                end.map_or("overflows".to_string(), |e| format!("ends at byte {e}"))
            ),
        )
    };
    let table_start = ifd_offset.checked_add(count_bytes);
    if table_start.is_none_or(|s| s > file_len) {
        return Err(beyond(
            format!("the first image directory (at byte {ifd_offset})"),
            table_start,
        ));
    }
    r.seek(SeekFrom::Start(ifd_offset)).map_err(io)?;
    let mut buf = [0u8; 20];
    r.read_exact(&mut buf[..count_bytes as usize]).map_err(io)?;
    let entries = if big {
        u64_at(&buf)
    } else {
        u16_at(&buf) as u64
    };
    let table_end = entries
        .checked_mul(entry_bytes)
        .and_then(|b| b.checked_add(ifd_offset + count_bytes));
    if table_end.is_none_or(|e| e > file_len) {
        return Err(beyond(
            format!(
                "the first image directory (at byte {ifd_offset}) declares {entries} entries of {entry_bytes} bytes, which"
            ),
            table_end,
        ));
    }
    for _ in 0..entries {
        let e = &mut buf[..entry_bytes as usize];
        r.read_exact(e).map_err(io)?;
        let (tag, field_type) = (u16_at(&e[0..2]), u16_at(&e[2..4]));
        let (count, offset) = if big {
            (u64_at(&e[4..12]), u64_at(&e[12..20]))
        } else {
            (u32_at(&e[4..8]) as u64, u32_at(&e[8..12]) as u64)
        };
        let Some(size) = type_size(field_type) else {
            continue;
        };
        let bytes = count.checked_mul(size);
        if bytes.is_some_and(|b| b <= field_bytes) {
            continue; // the values sit inline in the entry
        }
        let end = bytes.and_then(|b| b.checked_add(offset));
        if end.is_none_or(|e| e > file_len) {
            return Err(beyond(
                format!(
                    "TIFF tag {tag} claims {count} values of {size} bytes at byte {offset}, which"
                ),
                end,
            ));
        }
    }
    Ok(())
}

/// Read as much of `buf` as the source has.
fn read_up_to<R: Read>(r: &mut R, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    /// A little-endian classic TIFF header and one-entry IFD at byte 8.
    fn one_entry(tag: u16, field_type: u16, count: u32, offset: u32) -> Vec<u8> {
        let mut b = b"II\x2a\x00\x08\x00\x00\x00".to_vec();
        b.extend(1u16.to_le_bytes());
        b.extend(tag.to_le_bytes());
        b.extend(field_type.to_le_bytes());
        b.extend(count.to_le_bytes());
        b.extend(offset.to_le_bytes());
        b.extend(0u32.to_le_bytes());
        b
    }

    fn check(bytes: &[u8]) -> Result<()> {
        check_first_ifd(
            &mut Cursor::new(bytes),
            bytes.len() as u64,
            Path::new("t.tif"),
        )
    }

    #[test]
    fn entries_whose_values_lie_beyond_the_file_are_refused() {
        // 2²⁴ LONG offsets (64 MiB) claimed by a 26-byte file.
        let e = check(&one_entry(273, 4, 1 << 24, 8))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "t.tif: TIFF tag 273 claims 16777216 values of 4 bytes at byte 8, which ends at byte \
             67108872, but the file has 26 bytes: truncated or corrupt TIFF"
        );
        // Inline values (≤ 4 bytes) and values inside the file pass.
        assert!(check(&one_entry(256, 3, 2, 0xFFFF_FFFF)).is_ok());
        assert!(check(&one_entry(273, 1, 8, 10)).is_ok());
        assert!(check(&one_entry(273, 1, 8, 19)).is_err()); // 19 + 8 = 27 > 26
        // A directory that starts (or whose entries end) beyond the file.
        let mut b = one_entry(256, 3, 1, 0);
        b[4] = 200;
        assert!(check(&b).unwrap_err().to_string().contains("at byte 200"));
        let mut b = one_entry(256, 3, 1, 0);
        b[8] = 3;
        assert!(
            check(&b)
                .unwrap_err()
                .to_string()
                .contains("declares 3 entries")
        );
        // Not a TIFF: left to the crate.
        assert!(check(b"P5 1 1 255\n\0").is_ok());
    }
}
