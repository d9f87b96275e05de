//! The tilted orthographic camera (`[camera] zenith`, `azimuth`, `grid_height`): a surface on
//! the grid's plane is imaged where the nadir camera images it, and one h above it moves h·tan θ
//! away from the sensor (docs/theory.md eq. 55) — exact on a raised square over flat ground.

use super::truth::{dir, materials, plane};
use crate::support::render::*;

/// A 40 × 20 image of 1 m pixels over x ∈ [0, 40], y ∈ [0, 20] (pixel (c, r) is x ∈ [c, c + 1],
/// y ∈ [19 − r, 20 − r] on the plane z = 0), 16 rays a pixel, seen from `view` (extra
/// `[camera]` keys); a ground plane g at z = 0 and a 4 × 4 m roof r at z = 6 over x ∈ [18, 22],
/// y ∈ [8, 12]. Returns the roof's abundance, row by row.
fn roof_abundance(d: &Dir, view: &str, out: &str) -> Vec<Vec<f32>> {
    let scene = format!(
        "{SENSOR}[camera]\nkind = \"orthographic\"\ncentre = [20.0, 10.0]\ngsd = 1.0\n\
         altitude = 20.0\nwidth = 40\nheight = 20\n{view}\n[render]\nrays_per_pixel = 16\n\n{}{}{}",
        materials(&["g", "r"]),
        plane("ground", "g", [100.0, 100.0], [20.0, 10.0, 0.0]),
        plane("roof", "r", [4.0, 4.0], [20.0, 10.0, 6.0]),
    );
    d.render(&scene, out, 2).unwrap();
    let ab = envi(&d.path(&format!("{out}/abundance.hdr")));
    (0..20)
        .map(|r| (0..40).map(|c| ab.pixel(r, c)[1]).collect())
        .collect()
}

/// The roof's image: 1 in the pixels of x ∈ [x0, x0 + 4], y ∈ [y0, y0 + 4], 0 elsewhere.
fn square_at(x0: usize, y0: usize) -> Vec<Vec<f32>> {
    (0..20)
        .map(|r| {
            let y = 19 - r;
            (0..40)
                .map(|c| f32::from((x0..x0 + 4).contains(&c) && (y0..y0 + 4).contains(&y)))
                .collect()
        })
        .collect()
}

#[test]
fn a_raised_surface_moves_by_its_height_times_tan_zenith_away_from_the_sensor() {
    let d = dir();
    assert_eq!(roof_abundance(&d, "", "nadir"), square_at(18, 8));
    // 45° off nadir: the roof, 6 m up, moves 6 m away from the sensor on the ground grid.
    let view = |azimuth: f64| format!("zenith = 45.0\nazimuth = {azimuth}\n");
    assert_eq!(roof_abundance(&d, &view(90.0), "east"), square_at(12, 8));
    assert_eq!(roof_abundance(&d, &view(180.0), "south"), square_at(18, 14));
    assert_eq!(roof_abundance(&d, &view(270.0), "west"), square_at(24, 8));
    // With the grid on the roof's plane, the roof stays and the ground moves instead.
    let on_roof = format!("{}grid_height = 6.0\n", view(90.0));
    assert_eq!(
        roof_abundance(&d, &on_roof, "east-on-roof"),
        square_at(18, 8)
    );
}
