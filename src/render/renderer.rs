//! `render_scene`: a loaded scene → the output folder. The image is traced in tiles of 256
//! pixels in parallel, strip of rows by strip of rows ([`render_strips`]); each strip goes to the writers
//! in order, so memory stays bounded by one strip whatever the image height, and every byte is
//! the same on any number of threads (a pixel depends on (seed, pixel, sample) only).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::materials::ShadingMaterials;
use super::outputs::Outputs;
use super::pixel::PixelLayout;
use super::product::OutputSpec;
use super::products::{ObjectEntry, REPORT, all_outputs};
use super::report::{
    MaterialSummary, PixelSummary, RadiometrySummary, RaySummary, RenderReport, SunSummary, Timings,
};
use super::stop::StopFlag;
use super::window::{Window, shade_window};
use crate::error::{Error, Result};
use crate::io::atomic::{Staged, stage_atomic};
use crate::io::cube_format::CubeFormat;
use crate::scene::Scene;
use crate::trace::thread_pool;

/// How to run a render.
#[derive(Debug, Clone, Default)]
pub struct RenderOptions {
    /// The output folder (created if missing; its parent must exist).
    pub out_dir: PathBuf,
    /// Worker threads; `None` = the scene's `[render] threads` (0 = one per core).
    pub threads: Option<usize>,
    /// Seconds the caller spent loading the scene (BVH build included), for the report.
    pub load_seconds: f64,
    /// Replace the outputs of an earlier render in `out_dir` (`--force`); without it a folder
    /// holding any of them is refused. Other files in the folder are never touched.
    pub force: bool,
    /// Write the outputs even when no ray hits a surface (`--allow-empty`); without it such a
    /// render is an error and writes nothing (an all-nodata cube is a trap in batch jobs).
    pub allow_empty: bool,
    /// Checked between pixels, strips and files: a request stops the render with
    /// [`Error::Interrupted`], leaving every final name as it was.
    pub stop: StopFlag,
    /// Render only this part of the image (the outputs are window-sized; `None` = the whole).
    pub window: Option<Window>,
    /// The format of the image products (`--format`), replacing the scene's `[output] format`.
    pub format: Option<CubeFormat>,
    /// The products to write (`--products`), replacing the scene's `[output] products`.
    pub products: Option<Vec<String>>,
}

/// Create `dir` if it is missing (not its parents); refuse a path that is not a folder.
pub fn prepare_output_dir(dir: &Path) -> Result<()> {
    check_output_dir(dir, true)?;
    if dir.is_dir() {
        return Ok(());
    }
    std::fs::create_dir(dir).map_err(|e| Error::io(dir, e))
}

/// Check that `dir` is a folder or can be created as one (its parent exists), creating nothing;
/// unless `force`, refuse a folder that already holds an output of a render
/// ([`all_outputs`] or `report.json`).
pub fn check_output_dir(dir: &Path, force: bool) -> Result<()> {
    if dir.is_dir() {
        if force {
            return Ok(());
        }
        return refuse_existing(dir, all_outputs().into_iter().chain([REPORT]));
    }
    if dir.exists() {
        return Err(Error::usage(format!(
            "{}: exists and is not a folder: expected an output folder",
            dir.display()
        )));
    }
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(p) = parent
        && !p.is_dir()
    {
        return Err(Error::usage(format!(
            "{}: its parent folder {} does not exist: create it first",
            dir.display(),
            p.display()
        )));
    }
    Ok(())
}

/// A usage error naming the first of `names` (relative to `dir`) that exists, if one does.
pub fn refuse_existing<S: AsRef<Path>>(
    dir: &Path,
    names: impl IntoIterator<Item = S>,
) -> Result<()> {
    match names
        .into_iter()
        .find(|n| dir.join(n).symlink_metadata().is_ok())
    {
        None => Ok(()),
        Some(n) => Err(Error::usage(format!(
            "{}: already holds {}, an output of mottle: pass --force to replace mottle's outputs; other files in the folder are kept",
            dir.display(),
            n.as_ref().display()
        ))),
    }
}

/// Remove the temporary files of a killed render from `dir` (only mottle's temporary names of
/// render outputs whose process is gone, and `own_pid`'s when given). Returns their names.
pub fn remove_stale_temps(dir: &Path, own_pid: Option<u32>) -> Vec<String> {
    let names = all_outputs();
    crate::io::atomic::remove_stale_temps(
        dir,
        |name| name == REPORT || names.contains(&name),
        own_pid,
    )
}

/// Render `scene` into `options.out_dir`; `progress(rows_done, rows)` is called after each strip.
pub fn render_scene(
    scene: &Scene,
    options: &RenderOptions,
    progress: &mut dyn FnMut(u32, u32),
) -> Result<RenderReport> {
    let start = Instant::now();
    let stop = &options.stop;
    check_output_dir(&options.out_dir, options.force)?;
    let camera = &scene.camera;
    let window = options
        .window
        .unwrap_or(Window::full(camera.width(), camera.height()))
        .inside(camera.width(), camera.height())?;
    let output = output_settings(scene, options);
    let wanted = super::products::wanted_products(&output)?;
    let shading = ShadingMaterials::prepare(scene);
    let prepare_seconds = start.elapsed().as_secs_f64();
    stop.check()?;
    // Created only now, so that a scene with bad maps leaves nothing behind.
    let created_dir = !options.out_dir.is_dir();
    prepare_output_dir(&options.out_dir)?;
    let stale_temps_removed = remove_stale_temps(&options.out_dir, None);

    let (w, h) = (window.width, window.height);
    // The record carries what the written products read: fewer products, less work.
    let layout = PixelLayout::for_scene(scene).for_products(wanted.as_deref());
    let threads = options.threads.unwrap_or(scene.render.threads);
    let pool = thread_pool(threads)?;
    let names: Vec<String> = scene.materials.iter().map(|m| m.name.clone()).collect();
    let objects = ObjectEntry::for_scene(scene);
    let out = Outputs::create(&OutputSpec {
        dir: &options.out_dir,
        layout,
        sensor: &scene.sensor,
        width: w as usize,
        height: h as usize,
        rays_per_pixel: camera.rays_per_pixel(),
        nodata: scene.render.nodata,
        material_names: &names,
        output: &output,
        objects: &objects,
        truth: scene.truth,
        sensor_stage: &scene.sensor_stage,
        origin: (window.col, window.row),
    });
    // A product the scene cannot have (`shaded` without a sun) leaves no folder behind.
    let mut out = out.inspect_err(|_| {
        if created_dir {
            let _ = std::fs::remove_dir(&options.out_dir);
        }
    })?;
    if let Some(georef) = scene.registration() {
        out.set_georef(&georef.window(window.col, window.row));
    }
    let times = shade_window(
        scene,
        &shading,
        layout,
        &pool,
        window,
        stop,
        &mut out,
        &mut |done, _| progress(done, h),
    )?;
    // On the render's pool: the sensor stage's last rows (the PSF's tail) get their noise
    // there, on `--threads` workers like every other row.
    let (tally, legend, staged) = pool.install(|| out.finish(stop))?;
    // A window of a larger image (a tile) may rightly see nothing; a whole image may not.
    let whole_image = options.window.is_none();
    if tally.pixels_hit + tally.pixels_partial == 0 && !options.allow_empty && whole_image {
        // Nothing is committed: the staged files are removed as they drop, and the folder
        // too if this render created it and it is still empty.
        drop(staged);
        if created_dir {
            let _ = std::fs::remove_dir(&options.out_dir);
        }
        return Err(nothing_seen(scene));
    }

    let geometry = scene.geometry();
    let rays = RaySummary {
        camera: tally.camera_rays,
        centre: tally.centre_rays,
        shadow: tally.shadow_rays,
        total: tally.camera_rays + tally.centre_rays + tally.shadow_rays,
    };
    let mut outputs_list: Vec<String> = staged
        .iter()
        .filter_map(|f| f.path().file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .collect();
    outputs_list.push(REPORT.to_string());
    let mut warnings = scene.warnings.clone();
    warnings.extend(shading.warnings.iter().cloned());
    let wl = scene.sensor.wavelengths();
    let bvh = scene.tracer.build_time().as_secs_f64();
    let report = RenderReport {
        scene: scene.path.display().to_string(),
        output_dir: options.out_dir.display().to_string(),
        width: w,
        height: h,
        window: options.window.map(|_| window),
        bands: layout.n_bands,
        wavelength_range_um: [wl.first(), wl.last()],
        rays_per_pixel: camera.rays_per_pixel(),
        seed: scene.render.seed,
        threads: pool.current_num_threads(),
        triangles: geometry.n_triangles(),
        objects: geometry.objects().iter().map(|o| o.name.clone()).collect(),
        materials: scene
            .materials
            .iter()
            .zip(&shading.materials)
            .map(|(m, s)| MaterialSummary {
                name: m.name.clone(),
                measured_curves: s.measured_curves,
                curves: s.family.n_curves(),
                expanded: m.expand.is_some(),
                maps: m
                    .maps
                    .iter()
                    .map(|&i| {
                        let e = &scene.maps[i];
                        e.name
                            .clone()
                            .unwrap_or_else(|| format!("map at line {}", e.line))
                    })
                    .collect(),
            })
            .collect(),
        sun: scene.illumination.map(|i| SunSummary {
            zenith_deg: i.sun_zenith,
            azimuth_deg: i.sun_azimuth,
            sky_fraction: i.sky_fraction,
        }),
        radiometry: scene.radiometry.as_ref().map(|r| RadiometrySummary {
            solar: r.solar_source.describe(),
            earth_sun_distance_au: r.earth_sun_distance,
            atmosphere: r
                .atmosphere_file
                .as_ref()
                .map_or("none".to_string(), |p| p.display().to_string()),
            temperatures_k: scene
                .materials
                .iter()
                .filter_map(|m| m.temperature.map(|t| (m.name.clone(), t)))
                .collect(),
        }),
        timings_s: Timings {
            load: (options.load_seconds - bvh).max(0.0),
            bvh_build: bvh,
            prepare: prepare_seconds,
            trace_and_shade: times.shade_wall,
            trace_and_shade_cpu: times.shade_cpu,
            sensor_cpu: tally.sensor_cpu_seconds,
            write: tally.write_seconds,
            total: options.load_seconds + start.elapsed().as_secs_f64(),
        },
        mrays_per_s: per_second(rays.total, times.shade_wall),
        mrays_per_cpu_s: per_second(rays.total, times.shade_cpu),
        rays,
        pixels: PixelSummary {
            full: tally.pixels_hit,
            partial: tally.pixels_partial,
            nodata: tally.pixels_nodata,
        },
        legend,
        outputs: outputs_list,
        warnings,
        inputs_outside_scene_folder: outside_folder(
            &scene.base_dir,
            scene.inputs.iter().chain(&shading.map_images),
        ),
        stale_temps_removed,
    };
    let json = serde_json::to_string_pretty(&report).expect("a report serialises");
    let report_file = stage_atomic(options.out_dir.join(REPORT), format!("{json}\n").as_bytes())?;
    stop.commit(|| commit_set(&options.out_dir, staged, report_file))?;
    Ok(report)
}

/// The scene's `[output]` with the command line's `--format` and `--products` applied.
fn output_settings(scene: &Scene, options: &RenderOptions) -> crate::scene::OutputSettings {
    let mut output = scene.output.clone();
    if let Some(f) = options.format {
        output.format = f;
    }
    if let Some(p) = &options.products {
        output.products = Some(p.clone());
        output.products_origin = "--products".to_string();
    }
    output
}

/// Millions of `rays` per second of `seconds`; `None` when the time is not known or too short
/// to measure (never a made-up zero).
fn per_second(rays: u64, seconds: f64) -> Option<f64> {
    (seconds.is_finite() && seconds > 0.0).then(|| rays as f64 / seconds / 1e6)
}

/// The error of a render in which no ray hit a surface.
fn nothing_seen(scene: &Scene) -> Error {
    let b = scene.tracer.bounds();
    let (w, h) = (scene.camera.width(), scene.camera.height());
    Error::invalid(format!(
        "{}: the camera sees nothing: no ray of its {w}×{h} image hits a surface (scene bounds \
         x {}…{}, y {}…{}, z {}…{}), so every pixel would be nodata; nothing was written. Check \
         [camera], or pass --allow-empty to write the all-nodata outputs",
        scene.path.display(),
        b.min.x,
        b.max.x,
        b.min.y,
        b.max.y,
        b.min.z,
        b.max.z
    ))
}

/// The files of `inputs` that resolve outside `folder` (symbolic links and `..` followed),
/// each once, as resolved against the scene's folder.
fn outside_folder<'a>(folder: &Path, inputs: impl Iterator<Item = &'a PathBuf>) -> Vec<String> {
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let root = canon(if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    });
    let mut out: Vec<String> = Vec::new();
    for p in inputs {
        let shown = p.display().to_string();
        if !canon(p).starts_with(&root) && !out.contains(&shown) {
            out.push(shown);
        }
    }
    out
}

/// The final rename burst (microseconds: renames in one folder). `report.json` of an earlier
/// render goes first and the new one is renamed last, so whenever a `report.json` exists the
/// folder holds one render's complete set; mottle's outputs of an earlier render that this one
/// does not write (a `shaded` cube of a scene that had a sun) are removed with it.
fn commit_set(dir: &Path, staged: Vec<Staged>, report: Staged) -> Result<()> {
    let remove = |name: &str| match std::fs::remove_file(dir.join(name)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io(dir.join(name), e)),
        _ => Ok(()),
    };
    remove(REPORT)?;
    for name in all_outputs() {
        if !staged.iter().any(|f| f.path() == dir.join(name)) {
            remove(name)?;
        }
    }
    for file in staged {
        file.commit()?;
    }
    report.commit()
}
