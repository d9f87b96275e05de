//! Packets of rays (`Tracer::closest_hits`, `Tracer::occluded_each`) give every ray exactly
//! what it gets traced alone — the same hit record bit for bit, the same occlusion — for
//! coherent packets (a pixel's parallel camera rays, shadow rays to the sun from neighbouring
//! hits), for rays that have nothing in common, for rays that see nothing (origins beyond
//! `f32`), for ranges, filters that cut holes, counts that are not multiples of the packet
//! size, and heightfields walked on their grid as well as in the BVH.

use glam::DVec3;
use mottle::geometry::{Geometry, ObjectKind, Transform, plane_mesh};
use mottle::trace::{HeightfieldTracing, Hit, Ray, Tracer};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

use super::heightfield::{random_rays, terrain};
use super::queries::{random_direction, random_soup};

/// Rays in groups of `n` as a renderer makes them: parallel, from a `size`-wide square.
fn coherent(rng: &mut ChaCha8Rng, centre: DVec3, size: f64, dir: DVec3, n: usize) -> Vec<Ray> {
    let (u, v) = dir.any_orthonormal_pair();
    (0..n)
        .map(|_| {
            let o = centre
                + u * rng.random_range(-0.5..0.5) * size
                + v * rng.random_range(-0.5..0.5) * size;
            Ray::new(o, dir)
        })
        .collect()
}

/// Packet queries equal single-ray ones on `rays`, with and without a hole filter; returns
/// (hits, blocked shadow rays).
fn packets_agree(tracer: &Tracer, rays: &[Ray], sun: DVec3) -> (usize, usize) {
    let keep = |h: &Hit| h.triangle % 5 != 2;
    let mut hits = Vec::new();
    tracer.closest_hits(rays, &mut hits);
    assert_eq!(hits.len(), rays.len());
    for (ray, hit) in rays.iter().zip(&hits) {
        assert_eq!(*hit, tracer.closest_hit(ray), "closest hit of {ray:?}");
    }
    let mut blocked = Vec::new();
    tracer.occluded_each(rays, &mut blocked);
    assert_eq!(blocked.len(), rays.len());
    for (ray, &b) in rays.iter().zip(&blocked) {
        assert_eq!(b, tracer.occluded(ray), "occlusion of {ray:?}");
    }
    // The filter sees the ray's own index.
    tracer.occluded_each_where(
        rays,
        |k, h| {
            assert!(k < rays.len());
            keep(h)
        },
        &mut blocked,
    );
    for (ray, &b) in rays.iter().zip(&blocked) {
        assert_eq!(b, tracer.occluded_where(ray, keep), "filtered {ray:?}");
    }
    // Shadow rays from the hits, towards one sun: coherent when the camera rays were.
    let shadow: Vec<Ray> = hits
        .iter()
        .flatten()
        .map(|h| tracer.shadow_ray(h, sun))
        .collect();
    tracer.occluded_each(&shadow, &mut blocked);
    for (ray, &b) in shadow.iter().zip(&blocked) {
        assert_eq!(b, tracer.occluded(ray), "shadow ray {ray:?}");
    }
    (
        hits.iter().flatten().count(),
        blocked.iter().filter(|&&b| b).count(),
    )
}

#[test]
fn packets_equal_single_rays_on_random_triangles() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let tracer = Tracer::new(random_soup(&mut rng, 400)).unwrap();
    let sun = DVec3::new(0.3, 0.2, 0.9).normalize();
    let (mut hits, mut blocked) = (0, 0);
    for k in 0..300 {
        // A packet of 1 to 20 rays: coherent, or with nothing in common.
        let n = 1 + k % 20;
        let o = DVec3::new(
            rng.random_range(-15.0..15.0),
            rng.random_range(-15.0..15.0),
            rng.random_range(-15.0..15.0),
        );
        let mut rays = if k % 3 == 0 {
            (0..n)
                .map(|_| Ray::new(o, random_direction(&mut rng)))
                .collect()
        } else {
            let dir = random_direction(&mut rng);
            coherent(&mut rng, o, 0.5, dir, n)
        };
        // Bounded ranges, and a ray whose origin no f32 holds (it sees nothing).
        if k % 4 == 1 {
            for r in &mut rays {
                *r = r.with_range(0.3, rng.random_range(1.0..25.0));
            }
        }
        if k % 7 == 3 {
            rays[n / 2] = Ray::new(DVec3::new(1e300, 0.0, 0.0), -DVec3::X);
        }
        let (h, b) = packets_agree(&tracer, &rays, sun);
        hits += h;
        blocked += b;
    }
    assert!(hits > 500 && blocked > 50, "{hits} hits, {blocked} blocked");
}

/// A 120 × 90-cell terrain (relief 0–60 m) with nodata holes, and a tilted 6 m panel above it.
pub(super) fn terrain_with_holes_and_panel() -> Geometry {
    let mut g = Geometry::new();
    terrain::add_terrain(&mut g, 120, 90, &Transform::IDENTITY, |c, r| {
        (c * 7 + r * 13).is_multiple_of(29)
    });
    let panel = plane_mesh(6.0, 6.0).unwrap();
    let t = Transform::new([50.0, 40.0, 70.0], [15.0, 0.0, 0.0], [1.0; 3]).unwrap();
    g.add_object("panel", ObjectKind::Plane, &panel, &t, &[], Some(1))
        .unwrap();
    g
}

#[test]
fn packets_equal_single_rays_on_terrain_with_holes_grid_and_bvh() {
    let g = terrain_with_holes_and_panel();
    let sun = DVec3::new(0.5, -0.3, 0.6).normalize();
    for mode in [HeightfieldTracing::Triangles, HeightfieldTracing::Grid] {
        let tracer = Tracer::with_heightfields(g.clone(), mode).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (mut hits, mut blocked) = (0, 0);
        // Pixels of nadir and oblique cameras: 16 and 13 rays a pixel.
        for k in 0..400 {
            let centre = DVec3::new(
                rng.random_range(-5.0..125.0),
                rng.random_range(-5.0..95.0),
                120.0,
            );
            let dir = if k % 2 == 0 {
                -DVec3::Z
            } else {
                DVec3::new(0.4, 0.3, -1.0).normalize()
            };
            let rays = coherent(&mut rng, centre, 0.7, dir, if k % 3 == 0 { 13 } else { 16 });
            let (h, b) = packets_agree(&tracer, &rays, sun);
            hits += h;
            blocked += b;
        }
        // Grazing rays, rays from below, along grid lines, through vertices: in packets of 8
        // that have nothing in common.
        let rays = random_rays(&mut rng, 120.0, 90.0, &Transform::IDENTITY, 4000);
        let (h, b) = packets_agree(&tracer, &rays, sun);
        hits += h;
        blocked += b;
        assert!(
            hits > 4000 && blocked > 300,
            "{mode:?}: {hits} hits, {blocked} blocked"
        );
    }
}
