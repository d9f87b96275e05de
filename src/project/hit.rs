//! `Hit`: the record of one ray–surface intersection that the projectors consume.

use glam::{DVec2, DVec3};

use crate::maps::MaterialId;

/// One ray hit, as the ray tracer reports it.
///
/// Everything is `f64`: world coordinates may be large (UTM metres), and a drape projector divides
/// them by a ground sample distance of centimetres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// The hit point in world coordinates (the drape projector uses x and y; z is ignored).
    pub point: DVec3,
    /// Index of the hit triangle in its object.
    pub triangle: u32,
    /// Barycentric weights of the triangle's vertices 0, 1, 2 at the hit (they sum to 1).
    pub barycentric: DVec3,
    /// The triangle's per-vertex texture coordinates (OBJ `vt`); all zero when `has_uvs` is
    /// false.
    ///
    /// Not an `Option`: with `None`, the bytes of the payload are left uninitialised, the
    /// optimiser may evaluate the UV interpolation speculatively on them, and when they happen to
    /// hold subnormal floats every hit pays microcode assists — measured at 4× the cost of a
    /// whole drape → material → texture evaluation. Zeros are always cheap.
    pub uvs: [DVec2; 3],
    /// Whether the geometry carries texture coordinates.
    pub has_uvs: bool,
    /// Index of the hit object (instance) in the scene.
    pub object: u32,
    /// The surface's own material, before any map changes it.
    pub material: MaterialId,
}

impl Hit {
    /// A hit at a world point on geometry without UVs (enough for drape-projected maps).
    pub fn at_point(point: DVec3, material: MaterialId) -> Self {
        Hit {
            point,
            triangle: 0,
            barycentric: DVec3::new(1.0, 0.0, 0.0),
            uvs: [DVec2::ZERO; 3],
            has_uvs: false,
            object: 0,
            material,
        }
    }

    /// The same hit on a triangle with vertex texture coordinates `uvs`.
    pub fn with_uvs(mut self, uvs: [DVec2; 3]) -> Self {
        self.uvs = uvs;
        self.has_uvs = true;
        self
    }

    /// The texture coordinate at the hit: the barycentric interpolation
    /// (u, v) = Σᵢ bᵢ·(uᵢ, vᵢ) of the vertex UVs (docs/theory.md §4, UV projector). `None` without
    /// UVs.
    #[inline]
    pub fn uv(&self) -> Option<DVec2> {
        if !self.has_uvs {
            return None;
        }
        let [a, b, c] = self.uvs;
        let w = self.barycentric;
        Some(a * w.x + b * w.y + c * w.z)
    }
}
