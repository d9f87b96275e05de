//! The record of a ray hitting a surface, computed in `f64` from the exact vertex positions.

use glam::{DVec2, DVec3};

use super::Ray;
use crate::scene::Geometry;

/// A ray/surface intersection.
///
/// The BVH finds *which* triangle is hit in `f32`; everything here is then recomputed in `f64`
/// against that triangle's world-space vertices, so `point` is accurate to `f64` round-off even
/// on UTM-sized coordinates (the drape projection of docs/theory.md §4 works on it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the ray (the ray's direction is a unit vector).
    pub t: f64,
    /// World point `origin + t·direction`.
    pub point: DVec3,
    /// Triangle index in the scene geometry.
    pub triangle: u32,
    /// Object index in the scene geometry.
    pub object: u32,
    /// Material slot (index into the scene's materials).
    pub material: u32,
    /// Barycentric weights of the triangle's three vertices (non-negative, sum 1).
    pub barycentric: [f64; 3],
    /// Unit geometric normal, turned to face the ray's origin.
    pub normal: DVec3,
    /// Interpolated texture coordinates, when the triangle has vertex UVs.
    pub uv: Option<DVec2>,
}

impl Hit {
    /// Refine a hit of `ray` on `triangle` found by the `f32` traversal at distance `t32`.
    ///
    /// Möller–Trumbore in `f64`; the barycentrics are clamped into the triangle (the `f32` test
    /// may accept a ray that passes within round-off of an edge). A ray parallel to the
    /// triangle's plane (det = 0 in `f64`) keeps the `f32` distance.
    pub fn refine(geometry: &Geometry, ray: &Ray, triangle: u32, t32: f32) -> Hit {
        let tri = geometry.triangles()[triangle as usize];
        let [p0, p1, p2] = geometry.vertices(triangle);
        let (e1, e2) = (p1 - p0, p2 - p0);
        let d = ray.direction;
        let pvec = d.cross(e2);
        let det = e1.dot(pvec);
        let (t, mut b1, mut b2);
        if det != 0.0 {
            let inv = 1.0 / det;
            let tvec = ray.origin - p0;
            let qvec = tvec.cross(e1);
            b1 = tvec.dot(pvec) * inv;
            b2 = d.dot(qvec) * inv;
            t = e2.dot(qvec) * inv;
        } else {
            t = t32 as f64;
            (b1, b2) = barycentric_of_point(ray.at(t), p0, e1, e2);
        }
        b1 = b1.clamp(0.0, 1.0);
        b2 = b2.clamp(0.0, 1.0);
        if b1 + b2 > 1.0 {
            let s = b1 + b2;
            b1 /= s;
            b2 /= s;
        }
        let b0 = (1.0 - b1 - b2).max(0.0);
        let mut normal = e1.cross(e2).normalize_or_zero();
        if normal.dot(d) > 0.0 {
            normal = -normal;
        }
        let uv = geometry
            .vertex_uvs(triangle)
            .map(|[u0, u1, u2]| u0 * b0 + u1 * b1 + u2 * b2);
        Hit {
            t,
            point: ray.at(t),
            triangle,
            object: tri.object,
            material: tri.material,
            barycentric: [b0, b1, b2],
            normal,
            uv,
        }
    }
}

/// Barycentric weights (of the second and third vertex) of the point of the triangle's plane
/// closest to `p`.
fn barycentric_of_point(p: DVec3, p0: DVec3, e1: DVec3, e2: DVec3) -> (f64, f64) {
    let w = p - p0;
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (w1, w2) = (w.dot(e1), w.dot(e2));
    let den = d11 * d22 - d12 * d12;
    if den == 0.0 {
        return (0.0, 0.0);
    }
    ((d22 * w1 - d12 * w2) / den, (d11 * w2 - d12 * w1) / den)
}
