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
        self.surface_of(ray, hit)
    }

    /// [`Surfaces::closest`] of every ray of `rays`, split in two: the hits into `hits` and
    /// what the maps make of them into `evaluations` (both cleared first; an empty evaluation
    /// where a ray hits nothing). The plain closest hits are traced in packets
    /// ([`Tracer::closest_hits`], the same hits); a hit that is a hole is replaced in place by
    /// the closest surface behind it, so no hit record is copied.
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

    /// The surface of `ray`'s plain closest hit `hit`, or — when that is a hole — the closest
    /// one behind it that is not.
    #[inline]
    fn surface_of(&self, ray: &Ray, hit: Hit) -> Option<SurfaceHit> {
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

    /// For shadow rays `rays` (from [`Tracer::shadow_ray`]), whether a surface that is really
    /// there blocks each, into `blocked` (cleared first): [`Surfaces::sunlit`]'s test, negated,
    /// traced in packets.
    pub fn shadowed_each(&self, rays: &[Ray], blocked: &mut Vec<bool>) {
        if self.shading.has_holes {
            self.tracer
                .occluded_each_where(rays, |_, h| !self.evaluate(h).is_hole(), blocked);
        } else {
            self.tracer.occluded_each(rays, blocked);
        }
    }
}
