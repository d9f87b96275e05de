//! Watertight ray/triangle intersection in `f32` (Woop, Benthin & Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2(1), 2013), used inside the BVH traversal.
//!
//! Hand-written because the triangle tests that ship with `obvhs` (Möller–Trumbore) are not
//! watertight: a ray through the shared edge of two triangles can miss both, which on a terrain
//! shows up as nodata speckles (or a view of whatever lies below). The test below shears the
//! triangle into a frame where the ray is the +z axis and evaluates three 2-D edge functions
//! from the *same* transformed vertices for both triangles of a shared edge, so the edge is
//! covered by one side or the other (or both, then the caller's tie rule picks one), never by
//! neither. Edge functions that come out exactly zero are recomputed in `f64`, as the paper does.

use glam::Vec3A;

/// A triangle's three vertices in the tracer's local frame, each padded to four floats so a
/// component can be read with a runtime index without a bounds check (`k & 3`).
pub type LocalTriangle = [[f32; 4]; 3];

/// Pack three vertices into a [`LocalTriangle`].
#[inline(always)]
pub fn local_triangle(v: [Vec3A; 3]) -> LocalTriangle {
    let [a, b, c] = v;
    [
        [a.x, a.y, a.z, 0.0],
        [b.x, b.y, b.z, 0.0],
        [c.x, c.y, c.z, 0.0],
    ]
}

/// A ray prepared for [`intersect`]: origin in the tracer's local frame and the shear constants.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShearedRay {
    /// Origin components along kx, ky, kz.
    ox: f32,
    oy: f32,
    oz: f32,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
    pub t_min: f32,
}

impl ShearedRay {
    /// Prepare a ray (origin in the local frame, any non-zero direction).
    pub fn new(origin: Vec3A, direction: Vec3A, t_min: f32) -> ShearedRay {
        let d = direction.to_array();
        let a = direction.abs();
        // kz: the dimension where the direction is largest in magnitude.
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding consistent when the ray points down its major axis.
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let o = origin.to_array();
        ShearedRay {
            ox: o[kx],
            oy: o[ky],
            oz: o[kz],
            kx,
            ky,
            kz,
            sx: d[kx] / d[kz],
            sy: d[ky] / d[kz],
            sz: 1.0 / d[kz],
            t_min,
        }
    }

    /// The test's axes (kx, ky, kz: kz the direction's largest) and shear (sx, sy, sz) of this
    /// ray's direction: the frame [`ParallelGrid`](super::parallel::ParallelGrid) bins in.
    pub fn shear_frame(&self) -> ([usize; 3], [f32; 3]) {
        ([self.kx, self.ky, self.kz], [self.sx, self.sy, self.sz])
    }

    /// The same direction from another origin: equal to [`ShearedRay::new`] with this ray's
    /// direction, without its divisions (a packet's parallel rays share them).
    #[inline]
    pub fn moved(&self, origin: Vec3A, t_min: f32) -> ShearedRay {
        let o = origin.to_array();
        ShearedRay {
            ox: o[self.kx & 3],
            oy: o[self.ky & 3],
            oz: o[self.kz & 3],
            t_min,
            ..*self
        }
    }
}

/// Distance along the ray to the triangle `v`, or `f32::INFINITY` when the ray misses it or the
/// hit lies outside `[ray.t_min, t_max]`. Both faces count (no back-face culling).
#[inline(always)]
pub fn intersect(ray: &ShearedRay, v: &LocalTriangle, t_max: f32) -> f32 {
    let (kx, ky, kz) = (ray.kx & 3, ray.ky & 3, ray.kz & 3);
    let (ox, oy, oz) = (ray.ox, ray.oy, ray.oz);
    // Vertices relative to the ray origin, sheared so the ray runs along +z.
    let (ax, ay, az) = (v[0][kx] - ox, v[0][ky] - oy, v[0][kz] - oz);
    let (bx, by, bz) = (v[1][kx] - ox, v[1][ky] - oy, v[1][kz] - oz);
    let (cx, cy, cz) = (v[2][kx] - ox, v[2][ky] - oy, v[2][kz] - oz);
    let (ax, ay) = (ax - ray.sx * az, ay - ray.sy * az);
    let (bx, by) = (bx - ray.sx * bz, by - ray.sy * bz);
    let (cx, cy) = (cx - ray.sx * cz, cy - ray.sy * cz);
    // Scaled barycentric coordinates (2-D edge functions).
    let mut u = cx * by - cy * bx;
    let mut w_v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || w_v == 0.0 || w == 0.0 {
        let (ax, ay, bx, by, cx, cy) = (
            ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64,
        );
        u = (cx * by - cy * bx) as f32;
        w_v = (ax * cy - ay * cx) as f32;
        w = (bx * ay - by * ax) as f32;
    }
    if (u < 0.0 || w_v < 0.0 || w < 0.0) && (u > 0.0 || w_v > 0.0 || w > 0.0) {
        return f32::INFINITY;
    }
    let det = u + w_v + w;
    if det == 0.0 {
        return f32::INFINITY;
    }
    let t_scaled = u * (ray.sz * az) + w_v * (ray.sz * bz) + w * (ray.sz * cz);
    let t = t_scaled / det;
    if t >= ray.t_min && t <= t_max {
        t
    } else {
        f32::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::vec3a;

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> LocalTriangle {
        local_triangle([Vec3A::from(a), Vec3A::from(b), Vec3A::from(c)])
    }

    #[test]
    fn hits_front_and_back_at_the_right_distance() {
        let t = tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let down = ShearedRay::new(vec3a(0.25, 0.25, 5.0), vec3a(0.0, 0.0, -1.0), 0.0);
        assert_eq!(intersect(&down, &t, f32::INFINITY), 5.0);
        let up = ShearedRay::new(vec3a(0.25, 0.25, -2.0), vec3a(0.0, 0.0, 1.0), 0.0);
        assert_eq!(intersect(&up, &t, f32::INFINITY), 2.0);
        // Outside the triangle, behind the origin, and beyond t_max: misses.
        let out = ShearedRay::new(vec3a(0.75, 0.75, 5.0), vec3a(0.0, 0.0, -1.0), 0.0);
        assert_eq!(intersect(&out, &t, f32::INFINITY), f32::INFINITY);
        let away = ShearedRay::new(vec3a(0.25, 0.25, 5.0), vec3a(0.0, 0.0, 1.0), 0.0);
        assert_eq!(intersect(&away, &t, f32::INFINITY), f32::INFINITY);
        assert_eq!(intersect(&down, &t, 4.0), f32::INFINITY);
    }

    #[test]
    fn oblique_ray_distance() {
        let t = tri([0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]);
        let d = vec3a(1.0, 1.0, -1.0).normalize();
        let r = ShearedRay::new(vec3a(1.0, 1.0, 3.0), d, 0.0);
        let hit = intersect(&r, &t, f32::INFINITY);
        assert!((hit - 3.0 * 3f32.sqrt()).abs() < 1e-5, "{hit}");
    }
}
