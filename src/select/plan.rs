//! Where a selection goes and in which order it is written: [`SelectPlan`] turns `mottle
//! select`'s output names into the cube's data file, header and interleave and the index map's
//! files, refuses names that would collide before any work is done, and writes the cube and the
//! index map so that a failure of either leaves neither half-written: the index map is encoded
//! first under a temporary name (it is small), the cube is streamed, and the index map is
//! renamed onto its name only after the cube is complete.

use std::path::{Path, PathBuf};

use super::cube::{cube_header, write_selection_cube, write_selection_tiff};
use super::index_map::{IndexMapPath, PendingIndexMap};
use crate::error::{Error, Result};
use crate::io::cube_format::CubeFormat;
use crate::io::envi::{CubeWriter, Interleave, header_path_for};
use crate::io::geotiff::GeoTiffWriter;
use crate::spectral::CurveFamily;

/// The files of a selection: the cube (ENVI data and header, or one GeoTIFF) and, if asked,
/// the index map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SelectPlan {
    data: PathBuf,
    /// The ENVI header (`None` for a GeoTIFF).
    header: Option<PathBuf>,
    interleave: Interleave,
    format: CubeFormat,
    index_map: Option<IndexMapPath>,
}

impl SelectPlan {
    /// The plan for the cube name `output` (`name.bil`/`.bsq`/`.bip`: that interleave;
    /// `name.hdr`: the data beside it; no extension: `name.bil`; any other name: the data file,
    /// its header `name.hdr`), the interleave asked for (default: the extension's, else BIL),
    /// and the index map's name (a 16-bit PNG for `.png`, else one-band ENVI uint16).
    ///
    /// `format` (default: GeoTIFF for a `.tif`/`.tiff` name, else ENVI) `geotiff` or `cog`
    /// writes one file, `name.tif` for a name without extension.
    ///
    /// Usage errors: an interleave that contradicts the extension, an index map that would
    /// write one of the cube's files, an ENVI name for a GeoTIFF (or the reverse), an
    /// interleave asked of a GeoTIFF (it is band-interleaved).
    pub fn new(
        output: &Path,
        interleave: Option<Interleave>,
        index_map: Option<&Path>,
        format: Option<CubeFormat>,
    ) -> Result<Self> {
        let ext = output
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let tiff_name = ext == "tif" || ext == "tiff";
        let format = format.unwrap_or(if tiff_name {
            CubeFormat::GeoTiff
        } else {
            CubeFormat::Envi
        });
        let (data, header, interleave) = if format == CubeFormat::Envi {
            if tiff_name {
                return Err(Error::usage(format!(
                    "-o {} names a GeoTIFF but --format is envi: name the cube .bil, .bsq or .bip",
                    output.display()
                )));
            }
            let (data, interleave) = cube_paths(output, interleave)?;
            let header = header_path_for(&data);
            (data, Some(header), interleave)
        } else {
            if let Some(il) = interleave {
                return Err(Error::usage(format!(
                    "--interleave {} applies to ENVI cubes: a GeoTIFF ({format}) is \
                     band-interleaved",
                    il.name()
                )));
            }
            if Interleave::parse(&ext).is_some() || ext == "hdr" {
                return Err(Error::usage(format!(
                    "-o {} names an ENVI cube but --format is {format}: name it .tif",
                    output.display()
                )));
            }
            let data = if ext.is_empty() {
                output.with_extension("tif")
            } else {
                output.to_path_buf()
            };
            (data, None, Interleave::Bsq)
        };
        let index_path = index_map.map(IndexMapPath::for_name);
        if let (Some(name), Some(ip)) = (index_map, &index_path)
            && let Some(clash) = ip
                .files()
                .into_iter()
                .find(|f| *f == data || header.as_deref() == Some(*f))
        {
            return Err(Error::usage(format!(
                "--index-map {} would write {}, which the cube {} also writes: choose another name",
                name.display(),
                clash.display(),
                data.display()
            )));
        }
        Ok(SelectPlan {
            data,
            header,
            interleave,
            format,
            index_map: index_path,
        })
    }

    /// The cube's data file.
    pub fn data_path(&self) -> &Path {
        &self.data
    }
    /// The cube's ENVI header (`None` for a GeoTIFF).
    pub fn header_path(&self) -> Option<&Path> {
        self.header.as_deref()
    }
    /// The cube's interleave (a GeoTIFF's is band by band, as BSQ).
    pub fn interleave(&self) -> Interleave {
        self.interleave
    }
    /// The cube's file format.
    pub fn format(&self) -> CubeFormat {
        self.format
    }
    /// The index map's files, if one is written.
    pub fn index_map(&self) -> Option<&IndexMapPath> {
        self.index_map.as_ref()
    }

    /// Write the `width × height` cube whose pixel p is curve `index[p]` of `family` (header
    /// `description` as given), then the index map: prepared before the cube, committed after
    /// it. `progress(n)` is called with the lines of the cube written.
    pub fn write(
        &self,
        family: &CurveFamily,
        width: usize,
        height: usize,
        index: &[u32],
        description: String,
        progress: impl FnMut(usize),
    ) -> Result<()> {
        let pending = match &self.index_map {
            Some(p) => Some(PendingIndexMap::prepare(
                p,
                index,
                width,
                height,
                family.n_curves(),
            )?),
            None => None,
        };
        let mut header = cube_header(family, width, height, self.interleave);
        header.description = Some(description);
        match self.format.tiff_layout() {
            None => {
                let cube = CubeWriter::create(&self.data, header)?;
                write_selection_cube(cube, family, index, progress)?;
            }
            Some(layout) => {
                let tiff = GeoTiffWriter::create(&self.data, &header, layout)?;
                write_selection_tiff(tiff, family, index, progress)?;
            }
        }
        if let Some(p) = pending {
            p.commit()?;
        }
        Ok(())
    }
}

/// The cube's data file and interleave from its name and the interleave asked for (see
/// [`SelectPlan::new`]).
fn cube_paths(output: &Path, asked: Option<Interleave>) -> Result<(PathBuf, Interleave)> {
    let ext = output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext == "hdr" {
        let il = asked.unwrap_or_default();
        return Ok((output.with_extension(il.name()), il));
    }
    match Interleave::parse(&ext) {
        Some(from_ext) => match asked {
            Some(il) if il != from_ext => Err(Error::usage(format!(
                "-o {} asks for {} but --interleave is {}: make them agree",
                output.display(),
                from_ext.name(),
                il.name()
            ))),
            _ => Ok((output.to_path_buf(), from_ext)),
        },
        None if ext.is_empty() => {
            let il = asked.unwrap_or_default();
            Ok((output.with_extension(il.name()), il))
        }
        None => Ok((output.to_path_buf(), asked.unwrap_or_default())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_paths_follow_the_extension() {
        let p =
            |s: &str, il| cube_paths(Path::new(s), il).map(|(d, i)| (d.display().to_string(), i));
        assert_eq!(p("c.bil", None).unwrap(), ("c.bil".into(), Interleave::Bil));
        assert_eq!(p("c.bsq", None).unwrap(), ("c.bsq".into(), Interleave::Bsq));
        assert_eq!(
            p("c.hdr", Some(Interleave::Bip)).unwrap(),
            ("c.bip".into(), Interleave::Bip)
        );
        assert_eq!(p("c", None).unwrap(), ("c.bil".into(), Interleave::Bil));
        assert_eq!(
            p("c.img", Some(Interleave::Bsq)).unwrap(),
            ("c.img".into(), Interleave::Bsq)
        );
        assert!(
            p("c.bil", Some(Interleave::Bsq))
                .unwrap_err()
                .to_string()
                .contains("make them agree")
        );
    }

    #[test]
    fn an_index_map_may_not_write_a_file_of_the_cube() {
        let plan = SelectPlan::new(Path::new("c.img"), None, Some(Path::new("c.hdr")), None);
        let e = plan.unwrap_err().to_string();
        assert!(
            e.contains("--index-map c.hdr would write c.img, which the cube c.img also writes"),
            "{e}"
        );
        let plan =
            SelectPlan::new(Path::new("c.bil"), None, Some(Path::new("i.png")), None).unwrap();
        assert_eq!(plan.header_path(), Some(Path::new("c.hdr")));
        assert_eq!(
            plan.index_map(),
            Some(&IndexMapPath::Png(PathBuf::from("i.png")))
        );
    }

    #[test]
    fn a_geotiff_is_one_file_named_tif() {
        let plan = |o: &str, il, f| SelectPlan::new(Path::new(o), il, None, f);
        let p = plan("c.tif", None, None).unwrap();
        assert_eq!((p.data_path(), p.header_path()), (Path::new("c.tif"), None));
        assert_eq!(p.format(), CubeFormat::GeoTiff);
        let p = plan("c", None, Some(CubeFormat::Cog)).unwrap();
        assert_eq!(p.data_path(), Path::new("c.tif"));
        let e = |r: Result<SelectPlan>| r.unwrap_err().to_string();
        assert!(e(plan("c.bil", None, Some(CubeFormat::GeoTiff))).contains("name it .tif"));
        assert!(e(plan("c.tif", None, Some(CubeFormat::Envi))).contains("names a GeoTIFF"));
        assert!(e(plan("c.tif", Some(Interleave::Bip), None)).contains("band-interleaved"));
    }
}
