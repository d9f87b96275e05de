//! The files of a render, written as the strips of pixels arrive (top to bottom): every
//! product of the table [`PRODUCTS`] that the scene has is opened, and each strip goes to all
//! of them (the cubes and label images stream through the one strided ENVI writer; the
//! pictures keep what they need and are written at the end). [`Outputs::finish`] completes
//! every file under its temporary name and hands them back in commit order; nothing appears
//! under a final name before the renderer renames the whole set, so a failed or stopped render
//! changes nothing.

use super::material_png::{LegendEntry, legend};
use super::product::{Commit, OutputSpec, Product, Strip};
use super::products::PRODUCTS;
use super::stop::StopFlag;
use crate::error::{Error, Result};
use crate::io::atomic::Staged;
use crate::render::pixel::PixelLayout;
use rayon::prelude::*;

/// What the strips added up to.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    /// Pixels with at least one hit / all rays hit / no hit.
    pub pixels_hit: u64,
    pub pixels_partial: u64,
    pub pixels_nodata: u64,
    pub camera_rays: u64,
    pub centre_rays: u64,
    pub shadow_rays: u64,
    /// Pixels per centre-ray material: index 0 = none, then material slot + 1.
    pub material_pixels: Vec<u64>,
    /// Wall time spent writing (converting and writing the streamed files), seconds.
    pub write_seconds: f64,
    /// Worker CPU time of the sensor stages' noise and quantisation, all cubes, seconds.
    pub sensor_cpu_seconds: f64,
}

/// The open outputs of one render.
pub struct Outputs {
    layout: PixelLayout,
    width: usize,
    rays_per_pixel: u32,
    material_names: Vec<String>,
    products: Vec<Box<dyn Product>>,
    tally: Tally,
    /// The products' encoded bytes of one strip (reused).
    scratch: Vec<u8>,
}

impl Outputs {
    /// Open every product of `spec`'s render in `spec.dir` (which must exist).
    pub fn create(spec: &OutputSpec<'_>) -> Result<Outputs> {
        let wanted = super::products::wanted_products(spec.output)?;
        let mut products = Vec::new();
        for kind in PRODUCTS {
            if wanted.as_ref().is_some_and(|w| !w.contains(&kind.name)) {
                continue;
            }
            match (kind.open)(spec)? {
                Some(p) => products.push(p),
                None if wanted.is_some() => {
                    return Err(Error::usage(format!(
                        "{}: '{}' is asked for, but this scene has no such output ({}): leave \
                         it out of the list",
                        spec.output.products_origin, kind.name, kind.help
                    )));
                }
                None => {}
            }
        }
        Ok(Outputs {
            layout: spec.layout,
            width: spec.width,
            rays_per_pixel: spec.rays_per_pixel,
            material_names: spec.material_names.to_vec(),
            products,
            tally: Tally {
                material_pixels: vec![0; spec.material_names.len() + 1],
                ..Tally::default()
            },
            scratch: Vec::new(),
        })
    }

    /// Take `rows` whole rows of pixel records (see [`PixelLayout`]).
    pub fn write_strip(&mut self, rows: usize, values: &[f32]) -> Result<()> {
        let start = std::time::Instant::now();
        let strip = Strip {
            rows,
            layout: self.layout,
            records: values,
        };
        let pixels = rows * self.width;
        debug_assert_eq!(strip.pixels().len(), pixels);
        for product in &mut self.products {
            product.write_strip(&strip, &mut self.scratch)?;
        }
        let t = &mut self.tally;
        for p in strip.pixels() {
            let l = p.labels;
            t.camera_rays += self.rays_per_pixel as u64;
            t.shadow_rays += l.shadow_rays as u64;
            t.material_pixels[l.material as usize] += 1;
            match l.hits {
                0 => t.pixels_nodata += 1,
                h if h < self.rays_per_pixel => t.pixels_partial += 1,
                _ => t.pixels_hit += 1,
            }
        }
        if self.rays_per_pixel > 1 {
            t.centre_rays += pixels as u64;
        }
        t.write_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// Register every ENVI output on the map grid `georef` (an orthographic camera over a
    /// georeferenced scene, see [`Scene::registration`](crate::scene::Scene::registration)).
    pub fn set_georef(&mut self, georef: &crate::io::georef::Georef) {
        for product in &mut self.products {
            product.set_georef(georef);
        }
    }

    /// Write the end-of-render files and complete every output under its temporary name
    /// (checking `stop` between products). Returns the tally, the material legend and the
    /// staged files in commit order (see [`all_outputs`](super::products::all_outputs);
    /// `report.json` is the caller's).
    pub fn finish(mut self, stop: &StopFlag) -> Result<(Tally, Vec<LegendEntry>, Vec<Staged>)> {
        let start = std::time::Instant::now();
        let mut staged: Vec<(Commit, Staged)> = Vec::new();
        for product in &mut self.products {
            product.end_strips(&mut self.scratch)?;
            self.tally.sensor_cpu_seconds += product.sensor_cpu_seconds();
        }
        // Side by side: a cube's finish waits for its writing thread to drain, the pictures
        // encode their PNGs. The first failure in product order is the one reported.
        let tally = &self.tally;
        let finished: Vec<Result<Vec<(Commit, Staged)>>> = self
            .products
            .into_par_iter()
            .map(|product| {
                stop.check()?;
                product.finish(tally)
            })
            .collect();
        for files in finished {
            staged.extend(files?);
        }
        staged.sort_by_key(|(commit, _)| *commit); // stable: product order within a phase
        let legend = legend(&self.material_names, &self.tally.material_pixels);
        self.tally.write_seconds += start.elapsed().as_secs_f64();
        Ok((
            self.tally,
            legend,
            staged.into_iter().map(|(_, s)| s).collect(),
        ))
    }
}
