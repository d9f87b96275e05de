//! The scene's geometry in world space: every object's triangles, with the per-triangle record
//! the renderer needs (object, material slot, UVs) and the exact `f64` vertex positions.

use glam::{DVec2, DVec3};

use super::mesh::Mesh;
use super::transform::Transform;
use crate::error::{Error, Result};

/// Marks a triangle corner without texture coordinates.
const NO_UV: u32 = u32::MAX;

/// What kind of `[[object]]` a triangle came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectKind {
    Mesh,
    Plane,
    Heightfield,
}

/// One placed object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectInfo {
    pub name: String,
    pub kind: ObjectKind,
    /// Its triangles are `first_triangle .. first_triangle + n_triangles` of the geometry.
    pub first_triangle: u32,
    pub n_triangles: u32,
    /// Its vertices are `first_vertex ..` of [`Geometry::positions`].
    pub first_vertex: u32,
    /// The sample grid of a heightfield (set by [`Geometry::attach_grid`]), which lets the
    /// tracer walk the DEM instead of a BVH over its triangles.
    pub grid: Option<HeightfieldGrid>,
}

/// The DEM grid behind a heightfield object: `width × height` samples, sample (col, row) at
/// object-space `(col·cell[0], (height−1−row)·cell[1], z)` (see `heightfield_mesh`), placed in
/// the world by `transform`. Vertex `first_vertex + row·width + col` of the geometry is that
/// sample; the object's triangles are its cells' two triangles in row-major cell order, those
/// touching a nodata sample left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeightfieldGrid {
    pub width: u32,
    pub height: u32,
    pub cell: [f64; 2],
    pub transform: Transform,
}

/// One world-space triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// Indices into [`Geometry::positions`].
    pub v: [u32; 3],
    uv: [u32; 3],
    /// Index into [`Geometry::objects`].
    pub object: u32,
    /// Material slot: index into the scene's material list.
    pub material: u32,
}

/// All triangles of a scene, world space, `f64`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Geometry {
    positions: Vec<DVec3>,
    uvs: Vec<DVec2>,
    triangles: Vec<Triangle>,
    objects: Vec<ObjectInfo>,
}

/// Axis-aligned bounds in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: DVec3,
    pub max: DVec3,
}

impl Bounds {
    pub fn centre(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }
    /// The largest side length.
    pub fn extent(&self) -> f64 {
        (self.max - self.min).max_element()
    }
}

impl Geometry {
    pub fn new() -> Geometry {
        Geometry::default()
    }

    /// Place `mesh` in the world with `transform` and append its triangles as a new object.
    ///
    /// `group_material[g]` is the material slot of the triangles of `usemtl` group `g`;
    /// `default_material` that of triangles without a group (the caller has checked it exists
    /// when [`Mesh::has_ungrouped`]). Returns the new object's index.
    pub fn add_object(
        &mut self,
        name: impl Into<String>,
        kind: ObjectKind,
        mesh: &Mesh,
        transform: &Transform,
        group_material: &[u32],
        default_material: Option<u32>,
    ) -> Result<u32> {
        let name = name.into();
        let object = u32::try_from(self.objects.len()).expect("fewer than 2³² objects");
        let too_many = || {
            Error::invalid(format!(
                "object '{name}': the scene exceeds 2³² vertices or triangles"
            ))
        };
        let v0 = u32::try_from(self.positions.len()).map_err(|_| too_many())?;
        let uv0 = u32::try_from(self.uvs.len()).map_err(|_| too_many())?;
        let t0 = u32::try_from(self.triangles.len()).map_err(|_| too_many())?;
        if (v0 as u64 + mesh.positions.len() as u64) >= u32::MAX as u64
            || (t0 as u64 + mesh.triangles.len() as u64) >= u32::MAX as u64
            || (uv0 as u64 + mesh.uvs.len() as u64) >= NO_UV as u64
        {
            return Err(too_many());
        }
        self.positions.reserve(mesh.positions.len());
        if transform.is_identity() {
            self.positions.extend_from_slice(&mesh.positions);
        } else {
            self.positions
                .extend(mesh.positions.iter().map(|&p| transform.apply(p)));
        }
        self.uvs.extend_from_slice(&mesh.uvs);
        self.triangles.reserve(mesh.triangles.len());
        for t in &mesh.triangles {
            let material = match t.group {
                Some(g) => group_material[g as usize],
                None => default_material.ok_or_else(|| {
                    Error::invalid(format!("object '{name}' has faces without a material"))
                })?,
            };
            self.triangles.push(Triangle {
                v: t.v.map(|i| v0 + i),
                uv: t.uv.map_or([NO_UV; 3], |uv| uv.map(|i| uv0 + i)),
                object,
                material,
            });
        }
        self.objects.push(ObjectInfo {
            name,
            kind,
            first_triangle: t0,
            n_triangles: mesh.triangles.len() as u32,
            first_vertex: v0,
            grid: None,
        });
        Ok(object)
    }

    /// Record the DEM grid of the heightfield object just added (`object` must be the last
    /// one, of kind [`ObjectKind::Heightfield`], with `width × height` vertices).
    pub fn attach_grid(&mut self, object: u32, grid: HeightfieldGrid) -> Result<()> {
        let last = self.objects.len().checked_sub(1);
        let n_vertices = self.positions.len() as u64;
        let info = self
            .objects
            .get_mut(object as usize)
            .filter(|_| last == Some(object as usize))
            .ok_or_else(|| Error::invalid(format!("object {object} is not the last one added")))?;
        let samples = grid.width as u64 * grid.height as u64;
        if info.kind != ObjectKind::Heightfield || n_vertices - info.first_vertex as u64 != samples
        {
            return Err(Error::invalid(format!(
                "object '{}' is not a heightfield of {}×{} samples",
                info.name, grid.width, grid.height
            )));
        }
        info.grid = Some(grid);
        Ok(())
    }

    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }
    pub fn objects(&self) -> &[ObjectInfo] {
        &self.objects
    }
    pub fn n_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// The three world-space vertices of triangle `i`.
    #[inline]
    pub fn vertices(&self, i: u32) -> [DVec3; 3] {
        self.triangles[i as usize]
            .v
            .map(|k| self.positions[k as usize])
    }

    /// The vertex UVs of triangle `i`, if its face had texture coordinates.
    #[inline]
    pub fn vertex_uvs(&self, i: u32) -> Option<[DVec2; 3]> {
        let uv = self.triangles[i as usize].uv;
        (uv[0] != NO_UV).then(|| uv.map(|k| self.uvs[k as usize]))
    }

    /// Bounds of the vertices that triangles use (a heightfield's nodata samples are vertices
    /// no triangle uses); `None` for an empty geometry.
    pub fn bounds(&self) -> Option<Bounds> {
        if self.triangles.is_empty() {
            return None;
        }
        let mut min = DVec3::splat(f64::INFINITY);
        let mut max = DVec3::splat(f64::NEG_INFINITY);
        for t in &self.triangles {
            for &k in &t.v {
                let p = self.positions[k as usize];
                min = min.min(p);
                max = max.max(p);
            }
        }
        Some(Bounds { min, max })
    }
}
