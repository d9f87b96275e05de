//! Ray queries: the BVH's closest hit equals a brute-force search, shared edges leak no ray,
//! holes let rays (and light) through, shadow rays do not find their own surface, and hit
//! points keep f64 precision far from the origin.

use glam::{DVec2, DVec3};
use mottle::geometry::{
    Geometry, HeightfieldParams, MaterialId, Mesh, MeshTriangle, ObjectKind, Transform,
    heightfield_mesh, plane_mesh,
};
use mottle::io::raster::{Raster, Samples};
use mottle::trace::{Ray, Tracer};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Exact-arithmetic-ish reference: Möller–Trumbore in f64 over every triangle.
fn brute_force(g: &Geometry, ray: &Ray) -> Option<(f64, u32)> {
    let mut best: Option<(f64, u32)> = None;
    for i in 0..g.n_triangles() as u32 {
        let [p0, p1, p2] = g.vertices(i);
        let (e1, e2) = (p1 - p0, p2 - p0);
        let p = ray.direction.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            continue;
        }
        let s = ray.origin - p0;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = ray.direction.dot(q) / det;
        let t = e2.dot(q) / det;
        if u >= 0.0
            && v >= 0.0
            && u + v <= 1.0
            && t >= ray.t_min
            && t <= ray.t_max
            && best.is_none_or(|b| t < b.0)
        {
            best = Some((t, i));
        }
    }
    best
}

pub(super) fn random_soup(rng: &mut ChaCha8Rng, n: usize) -> Geometry {
    let mut mesh = Mesh::default();
    for k in 0..n {
        let c = DVec3::new(
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
        );
        for _ in 0..3 {
            mesh.positions.push(
                c + DVec3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                ),
            );
        }
        let b = 3 * k as u32;
        mesh.triangles.push(MeshTriangle {
            v: [b, b + 1, b + 2],
            uv: None,
            group: None,
        });
    }
    let mut g = Geometry::new();
    g.add_object(
        "soup",
        ObjectKind::Mesh,
        &mesh,
        &Transform::IDENTITY,
        &[],
        Some(0),
    )
    .unwrap();
    g
}

pub(super) fn random_direction(rng: &mut ChaCha8Rng) -> DVec3 {
    loop {
        let d = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if d.length() > 0.1 && d.length() <= 1.0 {
            return d.normalize();
        }
    }
}

#[test]
fn closest_hit_equals_brute_force_on_random_triangles() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let g = random_soup(&mut rng, 400);
    let tracer = Tracer::new(g.clone()).unwrap();
    let mut hits = 0;
    for _ in 0..3000 {
        let o = DVec3::new(
            rng.random_range(-15.0..15.0),
            rng.random_range(-15.0..15.0),
            rng.random_range(-15.0..15.0),
        );
        let ray = Ray::new(o, random_direction(&mut rng));
        let got = tracer.closest_hit(&ray);
        let want = brute_force(&g, &ray);
        match (got, want) {
            (None, None) => {}
            (Some(h), Some((t, tri))) => {
                hits += 1;
                // Same surface, or one within f32 round-off of the same distance.
                assert!(
                    (h.t - t).abs() < 1e-4,
                    "t {} vs {t} (triangles {} vs {tri})",
                    h.t,
                    h.triangle
                );
                assert!((h.point - ray.at(t)).length() < 1e-4);
            }
            (g, w) => {
                // Only grazing an edge within f32 round-off may disagree.
                let (t, tri) = g.map(|h| (h.t, h.triangle)).or(w).unwrap();
                let [p0, p1, p2] = tracer.geometry().vertices(tri);
                let p = ray.at(t);
                let edge_distance = [(p0, p1), (p1, p2), (p2, p0)]
                    .iter()
                    .map(|(a, b)| {
                        let ab = *b - *a;
                        let s = ((p - *a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                        (p - (*a + ab * s)).length()
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    edge_distance < 1e-4,
                    "disagreement away from an edge: mottle {g:?} reference {w:?}"
                );
            }
        }
    }
    assert!(hits > 500, "the test should hit often ({hits})");
}

/// Shadow rays (any hit, with early exit) and closest hits run the same box and triangle tests
/// over the same BVH, so "something lies within the ray's range" must agree exactly: a child
/// box the any-hit walk failed to push, or pushed twice, shows up here.
#[test]
fn occlusion_agrees_with_closest_hits_on_random_triangles_and_ranges() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let soup = random_soup(&mut rng, 400);
    let ground = terrain(40, 30, DVec3::new(-20.0, -15.0, -1.0));
    for g in [soup, ground] {
        let tracer = Tracer::new(g).unwrap();
        let (mut blocked, mut open) = (0, 0);
        for _ in 0..4000 {
            let o = DVec3::new(
                rng.random_range(-15.0..15.0),
                rng.random_range(-15.0..15.0),
                rng.random_range(-3.0..15.0),
            );
            let range = rng.random_range(0.5..30.0);
            let ray = Ray::new(o, random_direction(&mut rng)).with_range(0.0, range);
            let occluded = tracer.occluded(&ray);
            assert_eq!(
                occluded,
                tracer.closest_hit(&ray).is_some(),
                "ray from {o} within {range}"
            );
            if occluded {
                blocked += 1;
            } else {
                open += 1;
            }
        }
        assert!(
            blocked > 400 && open > 400,
            "{blocked} blocked, {open} open"
        );
    }
}

/// A rough heightfield of `w × h` samples, heights 0–1.2 m on 1 m cells, at `offset`.
fn terrain(w: usize, h: usize, offset: DVec3) -> Geometry {
    let z: Vec<f32> = (0..w * h).map(|i| ((i * 7919) % 13) as f32 * 0.1).collect();
    let dem = Raster::new(w, h, 1, Samples::F32(z), "t").unwrap();
    let p = HeightfieldParams {
        cell: [1.0, 1.0],
        height_scale: 1.0,
        height_offset: 0.0,
        nodata: None,
    };
    let mesh = heightfield_mesh(&dem, &p).unwrap();
    let t = Transform::new(offset.to_array(), [0.0; 3], [1.0; 3]).unwrap();
    let mut g = Geometry::new();
    g.add_object("terrain", ObjectKind::Heightfield, &mesh, &t, &[], Some(0))
        .unwrap();
    g
}

#[test]
fn rays_through_shared_edges_and_vertices_never_leak() {
    let g = terrain(33, 33, DVec3::ZERO);
    let tracer = Tracer::new(g.clone()).unwrap();
    let vertex = |i: usize, j: usize| g.positions()[j * 33 + i];
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut n = 0;
    // Aim at every interior vertex and at the midpoints of its right, lower and diagonal edges,
    // straight down and obliquely (rays steeper than the steepest slope, 1.2, so each ray
    // crosses the surface once and must hit it).
    for j in 1..31 {
        for i in 1..31 {
            let v = vertex(i, j);
            let targets = [
                v,
                (v + vertex(i + 1, j)) / 2.0,
                (v + vertex(i, j + 1)) / 2.0,
                (v + vertex(i + 1, j + 1)) / 2.0,
            ];
            for target in targets {
                for oblique in [false, true] {
                    let d = if oblique {
                        DVec3::new(
                            rng.random_range(-0.4..0.4),
                            rng.random_range(-0.4..0.4),
                            -1.0,
                        )
                        .normalize()
                    } else {
                        DVec3::NEG_Z
                    };
                    let ray = Ray::new(target - d * 30.0, d);
                    n += 1;
                    let h = tracer.closest_hit(&ray);
                    assert!(
                        h.is_some(),
                        "ray {n} at {target} leaked, d = {d}; brute force: {:?}",
                        brute_force(&g, &ray)
                    );
                }
            }
        }
    }
    assert_eq!(n, 30 * 30 * 8);
}

#[test]
fn holes_let_rays_and_light_through() {
    // Two planes: a 10×10 canopy at z = 5 (object 0) above ground at z = 0 (object 1).
    let mut g = Geometry::new();
    let canopy = Transform::new([0.0, 0.0, 5.0], [0.0; 3], [1.0; 3]).unwrap();
    g.add_object(
        "canopy",
        ObjectKind::Plane,
        &plane_mesh(10.0, 10.0).unwrap(),
        &canopy,
        &[],
        Some(0),
    )
    .unwrap();
    g.add_object(
        "ground",
        ObjectKind::Plane,
        &plane_mesh(20.0, 20.0).unwrap(),
        &Transform::IDENTITY,
        &[],
        Some(1),
    )
    .unwrap();
    let tracer = Tracer::new(g).unwrap();
    // A hole wherever the canopy's u < 0.5 (its western half).
    let keep = |h: &mottle::trace::Hit| !(h.object == 0 && h.uv().unwrap().x < 0.5);
    let west = Ray::new(DVec3::new(-2.0, 0.0, 10.0), DVec3::NEG_Z);
    let east = Ray::new(DVec3::new(2.0, 0.0, 10.0), DVec3::NEG_Z);
    assert_eq!(tracer.closest_hit(&west).unwrap().object, 0);
    let through = tracer.closest_hit_where(&west, keep).unwrap();
    assert_eq!((through.object, through.material), (1, MaterialId(1)));
    assert!((through.t - 10.0).abs() < 1e-9 && (through.point.z).abs() < 1e-9);
    assert_eq!(tracer.closest_hit_where(&east, keep).unwrap().object, 0);
    // Shadow rays from the ground straight up: blocked under the east half only.
    let up = |x: f64| {
        let h = tracer
            .closest_hit(&Ray::new(DVec3::new(x, 1.0, -1.0), DVec3::Z))
            .unwrap();
        assert_eq!(h.object, 1);
        tracer.shadow_ray(&h, DVec3::Z)
    };
    assert!(tracer.occluded(&up(-2.0)));
    assert!(!tracer.occluded_where(&up(-2.0), keep));
    assert!(tracer.occluded_where(&up(2.0), keep));
    assert!(
        !tracer.occluded(&up(8.0)),
        "outside the canopy the sky is open"
    );
    // A ray's range limits occlusion.
    let short = Ray::new(DVec3::new(2.0, 1.0, 0.1), DVec3::Z).with_range(0.0, 4.0);
    assert!(!tracer.occluded(&short));
}

#[test]
fn shadow_rays_leave_their_own_surface() {
    // A tilted, finely triangulated terrain lit from a low sun: no point shadows itself.
    let mut g = Geometry::new();
    let dem = Raster::new(40, 40, 1, Samples::F32(vec![0.0; 1600]), "flat").unwrap();
    let p = HeightfieldParams {
        cell: [0.25, 0.25],
        height_scale: 1.0,
        height_offset: 0.0,
        nodata: None,
    };
    let tilt = Transform::new([300.0, -200.0, 50.0], [20.0, 10.0, 30.0], [1.0; 3]).unwrap();
    g.add_object(
        "slope",
        ObjectKind::Heightfield,
        &heightfield_mesh(&dem, &p).unwrap(),
        &tilt,
        &[],
        Some(0),
    )
    .unwrap();
    let tracer = Tracer::new(g).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut lit = 0;
    for _ in 0..2000 {
        let o = DVec3::new(
            300.0 + rng.random_range(0.0..8.0),
            -200.0 + rng.random_range(0.0..8.0),
            100.0,
        );
        let Some(h) = tracer.closest_hit(&Ray::new(o, DVec3::NEG_Z)) else {
            continue;
        };
        // A sun 75° from the vertical on the side the surface faces.
        let sun = (h.normal * 0.3 + DVec3::new(0.9, 0.1, 0.26)).normalize();
        if sun.dot(h.normal) <= 0.05 {
            continue;
        }
        lit += 1;
        assert!(
            !tracer.occluded(&tracer.shadow_ray(&h, sun)),
            "self-shadowed at {}",
            h.point
        );
    }
    assert!(lit > 1000, "{lit}");
}

#[test]
fn hit_records_carry_barycentrics_uvs_and_a_facing_normal() {
    let mut g = Geometry::new();
    let t = Transform::new([100.0, 200.0, 3.0], [0.0; 3], [1.0; 3]).unwrap();
    g.add_object(
        "p",
        ObjectKind::Plane,
        &plane_mesh(4.0, 2.0).unwrap(),
        &t,
        &[],
        Some(7),
    )
    .unwrap();
    let tracer = Tracer::new(g).unwrap();
    let h = tracer
        .closest_hit(&Ray::new(DVec3::new(101.0, 200.5, 10.0), DVec3::NEG_Z))
        .unwrap();
    assert_eq!(h.material, MaterialId(7));
    let uv = h.uv().unwrap();
    assert!((uv - DVec2::new(0.75, 0.75)).length() < 1e-12, "{uv}");
    assert!((h.barycentric.element_sum() - 1.0).abs() < 1e-12);
    assert!(h.barycentric.to_array().iter().all(|&b| b >= 0.0));
    let [p0, p1, p2] = tracer.geometry().vertices(h.triangle);
    let p = p0 * h.barycentric[0] + p1 * h.barycentric[1] + p2 * h.barycentric[2];
    assert!((p - h.point).length() < 1e-12);
    assert_eq!(h.normal, DVec3::Z);
    let below = tracer
        .closest_hit(&Ray::new(DVec3::new(101.0, 200.5, -10.0), DVec3::Z))
        .unwrap();
    assert_eq!(below.normal, DVec3::NEG_Z, "the normal faces the ray");
}

#[test]
fn hit_points_keep_f64_precision_at_utm_coordinates() {
    // A terrain 500 km east and 4 200 km north: f32 would round coordinates to 0.5 m.
    let offset = DVec3::new(500_000.0, 4_200_000.0, 1200.0);
    let g = terrain(9, 9, offset);
    let tracer = Tracer::new(g.clone()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..500 {
        let x = offset.x + rng.random_range(0.0..8.0);
        let y = offset.y + rng.random_range(0.0..8.0);
        let ray = Ray::new(DVec3::new(x, y, offset.z + 50.0), DVec3::NEG_Z);
        let h = tracer.closest_hit(&ray).unwrap();
        let (t, _) = brute_force(&g, &ray).unwrap();
        assert!((h.t - t).abs() < 1e-8, "{} vs {t}", h.t);
        assert!((h.point.x - x).abs() < 1e-9 && (h.point.y - y).abs() < 1e-9);
    }
}

#[test]
fn degenerate_and_empty_geometry() {
    let mut mesh = plane_mesh(1.0, 1.0).unwrap();
    mesh.positions.push(DVec3::ZERO);
    mesh.triangles.push(MeshTriangle {
        v: [4, 4, 0],
        uv: None,
        group: None,
    });
    let mut g = Geometry::new();
    g.add_object(
        "p",
        ObjectKind::Mesh,
        &mesh,
        &Transform::IDENTITY,
        &[],
        Some(0),
    )
    .unwrap();
    let tracer = Tracer::new(g).unwrap();
    assert_eq!(tracer.degenerate_triangles(), &[2]);
    assert!(
        tracer
            .closest_hit(&Ray::new(DVec3::new(0.1, 0.1, 1.0), DVec3::NEG_Z))
            .is_some()
    );
    let e = Tracer::new(Geometry::new()).err().unwrap().to_string();
    assert!(e.contains("no triangles"), "{e}");
}
