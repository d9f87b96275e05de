//! The view check: a grid of test rays across the image warns when the camera sees nothing.

use super::Loader;
use crate::scene::camera::Camera;
use crate::trace::Tracer;

/// Side of the grid of test rays that checks the camera sees something.
const VIEW_CHECK_GRID: u32 = 32;

impl Loader<'_> {
    /// Warn when a grid of test rays across the image hits nothing.
    pub(super) fn check_view(&mut self, camera: &Camera, tracer: &Tracer) {
        let (w, h) = (camera.width(), camera.height());
        let (nx, ny) = (w.min(VIEW_CHECK_GRID), h.min(VIEW_CHECK_GRID));
        let coord = |k: u32, n: u32, size: u32| {
            if n == 1 {
                size as f64 / 2.0
            } else {
                0.5 + (size as f64 - 1.0) * k as f64 / (n - 1) as f64
            }
        };
        let any = (0..ny).any(|j| {
            (0..nx).any(|i| {
                tracer
                    .closest_hit(&camera.ray_through(coord(i, nx, w), coord(j, ny, h)))
                    .is_some()
            })
        });
        if !any {
            let b = tracer.bounds();
            self.warnings.push(format!(
                "the camera sees nothing: none of {} test rays across its {w}×{h} image hits a surface \
                 (scene bounds x {}…{}, y {}…{}, z {}…{}); check [camera]",
                nx * ny,
                b.min.x,
                b.max.x,
                b.min.y,
                b.max.y,
                b.min.z,
                b.max.z
            ));
        }
    }
}
