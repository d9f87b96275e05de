//! A ray in world space, in `f64` so that hit points keep full precision on large (UTM-sized)
//! coordinates. The tracer converts it to `f32` in its own local frame for the BVH.

use glam::DVec3;

/// A ray `origin + t·direction` for `t` in `[t_min, t_max]`; `direction` is a unit vector, so `t`
/// is a distance in world units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub direction: DVec3,
    pub t_min: f64,
    pub t_max: f64,
}

impl Ray {
    /// A ray from `origin` along `direction` (normalised here), unbounded beyond the origin.
    ///
    /// `direction` must be finite and non-zero; callers construct it from validated camera and
    /// sun parameters.
    pub fn new(origin: DVec3, direction: DVec3) -> Ray {
        Ray {
            origin,
            direction: direction.normalize(),
            t_min: 0.0,
            t_max: f64::INFINITY,
        }
    }

    /// The same ray restricted to `[t_min, t_max]`.
    pub fn with_range(mut self, t_min: f64, t_max: f64) -> Ray {
        self.t_min = t_min;
        self.t_max = t_max;
        self
    }

    /// The point at distance `t`, in `f64`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.direction * t
    }
}
