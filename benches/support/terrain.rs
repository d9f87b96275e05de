//! The benchmark terrain of benches/trace.rs, shared with the equality tests
//! (tests/it/trace/heightfield.rs): a smooth synthetic relief of about 0–60 m on 1 m cells.

use mottle::geometry::{
    Geometry, HeightfieldGrid, HeightfieldParams, ObjectKind, Transform, heightfield_mesh,
};
use mottle::io::raster::{Raster, Samples};

/// Height of the relief at sample (col, row).
pub fn relief(col: usize, row: usize) -> f32 {
    let (x, y) = (col as f32, row as f32);
    30.0 + 14.0 * (x / 97.0).sin() * (y / 131.0).cos()
        + 9.0 * ((x + 2.0 * y) / 41.0).sin()
        + 5.0 * ((3.0 * x - y) / 13.0).cos()
        + 2.0 * (x / 3.1).sin() * (y / 4.3).sin()
}

/// Add a `cols × rows`-cell heightfield of [`relief`] to `g` (material slot 0): samples where
/// `hole(col, row)` holds get the DEM's nodata value.
pub fn add_terrain(
    g: &mut Geometry,
    cols: usize,
    rows: usize,
    transform: &Transform,
    hole: impl Fn(usize, usize) -> bool,
) -> u32 {
    let (w, h) = (cols + 1, rows + 1);
    let mut z = Vec::with_capacity(w * h);
    for row in 0..h {
        for col in 0..w {
            z.push(if hole(col, row) {
                -9999.0
            } else {
                relief(col, row)
            });
        }
    }
    let dem = Raster::new(w, h, 1, Samples::F32(z), "synthetic terrain").unwrap();
    let cell = [1.0, 1.0];
    let params = HeightfieldParams {
        cell,
        height_scale: 1.0,
        height_offset: 0.0,
        nodata: Some(-9999.0),
    };
    let mesh = heightfield_mesh(&dem, &params).unwrap();
    let object = g
        .add_object(
            "terrain",
            ObjectKind::Heightfield,
            &mesh,
            transform,
            &[],
            Some(0),
        )
        .unwrap();
    let grid = HeightfieldGrid {
        width: w as u32,
        height: h as u32,
        cell,
        transform: *transform,
    };
    g.attach_grid(object, grid).unwrap();
    object
}
