//! The scene's map frame: when any input places itself by its map registration
//! (`georeferenced = true` on a heightfield or a drape projector), world x and y *are* that
//! map's coordinates (easting and northing in metres for UTM, degrees for geographic systems) and
//! z is height. Every georeferenced input must be in the same coordinate reference system;
//! [`MapFrame::join`] refuses a second one, naming both files.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::georef::{Crs, Georef};
use crate::io::raster::read_georef;
use crate::maps::MapConfig;

/// The CRS of a scene and the first file that set it.
#[derive(Debug, Clone, Default)]
pub struct MapFrame {
    first: Option<(Crs, PathBuf)>,
}

impl MapFrame {
    /// Add an input placed by `georef`, read from `source`.
    pub fn join(&mut self, georef: &Georef, source: &Path) -> Result<()> {
        match &self.first {
            None => {
                self.first = Some((georef.crs, source.to_path_buf()));
                Ok(())
            }
            Some((crs, _)) if *crs == georef.crs => Ok(()),
            Some((crs, first)) => Err(Error::invalid(format!(
                "{} is in {}, but {} is in {}: all georeferenced inputs of a scene must share \
                 one coordinate system (reproject one of them)",
                source.display(),
                georef.crs,
                first.display(),
                crs
            ))),
        }
    }

    /// Add the image of a map whose projector is a georeferenced drape (its `image`, or the
    /// first band's image); other maps are left alone (they are checked in full when the maps
    /// are built).
    pub fn join_map(&mut self, config: &MapConfig, base_dir: &Path) -> Result<()> {
        if !config.projector().is_georeferenced() {
            return Ok(());
        }
        if let Some(image) = config.images().first() {
            let path = base_dir.join(image);
            self.join(&read_georef(&path)?, &path)?;
        }
        Ok(())
    }

    /// The scene's CRS, if any input is georeferenced.
    pub fn crs(&self) -> Option<Crs> {
        self.first.as_ref().map(|(c, _)| *c)
    }
}
