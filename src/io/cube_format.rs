//! The file format of an image cube or label image mottle writes: ENVI (a raw data file and its
//! `.hdr`), GeoTIFF, or Cloud-Optimized GeoTIFF (see [`geotiff`](super::geotiff)).

use std::fmt;

use super::geotiff::TiffLayout;

/// `--format envi|geotiff|cog`, `[output] format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CubeFormat {
    #[default]
    Envi,
    GeoTiff,
    Cog,
}

impl CubeFormat {
    pub const ALL: [CubeFormat; 3] = [CubeFormat::Envi, CubeFormat::GeoTiff, CubeFormat::Cog];

    pub fn name(self) -> &'static str {
        match self {
            CubeFormat::Envi => "envi",
            CubeFormat::GeoTiff => "geotiff",
            CubeFormat::Cog => "cog",
        }
    }

    /// The format of a name (case-insensitive), or `None`.
    pub fn parse(s: &str) -> Option<CubeFormat> {
        Self::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s.trim()))
    }

    /// The GeoTIFF layout, `None` for ENVI.
    pub fn tiff_layout(self) -> Option<TiffLayout> {
        match self {
            CubeFormat::Envi => None,
            CubeFormat::GeoTiff => Some(TiffLayout::Streamed),
            CubeFormat::Cog => Some(TiffLayout::CloudOptimized),
        }
    }
}

impl fmt::Display for CubeFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for CubeFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        CubeFormat::parse(s).ok_or_else(|| format!("format '{s}': expected envi, geotiff or cog"))
    }
}
