//! `type = "bump"`: a grey image of heights whose gradients tilt the shading normal
//! (docs/theory.md eq. 34) — its configuration, its loading and its evaluation.
//!
//! ```toml
//! [[map]]
//! type = "bump"
//! attach_to = ["asphalt"]
//! image = "maps/cracks.png"
//! scale = 0.002               # world height per DC (0.002 m per DC: 255 DC = 0.51 m)
//! projector = { type = "drape", insert = [0.0, 0.0], gsd = 0.05 }
//! ```
//!
//! The geometry is not displaced: the sun term uses the tilted normal, the shadow ray still
//! leaves from the geometric surface, so bumps cast no shadows on each other.

use std::path::PathBuf;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{LoadContext, MapKind, NormalLevel, map_kind_common};
use super::load::{attach_to, in_map, read_image};
use super::relief::{GridAxes, grid_axes, mirror_sign};
use crate::error::{Error, Result};
use crate::io::raster::{Raster, Samples};
use crate::project::{Projector, ProjectorConfig, TexelFrame};
use crate::trace::Hit;

/// `type = "bump"`: heights `scale × DC` on the map's grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    /// A one-band height image (8/16-bit or float), or `band = k` of a multi-band one.
    pub image: PathBuf,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<usize>,
    /// World height per DC (world units, like the gsd); may be negative (DC = depth).
    pub scale: f64,
    pub projector: ProjectorConfig,
}

impl MapKind for BumpMapConfig {
    map_kind_common!("bump map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let attach = attach_to(&self.attach_to, cx)?;
        if !self.scale.is_finite() {
            return Err(Error::invalid(format!(
                "{}: scale = {}: expected a finite world height per DC",
                cx.what, self.scale
            )));
        }
        let raster = read_image(&self.image, self.band, cx)?;
        let projector = self
            .projector
            .build_on(&raster)
            .map_err(|e| in_map(cx.what, e))?;
        let map = BumpMap::new(cx.name, &raster, self.scale, projector);
        builder.add_normal_level(map, &attach)
    }
}

/// A bump map: per texel the height differences to its neighbours, computed once.
#[derive(Debug, Clone)]
pub struct BumpMap {
    name: String,
    projector: Projector,
    /// Per texel (row-major): (∂h/∂c, ∂h/∂r) per grid step in the first tile of the grid
    /// (grid texels 0..W × 0..H), where the flips are already applied. Under `repeat`, `clamp`
    /// and `none` a texel has the same neighbours in every tile; under `mirror` the slopes
    /// change sign in the mirrored tiles ([`mirror_sign`]).
    slopes: Vec<[f32; 2]>,
}

impl BumpMap {
    /// A bump map of the one-band `raster`, `scale` world units per DC.
    pub fn new(name: &str, raster: &Raster, scale: f64, projector: Projector) -> Self {
        let dcs: Vec<f32> = match raster.samples() {
            Samples::U8(v) => v.iter().map(|&d| d as f32).collect(),
            Samples::U16(v) => v.iter().map(|&d| d as f32).collect(),
            Samples::F32(v) => v.clone(),
        };
        let frame = *projector.frame();
        let mut slopes = vec![[0f32; 2]; dcs.len()];
        for j in 0..frame.height() as i64 {
            for i in 0..frame.width() as i64 {
                let t = frame.texel(i, j).expect("a grid texel of the first tile");
                let (hc, hr) = gradient(&dcs, &frame, 0.5 * scale, i, j);
                slopes[frame.index(t)] = [hc as f32, hr as f32];
            }
        }
        BumpMap {
            name: name.to_string(),
            projector,
            slopes,
        }
    }
}

/// The height differences per texel step at grid texel (i, j), (∂h/∂c, ∂h/∂r), by central
/// differences with the frame's extend and flip rules (`half_scale` = world height per DC / 2);
/// beyond an edge with `none`, the one-sided difference.
fn gradient(dcs: &[f32], frame: &TexelFrame, half_scale: f64, i: i64, j: i64) -> (f64, f64) {
    let dc = |i, j| frame.texel(i, j).map(|t| dcs[frame.index(t)]);
    let centre = dc(i, j).unwrap_or(0.0);
    let diff = |plus: Option<f32>, minus: Option<f32>| -> f64 {
        match (plus, minus) {
            (Some(p), Some(m)) => (p - m) as f64 * half_scale,
            (Some(p), None) => (p - centre) as f64 * 2.0 * half_scale,
            (None, Some(m)) => (centre - m) as f64 * 2.0 * half_scale,
            (None, None) => 0.0,
        }
    };
    (
        diff(dc(i + 1, j), dc(i - 1, j)),
        diff(dc(i, j + 1), dc(i, j - 1)),
    )
}

impl NormalLevel for BumpMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "bump map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }

    /// docs/theory.md eq. 34: with the surface axes ∂p/∂c, ∂p/∂r along the grid (eq. 33) and
    /// the height differences h_c, h_r of the texel that contains the hit, the displaced
    /// surface p + h·n has the normal (∂p/∂c + h_c·n) × (∂p/∂r + h_r·n), normalised and turned
    /// to the side of n.
    ///
    /// With the axes given times s > 0 (P_c = s·∂p/∂c, P_r = s·∂p/∂r) and n × n = 0, the cross
    /// product is, up to the factor s² > 0, P_c × P_r + h_c·s·(n × P_r) + h_r·s·(P_c × n): the
    /// three cross products do not depend on the texel, so they are computed while its slopes
    /// load, and the side of n is read before the normalisation.
    #[inline]
    fn normal_at(&self, hit: &Hit) -> Option<DVec3> {
        let frame = self.projector.frame();
        let (i, j) = TexelFrame::grid_texel(self.projector.grid(hit)?)?;
        let [hc, hr] = self.slopes[frame.index(frame.texel(i, j)?)];
        let GridAxes { pc, pr, scale, .. } = grid_axes(&self.projector, hit)?;
        let n = hit.shading_normal;
        // The factors of h_c and h_r, with the mirror signs of the texel's tile: all known
        // before the slopes arrive, so only two products and two sums wait for them.
        let along_c = (scale * mirror_sign(frame.extend_x, i, frame.width())) * n.cross(pr);
        let along_r = (scale * mirror_sign(frame.extend_y, j, frame.height())) * pc.cross(n);
        let tilted = pc.cross(pr) + hc as f64 * along_c + hr as f64 * along_r;
        let inv_len = tilted.length_recip();
        if !(inv_len.is_finite() && inv_len > 0.0) {
            return None;
        }
        Some(
            tilted
                * if tilted.dot(n) < 0.0 {
                    -inv_len
                } else {
                    inv_len
                },
        )
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::geometry::MaterialId;
    use crate::project::{DrapeProjector, Extend, Origin};

    /// A bump map of the `w` × `h` heights `dc(col, row)` draped at 2 m texels from (0, h),
    /// 0.1 world units per DC, with `extend` on both axes and the flips given.
    fn draped(
        w: usize,
        h: usize,
        dc: impl Fn(usize, usize) -> u8,
        extend: Extend,
        flips: (bool, bool),
    ) -> BumpMap {
        let dcs: Vec<u8> = (0..h)
            .flat_map(|r| (0..w).map(move |c| (r, c)))
            .map(|(r, c)| dc(c, r))
            .collect();
        let raster = Raster::new(w, h, 1, Samples::U8(dcs), "heights.png").unwrap();
        let frame = TexelFrame::new(w, h)
            .with_extend(extend, extend)
            .with_flips(flips.0, flips.1);
        let drape = DrapeProjector::new(
            DVec2::new(0.0, h as f64),
            DVec2::splat(2.0),
            Origin::UpperLeft,
            frame,
        );
        BumpMap::new("heights", &raster, 0.1, Projector::Drape(drape.unwrap()))
    }

    /// A ramp rising 10 DC per column.
    fn ramp(w: usize, h: usize, extend: Extend, flip_x: bool) -> BumpMap {
        draped(w, h, |c, _| 10 * c as u8, extend, (flip_x, false))
    }

    fn ground_hit(x: f64, y: f64) -> Hit {
        Hit::at_point(DVec3::new(x, y, 0.0), MaterialId(0))
    }

    /// The factored cross product equals eq. 34 written out (axes with their divisions, the
    /// cross product of the displaced axes, normalised, turned to n) on tilted faces.
    #[test]
    fn the_tilted_normal_equals_the_naive_cross_product() {
        use rand::rngs::ChaCha8Rng;
        use rand::{RngExt, SeedableRng};
        // Heights that vary along both axes (so both slopes and both mirror signs count), under
        // repeat, and under mirror with flips.
        let dc = |c: usize, r: usize| ((10 * c + 37 * r + 5 * c * r) % 251) as u8;
        let maps = [
            draped(8, 4, dc, Extend::Repeat, (false, false)),
            draped(8, 4, dc, Extend::Mirror, (true, true)),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for k in 0..4000 {
            let map = &maps[k % 2];
            let mut hit = ground_hit(rng.random_range(-20.0..20.0), rng.random_range(-9.0..9.0));
            let v = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.z.abs() < 0.05 || v.length() < 0.1 {
                continue;
            }
            let n = v.normalize();
            hit.shading_normal = n;
            let frame = map.projector.frame();
            let (i, j) = TexelFrame::grid_texel(map.projector.grid(&hit).unwrap()).unwrap();
            let [hc, hr] = map.slopes[frame.index(frame.texel(i, j).unwrap())].map(f64::from);
            let hc = hc * mirror_sign(frame.extend_x, i, frame.width());
            let hr = hr * mirror_sign(frame.extend_y, j, frame.height());
            let pc = 2.0 * DVec3::new(1.0, 0.0, -n.x / n.z);
            let pr = -2.0 * DVec3::new(0.0, 1.0, -n.y / n.z);
            let naive = (pc + hc * n).cross(pr + hr * n).normalize();
            let naive = if naive.dot(n) < 0.0 { -naive } else { naive };
            let got = map.normal_at(&hit).unwrap();
            assert!((got - naive).length() < 1e-12, "{k}: {got} against {naive}");
        }
    }

    /// A ramp rising 1 (10 DC × 0.1) per 2 m texel in +x: the normal of the plane z = x/2.
    #[test]
    fn a_ramp_tilts_the_normal_like_the_plane_it_describes() {
        let map = ramp(8, 4, Extend::Clamp, false);
        let expect = DVec3::new(-0.5, 0.0, 1.0).normalize();
        for c in 1..7 {
            let n = map
                .normal_at(&ground_hit(2.0 * c as f64 + 0.7, 3.1))
                .unwrap();
            assert!((n - expect).length() < 1e-15, "{c}: {n}");
        }
        // At a clamped edge the image continues flat: half the slope.
        let n = map.normal_at(&ground_hit(0.5, 3.1)).unwrap();
        assert!((n - DVec3::new(-0.25, 0.0, 1.0).normalize()).length() < 1e-15);
        // Flipped, the ramp falls in +x.
        let n = ramp(8, 4, Extend::Clamp, true)
            .normal_at(&ground_hit(6.5, 3.1))
            .unwrap();
        assert!((n - DVec3::new(0.5, 0.0, 1.0).normalize()).length() < 1e-15);
        // Under `mirror` the next tile is the image mirrored: the ramp falls there.
        let mirror = ramp(8, 4, Extend::Mirror, false);
        let n = mirror
            .normal_at(&ground_hit(2.0 * 11.0 + 0.7, 3.1))
            .unwrap();
        assert!(
            (n - DVec3::new(0.5, 0.0, 1.0).normalize()).length() < 1e-15,
            "{n}"
        );
        let n = mirror.normal_at(&ground_hit(2.0 * 3.0 + 0.7, 3.1)).unwrap();
        assert!((n - expect).length() < 1e-15, "{n}");
        // Off the image with `none`: the map does not apply; at its edge, one-sided.
        let none = ramp(8, 4, Extend::None, false);
        assert!(none.normal_at(&ground_hit(-0.5, 3.1)).is_none());
        assert!((none.normal_at(&ground_hit(0.5, 3.1)).unwrap() - expect).length() < 1e-15);
    }
}
