//! An ENVI cube opened by memory-mapping its data file: the viewer reads one pixel's spectrum or
//! one band's image straight from the mapping, so a cube of any size opens at once and only the
//! pages a request touches are read (the page cache holds them, not the process's heap).
//!
//! The header is read with the project's ENVI reader ([`EnviHeader::read`]) and the data file's
//! size is checked against it before mapping, so a hostile header cannot make a read run past
//! the file.

use std::path::{Path, PathBuf};

use memmap2::Mmap;

use crate::error::{Error, Result};
use crate::io::envi::{DataType, EnviHeader, Interleave, check_data_size, locate_envi_files};

/// One memory-mapped ENVI image (any interleave, data type or byte order mottle reads).
pub struct MappedCube {
    header: EnviHeader,
    header_path: PathBuf,
    data_path: PathBuf,
    wavelengths_um: Option<Vec<f64>>,
    map: Mmap,
}

impl MappedCube {
    /// Open the cube of header `header_path` (its data file is found as [`locate_envi_files`]
    /// finds it) and map its data read-only.
    pub fn open(header_path: &Path) -> Result<MappedCube> {
        let (header_path, data_path) = locate_envi_files(header_path)?;
        let header = EnviHeader::read(&header_path)?;
        check_data_size(&header, &header_path, &data_path)?;
        let wavelengths_um = header.wavelengths_um()?;
        let file = std::fs::File::open(&data_path).map_err(|e| Error::io(&data_path, e))?;
        // SAFETY: the mapping is read-only and private to this process. Another process may
        // truncate the file while it is mapped (reads would then fault); mottle's writers never
        // do (they write a temporary file and rename it over the old one, which leaves this
        // mapping on the old, intact inode).
        let map = unsafe { Mmap::map(&file) }.map_err(|e| Error::io(&data_path, e))?;
        Ok(MappedCube {
            header,
            header_path,
            data_path,
            wavelengths_um,
            map,
        })
    }

    pub fn header(&self) -> &EnviHeader {
        &self.header
    }
    pub fn header_path(&self) -> &Path {
        &self.header_path
    }
    pub fn data_path(&self) -> &Path {
        &self.data_path
    }
    /// Columns (ENVI `samples`).
    pub fn width(&self) -> usize {
        self.header.samples
    }
    /// Rows (ENVI `lines`).
    pub fn height(&self) -> usize {
        self.header.lines
    }
    pub fn bands(&self) -> usize {
        self.header.bands
    }
    /// Band centres in µm, when the header has `wavelength`.
    pub fn wavelengths_um(&self) -> Option<&[f64]> {
        self.wavelengths_um.as_deref()
    }

    /// Index (in samples, not bytes) of `(band, col, row)` in the data file.
    fn index(&self, band: usize, col: usize, row: usize) -> usize {
        let (s, l, b) = (self.header.samples, self.header.lines, self.header.bands);
        match self.header.interleave {
            Interleave::Bsq => (band * l + row) * s + col,
            Interleave::Bil => (row * b + band) * s + col,
            Interleave::Bip => (row * s + col) * b + band,
        }
    }

    /// The sample at element index `i`, decoded to f64 (exact for every ENVI type mottle reads).
    fn sample(&self, i: usize) -> f64 {
        let size = self.header.data_type.size();
        let at = self.header.header_offset + i * size;
        decode(
            &self.map[at..at + size],
            self.header.data_type,
            self.header.byte_order,
        )
    }

    /// Every band's value at pixel `(col, row)`; `None` outside the image.
    pub fn spectrum(&self, col: usize, row: usize) -> Option<Vec<f64>> {
        if col >= self.width() || row >= self.height() {
            return None;
        }
        let v = (0..self.bands())
            .map(|k| self.sample(self.index(k, col, row)))
            .collect();
        self.release_pages();
        Some(v)
    }

    /// Drop this process's mapping of the pages read so far (they stay in the page cache), so
    /// the viewer's resident memory stays that of one request however many bands were served.
    fn release_pages(&self) {
        // SAFETY: the mapping is read-only and private and never written, so its pages are
        // exactly the file's: after MADV_DONTNEED the next read faults the same bytes back in.
        // No reference into the mapping outlives the calls that read it.
        let _ = unsafe {
            self.map
                .unchecked_advise(memmap2::UncheckedAdvice::DontNeed)
        };
    }

    /// The whole image of band `band`, row-major, top row first; `None` for a band out of range.
    /// Rows of BSQ and BIL files are contiguous and decoded a row at a time.
    pub fn band_image(&self, band: usize) -> Option<Vec<f32>> {
        if band >= self.bands() {
            return None;
        }
        let (w, h) = (self.width(), self.height());
        let mut out = Vec::with_capacity(w * h);
        let size = self.header.data_type.size();
        let (dt, bo) = (self.header.data_type, self.header.byte_order);
        for row in 0..h {
            match self.header.interleave {
                Interleave::Bsq | Interleave::Bil => {
                    let at = self.header.header_offset + self.index(band, 0, row) * size;
                    let bytes = &self.map[at..at + w * size];
                    out.extend(bytes.chunks_exact(size).map(|c| decode(c, dt, bo) as f32));
                }
                Interleave::Bip => {
                    out.extend((0..w).map(|col| self.sample(self.index(band, col, row)) as f32))
                }
            }
        }
        self.release_pages();
        Some(out)
    }
}

/// Decode one sample of type `dt` in byte order `byte_order` (0 little, 1 big endian).
fn decode(bytes: &[u8], dt: DataType, byte_order: u8) -> f64 {
    macro_rules! num {
        ($t:ty) => {{
            let a = bytes.try_into().expect("sample slice has the type's size");
            if byte_order == 0 {
                <$t>::from_le_bytes(a) as f64
            } else {
                <$t>::from_be_bytes(a) as f64
            }
        }};
    }
    match dt {
        DataType::U8 => bytes[0] as f64,
        DataType::I16 => num!(i16),
        DataType::U16 => num!(u16),
        DataType::F32 => num!(f32),
        DataType::F64 => num!(f64),
    }
}
