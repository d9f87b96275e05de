//! `ProjectorConfig`: the serde form of a projector, as a scene file writes it.
//!
//! ```toml
//! projector = { type = "drape", insert = [500000.0, 4200000.0], gsd = 30.0 }
//! projector = { type = "drape", insert = [0, 0, 0], gsd_x = 0.5, gsd_y = 0.25,
//!               origin = "lower-left", flip_x = true, extend = "mirror", extend_y = "none" }
//! projector = { type = "uv", flip_y = false, extend = "clamp" }
//! ```

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::drape::{DrapeProjector, Origin};
use super::extend::Extend;
use super::frame::TexelFrame;
use super::projector::Projector;
use super::uv::UvProjector;
use crate::error::{Error, Result};
use crate::io::raster::Raster;

/// A projector as configured; [`ProjectorConfig::build`] binds it to an image size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ProjectorConfig {
    /// Vertical projection onto the x-y plane (tiling).
    Drape(DrapeConfig),
    /// Per-vertex texture coordinates of the geometry.
    Uv(UvConfig),
}

/// Keys of a `type = "drape"` projector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrapeConfig {
    /// World position (x, y) of the image's origin corner; a third value (z) is accepted and
    /// ignored, as in DIRSIG's `INSERT_POINT`. Empty (absent) when `georeferenced`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub insert: Vec<f64>,
    /// Take the insert point and texel size from the image's own map registration (GeoTIFF
    /// geokeys or ENVI `map info`); `insert`, `gsd`, `gsd_x`, `gsd_y` are then errors.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub georeferenced: bool,
    /// Texel size in world units on both axes (or give `gsd_x` and `gsd_y`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gsd: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gsd_x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gsd_y: Option<f64>,
    /// `upper-left` (default) or `lower-left`: which image corner sits at `insert`.
    #[serde(default)]
    pub origin: Origin,
    #[serde(default)]
    pub flip_x: bool,
    #[serde(default)]
    pub flip_y: bool,
    /// Extend rule of both axes (default `repeat`); `extend_x`/`extend_y` override one axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend: Option<Extend>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_x: Option<Extend>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_y: Option<Extend>,
}

/// Keys of a `type = "uv"` projector.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UvConfig {
    #[serde(default)]
    pub flip_x: bool,
    #[serde(default)]
    pub flip_y: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend: Option<Extend>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_x: Option<Extend>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_y: Option<Extend>,
}

impl DrapeConfig {
    /// A drape with upper-left origin, no flips and `repeat` on both axes.
    pub fn new(insert: [f64; 2], gsd: f64) -> Self {
        DrapeConfig {
            insert: insert.to_vec(),
            georeferenced: false,
            gsd: Some(gsd),
            gsd_x: None,
            gsd_y: None,
            origin: Origin::UpperLeft,
            flip_x: false,
            flip_y: false,
            extend: None,
            extend_x: None,
            extend_y: None,
        }
    }
}

impl ProjectorConfig {
    /// Whether the projector reads the geometry's texture coordinates.
    pub fn needs_uvs(&self) -> bool {
        matches!(self, ProjectorConfig::Uv(_))
    }

    /// The extend rules as written, `(x, y)`: each axis's own key, else `extend`, else `None`
    /// (the default `repeat` is applied when the projector is built).
    pub fn extends(&self) -> (Option<Extend>, Option<Extend>) {
        let (both, x, y) = match self {
            ProjectorConfig::Drape(d) => (d.extend, d.extend_x, d.extend_y),
            ProjectorConfig::Uv(u) => (u.extend, u.extend_x, u.extend_y),
        };
        (x.or(both), y.or(both))
    }

    /// Whether the projector places its image by the image's own map registration.
    pub fn is_georeferenced(&self) -> bool {
        matches!(self, ProjectorConfig::Drape(c) if c.georeferenced)
    }

    /// Check the keys and bind the projector to `image`: its size, and for a georeferenced
    /// drape its map registration (upper-left corner → insert point, texel size → gsd).
    pub fn build_on(&self, image: &Raster) -> Result<Projector> {
        let ProjectorConfig::Drape(c) = self else {
            return self.build(image.width(), image.height());
        };
        if !c.georeferenced {
            return self.build(image.width(), image.height());
        }
        for (key, given) in [
            ("insert", !c.insert.is_empty()),
            ("gsd", c.gsd.is_some()),
            ("gsd_x", c.gsd_x.is_some()),
            ("gsd_y", c.gsd_y.is_some()),
            ("origin", c.origin != Origin::UpperLeft),
        ] {
            if given {
                return Err(Error::invalid(format!(
                    "drape projector has `georeferenced = true` and `{key}`: a georeferenced \
                     image places itself (insert point and gsd come from {}); remove `{key}`",
                    image.source().display()
                )));
            }
        }
        let t = image.georef()?.transform;
        let placed = DrapeConfig {
            insert: t.origin.to_vec(),
            georeferenced: false,
            gsd: None,
            gsd_x: Some(t.pixel_size[0]),
            gsd_y: Some(t.pixel_size[1]),
            ..c.clone()
        };
        ProjectorConfig::Drape(placed).build(image.width(), image.height())
    }

    /// Check the keys and bind the projector to a `width × height` image (a georeferenced drape
    /// needs its image: [`ProjectorConfig::build_on`]).
    pub fn build(&self, width: usize, height: usize) -> Result<Projector> {
        match self {
            ProjectorConfig::Drape(c) if c.georeferenced => Err(Error::invalid(
                "a georeferenced drape projector needs an image with a map registration: it \
                 cannot project a virtual (random) texture",
            )),
            ProjectorConfig::Drape(c) => {
                let frame = frame(
                    width,
                    height,
                    (c.flip_x, c.flip_y),
                    (c.extend, c.extend_x, c.extend_y),
                );
                let insert = match c.insert.as_slice() {
                    [x, y] | [x, y, _] => DVec2::new(*x, *y),
                    v => {
                        return Err(Error::invalid(format!(
                            "projector insert = {v:?}: expected [x, y] or [x, y, z] (world \
                             coordinates of the image's origin corner)"
                        )));
                    }
                };
                let gsd = match (c.gsd, c.gsd_x, c.gsd_y) {
                    (Some(g), None, None) => DVec2::splat(g),
                    (None, Some(x), Some(y)) => DVec2::new(x, y),
                    (None, None, None) => {
                        return Err(Error::invalid(
                            "drape projector has no texel size: set gsd, or gsd_x and gsd_y",
                        ));
                    }
                    _ => {
                        return Err(Error::invalid(
                            "drape projector: give either gsd alone, or both gsd_x and gsd_y",
                        ));
                    }
                };
                Ok(Projector::Drape(DrapeProjector::new(
                    insert, gsd, c.origin, frame,
                )?))
            }
            ProjectorConfig::Uv(c) => Ok(Projector::Uv(UvProjector::new(frame(
                width,
                height,
                (c.flip_x, c.flip_y),
                (c.extend, c.extend_x, c.extend_y),
            )))),
        }
    }
}

fn frame(
    width: usize,
    height: usize,
    (flip_x, flip_y): (bool, bool),
    (both, x, y): (Option<Extend>, Option<Extend>, Option<Extend>),
) -> TexelFrame {
    let both = both.unwrap_or_default();
    TexelFrame::new(width, height)
        .with_flips(flip_x, flip_y)
        .with_extend(x.unwrap_or(both), y.unwrap_or(both))
}
