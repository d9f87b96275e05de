//! `type = "normal"`: an RGB image of encoded unit normals that replaces the shading normal
//! (docs/theory.md eq. 35) — its configuration, its loading and its evaluation.
//!
//! ```toml
//! [[map]]
//! type = "normal"
//! attach_to = ["hull"]
//! image = "maps/plates_normal.png"
//! space = "tangent"           # or "object"
//! flip_green = false          # true for DirectX-style maps (green = down)
//! projector = { type = "uv" }
//! ```

use std::path::PathBuf;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{LoadContext, MapKind, NormalLevel, map_kind_common};
use super::load::{attach_to, in_map};
use super::relief::{TangentFrame, mirror_sign, tangent_frame};
use crate::error::{Error, Result};
use crate::io::raster::{BandSelection, Raster, Samples, read_raster};
use crate::project::{Projector, ProjectorConfig, TexelFrame};
use crate::trace::Hit;

/// In which axes a normal map's vectors are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalSpace {
    /// Red along the image's columns (right), green along image up, blue along the surface
    /// normal: the tangent frame of the map's projector (UV tangents or the drape's x/y axes).
    #[default]
    Tangent,
    /// Red, green, blue along the scene's x, y, z axes.
    Object,
}

/// A decoded normal is accepted when its length is within this of 1 (8-bit quantisation alone
/// gives at most √3/255 ≈ 0.007); it is then normalised.
pub const NORMAL_LENGTH_TOLERANCE: f64 = 0.2;

/// `type = "normal"`: per texel an RGB-encoded unit normal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    /// An 8- or 16-bit RGB (or RGBA: alpha ignored) image.
    pub image: PathBuf,
    #[serde(default)]
    pub space: NormalSpace,
    /// Green points down the image (DirectX convention) instead of up (OpenGL).
    #[serde(default)]
    pub flip_green: bool,
    pub projector: ProjectorConfig,
}

impl MapKind for NormalMapConfig {
    map_kind_common!("normal map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let attach = attach_to(&self.attach_to, cx)?;
        let raster = read_raster(cx.base_dir.join(&self.image), BandSelection::All)
            .map_err(|e| in_map(cx.what, e))?;
        let projector = self
            .projector
            .build_on(&raster)
            .map_err(|e| in_map(cx.what, e))?;
        let map = NormalMap::new(cx.name, &raster, self.space, self.flip_green, projector)
            .map_err(|e| in_map(cx.what, e))?;
        builder.add_normal_level(map, &attach)
    }
}

/// A normal map: per texel a unit vector in its [`NormalSpace`].
#[derive(Debug, Clone)]
pub struct NormalMap {
    name: String,
    projector: Projector,
    space: NormalSpace,
    /// Per texel (row-major): the decoded, normalised normal.
    normals: Vec<[f32; 3]>,
}

impl NormalMap {
    /// Decode every texel of `raster`: component = 2·DC/(2ᵇ − 1) − 1 for a b-bit image, green
    /// negated with `flip_green`. Refused: an image that is not 8/16-bit RGB(A), a texel whose
    /// vector is not of unit length within [`NORMAL_LENGTH_TOLERANCE`] (zero-length ones
    /// included), and in tangent space one pointing into the surface (blue ≤ 0).
    pub fn new(
        name: &str,
        raster: &Raster,
        space: NormalSpace,
        flip_green: bool,
        projector: Projector,
    ) -> Result<Self> {
        let src = raster.source().display();
        let Some(bits) = raster.bit_depth() else {
            return Err(Error::invalid(format!(
                "{src} has float samples: a normal map is an 8- or 16-bit RGB image (DC 0 → −1, \
                 2ᵇ − 1 → +1)"
            )));
        };
        if !(raster.bands() == 3 || raster.bands() == 4) {
            return Err(Error::invalid(format!(
                "{src} has {} band(s): a normal map is an RGB (or RGBA) image, red/green/blue = \
                 x/y/z",
                raster.bands()
            )));
        }
        let max = ((1u32 << bits) - 1) as f64;
        let (w, h) = (raster.width(), raster.height());
        let plane = w * h;
        let dc = |k: usize, i: usize| -> u32 {
            match raster.samples() {
                Samples::U8(v) => v[k * plane + i] as u32,
                Samples::U16(v) => v[k * plane + i] as u32,
                Samples::F32(_) => unreachable!("integer raster"),
            }
        };
        let mut normals = Vec::with_capacity(plane);
        for i in 0..plane {
            let rgb = [dc(0, i), dc(1, i), dc(2, i)];
            let [x, y, z] = rgb.map(|d| 2.0 * d as f64 / max - 1.0);
            let v = DVec3::new(x, if flip_green { -y } else { y }, z);
            let len = v.length();
            let at = format!(
                "texel (col {}, row {}) RGB ({}, {}, {})",
                i % w,
                i / w,
                rgb[0],
                rgb[1],
                rgb[2]
            );
            if (len - 1.0).abs() > NORMAL_LENGTH_TOLERANCE {
                let what = if len < NORMAL_LENGTH_TOLERANCE {
                    "a zero-length normal".to_string()
                } else {
                    format!("a normal of length {len:.3}")
                };
                return Err(Error::invalid(format!(
                    "{src}: {at} decodes to ({x:.3}, {y:.3}, {z:.3}), {what}: expected unit \
                     normals (length 1 ± {NORMAL_LENGTH_TOLERANCE}; flat is (128, 128, 255) in \
                     8 bits)"
                )));
            }
            if space == NormalSpace::Tangent && z <= 0.0 {
                return Err(Error::invalid(format!(
                    "{src}: {at} decodes to ({x:.3}, {y:.3}, {z:.3}), which points into the \
                     surface: a tangent-space normal needs blue > half ({} in {bits} bits)",
                    (max / 2.0).ceil()
                )));
            }
            let v = v / len;
            normals.push([v.x as f32, v.y as f32, v.z as f32]);
        }
        Ok(NormalMap {
            name: name.to_string(),
            projector,
            space,
            normals,
        })
    }
}

impl NormalLevel for NormalMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "normal map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }

    /// docs/theory.md eq. 35: tangent space n' = x·T + y·B + z·n with the frame (T, B) of the
    /// projector's grid at the hit; object space n' = (x, y, z) turned to the side of the hit's
    /// normal. In tangent space n'·n = z > 0 (blue above half is checked at load), so no turn is
    /// needed there.
    #[inline]
    fn normal_at(&self, hit: &Hit) -> Option<DVec3> {
        let frame = self.projector.frame();
        let (i, j) = TexelFrame::grid_texel(self.projector.grid(hit)?)?;
        let t = frame.texel(i, j)?;
        let [x, y, z] = self.normals[frame.index(t)].map(f64::from);
        let n = hit.shading_normal;
        Some(match self.space {
            NormalSpace::Object => {
                let tilted = DVec3::new(x, y, z);
                if tilted.dot(n) < 0.0 { -tilted } else { tilted }
            }
            NormalSpace::Tangent => {
                let TangentFrame { t, b, inv_len } = tangent_frame(&self.projector, hit)?;
                let flip = |f: bool| if f { -inv_len } else { inv_len };
                let sx = flip(frame.flip_x) * mirror_sign(frame.extend_x, i, frame.width());
                // Rows grow downwards, so a mirrored row axis flips the image's "up" too.
                let sy = flip(frame.flip_y) * mirror_sign(frame.extend_y, j, frame.height());
                // Unit already (an orthonormal frame, a unit vector): no normalisation.
                (sx * x) * t + (sy * y) * b + z * n
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::geometry::MaterialId;
    use crate::project::{DrapeProjector, Origin};

    fn map(rgb: [u8; 3], space: NormalSpace, flip_green: bool) -> Result<NormalMap> {
        let samples: Vec<u8> = rgb.iter().flat_map(|&c| [c; 4]).collect();
        let raster = Raster::new(2, 2, 3, Samples::U8(samples), "n.png").unwrap();
        let drape = DrapeProjector::new(
            DVec2::ZERO,
            DVec2::ONE,
            Origin::UpperLeft,
            TexelFrame::new(2, 2),
        );
        NormalMap::new(
            "n",
            &raster,
            space,
            flip_green,
            Projector::Drape(drape.unwrap()),
        )
    }

    fn hit() -> Hit {
        Hit::at_point(DVec3::new(0.5, -0.5, 0.0), MaterialId(0))
    }

    #[test]
    fn tangent_normals_follow_the_drape_axes() {
        // Red full: tilted towards +x (image right).
        let n = map([255, 128, 128], NormalSpace::Tangent, false)
            .unwrap()
            .normal_at(&hit())
            .unwrap();
        assert!(n.x > 0.99 && n.z > 0.0, "{n}");
        // Green full: towards image up = +y; with flip_green, towards −y.
        let up = map([128, 230, 200], NormalSpace::Tangent, false)
            .unwrap()
            .normal_at(&hit())
            .unwrap();
        let down = map([128, 230, 200], NormalSpace::Tangent, true)
            .unwrap()
            .normal_at(&hit())
            .unwrap();
        assert!(up.y > 0.5 && down.y < -0.5 && (up.y + down.y).abs() < 1e-7);
        // Object space: the scene's axes.
        let o = map([128, 128, 255], NormalSpace::Object, false)
            .unwrap()
            .normal_at(&hit())
            .unwrap();
        assert!((o - DVec3::Z).length() < 0.01);
    }

    #[test]
    fn bad_normals_are_refused_with_the_texel() {
        let e = map([128, 128, 128], NormalSpace::Tangent, false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("texel (col 0, row 0) RGB (128, 128, 128)") && e.contains("zero-length"),
            "{e}"
        );
        let e = map([255, 255, 255], NormalSpace::Object, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("a normal of length 1.732"), "{e}");
        let e = map([128, 128, 0], NormalSpace::Tangent, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("points into the surface"), "{e}");
        // In object space a normal may point down.
        assert!(map([128, 128, 0], NormalSpace::Object, false).is_ok());
    }
}
