//! `UvProjector`: texture coordinates carried by the geometry (docs/theory.md eq. 19).

use glam::DVec2;

use super::frame::{Texel, TexelFrame};

/// Reads the map at the hit's interpolated texture coordinate (u, v):
/// col = u·W, row = (1 − v)·H (the OBJ convention: v grows upwards, image rows downwards).
///
/// u, v outside [0, 1] follow the frame's extend rules, exactly like a drape beyond the image
/// edge; the border rule is the same half-open one, so u = 1 (col = W) is the first column of the
/// next tile — with `repeat` that is column 0, with `clamp` or `mirror` column W − 1, and with
/// `none` it is off the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvProjector {
    frame: TexelFrame,
}

impl UvProjector {
    pub fn new(frame: TexelFrame) -> Self {
        UvProjector { frame }
    }

    pub fn frame(&self) -> &TexelFrame {
        &self.frame
    }

    /// Grid coordinates (col, row) of texture coordinate `uv`.
    #[inline]
    pub fn grid(&self, uv: DVec2) -> DVec2 {
        DVec2::new(
            uv.x * self.frame.width() as f64,
            (1.0 - uv.y) * self.frame.height() as f64,
        )
    }

    /// The texel at texture coordinate `uv`.
    #[inline]
    pub fn texel(&self, uv: DVec2) -> Option<Texel> {
        self.frame.nearest(self.grid(uv))
    }
}
