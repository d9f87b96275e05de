//! Map registration of rasters and cubes: where a north-up image lies in a map coordinate
//! reference system (CRS), read from GeoTIFF geokeys or an ENVI `map info`, and written back into
//! ENVI headers (`map info`, `coordinate system string`).
//!
//! The model is the one GDAL and rasterio call an affine geotransform, restricted to north-up
//! images (docs/theory.md eq. 30): the map coordinates of the *corner* of texel (col, row) are
//!
//! ```text
//! x = x₀ + col · Δx,     y = y₀ − row · Δy,      Δx, Δy > 0,
//! ```
//!
//! so the texel's centre is at col + ½, row + ½. A rotated or sheared transform is refused: the
//! drape projector and the orthographic camera's map output are axis-aligned.
//!
//! A CRS is kept as its EPSG code. mottle describes the systems of almost every remote-sensing
//! product it is likely to meet — geographic WGS 84 and NAD83, and their UTM zones — as ENVI
//! `map info` and OGC WKT (see [`Crs`]); a file in another system is refused with a message that
//! says how to reproject it, rather than written with a registration GDAL would misread.

mod envi;
mod geotiff;
mod wkt;

pub use envi::{format_map_info, parse_map_info};
pub use geotiff::read_geokeys;

use std::fmt;

use crate::error::{Error, Result};

/// A north-up affine geotransform (docs/theory.md eq. 30).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoTransform {
    /// Map x, y of the upper-left corner of texel (0, 0).
    pub origin: [f64; 2],
    /// Texel size along x (columns) and y (rows, southwards), both > 0, in CRS units.
    pub pixel_size: [f64; 2],
}

impl GeoTransform {
    /// A transform from its upper-left corner and texel size; both must be finite and the
    /// sizes positive.
    pub fn new(origin: [f64; 2], pixel_size: [f64; 2], what: &str) -> Result<GeoTransform> {
        if !(origin.iter().all(|v| v.is_finite())) {
            return Err(Error::invalid(format!(
                "{what}: map origin ({}, {}) is not finite",
                origin[0], origin[1]
            )));
        }
        if !(pixel_size.iter().all(|v| v.is_finite() && *v > 0.0)) {
            return Err(Error::invalid(format!(
                "{what}: texel size {} × {}: expected finite positive sizes (a north-up image)",
                pixel_size[0], pixel_size[1]
            )));
        }
        Ok(GeoTransform { origin, pixel_size })
    }

    /// Map coordinates of the centre of texel (col, row).
    pub fn texel_centre(&self, col: f64, row: f64) -> [f64; 2] {
        [
            self.origin[0] + (col + 0.5) * self.pixel_size[0],
            self.origin[1] - (row + 0.5) * self.pixel_size[1],
        ]
    }

    /// The six GDAL geotransform coefficients `(x₀, Δx, 0, y₀, 0, −Δy)`.
    pub fn gdal(&self) -> [f64; 6] {
        [
            self.origin[0],
            self.pixel_size[0],
            0.0,
            self.origin[1],
            0.0,
            -self.pixel_size[1],
        ]
    }
}

/// A geodetic datum mottle can name in ENVI headers and WKT.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Datum {
    Wgs84,
    Nad83,
}

/// A coordinate reference system, identified by its EPSG code.
///
/// Described systems: EPSG 4326 (WGS 84 geographic), 4269 (NAD83 geographic), 32601–32660 and
/// 32701–32760 (WGS 84 / UTM zones north and south), 26901–26923 (NAD83 / UTM zones north).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crs {
    Geographic(Datum),
    /// Universal Transverse Mercator: zone 1–60, hemisphere.
    Utm {
        datum: Datum,
        zone: u8,
        north: bool,
    },
}

impl Crs {
    /// The CRS of an EPSG code, or an error naming `what` and the code.
    pub fn from_epsg(code: u32, what: &str) -> Result<Crs> {
        let crs = match code {
            4326 => Some(Crs::Geographic(Datum::Wgs84)),
            4269 => Some(Crs::Geographic(Datum::Nad83)),
            32601..=32660 => Some(Crs::Utm {
                datum: Datum::Wgs84,
                zone: (code - 32600) as u8,
                north: true,
            }),
            32701..=32760 => Some(Crs::Utm {
                datum: Datum::Wgs84,
                zone: (code - 32700) as u8,
                north: false,
            }),
            26901..=26923 => Some(Crs::Utm {
                datum: Datum::Nad83,
                zone: (code - 26900) as u8,
                north: true,
            }),
            _ => None,
        };
        crs.ok_or_else(|| {
            Error::invalid(format!(
                "{what}: EPSG:{code} is not a coordinate system mottle can describe: expected \
                 WGS 84 or NAD83, geographic (EPSG 4326, 4269) or UTM (EPSG 32601–32660, \
                 32701–32760, 26901–26923); reproject the file first (e.g. `gdalwarp -t_srs \
                 EPSG:326NN`)"
            ))
        })
    }

    /// The EPSG code.
    pub fn epsg(&self) -> u32 {
        match *self {
            Crs::Geographic(Datum::Wgs84) => 4326,
            Crs::Geographic(Datum::Nad83) => 4269,
            Crs::Utm {
                datum: Datum::Wgs84,
                zone,
                north,
            } => (if north { 32600 } else { 32700 }) + zone as u32,
            Crs::Utm {
                datum: Datum::Nad83,
                zone,
                ..
            } => 26900 + zone as u32,
        }
    }

    /// Whether coordinates are degrees (geographic) rather than metres.
    pub fn is_geographic(&self) -> bool {
        matches!(self, Crs::Geographic(_))
    }

    /// OGC WKT 1 of the system, with EPSG authority codes (what GDAL reads from an ENVI
    /// `coordinate system string`).
    pub fn wkt(&self) -> String {
        wkt::wkt(*self)
    }
}

impl fmt::Display for Crs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let datum = |d: Datum| match d {
            Datum::Wgs84 => "WGS 84",
            Datum::Nad83 => "NAD83",
        };
        match *self {
            Crs::Geographic(d) => write!(f, "EPSG:{} ({})", self.epsg(), datum(d)),
            Crs::Utm {
                datum: d,
                zone,
                north,
            } => write!(
                f,
                "EPSG:{} ({} / UTM zone {zone}{})",
                self.epsg(),
                datum(d),
                if north { "N" } else { "S" }
            ),
        }
    }
}

/// Where a raster lies on the map: its transform and its CRS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Georef {
    pub transform: GeoTransform,
    pub crs: Crs,
}

impl Georef {
    /// The registration of the sub-image whose upper-left texel is (col, row) of this one.
    pub fn window(&self, col: u32, row: u32) -> Georef {
        let t = &self.transform;
        Georef {
            transform: GeoTransform {
                origin: [
                    t.origin[0] + col as f64 * t.pixel_size[0],
                    t.origin[1] - row as f64 * t.pixel_size[1],
                ],
                pixel_size: t.pixel_size,
            },
            crs: self.crs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epsg_codes_round_trip() {
        for code in [4326, 4269, 32601, 32633, 32660, 32701, 32755, 26910, 26923] {
            assert_eq!(Crs::from_epsg(code, "t").unwrap().epsg(), code);
        }
        for code in [3857, 32600, 32661, 26924, 2154] {
            let e = Crs::from_epsg(code, "dem.tif").unwrap_err().to_string();
            assert!(
                e.contains(&format!("EPSG:{code}")) && e.contains("dem.tif"),
                "{e}"
            );
        }
    }

    #[test]
    fn texel_centres_are_half_a_texel_in() {
        let t = GeoTransform::new([500000.0, 4200000.0], [30.0, 10.0], "t").unwrap();
        assert_eq!(t.texel_centre(0.0, 0.0), [500015.0, 4199995.0]);
        assert_eq!(t.texel_centre(2.0, 3.0), [500075.0, 4199965.0]);
        assert_eq!(t.gdal(), [500000.0, 30.0, 0.0, 4200000.0, 0.0, -10.0]);
        assert!(GeoTransform::new([0.0, 0.0], [1.0, -1.0], "t").is_err());
    }
}
