//! What bump and normal maps share: the surface's axes along the map's texel grid at a hit
//! (docs/theory.md eq. 33), and the tangent frame built from them.

use glam::DVec3;

use crate::project::Projector;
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
            Some((
                DVec3::new(g.x, 0.0, -g.x * n.x / n.z),
                DVec3::new(0.0, -g.y, g.y * n.y / n.z),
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
#[inline]
pub(super) fn tangent_frame(projector: &Projector, hit: &Hit) -> Option<(DVec3, DVec3)> {
    let (pc, pr) = grid_axes(projector, hit)?;
    let n = hit.shading_normal;
    let t = (pc - pc.dot(n) * n).try_normalize()?;
    let up = -pr;
    let b = (up - up.dot(n) * n - up.dot(t) * t).try_normalize()?;
    Some((t, b))
}
