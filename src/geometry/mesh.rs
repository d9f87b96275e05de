//! A triangle mesh in its own object coordinates: what an OBJ file, a plane or a heightfield
//! becomes before it is placed in the world.

use glam::{DVec2, DVec3};

/// One triangle of a [`Mesh`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshTriangle {
    /// Indices into [`Mesh::positions`].
    pub v: [u32; 3],
    /// Indices into [`Mesh::uvs`], when the face has texture coordinates.
    pub uv: Option<[u32; 3]>,
    /// Index into [`Mesh::groups`] (the OBJ `usemtl` in force), `None` before any `usemtl`.
    pub group: Option<u32>,
}

/// A material group: the faces that follow one `usemtl` name.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialGroup {
    pub name: String,
    /// 1-based line of the first `usemtl` with this name (for messages).
    pub line: usize,
}

/// Positions, texture coordinates and triangles of one object, in object space.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    /// Texture coordinates (u, v), v up (OBJ convention).
    pub uvs: Vec<DVec2>,
    pub triangles: Vec<MeshTriangle>,
    pub groups: Vec<MaterialGroup>,
}

impl Mesh {
    /// True when some triangle carries no `usemtl` group (it takes the object's own material).
    pub fn has_ungrouped(&self) -> bool {
        self.triangles.iter().any(|t| t.group.is_none())
    }
}
