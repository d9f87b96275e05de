//! The files of a render, written as the strips of pixels arrive (top to bottom): the cubes and
//! one-band images stream through [`CubeWriter`]; the small per-pixel images (material labels,
//! preview) are kept and written at the end. [`Outputs::finish`] completes every file under its
//! temporary name and hands them back in commit order; nothing appears under a final name
//! before the renderer renames the whole set, so a failed or stopped render changes nothing.

use std::path::{Path, PathBuf};

use super::material_png::{LegendEntry, legend, stage_material_png};
use super::pixel::{NO_CURVE, PixelLayout};
use super::preview::PreviewCollector;
use super::stop::StopFlag;
use crate::error::Result;
use crate::io::atomic::{Staged, stage_atomic};
use crate::io::envi::{CubeWriter, DataType, EnviHeader, Interleave};
use crate::scene::Sensor;
use crate::spectral::WavelengthUnit;

/// File names inside the output folder.
pub const REFLECTANCE: &str = "reflectance.bil";
pub const SHADED: &str = "shaded.bil";
pub const CURVE_INDEX: &str = "curve-index.img";
pub const MASK: &str = "mask.img";
pub const MATERIAL_PNG: &str = "material.png";
pub const LEGEND: &str = "materials.json";
pub const PREVIEW: &str = "preview.png";
pub const REPORT: &str = "report.json";

/// Every file a render may write, in the order a finished render renames them onto their final
/// names: the data files, then their headers (a header never points at missing data), the
/// pictures and legend, and `report.json` last — its presence says the set is complete.
pub const ALL_OUTPUTS: [&str; 11] = [
    REFLECTANCE,
    SHADED,
    CURVE_INDEX,
    MASK,
    "reflectance.hdr",
    "shaded.hdr",
    "curve-index.hdr",
    "mask.hdr",
    MATERIAL_PNG,
    LEGEND,
    PREVIEW,
];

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
    /// Wall time spent writing (converting and writing the streamed files), seconds.
    pub write_seconds: f64,
}

/// The open outputs of one render.
pub struct Outputs {
    dir: PathBuf,
    layout: PixelLayout,
    width: usize,
    height: usize,
    rays_per_pixel: u32,
    reflectance: CubeWriter,
    shaded: Option<CubeWriter>,
    curve_index: CubeWriter,
    mask: CubeWriter,
    material_codes: Vec<u16>,
    preview: PreviewCollector,
    material_names: Vec<String>,
    tally: Tally,
    // Reused buffers for one strip.
    bytes_buf: Vec<u8>,
    label_buf: Vec<f32>,
}

/// The ENVI header of a float32 cube on the sensor's bands.
fn cube_header(
    sensor: &Sensor,
    width: usize,
    height: usize,
    nodata: f64,
    what: &str,
) -> EnviHeader {
    let wl = sensor.wavelengths().as_slice();
    let mut h = EnviHeader::new(width, height, wl.len(), DataType::F32, Interleave::Bil);
    h.wavelength_units = Some(WavelengthUnit::Micrometers);
    h.wavelength = Some(wl.to_vec());
    h.fwhm = sensor.fwhm().map(<[f64]>::to_vec);
    h.band_names = Some(wl.iter().map(|w| format!("{w} um")).collect());
    h.data_ignore_value = Some(nodata);
    h.description = Some(format!("mottle render: {what}"));
    h
}

fn band_header(width: usize, height: usize, dt: DataType, name: &str, what: &str) -> EnviHeader {
    let mut h = EnviHeader::new(width, height, 1, dt, Interleave::Bsq);
    h.band_names = Some(vec![name.to_string()]);
    h.description = Some(format!("mottle render: {what}"));
    h
}

impl Outputs {
    /// Open every streamed output in `dir` (which must exist).
    #[allow(clippy::too_many_arguments)]
    pub fn create(
        dir: &Path,
        layout: PixelLayout,
        sensor: &Sensor,
        width: usize,
        height: usize,
        rays_per_pixel: u32,
        nodata: f64,
        material_names: Vec<String>,
    ) -> Result<Outputs> {
        let reflectance = CubeWriter::create(
            dir.join(REFLECTANCE),
            cube_header(
                sensor,
                width,
                height,
                nodata,
                "reflectance (mean over each pixel's rays)",
            ),
        )?;
        let shaded = if layout.shaded {
            Some(CubeWriter::create(
                dir.join(SHADED),
                cube_header(
                    sensor,
                    width,
                    height,
                    nodata,
                    "shaded reflectance factor rho*(cos(i)*visible + sky_fraction)",
                ),
            )?)
        } else {
            None
        };
        let mut ci = band_header(
            width,
            height,
            DataType::U16,
            "curve index",
            "curve of the centre ray's material family (0-based), 65535 where none",
        );
        ci.data_ignore_value = Some(NO_CURVE as f64);
        let curve_index = CubeWriter::create(dir.join(CURVE_INDEX), ci)?;
        let mask = CubeWriter::create(
            dir.join(MASK),
            band_header(
                width,
                height,
                DataType::U8,
                "mask",
                "1 where at least one ray of the pixel hit a surface, 0 = nodata",
            ),
        )?;
        Ok(Outputs {
            dir: dir.to_path_buf(),
            layout,
            width,
            height,
            rays_per_pixel,
            reflectance,
            shaded,
            curve_index,
            mask,
            material_codes: Vec::with_capacity(width * height),
            preview: PreviewCollector::new(sensor.wavelengths(), width, height),
            material_names,
            tally: Tally::default(),
            bytes_buf: Vec::new(),
            label_buf: Vec::new(),
        })
    }

    /// Take `rows` whole rows of pixel records (see [`PixelLayout`]).
    pub fn write_strip(&mut self, rows: usize, values: &[f32]) -> Result<()> {
        let start = std::time::Instant::now();
        let l = self.layout;
        let vpp = l.values_per_pixel();
        let n = l.n_bands;
        let pixels = rows * self.width;
        debug_assert_eq!(values.len(), pixels * vpp);
        // One cube's bands straight into the BIL file layout (line, band, sample), little-endian
        // float32: a transposition of the pixel records (CubeWriter::write_lines would do the
        // same through a per-value conversion, several times slower at ~10⁸ values a render).
        let w = self.width;
        let cube = |offset: usize, writer: &mut CubeWriter, buf: &mut Vec<u8>| {
            buf.clear();
            buf.resize(pixels * n * 4, 0);
            for (r, line) in values.chunks_exact(w * vpp).enumerate() {
                let dst = &mut buf[r * w * n * 4..(r + 1) * w * n * 4];
                for (x, p) in line.chunks_exact(vpp).enumerate() {
                    for (k, v) in p[offset..offset + n].iter().enumerate() {
                        let o = (k * w + x) * 4;
                        dst[o..o + 4].copy_from_slice(&v.to_le_bytes());
                    }
                }
            }
            writer.write_encoded_lines(buf, rows)
        };
        cube(0, &mut self.reflectance, &mut self.bytes_buf)?;
        if let Some(wr) = self.shaded.as_mut() {
            cube(l.shaded_at(), wr, &mut self.bytes_buf)?;
        }
        self.label_buf.clear();
        self.label_buf
            .extend(values.chunks_exact(vpp).map(|p| p[l.curve_at()]));
        self.curve_index.write_lines(&self.label_buf)?;
        self.label_buf.clear();
        for p in values.chunks_exact(vpp) {
            let hits = p[l.hits_at()] as u32;
            self.label_buf.push(if hits > 0 { 1.0 } else { 0.0 });
            self.material_codes.push(p[l.material_at()] as u16);
            let shown = if l.shaded { &p[l.shaded_at()..] } else { p };
            self.preview.push(shown, hits > 0);
            self.tally.camera_rays += self.rays_per_pixel as u64;
            self.tally.shadow_rays += p[l.shadow_rays_at()] as u64;
            match hits {
                0 => self.tally.pixels_nodata += 1,
                h if h < self.rays_per_pixel => self.tally.pixels_partial += 1,
                _ => self.tally.pixels_hit += 1,
            }
        }
        if self.rays_per_pixel > 1 {
            self.tally.centre_rays += pixels as u64;
        }
        self.mask.write_lines(&self.label_buf)?;
        self.tally.write_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// The band indices shown in the preview.
    pub fn preview_bands(&self) -> [usize; 3] {
        self.preview.bands()
    }

    /// Register every ENVI output on the map grid `georef` (an orthographic camera over a
    /// georeferenced scene, see [`Scene::registration`](crate::scene::Scene::registration)).
    pub fn set_georef(&mut self, georef: &crate::io::georef::Georef) {
        self.reflectance.set_georef(georef);
        if let Some(s) = &mut self.shaded {
            s.set_georef(georef);
        }
        self.curve_index.set_georef(georef);
        self.mask.set_georef(georef);
    }

    /// Write the end-of-render files and complete every output under its temporary name
    /// (checking `stop` between files). Returns the tally, the material legend and the staged
    /// files in commit order (see [`ALL_OUTPUTS`]; `report.json` is the caller's).
    pub fn finish(mut self, stop: &StopFlag) -> Result<(Tally, Vec<LegendEntry>, Vec<Staged>)> {
        let start = std::time::Instant::now();
        let (w, h) = (self.width, self.height);
        let mut data = Vec::new();
        let mut headers = Vec::new();
        let cubes = [
            Some(self.reflectance),
            self.shaded,
            Some(self.curve_index),
            Some(self.mask),
        ];
        for cube in cubes.into_iter().flatten() {
            stop.check()?;
            let [d, hdr] = cube.stage()?;
            data.push(d);
            headers.push(hdr);
        }
        stop.check()?;
        let material_png = stage_material_png(
            &self.dir.join(MATERIAL_PNG),
            w,
            h,
            &self.material_codes,
            self.material_names.len(),
        )?;
        let legend = legend(&self.material_names, &self.material_codes);
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "description": "material.png: the value of each pixel is the material its centre ray hit",
            "materials": legend,
        }))
        .expect("a legend serialises");
        let legend_file = stage_atomic(self.dir.join(LEGEND), format!("{json}\n").as_bytes())?;
        stop.check()?;
        let preview = self.preview.stage(&self.dir.join(PREVIEW), w, h)?;
        let mut staged = data;
        staged.extend(headers);
        staged.extend([material_png, legend_file, preview]);
        self.tally.write_seconds += start.elapsed().as_secs_f64();
        Ok((self.tally, legend, staged))
    }
}
