//! One TIFF image file directory (IFD) and its out-of-line values, encoded for classic TIFF
//! (TIFF 6.0 §2: 12-byte entries, 32-bit offsets) or BigTIFF (20-byte entries, 64-bit offsets),
//! little endian.
//!
//! The block is laid out as the entries (sorted by tag, as the specification requires), the
//! offset of the next IFD (0: there is none), then every value too large to sit in its entry
//! (4 bytes classic, 8 BigTIFF), each at an even offset. Its length depends only on the tags,
//! their types and counts — not on their values — so a writer can size it, place the image data
//! after it, and encode it again with the data's offsets ([`Ifd::len`]).

/// TIFF field types mottle writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    Ascii = 2,
    Short = 3,
    Long = 4,
    Double = 12,
    Long8 = 16,
}

impl FieldType {
    fn size(self) -> usize {
        match self {
            FieldType::Ascii => 1,
            FieldType::Short => 2,
            FieldType::Long => 4,
            FieldType::Double | FieldType::Long8 => 8,
        }
    }
}

/// One entry: its tag, type, value count and the values' little-endian bytes.
#[derive(Debug, Clone)]
struct Entry {
    tag: u16,
    kind: FieldType,
    count: u64,
    bytes: Vec<u8>,
}

/// The entries of one IFD.
#[derive(Debug, Clone, Default)]
pub struct Ifd {
    entries: Vec<Entry>,
}

impl Ifd {
    pub fn shorts(&mut self, tag: u16, values: &[u16]) {
        self.push(
            tag,
            FieldType::Short,
            values.len(),
            values.iter().flat_map(|v| v.to_le_bytes()),
        );
    }

    pub fn longs(&mut self, tag: u16, values: &[u32]) {
        self.push(
            tag,
            FieldType::Long,
            values.len(),
            values.iter().flat_map(|v| v.to_le_bytes()),
        );
    }

    pub fn long8s(&mut self, tag: u16, values: &[u64]) {
        self.push(
            tag,
            FieldType::Long8,
            values.len(),
            values.iter().flat_map(|v| v.to_le_bytes()),
        );
    }

    /// Offsets or byte counts: LONG in classic TIFF (each must fit 32 bits), LONG8 in BigTIFF.
    pub fn offsets(&mut self, tag: u16, values: &[u64], bigtiff: bool) {
        if bigtiff {
            self.long8s(tag, values);
        } else {
            let v: Vec<u32> = values
                .iter()
                .map(|&v| u32::try_from(v).expect("classic TIFF offsets are checked to fit"))
                .collect();
            self.longs(tag, &v);
        }
    }

    pub fn doubles(&mut self, tag: u16, values: &[f64]) {
        self.push(
            tag,
            FieldType::Double,
            values.len(),
            values.iter().flat_map(|v| v.to_le_bytes()),
        );
    }

    /// ASCII text, NUL-terminated as the specification requires (the count includes the NUL).
    pub fn ascii(&mut self, tag: u16, text: &str) {
        let bytes: Vec<u8> = text.bytes().filter(|&b| b != 0).chain([0]).collect();
        self.push(tag, FieldType::Ascii, bytes.len(), bytes);
    }

    fn push(
        &mut self,
        tag: u16,
        kind: FieldType,
        count: usize,
        bytes: impl IntoIterator<Item = u8>,
    ) {
        let bytes: Vec<u8> = bytes.into_iter().collect();
        debug_assert_eq!(bytes.len(), count * kind.size());
        self.entries.retain(|e| e.tag != tag);
        self.entries.push(Entry {
            tag,
            kind,
            count: count as u64,
            bytes,
        });
        self.entries.sort_by_key(|e| e.tag);
    }

    /// Bytes of the encoded block (entries, next-IFD offset, out-of-line values).
    pub fn len(&self, bigtiff: bool) -> u64 {
        let (count_bytes, entry_bytes, next_bytes, inline) = shape(bigtiff);
        let mut n = (count_bytes + self.entries.len() * entry_bytes + next_bytes) as u64;
        for e in &self.entries {
            if e.bytes.len() > inline {
                n += e.bytes.len().next_multiple_of(2) as u64;
            }
        }
        n
    }

    /// The block as it sits in the file at byte `at` (even), with no next IFD.
    pub fn encode(&self, at: u64, bigtiff: bool) -> Vec<u8> {
        debug_assert!(at.is_multiple_of(2), "an IFD starts on a word boundary");
        let (count_bytes, entry_bytes, next_bytes, inline) = shape(bigtiff);
        let mut out = Vec::with_capacity(self.len(bigtiff) as usize);
        let mut extra: Vec<u8> = Vec::new();
        let extra_at = at + (count_bytes + self.entries.len() * entry_bytes + next_bytes) as u64;
        if bigtiff {
            out.extend((self.entries.len() as u64).to_le_bytes());
        } else {
            out.extend((self.entries.len() as u16).to_le_bytes());
        }
        for e in &self.entries {
            out.extend(e.tag.to_le_bytes());
            out.extend((e.kind as u16).to_le_bytes());
            let mut field = vec![0u8; inline];
            if e.bytes.len() <= inline {
                field[..e.bytes.len()].copy_from_slice(&e.bytes);
            } else {
                let offset = extra_at + extra.len() as u64;
                field[..inline].copy_from_slice(&offset.to_le_bytes()[..inline]);
                extra.extend(&e.bytes);
                if extra.len() % 2 == 1 {
                    extra.push(0);
                }
            }
            if bigtiff {
                out.extend(e.count.to_le_bytes());
            } else {
                out.extend((e.count as u32).to_le_bytes());
            }
            out.extend(field);
        }
        out.extend(std::iter::repeat_n(0u8, next_bytes)); // no next IFD
        out.extend(extra);
        debug_assert_eq!(out.len() as u64, self.len(bigtiff));
        out
    }
}

/// (entry-count bytes, entry bytes, next-offset bytes, inline value bytes).
fn shape(bigtiff: bool) -> (usize, usize, usize, usize) {
    if bigtiff {
        (8, 20, 8, 8)
    } else {
        (2, 12, 4, 4)
    }
}

/// The file header: byte order `II`, the version (42 classic, 43 BigTIFF) and the offset of the
/// first IFD.
pub fn file_header(first_ifd: u64, bigtiff: bool) -> Vec<u8> {
    let mut h = b"II".to_vec();
    if bigtiff {
        h.extend(43u16.to_le_bytes());
        h.extend(8u16.to_le_bytes()); // offset size
        h.extend(0u16.to_le_bytes());
        h.extend(first_ifd.to_le_bytes());
    } else {
        h.extend(42u16.to_le_bytes());
        h.extend(
            u32::try_from(first_ifd)
                .expect("checked to fit")
                .to_le_bytes(),
        );
    }
    h
}

/// Bytes of [`file_header`].
pub fn header_len(bigtiff: bool) -> u64 {
    if bigtiff { 16 } else { 8 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_sorted_and_long_values_go_out_of_line() {
        let mut ifd = Ifd::default();
        ifd.shorts(259, &[8]);
        ifd.shorts(256, &[3]);
        ifd.ascii(42113, "-9999");
        let b = ifd.encode(8, false);
        assert_eq!(b.len() as u64, ifd.len(false));
        assert_eq!(u16::from_le_bytes([b[0], b[1]]), 3);
        let tag = |i: usize| u16::from_le_bytes([b[2 + 12 * i], b[3 + 12 * i]]);
        assert_eq!([tag(0), tag(1), tag(2)], [256, 259, 42113]);
        // "-9999\0" is 6 bytes: out of line, right after the next-IFD offset, at 8 + 2 + 36 + 4.
        let e = 2 + 12 * 2;
        assert_eq!(u32::from_le_bytes(b[e + 4..e + 8].try_into().unwrap()), 6);
        assert_eq!(u32::from_le_bytes(b[e + 8..e + 12].try_into().unwrap()), 50);
        assert_eq!(&b[42..48], b"-9999\0");
        // In BigTIFF the 6 bytes fit the entry.
        assert_eq!(ifd.len(true), 8 + 3 * 20 + 8);
    }
}
