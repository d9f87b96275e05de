//! Map projection (docs/theory.md §4): from a ray hit to a texel of a map image.
//!
//! Read in this order:
//!
//! 1. [`Hit`](crate::trace::Hit) — what the ray tracer hands over (world point, barycentric
//!    weights, UV, normals, tangents …), read as it is;
//! 2. [`Extend`] — what lies beyond the image edge on one axis (repeat, mirror, clamp, none);
//! 3. [`TexelFrame`] — an image of W × H texels with its flips and extends: continuous grid
//!    coordinates → a [`Texel`], including the border rule;
//! 4. [`DrapeProjector`] — vertical (tiling) projection of a world point, docs/theory.md eq. 18;
//! 5. [`UvProjector`] — per-vertex texture coordinates, docs/theory.md eq. 19;
//! 6. [`Sampling`] and [`Bilinear`] — nearest texel or a bilinear blend of four;
//! 7. [`Projector`] — either projector behind one type, and [`ProjectorConfig`], the
//!    serde-friendly form the scene file holds.
//!
//! All of it is plain arithmetic on `f64` (world coordinates may be UTM metres) and allocates
//! nothing per hit.

mod config;
mod drape;
mod extend;
mod frame;
mod projector;
mod sample;
mod uv;

pub use config::{DrapeConfig, ProjectorConfig, UvConfig};
pub use drape::{DrapeProjector, Origin};
pub use extend::Extend;
pub use frame::{Texel, TexelFrame};
pub use projector::Projector;
pub use sample::{Bilinear, Sampling};
pub use uv::UvProjector;
