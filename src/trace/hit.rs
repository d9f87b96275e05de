//! `Hit`: the one record of a ray hitting a surface. The tracer builds it once, in `f64` from the
//! exact vertex positions; the projectors and maps above read it as it is (after pbrt-v4's
//! `SurfaceInteraction`).

use glam::{DVec2, DVec3};

use super::Ray;
use crate::geometry::{Geometry, MaterialId};

/// A ray/surface intersection and the surface's local geometry there.
///
/// The BVH finds *which* triangle is hit in `f32`; everything here is then recomputed in `f64`
/// against that triangle's world-space vertices, so `point` is accurate to `f64` round-off even
/// on UTM-sized coordinates (the drape projection of docs/theory.md eq. 18 works on it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the ray (the ray's direction is a unit vector).
    pub t: f64,
    /// World point `origin + t·direction` (the drape projector uses x and y).
    pub point: DVec3,
    /// Barycentric weights (b₀, b₁, b₂) of the triangle's vertices 0, 1, 2 at the hit
    /// (non-negative, sum 1).
    pub barycentric: DVec3,
    /// Texture coordinate at the hit, (u, v) = Σₙ bₙ (uₙ, vₙ) (docs/theory.md eq. 19), when
    /// `has_uvs`; zero otherwise. Read it through [`Hit::uv`].
    ///
    /// Not an `Option`: with `None`, the bytes of the payload are left uninitialised, the
    /// optimiser may evaluate the UV arithmetic speculatively on them, and when they happen to
    /// hold subnormal floats every hit pays microcode assists — measured at 4× the cost of a
    /// whole drape → material → texture evaluation. Zeros are always cheap.
    pub uv_or_zero: DVec2,
    /// Whether the triangle carries vertex texture coordinates (OBJ `vt`).
    pub has_uvs: bool,
    /// Unit geometric normal of the triangle's plane, turned to face the ray's origin.
    pub normal: DVec3,
    /// Unit shading normal, on the same side as `normal`. Interpolated vertex normals would go
    /// here; no mesh carries them yet (OBJ `vn` is read and ignored), so it equals `normal`.
    pub shading_normal: DVec3,
    /// ∂p/∂u and ∂p/∂v: how the world point moves with the texture coordinates on this
    /// triangle (docs/theory.md eq. 32). Without UVs, or when the triangle's UVs are degenerate
    /// (collinear), a unit frame (∂p/∂u, ∂p/∂v, n) around the unflipped geometric normal n
    /// instead, right-handed, the same for every hit on the triangle.
    pub dpdu: DVec3,
    pub dpdv: DVec3,
    /// Triangle index in the scene geometry.
    pub triangle: u32,
    /// Object index in the scene geometry.
    pub object: u32,
    /// The surface's own material (its triangle's material slot), before any map changes it.
    pub material: MaterialId,
}

impl Hit {
    /// Refine a hit of `ray` on `triangle` found by the `f32` traversal at distance `t32`.
    ///
    /// Möller–Trumbore in `f64`; the barycentrics are clamped into the triangle (the `f32` test
    /// may accept a ray that passes within round-off of an edge). A ray parallel to the
    /// triangle's plane (det = 0 in `f64`) keeps the `f32` distance.
    pub fn refine(geometry: &Geometry, ray: &Ray, triangle: u32, t32: f32) -> Hit {
        Hit::refine_on(&TriangleFrame::of(geometry, triangle), ray, t32)
    }

    /// [`Hit::refine`] on a triangle whose frame is already known: the same hit, bit for bit
    /// (many rays of a pixel hit the same triangle, and its frame costs a square root, a
    /// division and the tangents).
    pub fn refine_on(frame: &TriangleFrame, ray: &Ray, t32: f32) -> Hit {
        let TriangleFrame {
            p0,
            e1,
            e2,
            geometric,
            ..
        } = *frame;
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
            (b1, b2) = onto_edge(b1, b2);
        }
        let b0 = (1.0 - b1 - b2).max(0.0);
        let normal = if geometric.dot(d) > 0.0 {
            -geometric
        } else {
            geometric
        };
        let (uv_or_zero, has_uvs) = match frame.uvs {
            Some([u0, u1, u2]) => (u0 * b0 + u1 * b1 + u2 * b2, true),
            None => (DVec2::ZERO, false),
        };
        Hit {
            t,
            point: ray.at(t),
            barycentric: DVec3::new(b0, b1, b2),
            uv_or_zero,
            has_uvs,
            normal,
            shading_normal: normal,
            dpdu: frame.dpdu,
            dpdv: frame.dpdv,
            triangle: frame.triangle,
            object: frame.object,
            material: frame.material,
        }
    }

    /// A hit built by hand at a world point, on a surface facing +z without UVs (tests and
    /// benchmarks of drape-projected maps, which read only the point and the material):
    /// triangle and object 0, barycentrics (1, 0, 0), t = 0, tangents +x and +y.
    pub fn at_point(point: DVec3, material: MaterialId) -> Self {
        Hit {
            t: 0.0,
            point,
            barycentric: DVec3::new(1.0, 0.0, 0.0),
            uv_or_zero: DVec2::ZERO,
            has_uvs: false,
            normal: DVec3::Z,
            shading_normal: DVec3::Z,
            dpdu: DVec3::X,
            dpdv: DVec3::Y,
            triangle: 0,
            object: 0,
            material,
        }
    }

    /// The same hit on a triangle with vertex texture coordinates `uvs`: its UV becomes their
    /// interpolation at the hit's barycentrics (docs/theory.md eq. 19). The tangents are left as
    /// they are (a hand-built hit has no vertex positions).
    pub fn with_uvs(mut self, uvs: [DVec2; 3]) -> Self {
        let [a, b, c] = uvs;
        let w = self.barycentric;
        self.uv_or_zero = a * w.x + b * w.y + c * w.z;
        self.has_uvs = true;
        self
    }

    /// The texture coordinate at the hit (docs/theory.md eq. 19); `None` without UVs.
    #[inline]
    pub fn uv(&self) -> Option<DVec2> {
        self.has_uvs.then_some(self.uv_or_zero)
    }
}

/// What [`Hit::refine`] needs of a triangle, the same for every hit on it: its first vertex and
/// edges, unit geometric normal, vertex UVs, tangents (docs/theory.md eq. 32), object and
/// material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleFrame {
    /// Triangle index in the scene geometry.
    pub triangle: u32,
    p0: DVec3,
    e1: DVec3,
    e2: DVec3,
    /// Unit normal of the triangle's plane, (p₁ − p₀) × (p₂ − p₀) normalised, not turned.
    geometric: DVec3,
    uvs: Option<[DVec2; 3]>,
    dpdu: DVec3,
    dpdv: DVec3,
    object: u32,
    material: MaterialId,
}

impl TriangleFrame {
    /// The frame of `triangle` of `geometry`.
    pub fn of(geometry: &Geometry, triangle: u32) -> TriangleFrame {
        let tri = geometry.triangles()[triangle as usize];
        let [p0, p1, p2] = geometry.vertices(triangle);
        let (e1, e2) = (p1 - p0, p2 - p0);
        let geometric = e1.cross(e2).normalize_or_zero();
        let uvs = geometry.vertex_uvs(triangle);
        let (dpdu, dpdv) = uv_tangents([p0, p1, p2], uvs, geometric);
        TriangleFrame {
            triangle,
            p0,
            e1,
            e2,
            geometric,
            uvs,
            dpdu,
            dpdv,
            object: tri.object,
            material: MaterialId(tri.material as u16),
        }
    }
}

/// ∂p/∂u and ∂p/∂v of the triangle `p` with vertex texture coordinates `uvs`
/// (docs/theory.md eq. 32): the solution of
///
/// ```text
/// p₁ − p₀ = ∂p/∂u·(u₁ − u₀) + ∂p/∂v·(v₁ − v₀)
/// p₂ − p₀ = ∂p/∂u·(u₂ − u₀) + ∂p/∂v·(v₂ − v₀)
/// ```
///
/// by Cramer's rule. When there are no UVs, or the UV triangle is degenerate (its determinant
/// is zero or lost in round-off against the UV edges' lengths, or the result is not finite), a
/// right-handed orthonormal frame around the unit geometric normal `n` instead (Duff et al.
/// 2017, glam's `any_orthonormal_pair`), so that callers always get two finite tangents.
pub fn uv_tangents(p: [DVec3; 3], uvs: Option<[DVec2; 3]>, n: DVec3) -> (DVec3, DVec3) {
    if let Some([uv0, uv1, uv2]) = uvs {
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let (d1, d2) = (uv1 - uv0, uv2 - uv0);
        let det = d1.x * d2.y - d1.y * d2.x;
        if det.abs() > 4.0 * f64::EPSILON * d1.length() * d2.length() {
            let inv = 1.0 / det;
            let dpdu = (e1 * d2.y - e2 * d1.y) * inv;
            let dpdv = (e2 * d1.x - e1 * d2.x) * inv;
            if dpdu.is_finite() && dpdv.is_finite() {
                return (dpdu, dpdv);
            }
        }
    }
    fallback_frame(n)
}

/// Two unit tangents (t₁, t₂) with t₁ × t₂ = n for a unit `n` (+x, +y for a zero `n`).
fn fallback_frame(n: DVec3) -> (DVec3, DVec3) {
    if n == DVec3::ZERO || !n.is_finite() {
        return (DVec3::X, DVec3::Y);
    }
    n.any_orthonormal_pair()
}

/// Barycentric weights (b₁, b₂) with b₁ + b₂ > 1 scaled back onto the triangle's far edge.
///
/// Out of line and cold: the `f32` test accepts such a hit only within round-off of that edge,
/// and inlined, the compiler computed these divisions for every hit, on the path to the result.
#[cold]
#[inline(never)]
fn onto_edge(b1: f64, b2: f64) -> (f64, f64) {
    let s = b1 + b2;
    (b1 / s, b2 / s)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-worked triangle: p₀ = (1, 2, 3), p₁ = p₀ + (2, 0, 0), p₂ = p₀ + (1, 3, 0) with
    /// UVs (0, 0), (0.5, 0), (0, 0.25). By eq. 32: det = 0.5·0.25 − 0·0 = 0.125,
    /// ∂p/∂u = ((2,0,0)·0.25 − (1,3,0)·0)/0.125 = (4, 0, 0),
    /// ∂p/∂v = ((1,3,0)·0.5 − (2,0,0)·0)/0.125 = (4, 12, 0).
    #[test]
    fn tangents_of_a_hand_worked_triangle_are_exact() {
        let p0 = DVec3::new(1.0, 2.0, 3.0);
        let p = [
            p0,
            p0 + DVec3::new(2.0, 0.0, 0.0),
            p0 + DVec3::new(1.0, 3.0, 0.0),
        ];
        let uvs = [DVec2::ZERO, DVec2::new(0.5, 0.0), DVec2::new(0.0, 0.25)];
        let (dpdu, dpdv) = uv_tangents(p, Some(uvs), DVec3::Z);
        assert_eq!(dpdu, DVec3::new(4.0, 0.0, 0.0));
        assert_eq!(dpdv, DVec3::new(4.0, 12.0, 0.0));
        // The defining equations: ∂p/∂u·Δu + ∂p/∂v·Δv reproduces every edge.
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let d = uvs[j] - uvs[i];
            assert_eq!(dpdu * d.x + dpdv * d.y, p[j] - p[i], "edge {i}→{j}");
        }
    }

    #[test]
    fn tangents_reproduce_the_edges_of_a_general_triangle() {
        let p = [
            DVec3::new(500_123.25, 4_200_456.5, 812.0),
            DVec3::new(500_131.0, 4_200_449.75, 815.5),
            DVec3::new(500_118.5, 4_200_441.0, 809.25),
        ];
        let uvs = [
            DVec2::new(0.125, 0.75),
            DVec2::new(0.875, 0.625),
            DVec2::new(0.25, 0.0625),
        ];
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let (dpdu, dpdv) = uv_tangents(p, Some(uvs), n);
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let d = uvs[j] - uvs[i];
            let e = p[j] - p[i];
            let err = (dpdu * d.x + dpdv * d.y - e).length();
            assert!(err < 1e-12 * e.length().max(1.0), "edge {i}→{j}: {err}");
        }
        // Both tangents lie in the triangle's plane.
        assert!(dpdu.dot(n).abs() < 1e-12 * dpdu.length());
        assert!(dpdv.dot(n).abs() < 1e-12 * dpdv.length());
    }

    #[test]
    fn degenerate_or_missing_uvs_give_a_right_handed_unit_frame() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let n = DVec3::new(0.0, 0.6, 0.8);
        let collinear = [DVec2::ZERO, DVec2::new(0.5, 0.5), DVec2::new(1.0, 1.0)];
        let same = [DVec2::splat(0.3); 3];
        for uvs in [None, Some(collinear), Some(same)] {
            let (a, b) = uv_tangents(p, uvs, n);
            assert!((a.length() - 1.0).abs() < 1e-15 && (b.length() - 1.0).abs() < 1e-15);
            assert!(a.dot(b).abs() < 1e-15 && a.dot(n).abs() < 1e-15);
            assert!((a.cross(b) - n).length() < 1e-15, "{uvs:?}");
        }
        assert_eq!(uv_tangents(p, None, DVec3::ZERO), (DVec3::X, DVec3::Y));
    }

    #[test]
    fn a_refined_hit_carries_the_triangles_tangents() {
        use crate::geometry::{ObjectKind, Transform, plane_mesh};
        let mut g = Geometry::new();
        // A 4 × 2 plane (UVs span [0, 1]² along +x, +y), rotated 90° about z: u runs along +y.
        let t = Transform::new([10.0, 20.0, 0.0], [0.0, 0.0, 90.0], [1.0; 3]).unwrap();
        let mesh = plane_mesh(4.0, 2.0).unwrap();
        g.add_object("p", ObjectKind::Plane, &mesh, &t, &[], Some(2))
            .unwrap();
        let ray = Ray::new(DVec3::new(10.25, 20.5, 5.0), DVec3::NEG_Z);
        for triangle in 0..2 {
            let h = Hit::refine(&g, &ray, triangle, 5.0);
            assert!(
                (h.dpdu - DVec3::new(0.0, 4.0, 0.0)).length() < 1e-12,
                "{}",
                h.dpdu
            );
            assert!(
                (h.dpdv - DVec3::new(-2.0, 0.0, 0.0)).length() < 1e-12,
                "{}",
                h.dpdv
            );
            assert_eq!(h.shading_normal, h.normal);
            assert_eq!(h.material, MaterialId(2));
        }
    }
}
