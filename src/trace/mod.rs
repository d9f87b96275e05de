//! Ray tracing: the bounding-volume hierarchy over the scene triangles, closest-hit and
//! occlusion queries, and the tiled parallel traversal the renderer drives.

mod heightfield;
mod hit;
mod intersect;
mod ray;
mod tiles;
mod tracer;
mod wide_bvh;

pub use hit::Hit;
pub use intersect::{LocalTriangle, ShearedRay, intersect, local_triangle};
pub use ray::Ray;
pub use tiles::{TileOrder, render_strips, thread_pool};
pub use tracer::{HeightfieldTracing, Tracer};
