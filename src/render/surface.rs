//! What a ray sees: the closest surface that is really there (holes cut by `null` materials are
//! passed through, docs/theory.md §5) with its map evaluation, and whether the sun reaches a point.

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

    /// The closest surface that is not a hole along every ray of `rays`: the hits into `hits`
    /// and what the maps make of them into `evaluations` (both cleared first; an empty
    /// evaluation where a ray hits nothing).
    ///
    /// The plain closest hits are traced first, in packets ([`Tracer::closest_hits`], the same
    /// hits as one by one); only a ray whose hit is a hole is traced again, with the hole test
    /// applied to every candidate, and its hit replaced in place (so no hit record is copied).
    /// Both are pure functions of the ray, so the result does not depend on threads or tiles.
    pub fn closest_each(
        &self,
        rays: &[Ray],
        hits: &mut Vec<Option<Hit>>,
        evaluations: &mut Vec<Evaluation>,
    ) {
        self.tracer.closest_hits(rays, hits);
        evaluations.clear();
        for (ray, slot) in rays.iter().zip(hits.iter_mut()) {
            let Some(hit) = slot else {
                evaluations.push(Evaluation::start());
                continue;
            };
            let evaluation = self.evaluate(hit);
            if !evaluation.is_hole() {
                evaluations.push(evaluation);
                continue;
            }
            *slot = self
                .tracer
                .closest_hit_where(ray, |h| !self.evaluate(h).is_hole());
            evaluations.push(
                slot.as_ref()
                    .map_or_else(Evaluation::start, |h| self.evaluate(h)),
            );
        }
    }

    /// For shadow rays `rays` (from [`Tracer::shadow_ray`] towards the sun), whether a surface
    /// that is really there blocks each, into `blocked` (cleared first): light passes through
    /// holes. Traced in packets ([`Tracer::occluded_each`]).
    pub fn shadowed_each(&self, rays: &[Ray], blocked: &mut Vec<bool>) {
        if self.shading.has_holes {
            self.tracer
                .occluded_each_where(rays, |_, h| !self.evaluate(h).is_hole(), blocked);
        } else {
            self.tracer.occluded_each(rays, blocked);
        }
    }
}
