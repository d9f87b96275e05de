//! Reading a text file whole, with a message that names the line and byte offset of the first
//! byte that is not UTF-8 (the standard library's `read_to_string` names neither).

use std::path::Path;

use crate::error::{Error, Result};

/// Read `path` as UTF-8 text.
///
/// A file that is not UTF-8 (a Latin-1 export, a binary file read by mistake) is refused with
/// its 1-based line, the byte offset of the first invalid byte in the file and that byte.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        Error::parse(path, Some(line_of(bytes, at)), not_utf8(bytes, at))
    })
}

/// 1-based line of byte offset `at`.
fn line_of(bytes: &[u8], at: usize) -> usize {
    bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1
}

fn not_utf8(bytes: &[u8], at: usize) -> String {
    format!(
        "byte 0x{:02X} at byte offset {at} is not valid UTF-8: expected a UTF-8 text file \
         (re-save it as UTF-8; Latin-1 'é' is 0xE9, for example)",
        bytes[at]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_line_and_offset_of_the_first_invalid_byte() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("latin1.csv");
        std::fs::write(&p, b"wavelength,soil\n0.4,0.1\n0.5,caf\xe9\n").unwrap();
        let e = read_text(&p).unwrap_err().to_string();
        assert!(
            e.ends_with(
                "latin1.csv:3: byte 0xE9 at byte offset 31 is not valid UTF-8: expected a \
                         UTF-8 text file (re-save it as UTF-8; Latin-1 'é' is 0xE9, for example)"
            ),
            "{e}"
        );
        std::fs::write(&p, "λ,ρ\n").unwrap();
        assert_eq!(read_text(&p).unwrap(), "λ,ρ\n");
    }
}
