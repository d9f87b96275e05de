//! The heightfield intersector (the DEM grid walked through its min–max pyramid) gives exactly
//! the BVH's hits on the same triangles: same distance, triangle, barycentrics, normal — for
//! every ray of the tracing benchmark, and for random rays that graze the relief, start inside
//! it or below it, pass through nodata holes, and run exactly along cell edges and through
//! vertices; on a rotated, scaled heightfield; and beside other objects.

use glam::DVec3;
use mottle::geometry::{Geometry, ObjectKind, Transform, plane_mesh};
use mottle::scene::Camera;
use mottle::trace::{HeightfieldTracing, Ray, Tracer};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

#[path = "../../../benches/support/terrain.rs"]
pub(super) mod terrain;

/// Both tracers of `g`; the grid one must really use its grid.
fn tracers(g: &Geometry) -> (Tracer, Tracer) {
    let grid = Tracer::with_heightfields(g.clone(), HeightfieldTracing::Grid).unwrap();
    let bvh = Tracer::with_heightfields(g.clone(), HeightfieldTracing::Triangles).unwrap();
    assert!(grid.memory_bytes().1 > 0, "the grid tracer built no grid");
    assert_eq!(bvh.memory_bytes().1, 0);
    (grid, bvh)
}

/// Every query agrees on `ray`; returns whether it hit.
fn agree(grid: &Tracer, bvh: &Tracer, ray: &Ray) -> bool {
    let a = grid.closest_hit(ray);
    assert_eq!(a, bvh.closest_hit(ray), "closest_hit of {ray:?}");
    // A filter that cuts holes in a pattern of triangles, as a `null` material map does.
    let keep = |h: &mottle::trace::Hit| h.triangle % 3 != 1;
    assert_eq!(
        grid.closest_hit_where(ray, keep),
        bvh.closest_hit_where(ray, keep),
        "closest_hit_where of {ray:?}"
    );
    assert_eq!(grid.occluded(ray), bvh.occluded(ray), "occluded {ray:?}");
    assert_eq!(
        grid.occluded_where(ray, keep),
        bvh.occluded_where(ray, keep),
        "occluded_where {ray:?}"
    );
    a.is_some()
}

/// Random rays over a `cols × rows` grid in its object frame, mapped to the world by `t`.
pub(super) fn random_rays(
    rng: &mut ChaCha8Rng,
    cols: f64,
    rows: f64,
    t: &Transform,
    n: usize,
) -> Vec<Ray> {
    let world = |p: DVec3| t.linear() * p + t.translation();
    let mut rays = Vec::with_capacity(n);
    for k in 0..n {
        let on_grid = |rng: &mut ChaCha8Rng, k: usize| {
            // Every fourth point sits on a cell vertex, every fourth on an edge.
            let (mut x, mut y) = (
                rng.random_range(-5.0..cols + 5.0),
                rng.random_range(-5.0..rows + 5.0),
            );
            match k % 4 {
                0 => (x, y) = (x.round(), y.round()),
                1 => x = x.round(),
                _ => {}
            }
            (x, y)
        };
        let (x, y) = on_grid(rng, k);
        let ray = match k % 5 {
            // Nadir, exactly down (through vertices and along edges).
            0 => Ray::new(DVec3::new(x, y, 100.0), -DVec3::Z),
            // Grazing: nearly horizontal, from inside the relief's height range.
            1 => {
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                let dz = rng.random_range(-0.02..0.02);
                Ray::new(
                    DVec3::new(x, y, rng.random_range(10.0..60.0)),
                    DVec3::new(a.cos(), a.sin(), dz),
                )
            }
            // Upwards from below the surface.
            2 => Ray::new(
                DVec3::new(x, y, -20.0),
                DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    1.0,
                ),
            ),
            // Oblique down, from high above.
            3 => Ray::new(
                DVec3::new(x, y, 200.0),
                DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    -1.0,
                ),
            ),
            // Axis-aligned along a grid line (x or y exactly constant), a bounded range.
            _ => {
                let d = if k % 2 == 0 { DVec3::X } else { DVec3::Y };
                Ray::new(DVec3::new(x, y, rng.random_range(10.0..60.0)), d)
                    .with_range(rng.random_range(0.0..5.0), rng.random_range(5.0..200.0))
            }
        };
        // Directions are unit vectors in the world: map the two points, renormalise.
        let (o, p) = (world(ray.origin), world(ray.origin + ray.direction));
        rays.push(Ray::new(o, p - o).with_range(ray.t_min, ray.t_max));
    }
    rays
}

#[test]
fn random_rays_with_holes_edges_vertices_and_grazing_agree() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let (cols, rows) = (150, 97);
    // Nodata holes: a disc, a line, and scattered samples.
    let hole = |c: usize, r: usize| {
        let (x, y) = (c as f64 - 40.0, r as f64 - 30.0);
        x * x + y * y < 100.0 || c == 90 || (c * 7 + r * 13).is_multiple_of(41)
    };
    for transform in [
        Transform::IDENTITY,
        Transform::new([5.0e5, 4.1e6, 120.0], [3.0, -2.0, 31.0], [0.5, 2.0, 1.5]).unwrap(),
    ] {
        let mut g = Geometry::new();
        terrain::add_terrain(&mut g, cols, rows, &transform, hole);
        let (grid, bvh) = tracers(&g);
        let rays = random_rays(&mut rng, cols as f64, rows as f64, &transform, 40_000);
        let hits = rays.iter().filter(|r| agree(&grid, &bvh, r)).count();
        // The sample must exercise both outcomes.
        assert!(hits > 10_000 && hits < 39_000, "{hits} hits");
        // Rays through a hole's centre pass to what lies below: nothing here.
        let c = transform.linear() * DVec3::new(40.0, rows as f64 - 30.0, 100.0)
            + transform.translation();
        let down = transform.linear() * -DVec3::Z;
        assert!(grid.closest_hit(&Ray::new(c, down)).is_none());
    }
}

#[test]
fn beside_other_objects_and_for_shadow_rays() {
    // A terrain with a panel floating over it and one sunk below its surface: ties and
    // ordering between the grid leaf and ordinary BVH leaves.
    let mut g = Geometry::new();
    terrain::add_terrain(&mut g, 60, 60, &Transform::IDENTITY, |c, r| c == r);
    let panel = plane_mesh(10.0, 10.0).unwrap();
    for (z, rot) in [(70.0, 0.0), (30.0, 20.0)] {
        let t = Transform::new([30.0, 30.0, z], [rot, 0.0, 0.0], [1.0; 3]).unwrap();
        g.add_object("panel", ObjectKind::Plane, &panel, &t, &[], Some(1))
            .unwrap();
    }
    let (grid, bvh) = tracers(&g);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let sun = DVec3::new(0.5, -0.3, 0.8).normalize();
    for ray in random_rays(&mut rng, 60.0, 60.0, &Transform::IDENTITY, 20_000) {
        agree(&grid, &bvh, &ray);
        if let Some(hit) = grid.closest_hit(&ray) {
            agree(&grid, &bvh, &grid.shadow_ray(&hit, sun));
        }
    }
}

/// Every ray of `cam` has the same closest hit on both tracers; returns the number of hits.
fn every_pixel_ray_agrees(grid: &Tracer, bvh: &Tracer, cam: &Camera) -> usize {
    let mut rays = Vec::new();
    let (mut n, mut hits) = (0, 0);
    for row in 0..cam.height() {
        for col in 0..cam.width() {
            cam.pixel_rays(col, row, &mut rays);
            for r in &rays {
                let hit = grid.closest_hit(r);
                assert_eq!(hit, bvh.closest_hit(r), "{r:?}");
                hits += hit.is_some() as usize;
                n += 1;
            }
        }
    }
    assert_eq!(n, (4 * cam.width() * cam.height()) as usize);
    hits
}

#[test]
fn every_ray_of_the_benchmark_agrees() {
    // benches/trace.rs: 1000 × 1000 cells, a 1024² camera at 4 rays a pixel, nadir
    // orthographic and 30° off nadir (a pinhole 1.5 km from the centre); then long grazing
    // rays, whose walk starts high in the pyramid (level 6, 256-cell blocks).
    let mut g = Geometry::new();
    terrain::add_terrain(&mut g, 1000, 1000, &Transform::IDENTITY, |_, _| false);
    let (grid, bvh) = tracers(&g);
    // The pyramid and occupancy stay under a third of an f32 DEM (4 bytes a sample).
    let dem_bytes = 1001 * 1001 * 4;
    assert!(
        3 * grid.memory_bytes().1 <= dem_bytes,
        "{:?}",
        grid.memory_bytes()
    );
    let top = bvh.bounds().max.z + 10.0;
    let nadir = Camera::orthographic(
        glam::DVec2::new(500.0, 500.0),
        glam::DVec2::splat(1000.0 / 1024.0),
        0.0,
        top,
        1024,
        1024,
    )
    .unwrap()
    .with_sampling(4, 1)
    .unwrap();
    assert_eq!(every_pixel_ray_agrees(&grid, &bvh, &nadir), 4 * 1024 * 1024);
    let centre = DVec3::new(500.0, 500.0, 30.0);
    let off = 30f64.to_radians();
    let position = centre + 1500.0 * DVec3::new(0.0, -off.sin(), off.cos());
    let oblique = Camera::pinhole(position, centre, None, 40.0, 1024, 1024)
        .unwrap()
        .with_sampling(4, 1)
        .unwrap();
    let hits = every_pixel_ray_agrees(&grid, &bvh, &oblique);
    // The far rows look past the terrain's edge.
    assert!(hits > 3_000_000 && hits < 4 * 1024 * 1024, "{hits}");
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    let rays = random_rays(&mut rng, 1000.0, 1000.0, &Transform::IDENTITY, 20_000);
    let hits = rays.iter().filter(|r| agree(&grid, &bvh, r)).count();
    assert!(hits > 5_000 && hits < 19_000, "{hits} hits");
}
