//! Parallel-ray grids (`Tracer::add_parallel_rays`) give every ray of their direction exactly
//! what the BVH gives it — the same hit record bit for bit, the same occlusion, with and
//! without hole filters, alone and in packets — on random triangles, on a terrain with holes
//! and a panel (its heightfield in the BVH and on its DEM grid), for rays through vertices and
//! along edges, grazing directions, directions whose small components the tracer rounds, far
//! origins, bounded ranges, and origins outside the grid; rays of other directions are not
//! affected.

use glam::DVec3;
use mottle::trace::{HeightfieldTracing, Hit, Ray, Tracer};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

use super::packets::terrain_with_holes_and_panel;
use super::queries::{random_direction, random_soup};

/// Every query of `with` (which has a grid for the rays' direction) equals that of `without`
/// on `rays`; returns (hits, occluded).
fn same_answers(with: &Tracer, without: &Tracer, rays: &[Ray]) -> (usize, usize) {
    let keep = |h: &Hit| h.triangle % 5 != 2;
    let (mut hits, mut occluded) = (0, 0);
    for ray in rays {
        let hit = with.closest_hit(ray);
        assert_eq!(hit, without.closest_hit(ray), "closest hit of {ray:?}");
        assert_eq!(
            with.closest_hit_where(ray, keep),
            without.closest_hit_where(ray, keep),
            "filtered closest hit of {ray:?}"
        );
        let o = with.occluded(ray);
        assert_eq!(o, without.occluded(ray), "occlusion of {ray:?}");
        assert_eq!(
            with.occluded_where(ray, keep),
            without.occluded_where(ray, keep),
            "filtered occlusion of {ray:?}"
        );
        hits += usize::from(hit.is_some());
        occluded += usize::from(o);
    }
    // In batches too (the renderer's calls).
    same_batch_answers(with, without, rays);
    (hits, occluded)
}

/// Parallel rays of `dir` whose origins project all over the scene's footprint (and beyond it):
/// from random points of the box `lo..hi` moved back along `dir` by `back`, some with bounded
/// ranges.
fn parallel_rays(
    rng: &mut ChaCha8Rng,
    lo: DVec3,
    hi: DVec3,
    dir: DVec3,
    back: f64,
    n: usize,
) -> Vec<Ray> {
    (0..n)
        .map(|k| {
            let p = DVec3::new(
                rng.random_range(lo.x..hi.x),
                rng.random_range(lo.y..hi.y),
                rng.random_range(lo.z..hi.z),
            );
            let ray = Ray::new(p - dir * back, dir);
            if k % 5 == 1 {
                let t0 = rng.random_range(0.0..back + 1.0);
                ray.with_range(t0, t0 + rng.random_range(0.0..2.0 * back + 10.0))
            } else {
                ray
            }
        })
        .collect()
}

#[test]
fn parallel_grids_equal_the_bvh_on_random_triangles() {
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let soup = random_soup(&mut rng, 500);
    let without = Tracer::new(soup.clone()).unwrap();
    let mut directions = vec![
        -DVec3::Z,
        DVec3::X,
        // Components the tracer rounds to ±f32::EPSILON.
        DVec3::new(1e-9, -3e-8, -1.0).normalize(),
        DVec3::new(0.3, 0.2, 0.9).normalize(),
        // Nearly along the soup's planes' spread: long footprints.
        DVec3::new(1.0, 1.0, 0.01).normalize(),
    ];
    directions.extend((0..5).map(|_| random_direction(&mut rng)));
    let (mut hits, mut occluded) = (0, 0);
    for dir in directions {
        let mut with = Tracer::new(soup.clone()).unwrap();
        with.add_parallel_rays(dir);
        assert!(with.parallel_memory_bytes() > 0, "{dir}: no grid");
        let lo = DVec3::splat(-20.0);
        let mut rays = parallel_rays(&mut rng, lo, -lo, dir, 40.0, 600);
        // Rays through the triangles' vertices and edge midpoints, exactly.
        for t in (0..soup.n_triangles() as u32).step_by(7) {
            let [a, b, _] = soup.vertices(t);
            rays.push(Ray::new(a - dir * 30.0, dir));
            rays.push(Ray::new((a + b) / 2.0 - dir * 30.0, dir));
        }
        // Far origins (beyond f32: seen as nothing) and far outside the grid.
        rays.push(Ray::new(DVec3::new(1e300, 0.0, 0.0), dir));
        rays.push(Ray::new(DVec3::new(1e6, -1e6, 3e5), dir));
        let (h, o) = same_answers(&with, &without, &rays);
        hits += h;
        occluded += o;
        // Rays of other directions still take the BVH (and agree with it trivially).
        let elsewhere = random_direction(&mut rng);
        let other = parallel_rays(&mut rng, lo, -lo, elsewhere, 40.0, 50);
        same_answers(&with, &without, &other);
    }
    assert!(
        hits > 1500 && occluded > 1500,
        "{hits} hits, {occluded} occluded"
    );
}

#[test]
fn parallel_grids_equal_the_bvh_on_terrain_with_holes_grid_and_bvh() {
    let g = terrain_with_holes_and_panel();
    let nadir = -DVec3::Z;
    // Not unit vectors: the shadow rays' own direction (`Ray::new` normalises it) is the one
    // `add_shadow_rays` gives a grid.
    let sun = DVec3::new(0.5, -0.3, 0.6);
    let low_sun = DVec3::new(-0.9, 0.2, 0.08);
    for mode in [HeightfieldTracing::Triangles, HeightfieldTracing::Grid] {
        let without = Tracer::with_heightfields(g.clone(), mode).unwrap();
        let mut with = Tracer::with_heightfields(g.clone(), mode).unwrap();
        with.add_parallel_rays(nadir);
        let nadir_only = with.parallel_memory_bytes();
        with.add_shadow_rays(sun);
        with.add_shadow_rays(low_sun);
        assert!(
            with.parallel_memory_bytes() > 2 * nadir_only,
            "{mode:?}: three grids"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        // Nadir rays: random, and exactly through the DEM's vertices and along its grid lines.
        let (lo, hi) = (DVec3::new(-5.0, -5.0, 0.0), DVec3::new(125.0, 95.0, 60.0));
        let mut rays = parallel_rays(&mut rng, lo, hi, nadir, 150.0, 3000);
        for k in 0..2000 {
            let (mut x, mut y) = (rng.random_range(0.0..120.0), rng.random_range(0.0..90.0));
            match k % 3 {
                0 => (x, y) = (f64::round(x), f64::round(y)),
                1 => x = f64::round(x),
                _ => y = f64::round(y),
            }
            rays.push(Ray::new(DVec3::new(x, y, 150.0), nadir));
        }
        let (hits, _) = same_answers(&with, &without, &rays);
        assert!(hits > 3500, "{mode:?}: {hits} nadir hits");
        // Shadow rays from those hits towards a high and a grazing sun, as the renderer makes
        // them; and sun-parallel rays from anywhere.
        for to_sun in [sun, low_sun] {
            let mut shadow: Vec<Ray> = rays
                .iter()
                .filter_map(|r| without.closest_hit(r))
                .map(|h| without.shadow_ray(&h, to_sun))
                .collect();
            shadow.extend(parallel_rays(&mut rng, lo, hi, to_sun, 0.0, 1000));
            let (_, occluded) = same_answers(&with, &without, &shadow);
            assert!(
                occluded > 200 && occluded < shadow.len() - 200,
                "{mode:?}, sun {to_sun}: {occluded} of {} occluded",
                shadow.len()
            );
        }
    }
}

/// A batch mixing −0 and +0 direction components is not one family: the two prepare to
/// different `f32` directions (a zero component becomes ±`f32::EPSILON` by its sign), so the
/// −0 rays keep the BVH and every ray gets what it gets alone.
#[test]
fn signed_zero_directions_are_told_apart() {
    let g = terrain_with_holes_and_panel();
    let mut tracer = Tracer::new(g).unwrap();
    tracer.add_parallel_rays(DVec3::new(0.0, 0.0, -1.0));
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let rays: Vec<Ray> = (0..4000)
        .map(|k| {
            // On vertices and grid lines, where the drift's sign picks the triangle.
            let (x, y) = (
                rng.random_range(0..120) as f64,
                rng.random_range(0..90) as f64 + if k % 2 == 0 { 0.0 } else { 0.5 },
            );
            let dx = if k % 3 == 0 { -0.0 } else { 0.0 };
            Ray::new(DVec3::new(x, y, 150.0), DVec3::new(dx, -0.0 * dx, -1.0))
        })
        .collect();
    let mut hits = Vec::new();
    tracer.closest_hits(&rays, &mut hits);
    for (ray, hit) in rays.iter().zip(&hits) {
        assert_eq!(*hit, tracer.closest_hit(ray), "{ray:?}");
    }
    let mut blocked = Vec::new();
    tracer.occluded_each(&rays, &mut blocked);
    for (ray, &b) in rays.iter().zip(&blocked) {
        assert_eq!(b, tracer.occluded(ray), "{ray:?}");
    }
}

/// The batch queries of `with` equal those of `without` on `rays` (one batch); returns (hits,
/// occluded).
fn same_batch_answers(with: &Tracer, without: &Tracer, rays: &[Ray]) -> (usize, usize) {
    let keep = |h: &Hit| h.triangle % 5 != 2;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    with.closest_hits(rays, &mut a);
    without.closest_hits(rays, &mut b);
    assert!(
        a == b,
        "closest_hits differ on a batch of {} rays from {:?}",
        rays.len(),
        rays.first()
    );
    let hits = a.iter().flatten().count();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    with.occluded_each_where(rays, |_, h| keep(h), &mut a);
    without.occluded_each_where(rays, |_, h| keep(h), &mut b);
    assert!(
        a == b,
        "occluded_each_where differs on a batch of {} rays from {:?}",
        rays.len(),
        rays.first()
    );
    with.occluded_each(rays, &mut a);
    without.occluded_each(rays, &mut b);
    assert!(
        a == b,
        "occluded_each differs on a batch of {} rays from {:?}",
        rays.len(),
        rays.first()
    );
    (hits, a.iter().filter(|&&o| o).count())
}

/// Batches of nearby parallel rays, as a pixel's: their candidates are gathered once for the
/// batch (when they are few) and each ray walks that list; the answers are still the BVH's.
/// Clusters of 1 to 70 rays spread from nothing (all on one point, a vertex or a grid line)
/// to tens of metres (too many cells: each ray walks its own), and the shadow rays of their
/// hits, as the renderer makes them.
#[test]
fn batches_of_nearby_rays_equal_the_bvh() {
    let g = terrain_with_holes_and_panel();
    let nadir = -DVec3::Z;
    let sun = DVec3::new(0.5, -0.3, 0.6);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut hits, mut occluded, mut rays_seen) = (0, 0, 0);
    for mode in [HeightfieldTracing::Triangles, HeightfieldTracing::Grid] {
        let without = Tracer::with_heightfields(g.clone(), mode).unwrap();
        let mut with = Tracer::with_heightfields(g.clone(), mode).unwrap();
        with.add_parallel_rays(nadir);
        with.add_shadow_rays(sun);
        for k in 0..600 {
            let (mut x, mut y) = (rng.random_range(-2.0..122.0), rng.random_range(-2.0..92.0));
            if k % 4 == 0 {
                (x, y) = (f64::round(x), f64::round(y));
            } else if k % 4 == 1 {
                x = f64::round(x);
            }
            let spread = [0.0, 1e-5, 0.02, 0.3, 1.0, 4.0, 40.0][k % 7];
            let n = [1, 2, 5, 16, 33, 64, 70][k / 7 % 7];
            let rays: Vec<Ray> = (0..n)
                .map(|_| {
                    let jitter = |r: &mut ChaCha8Rng| {
                        if spread == 0.0 {
                            0.0
                        } else {
                            r.random_range(-spread..spread)
                        }
                    };
                    let p = DVec3::new(x + jitter(&mut rng), y + jitter(&mut rng), 150.0);
                    Ray::new(p, nadir)
                })
                .collect();
            let (h, _) = same_batch_answers(&with, &without, &rays);
            hits += h;
            let shadow: Vec<Ray> = rays
                .iter()
                .filter_map(|r| without.closest_hit(r))
                .map(|h| without.shadow_ray(&h, sun))
                .collect();
            let (_, o) = same_batch_answers(&with, &without, &shadow);
            occluded += o;
            rays_seen += shadow.len();
        }
    }
    assert!(
        hits > 10_000 && occluded > 1000 && occluded + 1000 < rays_seen,
        "{hits} hits, {occluded} of {rays_seen} shadow rays occluded"
    );
}
