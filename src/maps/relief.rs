//! What bump and normal maps share: the surface's axes along the map's texel grid at a hit
//! (docs/theory.md eq. 33), and the tangent frame built from them.

use glam::DVec3;

use crate::project::{Extend, Projector};
use crate::trace::Hit;

/// A drape does not apply to a face whose normal is within this of horizontal (|n_z| below it):
/// the vertical projection degenerates there (one texel covers an unbounded strip of the face).
pub(super) const MIN_DRAPE_NZ: f64 = 1e-6;

/// ∂p/∂c and ∂p/∂r at a hit: how the surface point moves per texel column and per texel row of
/// the map's grid (docs/theory.md eq. 33); `None` where the projector cannot say (a drape on
/// a vertical face).
///
/// * Drape: the surface seen as a function of (x, y) has ∂p/∂x = (1, 0, −n_x/n_z) and
///   ∂p/∂y = (0, 1, −n_y/n_z); col = (x − x₀)/g_x and row = (y₀ − y)/g_y (or H − (y − y₀)/g_y),
///   so ∂p/∂c = g_x·∂p/∂x and ∂p/∂r = −g_y·∂p/∂y.
/// * UV: col = u·W and row = (1 − v)·H, so ∂p/∂c = (∂p/∂u)/W and ∂p/∂r = −(∂p/∂v)/H, with the
///   triangle's ∂p/∂u, ∂p/∂v of eq. 32.
#[inline]
pub(super) fn grid_axes(projector: &Projector, hit: &Hit) -> Option<(DVec3, DVec3)> {
    match projector {
        Projector::Drape(d) => {
            let n = hit.shading_normal;
            if n.z.abs() < MIN_DRAPE_NZ {
                return None;
            }
            let g = d.gsd();
            let inv_nz = 1.0 / n.z;
            Some((
                DVec3::new(g.x, 0.0, -g.x * n.x * inv_nz),
                DVec3::new(0.0, -g.y, g.y * n.y * inv_nz),
            ))
        }
        Projector::Uv(u) => {
            let f = u.frame();
            Some((hit.dpdu / f.width() as f64, -hit.dpdv / f.height() as f64))
        }
    }
}

/// The unit tangent frame (T, B) at a hit: T along the map's columns (image right), B along
/// image up (−rows), both in the plane of the shading normal n and orthogonal (Gram–Schmidt);
/// with n they are the tangent space of a normal map (docs/theory.md eq. 35). `None` where the
/// axes are degenerate.
///
/// B is the unit part of −∂p/∂r orthogonal to n and T, which is ±(n × T): the cross product,
/// with the sign of its projection on −∂p/∂r, saves a normalisation.
#[inline]
pub(super) fn tangent_frame(projector: &Projector, hit: &Hit) -> Option<(DVec3, DVec3)> {
    let (pc, pr) = grid_axes(projector, hit)?;
    let n = hit.shading_normal;
    let t = (pc - pc.dot(n) * n).try_normalize()?;
    let b = n.cross(t);
    let along = -b.dot(pr);
    if along == 0.0 || !along.is_finite() {
        return None;
    }
    Some((t, if along > 0.0 { b } else { -b }))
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
