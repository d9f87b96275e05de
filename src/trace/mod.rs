//! Ray tracing: the bounding-volume hierarchy over the scene triangles, closest-hit and
//! occlusion queries, and the tiled parallel traversal the renderer drives.

mod cpu_clock;
mod heightfield;
mod hit;
mod intersect;
mod packet;
mod parallel;
mod ray;
mod tiles;
mod tracer;
mod wide_bvh;

pub use cpu_clock::thread_cpu_seconds;
pub use hit::{Hit, TriangleFrame};
pub use intersect::{LocalTriangle, ShearedRay, intersect, local_triangle};
pub use ray::Ray;
pub use tiles::{StripTimes, TileOrder, render_strips, thread_pool};
pub use tracer::{HeightfieldTracing, Tracer};
