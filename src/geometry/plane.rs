//! The built-in `plane` object: a rectangle in the object's x-y plane.

use glam::{DVec2, DVec3};

use super::mesh::{Mesh, MeshTriangle};
use crate::error::{Error, Result};

/// A `size_x × size_y` rectangle centred on the object origin at z = 0, as two triangles with
/// UVs spanning [0, 1] (u along +x, v along +y, so (0, 0) is the corner at −x, −y).
pub fn plane_mesh(size_x: f64, size_y: f64) -> Result<Mesh> {
    if !(size_x.is_finite() && size_x > 0.0 && size_y.is_finite() && size_y > 0.0) {
        return Err(Error::invalid(format!(
            "plane size {size_x} × {size_y}: expected two finite positive lengths"
        )));
    }
    let (hx, hy) = (size_x / 2.0, size_y / 2.0);
    let positions = vec![
        DVec3::new(-hx, -hy, 0.0),
        DVec3::new(hx, -hy, 0.0),
        DVec3::new(hx, hy, 0.0),
        DVec3::new(-hx, hy, 0.0),
    ];
    let uvs = vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(0.0, 1.0),
    ];
    let tri = |v: [u32; 3]| MeshTriangle {
        v,
        uv: Some(v),
        group: None,
    };
    Ok(Mesh {
        positions,
        uvs,
        triangles: vec![tri([0, 1, 2]), tri([0, 2, 3])],
        groups: Vec::new(),
    })
}
