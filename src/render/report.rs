//! `report.json`: what was rendered, how long each phase took and how fast the rays went.

use serde::Serialize;

use super::material_png::LegendEntry;

/// The whole report (also printed with `mottle render --json`).
#[derive(Debug, Clone, Serialize)]
pub struct RenderReport {
    pub scene: String,
    pub output_dir: String,
    pub width: u32,
    pub height: u32,
    /// The part of the camera's image rendered (`--window`); absent for the whole image.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<super::window::Window>,
    pub bands: usize,
    pub wavelength_range_um: [f64; 2],
    pub rays_per_pixel: u32,
    pub seed: u64,
    pub threads: usize,
    pub triangles: usize,
    pub objects: Vec<String>,
    pub materials: Vec<MaterialSummary>,
    pub sun: Option<SunSummary>,
    /// The Sun and atmosphere of `radiance.bil` (scenes with `[radiometry]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radiometry: Option<RadiometrySummary>,
    pub timings_s: Timings,
    pub rays: RaySummary,
    /// Rays (camera, centre and shadow) per second of the trace-and-shade phase's wall time,
    /// millions (`null` if that time was too short to measure).
    pub mrays_per_s: Option<f64>,
    /// The same rays per second of the workers' CPU time: the speed of one core.
    pub mrays_per_cpu_s: Option<f64>,
    pub pixels: PixelSummary,
    /// Pixels per material (centre ray), with the `material.png` legend.
    pub legend: Vec<LegendEntry>,
    /// Output files, relative to `output_dir`.
    pub outputs: Vec<String>,
    pub warnings: Vec<String>,
    /// Input files (curves, meshes, DEMs, band files, map images) that resolve outside the
    /// scene file's folder (`..`, absolute paths): allowed, listed so the scene's
    /// dependencies are known.
    pub inputs_outside_scene_folder: Vec<String>,
    /// Temporary files of an earlier, killed render that this one removed from `output_dir`.
    pub stale_temps_removed: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct MaterialSummary {
    pub name: String,
    pub measured_curves: usize,
    /// Size of the family the maps choose from (after expansion).
    pub curves: usize,
    pub expanded: bool,
    pub maps: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SunSummary {
    pub zenith_deg: f64,
    pub azimuth_deg: f64,
    pub sky_fraction: f64,
}

/// `[radiometry]` as rendered.
#[derive(Debug, Clone, Serialize)]
pub struct RadiometrySummary {
    /// The solar spectrum (bundled table or file).
    pub solar: String,
    pub earth_sun_distance_au: f64,
    /// The atmosphere table's file, or `none`.
    pub atmosphere: String,
    /// Materials with a temperature (K), in scene order.
    pub temperatures_k: Vec<(String, f64)>,
}

/// Seconds per phase, each measured where it happens: wall-clock time, and for the tracing also
/// the CPU time of the worker threads (never derived by subtraction).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timings {
    /// Reading the scene file, curves and meshes, resampling to the sensor (BVH excluded).
    pub load: f64,
    /// BVH build.
    pub bvh_build: f64,
    /// Expansion of the families and loading of the maps.
    pub prepare: f64,
    /// Tracing and shading (map evaluation and spectral accumulation), wall time of the
    /// parallel phase, measured around it (writing excluded).
    pub trace_and_shade: f64,
    /// CPU time the worker threads spent tracing and shading, summed over the threads
    /// (per-thread CPU clock around every tile; `null` where the platform has none).
    pub trace_and_shade_cpu: f64,
    /// CPU time the worker threads spent on the sensor stage's noise and quantisation
    /// (`[sensor]`), summed over the threads and the cubes that take it (per-thread CPU clock
    /// around every row; 0 without a `[sensor]` stage, near 0 with a PSF alone; `null` where the
    /// platform has no thread clock). It runs with the products, after
    /// each strip's shading, so `trace_and_shade_cpu` does not include it.
    pub sensor_cpu: f64,
    /// Converting and writing the outputs: wall time of the writer, measured around each
    /// strip's write and the end-of-render files.
    pub write: f64,
    pub total: f64,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct RaySummary {
    pub camera: u64,
    pub centre: u64,
    pub shadow: u64,
    pub total: u64,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct PixelSummary {
    /// Every ray of the pixel hit a surface.
    pub full: u64,
    /// Some rays hit: the pixel is the mean over those.
    pub partial: u64,
    /// No ray hit: nodata, mask 0.
    pub nodata: u64,
}
