//! The built-in `heightfield` object: a terrain surface from a DEM raster.

use glam::{DVec2, DVec3};

use super::mesh::{Mesh, MeshTriangle};
use crate::error::{Error, Result};
use crate::io::raster::Raster;

/// How DEM samples become terrain vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeightfieldParams {
    /// Distance between DEM samples along x (columns) and y (rows), world units.
    pub cell: [f64; 2],
    /// `z = value · height_scale + height_offset`.
    pub height_scale: f64,
    pub height_offset: f64,
    /// A DEM value meaning "no data": triangles touching such a sample are left out (a hole).
    pub nodata: Option<f64>,
}

/// Triangulate a single-band DEM of W × H samples into (W−1)·(H−1) cells of two triangles.
///
/// Sample (col, row) becomes the vertex `(col·cell_x, (H−1−row)·cell_y, z)`: the lower-left
/// sample sits at the object origin, x grows with columns and y with *decreasing* rows, so north
/// is up as in the image. UVs span [0, 1]: `u = col/(W−1)`, `v = 1 − row/(H−1)` (v up, OBJ
/// convention), so a UV-projected map covers the DEM exactly, upper-left on upper-left. Each cell
/// is split along its top-left → bottom-right diagonal.
pub fn heightfield_mesh(dem: &Raster, params: &HeightfieldParams) -> Result<Mesh> {
    let src = dem.source().display();
    let [cx, cy] = params.cell;
    if !(cx.is_finite() && cx > 0.0 && cy.is_finite() && cy > 0.0) {
        return Err(Error::invalid(format!(
            "{src}: cell size {cx} × {cy}: expected finite positive lengths"
        )));
    }
    if !(params.height_scale.is_finite() && params.height_offset.is_finite()) {
        return Err(Error::invalid(format!(
            "{src}: height_scale {} and height_offset {} must be finite",
            params.height_scale, params.height_offset
        )));
    }
    if dem.bands() != 1 {
        return Err(Error::invalid(format!(
            "{src} has {} bands: a DEM needs exactly one (choose it with `band`)",
            dem.bands()
        )));
    }
    let (w, h) = (dem.width(), dem.height());
    if w < 2 || h < 2 {
        return Err(Error::invalid(format!(
            "{src} is {w}×{h} samples: a heightfield needs at least 2×2"
        )));
    }
    if (w as u64) * (h as u64) > u32::MAX as u64 {
        return Err(Error::invalid(format!(
            "{src} is {w}×{h} samples: too many vertices (> 2³²)"
        )));
    }
    let mut positions = Vec::with_capacity(w * h);
    let mut uvs = Vec::with_capacity(w * h);
    let mut valid = Vec::with_capacity(w * h);
    for row in 0..h {
        for col in 0..w {
            let value = dem.value(0, col, row);
            valid.push(params.nodata != Some(value));
            let z = value * params.height_scale + params.height_offset;
            positions.push(DVec3::new(col as f64 * cx, (h - 1 - row) as f64 * cy, z));
            uvs.push(DVec2::new(
                col as f64 / (w - 1) as f64,
                1.0 - row as f64 / (h - 1) as f64,
            ));
        }
    }
    let mut triangles = Vec::with_capacity(2 * (w - 1) * (h - 1));
    let idx = |col: usize, row: usize| (row * w + col) as u32;
    for row in 0..h - 1 {
        for col in 0..w - 1 {
            let (tl, tr) = (idx(col, row), idx(col + 1, row));
            let (bl, br) = (idx(col, row + 1), idx(col + 1, row + 1));
            for v in [[tl, bl, br], [tl, br, tr]] {
                if v.iter().all(|&i| valid[i as usize]) {
                    triangles.push(MeshTriangle {
                        v,
                        uv: Some(v),
                        group: None,
                    });
                }
            }
        }
    }
    if triangles.is_empty() {
        return Err(Error::invalid(format!(
            "{src}: every cell touches a nodata sample ({:?}): the heightfield would be empty",
            params.nodata
        )));
    }
    Ok(Mesh {
        positions,
        uvs,
        triangles,
        groups: Vec::new(),
    })
}
