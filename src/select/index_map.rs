//! The index map of a selection: the chosen curve (0-based index into the family) of every
//! pixel, as a 16-bit gray PNG (`.png`) or a one-band ENVI uint16 image (any other name; a
//! `.hdr` name puts the data beside it as `name.img`).
//!
//! The map is encoded completely under a temporary name by [`PendingIndexMap::prepare`] and only
//! renamed onto its name by [`PendingIndexMap::commit`], so a caller can commit it after the cube
//! it belongs to, and a failure of either leaves neither half-written.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::io::envi::{CubeWriter, DataType, EnviHeader, Interleave, header_path_for};
use crate::io::raster::png_write::{PngPixels, encode_png};

/// The largest family an index map can index (16-bit samples).
pub const MAX_INDEXED_CURVES: usize = 1 << 16;

/// Where an index map goes: its data file and, for ENVI, its header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum IndexMapPath {
    Png(PathBuf),
    Envi { data: PathBuf, header: PathBuf },
}

impl IndexMapPath {
    /// The format the name asks for (see the module documentation).
    pub fn for_name(path: &Path) -> Self {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "png" => IndexMapPath::Png(path.to_path_buf()),
            "hdr" => IndexMapPath::Envi {
                data: path.with_extension("img"),
                header: path.to_path_buf(),
            },
            _ => IndexMapPath::Envi {
                data: path.to_path_buf(),
                header: header_path_for(path),
            },
        }
    }
    /// Every file this map writes.
    pub fn files(&self) -> Vec<&Path> {
        match self {
            IndexMapPath::Png(p) => vec![p],
            IndexMapPath::Envi { data, header } => vec![data, header],
        }
    }
}

/// An index map written under temporary names, waiting for [`PendingIndexMap::commit`].
pub enum PendingIndexMap {
    Png(AtomicFile),
    Envi(Box<CubeWriter>),
}

impl PendingIndexMap {
    /// Encode `index` (`width × height`, row-major) for a family of `n_curves` curves.
    pub fn prepare(
        path: &IndexMapPath,
        index: &[u32],
        width: usize,
        height: usize,
        n_curves: usize,
    ) -> Result<Self> {
        let name = path.files()[0].display().to_string();
        if n_curves > MAX_INDEXED_CURVES {
            return Err(Error::invalid(format!(
                "{name}: the family has {n_curves} curves, but an index map holds 16-bit indices \
                 (at most {MAX_INDEXED_CURVES} curves)"
            )));
        }
        if index.len() != width * height {
            return Err(Error::invalid(format!(
                "{name}: {} indices for a {width}×{height} map",
                index.len()
            )));
        }
        let samples: Vec<u16> = index.iter().map(|&i| i as u16).collect();
        match path {
            IndexMapPath::Png(p) => {
                let mut file = AtomicFile::create(p)?;
                encode_png(file.writer(), p, width, height, PngPixels::Gray16(&samples))?;
                Ok(PendingIndexMap::Png(file))
            }
            IndexMapPath::Envi { data, .. } => {
                let mut h = EnviHeader::new(width, height, 1, DataType::U16, Interleave::Bsq);
                h.band_names = Some(vec!["curve index".into()]);
                h.description = Some(format!(
                    "mottle select index map: the chosen curve of every pixel, 0-based, into a \
                     family of {n_curves} curves"
                ));
                let mut w = CubeWriter::create(data, h)?;
                let bytes: Vec<u8> = samples.iter().flat_map(|s| s.to_le_bytes()).collect();
                w.write_encoded_lines(&bytes, height)?;
                Ok(PendingIndexMap::Envi(Box::new(w)))
            }
        }
    }

    /// Rename the finished map onto its name.
    pub fn commit(self) -> Result<()> {
        match self {
            PendingIndexMap::Png(f) => f.commit(),
            PendingIndexMap::Envi(w) => w.finish(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_choose_the_format() {
        assert_eq!(
            IndexMapPath::for_name(Path::new("a/i.png")),
            IndexMapPath::Png("a/i.png".into())
        );
        assert_eq!(
            IndexMapPath::for_name(Path::new("i.hdr")),
            IndexMapPath::Envi {
                data: "i.img".into(),
                header: "i.hdr".into()
            }
        );
        assert_eq!(
            IndexMapPath::for_name(Path::new("i.raw")),
            IndexMapPath::Envi {
                data: "i.raw".into(),
                header: "i.hdr".into()
            }
        );
    }

    #[test]
    fn too_many_curves_for_16_bits_is_refused_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let p = IndexMapPath::for_name(&dir.path().join("i.png"));
        let e = PendingIndexMap::prepare(&p, &[0; 4], 2, 2, 70_000)
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("70000 curves") && e.contains("at most 65536"),
            "{e}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn an_uncommitted_map_leaves_nothing_and_a_committed_one_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let p = IndexMapPath::for_name(&dir.path().join("i.hdr"));
        drop(PendingIndexMap::prepare(&p, &[0, 1, 2, 65535], 2, 2, 65536).unwrap());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        PendingIndexMap::prepare(&p, &[0, 1, 2, 65535], 2, 2, 65536)
            .unwrap()
            .commit()
            .unwrap();
        let bytes = std::fs::read(dir.path().join("i.img")).unwrap();
        assert_eq!(bytes, [0, 0, 1, 0, 2, 0, 255, 255]);
        let h = EnviHeader::read(&dir.path().join("i.hdr")).unwrap();
        assert_eq!(
            (h.samples, h.lines, h.bands, h.data_type),
            (2, 2, 1, DataType::U16)
        );
    }
}
