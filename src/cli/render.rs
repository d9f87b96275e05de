//! `mottle render SCENE.toml -o DIR`: render a scene file into a folder of outputs.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::Global;
use super::signals::{self, Watchdog};
use mottle::Result;
use mottle::io::cube_format::CubeFormat;
use mottle::render::{RenderOptions, RenderReport, Window, check_output_dir, render_scene};
use mottle::scene::{Override, Scene};

/// Render a scene file (TOML, see docs/scene-format.md) into hyperspectral cubes.
///
/// Writes into DIR the products listed at the end of --help (ENVI cubes and label images,
/// pictures) and report.json (timings, rays, Mrays/s, pixels per material).
///
/// Every file is written under a temporary name (.NAME.mottle-tmp-PID) and the whole set is
/// renamed only when all are complete, report.json last: a report.json in DIR means DIR holds
/// one render's complete outputs. Ctrl-C (SIGINT) or SIGTERM stops within a second, removes
/// the temporary files and leaves DIR as it was (exit code 130 / 143). A DIR that already holds
/// mottle outputs is refused unless --force; other files in DIR are never touched. A render in
/// which no ray hits a surface is an error (exit 1, nothing written) unless --allow-empty.
///
/// --window COL,ROW,W,H renders only that part of the image (window-sized outputs, the window in
/// report.json); the pixels are exactly those of the same part of the full render, so windows
/// rendered by separate jobs put together give the full image (`mottle mosaic`). --set KEY=VALUE
/// changes one value of the scene by its dotted path (render.seed=7, illumination.sun_zenith=30,
/// object.1.translate=[10,0,0]) before it is read, checked like the file.
///
/// --format geotiff|cog writes every image product (cubes, label images) as a tiled,
/// DEFLATE-compressed, band-interleaved GeoTIFF NAME.tif with its map registration, no-data value
/// and band descriptions (cog: laid out as a Cloud-Optimized GeoTIFF, without overviews); the
/// PNG pictures stay. --products names the products to write (the list below), replacing the
/// scene's [output] products; [output] also sets the cubes' data type (float32, or uint16
/// reflectance × 10000) and ENVI interleave (docs/scene-format.md).
///
/// Example: mottle render scene.toml -o out
///          mottle render scene.toml -o tile-0-0 --window 0,0,256,256 --set render.seed=7
///          mottle render scene.toml -o out --format cog --products reflectance,mask
#[derive(clap::Args, Debug)]
#[command(after_help = format!("Products (name (files): content):\n{}", mottle::render::products_help()))]
pub struct Args {
    /// The scene file (TOML).
    #[arg(value_name = "SCENE.toml")]
    pub scene: PathBuf,

    /// Output folder (created if missing; its parent must exist). Nothing is written outside it.
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,

    /// Replace the outputs of an earlier render in DIR (only the files mottle writes; other
    /// files in DIR are kept). Without it, a DIR holding any of them is refused.
    #[arg(long)]
    pub force: bool,

    /// Worker threads (default: the scene's [render] threads; 0 = one per core). The outputs
    /// are byte-identical on any number.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,

    /// Print the render report (the content of report.json) as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,

    /// Write the outputs even if no ray hits a surface (all nodata). Without it, a render
    /// whose camera sees nothing is an error (exit 1) and writes nothing.
    #[arg(long)]
    pub allow_empty: bool,
    /// Render only columns COL..COL+W and rows ROW..ROW+H of the image.
    #[arg(long, value_name = "COL,ROW,W,H", value_parser = parse_window)]
    pub window: Option<Window>,

    /// Change one scene value by its dotted path, as if the file said so (repeatable; a TOML
    /// value: 7, 30.5, true, "text", [1, 2, 3]; other text is a string).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
    pub set: Vec<Override>,

    /// File format of the cubes and label images: envi (data + .hdr), geotiff (NAME.tif, tiled,
    /// DEFLATE) or cog (a Cloud-Optimized GeoTIFF). Default: the scene's [output] format, else
    /// envi.
    #[arg(long, value_name = "FORMAT", value_parser = parse_format)]
    pub format: Option<CubeFormat>,

    /// Write only these products (comma-separated names from the list below), replacing the
    /// scene's [output] products. Default: every product the scene has.
    #[arg(long, value_name = "A,B,…", value_delimiter = ',', value_parser = parse_product)]
    pub products: Option<Vec<String>>,
}

fn parse_format(s: &str) -> std::result::Result<CubeFormat, String> {
    s.parse()
}

fn parse_product(s: &str) -> std::result::Result<String, String> {
    let known = mottle::render::product_names();
    if known.contains(&s.trim()) {
        Ok(s.trim().to_string())
    } else {
        Err(format!(
            "unknown product '{s}': expected some of {}",
            known.join(", ")
        ))
    }
}

fn parse_window(s: &str) -> std::result::Result<Window, String> {
    Window::parse(s).map_err(|e| e.to_string())
}

fn parse_override(s: &str) -> std::result::Result<Override, String> {
    Override::parse(s).map_err(|e| e.to_string())
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let job = RenderJob {
        threads: args.threads,
        json: args.json,
        force: args.force,
        allow_empty: args.allow_empty,
        window: args.window,
        overrides: args.set,
        format: args.format,
        products: args.products,
    };
    render_file(&args.scene, &args.output, &job, g).map(|_| ())
}

/// The options `render` and `demo` share.
pub struct RenderJob {
    pub threads: Option<usize>,
    pub json: bool,
    pub force: bool,
    pub allow_empty: bool,
    pub window: Option<Window>,
    pub overrides: Vec<Override>,
    pub format: Option<CubeFormat>,
    pub products: Option<Vec<String>>,
}

/// Load, render and report: shared by `render` and `demo`.
pub fn render_file(
    scene_path: &Path,
    out_dir: &Path,
    job: &RenderJob,
    g: Global,
) -> Result<RenderReport> {
    // Check the output folder before the (possibly long) load.
    check_output_dir(out_dir, job.force)?;
    let stop = signals::stop_flag();
    let _watchdog = Watchdog::start(stop.clone(), out_dir.to_path_buf());
    let start = Instant::now();
    let spinner = spinner(g, "loading the scene and building the BVH");
    let scene = Scene::load_with(scene_path, &job.overrides);
    spinner.finish_and_clear();
    let scene = scene?;
    let load_seconds = start.elapsed().as_secs_f64();
    for w in &scene.warnings {
        g.warn(w);
    }
    let bar = progress_bar(
        g,
        job.window.map_or(scene.camera.height(), |w| w.height) as u64,
    );
    let report = render_scene(
        &scene,
        &RenderOptions {
            out_dir: out_dir.to_path_buf(),
            threads: job.threads,
            load_seconds,
            force: job.force,
            allow_empty: job.allow_empty,
            stop,
            window: job.window,
            format: job.format,
            products: job.products.clone(),
        },
        &mut |done, _| bar.set_position(done as u64),
    );
    bar.finish_and_clear();
    let report = report?;
    for w in report.warnings.iter().skip(scene.warnings.len()) {
        g.warn(w);
    }
    if !report.stale_temps_removed.is_empty() {
        g.note(format!(
            "removed {} temporary file(s) of an earlier, killed render from {}: {}",
            report.stale_temps_removed.len(),
            out_dir.display(),
            report.stale_temps_removed.join(", ")
        ));
    }
    if !report.inputs_outside_scene_folder.is_empty() {
        let outside = &report.inputs_outside_scene_folder;
        g.note(format!(
            "{} input file(s) outside the scene file's folder, first {}{} (report.json lists them under inputs_outside_scene_folder)",
            outside.len(),
            outside[0],
            if outside.len() > 1 { ", …" } else { "" }
        ));
    }
    if job.json {
        println!(
            "{}",
            serde_json::to_string(&report).expect("a report serialises")
        );
    }
    let t = &report.timings_s;
    let speed = |m: Option<f64>| {
        m.map_or("too fast to measure".to_string(), |m| {
            format!("{m:.1} Mrays/s")
        })
    };
    g.result(format!(
        "rendered {}×{} pixels × {} bands, {} rays: tracing {} s wall ({}), {} s of worker CPU \
         on {} thread(s) ({} a core); writing {} s; total {:.2} s",
        report.width,
        report.height,
        report.bands,
        report.rays.total,
        seconds(t.trace_and_shade),
        speed(report.mrays_per_s),
        seconds(t.trace_and_shade_cpu),
        report.threads,
        speed(report.mrays_per_cpu_s),
        seconds(t.write),
        t.total
    ));
    Ok(report)
}

/// A measured duration for a message: 3 significant digits (0.000123 s, not 0.00 s).
fn seconds(s: f64) -> String {
    if !s.is_finite() {
        "unknown".to_string()
    } else if s >= 1.0 {
        format!("{s:.2}")
    } else {
        format!("{s:.3e}")
            .parse::<f64>()
            .map_or_else(|_| s.to_string(), |v| v.to_string())
    }
}

fn spinner(g: Global, msg: &'static str) -> ProgressBar {
    if g.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let s = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
        .with_style(ProgressStyle::default_spinner());
    s.set_message(msg);
    s.enable_steady_tick(Duration::from_millis(120));
    s
}

fn progress_bar(g: Global, rows: u64) -> ProgressBar {
    if g.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("tracing {bar:40} {pos}/{len} rows ({eta})") {
        bar.set_style(style);
    }
    bar
}
