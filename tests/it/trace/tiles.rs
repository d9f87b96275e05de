//! The tiled parallel traversal: every pixel once, rows handed over in order, and the same
//! bytes on any number of threads, tile size, or BVH built on any number of threads.

use glam::{DVec2, DVec3};
use mottle::Error;
use mottle::geometry::{
    Geometry, HeightfieldParams, ObjectKind, Transform, heightfield_mesh, plane_mesh,
};
use mottle::io::raster::{Raster, Samples};
use mottle::scene::Camera;
use mottle::trace::{Ray, TileOrder, Tracer, render_strips, thread_pool};

#[test]
fn every_pixel_once_and_rows_in_order() {
    let (w, h) = (37u32, 23u32);
    for threads in [1, 2, 3] {
        let pool = thread_pool(threads).unwrap();
        for order in [
            TileOrder {
                tile_width: 1,
                tile_height: 1,
                rows_per_strip: 1,
            },
            TileOrder {
                tile_width: 5,
                tile_height: 2,
                rows_per_strip: 6,
            },
            TileOrder {
                tile_width: 64,
                tile_height: 3,
                rows_per_strip: 7,
            },
            TileOrder::for_image(w, 2, 4),
        ] {
            let mut next_row = 0;
            let mut image = Vec::new();
            render_strips(
                &pool,
                w,
                h,
                2,
                order,
                || (),
                |_, col, row, out: &mut [u32]| {
                    out[0] = col;
                    out[1] = row;
                    Ok(())
                },
                |first, rows, values| {
                    assert_eq!(first, next_row, "strips arrive top to bottom");
                    assert_eq!(values.len(), (rows * w * 2) as usize);
                    next_row += rows;
                    image.extend_from_slice(values);
                    Ok(())
                },
            )
            .unwrap();
            assert_eq!(next_row, h);
            let want: Vec<u32> = (0..h)
                .flat_map(|r| (0..w).flat_map(move |c| [c, r]))
                .collect();
            assert_eq!(image, want, "{threads} threads, {order:?}");
        }
    }
}

#[test]
fn the_first_error_in_row_order_wins() {
    for threads in [1, 2] {
        let pool = thread_pool(threads).unwrap();
        let mut sunk = 0;
        let e = render_strips(
            &pool,
            10,
            40,
            1,
            TileOrder {
                tile_width: 4,
                tile_height: 1,
                rows_per_strip: 40,
            },
            || (),
            |_, col, row, _: &mut [f32]| {
                if (row == 31 && col == 2) || (row == 7 && col == 9) {
                    Err(Error::invalid(format!("bad pixel {col},{row}")))
                } else {
                    Ok(())
                }
            },
            |_, _, _| {
                sunk += 1;
                Ok(())
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "bad pixel 9,7", "row 7 comes before row 31");
        assert_eq!(sunk, 0, "nothing of a failed strip reaches the sink");
    }
}

/// A terrain with a house-like box on it: shared edges everywhere, ties on vertex-aligned rays.
fn scene_geometry() -> Geometry {
    let (w, h) = (21, 17);
    let z: Vec<u16> = (0..w * h).map(|i| ((i * 31) % 17) as u16).collect();
    let dem = Raster::new(w, h, 1, Samples::U16(z), "dem").unwrap();
    let p = HeightfieldParams {
        cell: [1.0, 1.0],
        height_scale: 0.1,
        height_offset: 0.0,
        nodata: None,
    };
    let mut g = Geometry::new();
    g.add_object(
        "terrain",
        ObjectKind::Heightfield,
        &heightfield_mesh(&dem, &p).unwrap(),
        &Transform::IDENTITY,
        &[],
        Some(0),
    )
    .unwrap();
    for (k, (x, y)) in [(5.0, 5.0), (12.0, 9.0)].into_iter().enumerate() {
        let t = Transform::new([x, y, 3.0], [0.0, 0.0, 30.0 * k as f64], [1.0; 3]).unwrap();
        g.add_object(
            format!("roof {k}"),
            ObjectKind::Plane,
            &plane_mesh(4.0, 3.0).unwrap(),
            &t,
            &[],
            Some(1 + k as u32),
        )
        .unwrap();
    }
    g
}

/// Render (t, triangle, material, u, v) of every ray, pixel by pixel.
fn render(tracer: &Tracer, camera: &Camera, threads: usize, order: TileOrder) -> Vec<u8> {
    let pool = thread_pool(threads).unwrap();
    let n = camera.rays_per_pixel() as usize;
    let mut bytes = Vec::new();
    render_strips(
        &pool,
        camera.width(),
        camera.height(),
        5 * n,
        order,
        Vec::new,
        |rays: &mut Vec<Ray>, col, row, out: &mut [f64]| {
            camera.pixel_rays(col, row, rays);
            for (k, r) in rays.iter().enumerate() {
                let v = match tracer.closest_hit(r) {
                    Some(h) => {
                        let uv = h.uv().unwrap_or_default();
                        [h.t, h.triangle as f64, h.material.0 as f64, uv.x, uv.y]
                    }
                    None => [-1.0; 5],
                };
                out[5 * k..5 * k + 5].copy_from_slice(&v);
            }
            Ok(())
        },
        |_, _, values| {
            bytes.extend(values.iter().flat_map(|v| v.to_le_bytes()));
            Ok(())
        },
    )
    .unwrap();
    bytes
}

#[test]
fn identical_bytes_on_any_thread_count() {
    let geometry = scene_geometry();
    let tracers: Vec<Tracer> = [1, 2]
        .iter()
        .map(|&t| {
            thread_pool(t)
                .unwrap()
                .install(|| Tracer::new(geometry.clone()).unwrap())
        })
        .collect();
    let b = tracers[0].bounds();
    // Pixel centres on cell corners (1 m gsd, centre on a vertex) make ties on shared edges.
    let cameras = [
        Camera::orthographic(
            DVec2::new(10.5, 8.5),
            DVec2::ONE,
            0.0,
            b.max.z + 5.0,
            20,
            16,
        )
        .unwrap()
        .with_sampling(1, 0)
        .unwrap(),
        Camera::orthographic(
            DVec2::new(10.0, 8.0),
            DVec2::splat(0.37),
            17.0,
            b.max.z + 5.0,
            48,
            40,
        )
        .unwrap()
        .with_sampling(5, 99)
        .unwrap(),
        Camera::pinhole(
            DVec3::new(-5.0, -6.0, 12.0),
            DVec3::new(10.0, 8.0, 0.0),
            None,
            60.0,
            40,
            30,
        )
        .unwrap()
        .with_sampling(4, 3)
        .unwrap(),
    ];
    for cam in &cameras {
        let reference = render(
            &tracers[0],
            cam,
            1,
            TileOrder {
                tile_width: 1,
                tile_height: 1,
                rows_per_strip: 1,
            },
        );
        let hits = reference
            .chunks(8)
            .step_by(5)
            .filter(|t| f64::from_le_bytes((*t).try_into().unwrap()) >= 0.0)
            .count();
        assert!(hits > 0);
        for tracer in &tracers {
            for (threads, order) in [
                (1, TileOrder::for_image(cam.width(), 5, 8)),
                (
                    2,
                    TileOrder {
                        tile_width: 7,
                        tile_height: 3,
                        rows_per_strip: 9,
                    },
                ),
                (
                    2,
                    TileOrder {
                        tile_width: 64,
                        tile_height: 1,
                        rows_per_strip: 64,
                    },
                ),
            ] {
                assert!(
                    render(tracer, cam, threads, order) == reference,
                    "{threads} threads, {order:?}"
                );
            }
        }
    }
}
