//! What bump and normal maps share: the surface's axes along the map's texel grid at a hit
//! (docs/theory.md eq. 33), and the tangent frame built from them.

use glam::DVec3;

use crate::project::{Extend, Projector};
use crate::trace::Hit;

/// A drape does not apply to a face whose normal is within this of horizontal (|n_z| below it):
/// the vertical projection degenerates there (one texel covers an unbounded strip of the face).
pub(super) const MIN_DRAPE_NZ: f64 = 1e-6;

/// ∂p/∂c and ∂p/∂r at a hit — how the surface point moves per texel column and per texel row of
/// the map's grid (docs/theory.md eq. 33) — each multiplied by the same positive `scale`:
/// ∂p/∂c = `pc / scale`, ∂p/∂r = `pr / scale`. `None` where the projector cannot say (a drape on
/// a vertical face).
///
/// * Drape: the surface seen as a function of (x, y) has ∂p/∂x = (1, 0, −n_x/n_z) and
///   ∂p/∂y = (0, 1, −n_y/n_z); col = (x − x₀)/g_x and row = (y₀ − y)/g_y (or H − (y − y₀)/g_y),
///   so ∂p/∂c = g_x·∂p/∂x and ∂p/∂r = −g_y·∂p/∂y. Both are returned times |n_z| (`scale`), which
///   needs no division: the callers only use their directions and the ratio to the normal.
/// * UV: col = u·W and row = (1 − v)·H, so ∂p/∂c = (∂p/∂u)/W and ∂p/∂r = −(∂p/∂v)/H, with the
///   triangle's ∂p/∂u, ∂p/∂v of eq. 32 (`scale` = 1).
#[inline]
pub(super) fn grid_axes(projector: &Projector, hit: &Hit) -> Option<GridAxes> {
    match projector {
        Projector::Drape(d) => {
            let n = hit.shading_normal;
            if n.z.abs() < MIN_DRAPE_NZ {
                return None;
            }
            let g = d.gsd();
            let (scale, sign) = (n.z.abs(), n.z.signum());
            Some(GridAxes {
                pc: DVec3::new(g.x * scale, 0.0, -g.x * n.x * sign),
                pr: DVec3::new(0.0, -g.y * scale, g.y * n.y * sign),
                scale,
                tangent: true,
            })
        }
        Projector::Uv(u) => {
            let f = u.frame();
            Some(GridAxes {
                pc: hit.dpdu / f.width() as f64,
                pr: -hit.dpdv / f.height() as f64,
                scale: 1.0,
                tangent: false,
            })
        }
    }
}

/// The surface's axes along the map's grid at a hit, scaled ([`grid_axes`]).
pub(super) struct GridAxes {
    /// `scale` × ∂p/∂c.
    pub pc: DVec3,
    /// `scale` × ∂p/∂r.
    pub pr: DVec3,
    /// The positive factor on both axes.
    pub scale: f64,
    /// Whether `pc` lies in the plane of the shading normal by construction (a drape's axes
    /// are tangents of the surface itself; UV axes need not be, with interpolated normals).
    pub tangent: bool,
}

/// The tangent frame of a normal map at a hit (docs/theory.md eq. 35), unnormalised: the unit
/// frame is T = `t`·`inv_len` along the map's columns (image right) and B = `b`·`inv_len` along
/// image up (−rows), both in the plane of the shading normal n and orthogonal (Gram–Schmidt).
/// The normalisation is left to the caller, which folds 1/|T| into its per-texel weights instead
/// of scaling two vectors. `None` where the axes are degenerate.
pub(super) struct TangentFrame {
    pub t: DVec3,
    pub b: DVec3,
    pub inv_len: f64,
}

/// The [`TangentFrame`] at a hit. B is ±(n × T) with the sign of its projection on −∂p/∂r, which
/// saves a normalisation; its sign is found before T is normalised (scaling by 1/|T| > 0 does not
/// change it), so the square root runs alongside.
#[inline]
pub(super) fn tangent_frame(projector: &Projector, hit: &Hit) -> Option<TangentFrame> {
    let GridAxes {
        pc, pr, tangent, ..
    } = grid_axes(projector, hit)?;
    let n = hit.shading_normal;
    let t = if tangent { pc } else { pc - pc.dot(n) * n };
    let inv_len = t.length_recip();
    if !(inv_len.is_finite() && inv_len > 0.0) {
        return None;
    }
    let b = n.cross(t);
    let along = -b.dot(pr);
    if along == 0.0 || !along.is_finite() {
        return None;
    }
    Some(TangentFrame {
        t,
        b: if along > 0.0 { b } else { -b },
        inv_len,
    })
}

/// −1 where grid index `k` falls in a mirrored copy of the image on an axis (an odd tile under
/// `extend = "mirror"`), else 1: there the relief is mirrored, and so are its slopes and the
/// normal's component along that axis.
#[inline]
pub(super) fn mirror_sign(extend: Extend, k: i64, n: usize) -> f64 {
    if extend == Extend::Mirror && k.div_euclid(n as i64) % 2 != 0 {
        -1.0
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};

    use super::*;
    use crate::geometry::MaterialId;
    use crate::project::{DrapeProjector, Origin, TexelFrame, UvProjector};

    fn unit(rng: &mut ChaCha8Rng) -> DVec3 {
        DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize()
    }

    /// The unit frame the naive way: eq. 33's axes with their divisions, T by Gram–Schmidt and
    /// normalisation, B the normalised part of −∂p/∂r orthogonal to n and T.
    fn naive_frame(pc: DVec3, pr: DVec3, n: DVec3) -> (DVec3, DVec3) {
        let t = (pc - pc.dot(n) * n).normalize();
        let up = -pr;
        let b = (up - up.dot(n) * n - up.dot(t) * t).normalize();
        (t, b)
    }

    /// The scaled axes and the unnormalised frame give the naive unit frame on tilted drapes
    /// and on UV faces whose shading normal is not the face's.
    #[test]
    fn the_tangent_frame_equals_the_naive_gram_schmidt_frame() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let drape = Projector::Drape(
            DrapeProjector::new(
                DVec2::new(-3.0, 4.0),
                DVec2::new(0.5, 0.25),
                Origin::UpperLeft,
                TexelFrame::new(64, 32),
            )
            .unwrap(),
        );
        let uv = Projector::Uv(UvProjector::new(TexelFrame::new(256, 128)));
        for k in 0..2000 {
            let mut hit = Hit::at_point(DVec3::ZERO, MaterialId(0));
            hit.shading_normal = unit(&mut rng);
            if hit.shading_normal.z.abs() < 0.05 {
                continue;
            }
            let n = hit.shading_normal;
            let (projector, pc, pr) = if k % 2 == 0 {
                let (gx, gy) = (0.5, 0.25);
                let pc = gx * DVec3::new(1.0, 0.0, -n.x / n.z);
                let pr = -gy * DVec3::new(0.0, 1.0, -n.y / n.z);
                (&drape, pc, pr)
            } else {
                hit.dpdu = 3.0 * unit(&mut rng);
                hit.dpdv = 2.0 * unit(&mut rng);
                (&uv, hit.dpdu / 256.0, -hit.dpdv / 128.0)
            };
            let axes = grid_axes(projector, &hit).unwrap();
            assert!((axes.pc / axes.scale - pc).length() < 1e-12 * pc.length());
            assert!((axes.pr / axes.scale - pr).length() < 1e-12 * pr.length());
            let Some(f) = tangent_frame(projector, &hit) else {
                continue;
            };
            let (t, b) = naive_frame(pc, pr, n);
            assert!((f.t * f.inv_len - t).length() < 1e-12, "{k}: T {} {t}", f.t);
            assert!((f.b * f.inv_len - b).length() < 1e-12, "{k}: B {} {b}", f.b);
        }
    }
}
