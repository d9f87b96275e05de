//! Geometry: triangle meshes in object space, their placement in the world, and the scene's
//! world-space triangles with their bounds.
//!
//! Read in this order:
//!
//! 1. [`Mesh`] — positions, texture coordinates and triangles of one object in its own frame;
//! 2. [`read_obj`], [`plane_mesh`], [`heightfield_mesh`] — the three ways a mesh is made (an OBJ
//!    file, the built-in plane, a DEM raster);
//! 3. [`Transform`] — an object's placement: scale, rotate, translate;
//! 4. [`Geometry`] — every placed object's [`Triangle`]s in world space, `f64`, with their
//!    [`Bounds`];
//! 5. [`MaterialId`] — the small integer a triangle's material slot and a hit's material are.
//!
//! Nothing here knows about scene files, maps or rays: the ray tracer (`trace`) is built over a
//! [`Geometry`], and the scene loader (`scene`) fills one.

mod heightfield;
mod material_id;
mod mesh;
mod obj;
mod plane;
mod scene_geometry;
mod transform;

pub use heightfield::{HeightfieldParams, heightfield_mesh};
pub use material_id::MaterialId;
pub use mesh::{MaterialGroup, Mesh, MeshTriangle};
pub use obj::{parse_obj, read_obj};
pub use plane::plane_mesh;
pub use scene_geometry::{Bounds, Geometry, HeightfieldGrid, ObjectInfo, ObjectKind, Triangle};
pub use transform::Transform;
