//! What a ray sees: the closest surface that is really there (holes cut by `null` materials are
//! passed through, docs/theory.md §5) with its map evaluation, and whether the sun reaches a point.

use glam::DVec3;

use super::materials::ShadingMaterials;
use crate::maps::Evaluation;
use crate::trace::{Hit, Ray, Tracer};

/// A surface hit and what the maps make of it (never a hole).
#[derive(Debug, Clone, Copy)]
pub struct SurfaceHit {
    pub hit: Hit,
    pub evaluation: Evaluation,
}

/// Ray queries against the scene with its maps.
pub struct Surfaces<'a> {
    pub tracer: &'a Tracer,
    pub shading: &'a ShadingMaterials,
}

impl Surfaces<'_> {
    /// The maps read the tracer's hit record as it is.
    #[inline]
    fn evaluate(&self, hit: &Hit) -> Evaluation {
        self.shading.maps.evaluate(hit)
    }

    /// The closest surface along `ray` that is not a hole.
    ///
    /// The plain closest hit is tried first; only when it is a hole is the ray traced again
    /// with the hole test applied to every candidate. Both are pure functions of the ray, so
    /// the result does not depend on threads or tiles.
    #[inline]
    pub fn closest(&self, ray: &Ray) -> Option<SurfaceHit> {
        let hit = self.tracer.closest_hit(ray)?;
        let evaluation = self.evaluate(&hit);
        if !evaluation.is_hole() {
            return Some(SurfaceHit { hit, evaluation });
        }
        let hit = self
            .tracer
            .closest_hit_where(ray, |h| !self.evaluate(h).is_hole())?;
        Some(SurfaceHit {
            evaluation: self.evaluate(&hit),
            hit,
        })
    }

    /// Whether the sun (unit vector `to_sun`) reaches `hit`: no surface that is really there
    /// lies between (light passes through holes).
    #[inline]
    pub fn sunlit(&self, hit: &Hit, to_sun: DVec3) -> bool {
        let ray = self.tracer.shadow_ray(hit, to_sun);
        if self.shading.has_holes {
            !self
                .tracer
                .occluded_where(&ray, |h| !self.evaluate(h).is_hole())
        } else {
            !self.tracer.occluded(&ray)
        }
    }
}
