//! GeoTIFF geokeys (OGC GeoTIFF 1.1): the raster-to-model transform from `ModelPixelScale` +
//! `ModelTiepoint` or from `ModelTransformation`, and the CRS from the `GeoKeyDirectory`.
//!
//! * `GTRasterTypeGeoKey` (1025) = 1, *PixelIsArea* (the default): raster point (0, 0) is the
//!   upper-left corner of the first pixel. = 2, *PixelIsPoint*: raster point (0, 0) is that
//!   pixel's centre, so the corner lies half a pixel up and left (what GDAL does too).
//! * `GTModelTypeGeoKey` (1024) = 1 projected, read `ProjectedCSTypeGeoKey` (3072); = 2
//!   geographic, read `GeographicTypeGeoKey` (2048). User-defined systems (32767) are refused.
//!
//! Every count is checked against what the tags hold before it is used.

use std::io::{Read, Seek};

use ::tiff::decoder::Decoder;
use ::tiff::tags::Tag;

use super::{Crs, GeoTransform, Georef};

const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const GEOGRAPHIC_TYPE: u16 = 2048;
const GEOG_ANGULAR_UNITS: u16 = 2054;
const PROJECTED_CS_TYPE: u16 = 3072;
const PROJ_LINEAR_UNITS: u16 = 3076;
const USER_DEFINED: u16 = 32767;

/// What a TIFF says of its map registration: `None` when it has no geo tags at all, otherwise
/// the registration or why it cannot be used (kept as text: a TIFF read as a plain texture must
/// not fail over geokeys nobody asked for; the message is given when placement is asked for).
pub fn read_geokeys<R: Read + Seek>(
    dec: &mut Decoder<R>,
    width: usize,
    height: usize,
) -> Option<std::result::Result<Georef, String>> {
    let f64s = |dec: &mut Decoder<R>, tag: Tag| -> std::result::Result<Option<Vec<f64>>, String> {
        match dec.find_tag(tag) {
            Ok(None) => Ok(None),
            Ok(Some(v)) => v
                .into_f64_vec()
                .map(Some)
                .map_err(|e| format!("{tag:?} is not a list of numbers ({e})")),
            Err(e) => Err(format!("{tag:?} cannot be read ({e})")),
        }
    };
    let scale = f64s(dec, Tag::ModelPixelScaleTag);
    let tiepoints = f64s(dec, Tag::ModelTiepointTag);
    let matrix = f64s(dec, Tag::ModelTransformationTag);
    let keys = match dec.find_tag(Tag::GeoKeyDirectoryTag) {
        Ok(None) => Ok(None),
        Ok(Some(v)) => v
            .into_u16_vec()
            .map(Some)
            .map_err(|e| format!("GeoKeyDirectory is not a list of shorts ({e})")),
        Err(e) => Err(format!("GeoKeyDirectory cannot be read ({e})")),
    };
    let none = matches!(
        (&scale, &tiepoints, &matrix, &keys),
        (Ok(None), Ok(None), Ok(None), Ok(None))
    );
    if none {
        return None;
    }
    Some((|| {
        let keys = parse_key_directory(&keys?.ok_or(
            "has a model transform but no GeoKeyDirectory: its coordinate system is unknown",
        )?)?;
        let key = |id: u16| keys.iter().find(|k| k.0 == id).map(|k| k.1);
        let point = match key(GT_RASTER_TYPE) {
            None | Some(1) => false,
            Some(2) => true,
            Some(v) => {
                return Err(format!(
                    "GTRasterTypeGeoKey = {v}: expected 1 (area) or 2 (point)"
                ));
            }
        };
        let crs = match key(GT_MODEL_TYPE) {
            Some(1) => {
                if let Some(u) = key(PROJ_LINEAR_UNITS).filter(|&u| u != 9001) {
                    return Err(format!(
                        "ProjLinearUnitsGeoKey = {u}: expected metres (9001)"
                    ));
                }
                match key(PROJECTED_CS_TYPE) {
                    None => return Err("projected, but has no ProjectedCSTypeGeoKey".into()),
                    Some(USER_DEFINED) => {
                        return Err("has a user-defined projected system (32767): expected an \
                                    EPSG code"
                            .into());
                    }
                    Some(code) => Crs::from_epsg(code as u32, "its ProjectedCSTypeGeoKey")
                        .map_err(|e| e.to_string())?,
                }
            }
            Some(2) => {
                if let Some(u) = key(GEOG_ANGULAR_UNITS).filter(|&u| u != 9102) {
                    return Err(format!(
                        "GeogAngularUnitsGeoKey = {u}: expected degrees (9102)"
                    ));
                }
                match key(GEOGRAPHIC_TYPE) {
                    None | Some(USER_DEFINED) => {
                        return Err("geographic, but has no EPSG GeographicTypeGeoKey".into());
                    }
                    Some(code) => Crs::from_epsg(code as u32, "its GeographicTypeGeoKey")
                        .map_err(|e| e.to_string())?,
                }
            }
            Some(v) => {
                return Err(format!(
                    "GTModelTypeGeoKey = {v}: expected 1 (projected) or 2 (geographic)"
                ));
            }
            None => return Err("has no GTModelTypeGeoKey: its coordinate system is unknown".into()),
        };
        // Raster (i, j) → model (x, y) as x = a·i + b·j + c, y = d·i + e·j + f.
        let [a, b, c, d, e, f] = match (matrix?, scale?, tiepoints?) {
            (Some(m), _, _) => {
                if m.len() != 16 {
                    return Err(format!(
                        "ModelTransformation has {} values: expected 16 (a 4 × 4 matrix)",
                        m.len()
                    ));
                }
                [m[0], m[1], m[3], m[4], m[5], m[7]]
            }
            (None, Some(s), Some(t)) => {
                if s.len() < 2 {
                    return Err(format!(
                        "ModelPixelScale has {} value(s): expected 3 (x, y, z)",
                        s.len()
                    ));
                }
                if t.len() != 6 {
                    return Err(format!(
                        "ModelTiepoint has {} values: expected one tie point of 6 (several tie \
                         points describe a warped image mottle cannot place)",
                        t.len()
                    ));
                }
                let (i, j, x, y) = (t[0], t[1], t[3], t[4]);
                [s[0], 0.0, x - i * s[0], 0.0, -s[1], y + j * s[1]]
            }
            _ => {
                return Err("has geokeys but no ModelTiepoint + ModelPixelScale or \
                            ModelTransformation: its position is unknown"
                    .into());
            }
        };
        if b != 0.0 || d != 0.0 {
            return Err(format!(
                "its transform is rotated or sheared (terms {b}, {d}): expected a north-up image"
            ));
        }
        if !(a > 0.0 && e < 0.0) {
            return Err(format!(
                "its pixel size is {a} × {}: expected positive x and y sizes, rows running \
                 southwards (a north-up image)",
                -e
            ));
        }
        let (mut x0, mut y0) = (c, f);
        if point {
            x0 -= 0.5 * a;
            y0 -= 0.5 * e;
        }
        let far = [x0 + a * width as f64, y0 + e * height as f64];
        if !far.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "its transform puts the {width}×{height} image beyond finite coordinates"
            ));
        }
        let transform =
            GeoTransform::new([x0, y0], [a, -e], "its transform").map_err(|e| e.to_string())?;
        if crs.is_geographic()
            && (far[1] < -90.0 - 1e-9 || y0 > 90.0 + 1e-9 || (far[0] - x0) > 360.0 + 1e-9)
        {
            return Err(format!(
                "geographic coordinates from ({x0}, {y0}) to ({}, {}) fall outside latitudes \
                 ±90° or span more than 360° of longitude: the geokeys do not fit the image size",
                far[0], far[1]
            ));
        }
        Ok(Georef { transform, crs })
    })())
}

/// The (key id, short value) pairs of a GeoKeyDirectory; keys stored in other tags (doubles,
/// ASCII) are skipped, as mottle reads only short-valued keys.
fn parse_key_directory(dir: &[u16]) -> std::result::Result<Vec<(u16, u16)>, String> {
    if dir.len() < 4 {
        return Err(format!(
            "GeoKeyDirectory has {} values: expected a header of 4",
            dir.len()
        ));
    }
    let n = dir[3] as usize;
    if dir.len() < 4 + 4 * n {
        return Err(format!(
            "GeoKeyDirectory declares {n} keys ({} values) but holds {}: truncated",
            4 + 4 * n,
            dir.len()
        ));
    }
    Ok(dir[4..4 + 4 * n]
        .chunks_exact(4)
        .filter(|k| k[1] == 0)
        .map(|k| (k[0], k[3]))
        .collect())
}
