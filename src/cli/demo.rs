//! `mottle demo [-o DIR]`: render the scene embedded in the binary (`demo/demo.toml` and the real
//! data it uses from `data/`, with their licences), so that one command shows every part of
//! mottle on a fresh clone.

use std::path::{Path, PathBuf};

use super::Global;
use super::render::{RenderJob, render_file};
use mottle::Result;
use mottle::io::atomic::write_atomic;
use mottle::render::{check_output_dir, prepare_output_dir, refuse_existing};

/// Render the built-in demo scene.
///
/// A terrain draped with a material map made from a real image's classification (water,
/// vegetation, bare, built, with real spectra), texture maps from real photos on the vegetated
/// and bare classes, a UV-mapped globe, a net with holes cut by a `null` material, and the sun's
/// shadows: 512×512 pixels, 199 bands (0.42–2.40 µm), 4 rays per pixel. Besides reflectance it
/// writes at-sensor radiance (the ASTM E-490 Sun, top of the atmosphere, thermal emission).
///
/// The scene file and its data are written to DIR/scene (render it again with
/// `mottle render DIR/scene/demo.toml -o OTHER` after editing); the outputs go to DIR.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folder (created if missing; its parent must exist). Nothing is written outside it.
    #[arg(short, long, value_name = "DIR", default_value = "mottle-demo")]
    pub output: PathBuf,

    /// Replace the files of an earlier demo in DIR (the outputs and DIR/scene's files; other
    /// files are kept). Without it, a DIR holding any of them is refused.
    #[arg(long)]
    pub force: bool,

    /// Worker threads (0 = one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,

    /// Print the render report as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Every file of the demo: its path under DIR/scene (the repository layout) and its bytes.
macro_rules! embedded {
    ($($path:literal),* $(,)?) => {
        &[$(($path, include_bytes!(concat!("../../", $path)) as &[u8])),*]
    };
}

/// The embedded files (paths are repository paths; the repository's scene refers to
/// `../data/...`).
pub const DEMO_FILES: &[(&str, &[u8])] = embedded![
    "demo/demo.toml",
    "demo/pole.obj",
    "data/SOURCES.md",
    "data/LICENSES/dirsig-channel_Apache-2.0.txt",
    "data/LICENSES/earthlib-1.1.0_MIT.txt",
    "data/LICENSES/pyspectral-0.14.3_Apache-2.0.txt",
    "data/LICENSES/pyvista-0.49.3_MIT.txt",
    "data/LICENSES/rasterio-tests-data_README.rst",
    "data/LICENSES/scikit-image-0.26.0_LICENSE.txt",
    "data/dirsig/muddy_water.ems",
    "data/spectra/earthlib/bare_soil_santa_barbara.csv",
    "data/spectra/earthlib/bare_sand.csv",
    "data/spectra/earthlib/built_sidewalk.csv",
    "data/spectra/earthlib/npv_bark.csv",
    "data/spectra/usgs_splib07/vegetation_marsh_canopy.csv",
    "data/spectra/usgs_splib07/brick.csv",
    "data/spectra/usgs_splib07/asphalt_tar_roofing.csv",
    "data/maps/bahamas_classes.png",
    "data/maps/demo_dem.png",
    "data/maps/demo_net.png",
    "data/textures/grass.png",
    "data/textures/gravel.png",
    "data/textures/brick.png",
    "data/meshes/globe_uv_sphere.obj",
];

/// The scene file among [`DEMO_FILES`].
const SCENE: &str = "demo/demo.toml";

/// Where an embedded file goes under DIR/scene: the demo's own files (`demo/…`) at the top, next
/// to the data folder (`data/…`), so that every input of the scene lies inside the scene file's
/// folder — a copied or moved DIR/scene renders as it is.
pub fn scene_path(repo_path: &str) -> &str {
    repo_path.strip_prefix("demo/").unwrap_or(repo_path)
}

/// The bytes written for an embedded file. The scene file's paths are relative to the repository
/// layout (`../data/…` from `demo/`); under DIR/scene the data folder is beside it (`data/…`).
pub fn scene_bytes(repo_path: &str, bytes: &'static [u8]) -> std::borrow::Cow<'static, [u8]> {
    if repo_path == SCENE {
        let text = std::str::from_utf8(bytes).expect("the embedded scene file is UTF-8");
        std::borrow::Cow::Owned(text.replace("\"../data/", "\"data/").into_bytes())
    } else {
        std::borrow::Cow::Borrowed(bytes)
    }
}

pub fn run(args: Args, g: Global) -> Result<()> {
    check_output_dir(&args.output, args.force)?;
    if !args.force {
        let scene_files = DEMO_FILES
            .iter()
            .map(|(rel, _)| Path::new("scene").join(scene_path(rel)));
        refuse_existing(&args.output, scene_files)?;
    }
    // Handle Ctrl-C from here on: while the scene files are written it is seen when the render
    // starts (the files are complete: each is atomic).
    super::signals::stop_flag();
    prepare_output_dir(&args.output)?;
    let scene_dir = args.output.join("scene");
    write_demo_files(&scene_dir)?;
    let scene = scene_dir.join(scene_path(SCENE));
    g.result(format!("demo scene written to {}", scene.display()));
    let job = RenderJob {
        threads: args.threads,
        json: args.json,
        force: args.force,
        allow_empty: false,
        window: None,
        overrides: Vec::new(),
        format: None,
        products: None,
    };
    let report = render_file(&scene, &args.output, &job, g)?;
    if !g.quiet {
        eprintln!("outputs in {}:", args.output.display());
        for f in &report.outputs {
            eprintln!("  {}", args.output.join(f).display());
        }
    }
    Ok(())
}

/// Write every embedded file under `dir` (atomically, creating folders).
pub fn write_demo_files(dir: &Path) -> Result<()> {
    for (rel, bytes) in DEMO_FILES {
        let path = dir.join(scene_path(rel));
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| mottle::Error::io(parent, e))?;
        }
        write_atomic(&path, &scene_bytes(rel, bytes))?;
    }
    Ok(())
}
