//! Shared by the ENVI targets: split an input at its first NUL into header text and data bytes
//! and write them as `fuzz.hdr` + `fuzz.<ext>` in one temporary folder per process (in
//! /dev/shm when it exists, to keep the file system out of the way).

use std::path::PathBuf;
use std::sync::OnceLock;

static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();

/// Write the pair; returns (header path, data path).
pub fn write_pair(data: &[u8], ext: &str) -> (PathBuf, PathBuf) {
    let dir = DIR.get_or_init(|| {
        let shm = std::path::Path::new("/dev/shm");
        if shm.is_dir() {
            tempfile::tempdir_in(shm)
        } else {
            tempfile::tempdir()
        }
        .expect("temporary folder")
    });
    let (header, body) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let hdr = dir.path().join("fuzz.hdr");
    let dat = dir.path().join(format!("fuzz.{ext}"));
    std::fs::write(&hdr, header).expect("write header");
    std::fs::write(&dat, body).expect("write data");
    (hdr, dat)
}
