//! A real `mottle render` child killed with SIGINT and SIGKILL at points spread over its run:
//! every file under a final name is afterwards byte-identical to the previous
//! complete render's, or absent when the folder started empty; SIGINT ends the child within a
//! second with exit code 130 and says so; leftovers of a SIGKILL are temporary names only, and
//! the next render into the folder removes them.
//!
//! The scene (1024 × 1024 pixels, 100 bands, a sun, a material map and two texture maps on a
//! plane, from the repository's data) takes several seconds, most of it writing two 419 MB cubes.

use std::collections::BTreeMap;
use std::hash::Hasher;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const DATA: &[&str] = &[
    "maps/bahamas_classes.png",
    "textures/grass.png",
    "textures/gravel.png",
    "spectra/earthlib/bare_soil_santa_barbara.csv",
    "spectra/earthlib/bare_sand.csv",
    "spectra/usgs_splib07/vegetation_marsh_canopy.csv",
    "spectra/earthlib/built_sidewalk.csv",
    "dirsig/muddy_water.ems",
];

const SCENE: &str = r#"
[sensor]
start = 0.42
stop = 2.40
step = 0.02
fwhm = 0.012

[camera]
kind = "orthographic"
centre = [256.0, 256.0]
gsd = 0.5
width = 1024
height = 1024

[render]
rays_per_pixel = 1
seed = SEED

[illumination]
sun_zenith = 35.0
sun_azimuth = 135.0

[[material]]
name = "ground"
curves = "bare_soil_santa_barbara.csv"
maps = ["landcover"]

[[material]]
name = "water"
curves = "muddy_water.ems"

[[material]]
name = "vegetation"
curves = "vegetation_marsh_canopy.csv"
expand = 100
maps = ["grass"]

[[material]]
name = "bare"
curves = "bare_sand.csv"
expand = 100
maps = ["gravel"]

[[material]]
name = "built"
curves = "built_sidewalk.csv"

[[map]]
name = "landcover"
type = "material"
image = "bahamas_classes.png"
projector = { type = "drape", insert = [0.0, 512.0], gsd = 2.0, extend = "clamp" }
lut = [
  { dc = 0, material = "water" },
  { dc = 85, material = "vegetation" },
  { dc = 170, material = "bare" },
  { dc = 255, material = "built" },
]

[[map]]
name = "grass"
type = "texture"
projector = { type = "drape", insert = [0.0, 512.0], gsd = 0.5, extend = "mirror" }
bands = [{ image = "grass.png", bandpass = ["420nm", "700nm"] }]

[[map]]
name = "gravel"
type = "texture"
projector = { type = "drape", insert = [0.0, 512.0], gsd = 0.5, extend = "mirror" }
bands = [{ image = "gravel.png", bandpass = ["420nm", "700nm"] }]

[[object]]
kind = "plane"
size = [512.0, 512.0]
translate = [256.0, 256.0, 0.0]
material = "ground"
"#;

/// The scene folder (data copied from the repository) with `scene-1.toml` and `scene-2.toml`
/// (seeds 1 and 2: different bytes in every cube).
fn scene_folder(root: &Path) -> PathBuf {
    let dir = root.join("scene");
    std::fs::create_dir(&dir).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    for rel in DATA {
        let name = Path::new(rel).file_name().unwrap();
        std::fs::copy(data.join(rel), dir.join(name)).unwrap();
    }
    for seed in ["1", "2"] {
        std::fs::write(
            dir.join(format!("scene-{seed}.toml")),
            SCENE.replace("SEED", seed),
        )
        .unwrap();
    }
    dir
}

fn start(scene: &Path, out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mottle"))
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out)
        .args(["--force", "--threads", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn stderr_of(child: &mut Child) -> String {
    let mut s = String::new();
    child.stderr.take().unwrap().read_to_string(&mut s).unwrap();
    s
}

/// Final-name files of `dir` and a hash of their bytes (temporary names are left out).
fn final_files(dir: &Path) -> BTreeMap<String, u64> {
    let mut files = BTreeMap::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return files;
    };
    for e in entries {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.contains(".mottle-tmp-") {
            continue;
        }
        let mut f = std::fs::File::open(dir.join(&name)).unwrap();
        let mut h = std::hash::DefaultHasher::new();
        let mut buf = vec![0u8; 1 << 20];
        loop {
            let n = f.read(&mut buf).unwrap();
            if n == 0 {
                break;
            }
            h.write(&buf[..n]);
        }
        files.insert(name, h.finish());
    }
    files
}

fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".mottle-tmp-"))
                .collect()
        })
        .unwrap_or_default()
}

/// Send SIGINT to `child`.
fn interrupt(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -INT failed");
}

/// How a killed child ended.
enum Ending {
    /// It had finished before the signal (exit 0): its outputs are the new previous ones.
    Finished,
    Killed,
}

/// How long an interrupted render may take to end: the promised second on a machine with a core
/// free, and proportionally longer when more runnable jobs than cores share it (the one-minute
/// load average over the core count), since the child then gets that fraction of a core.
fn interrupt_limit() -> Duration {
    let load: f64 = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0.0);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    Duration::from_secs_f64((load / cores).max(1.0))
}

/// Send `signal` after `delay`, check how the child ends, and return whether it had finished.
fn kill_after(scene: &Path, out: &Path, delay: Duration, sigint: bool) -> Ending {
    let mut child = start(scene, out);
    std::thread::sleep(delay);
    if let Some(status) = child.try_wait().unwrap() {
        assert!(status.success(), "{}", stderr_of(&mut child));
        return Ending::Finished;
    }
    let sent = Instant::now();
    if !sigint {
        child.kill().unwrap();
        child.wait().unwrap();
        return Ending::Killed;
    }
    interrupt(&child);
    let status = child.wait().unwrap();
    let took = sent.elapsed();
    let err = stderr_of(&mut child);
    let limit = interrupt_limit();
    assert!(
        took < limit,
        "SIGINT after {delay:?}: the child took {took:?} to end ({status}), more than {limit:?}: {err}"
    );
    if status.success() {
        // The signal landed after the final renames: the render is complete.
        return Ending::Finished;
    }
    assert_eq!(status.code(), Some(130), "SIGINT after {delay:?}: {err}");
    assert!(
        err.contains("interrupted by SIGINT: no outputs were written or changed"),
        "{err}"
    );
    Ending::Killed
}

/// Kill a render into the empty folder `out` part-way: at 40 % of `run` (the first render's
/// time), or earlier if that render was faster than the first one (a shared machine's load
/// changes), so the kill does land before the end. The folder is emptied between attempts.
fn kill_mid_run(scene: &Path, out: &Path, run: Duration, sigint: bool) {
    for fraction in [0.4, 0.2, 0.1, 0.05] {
        match kill_after(scene, out, run.mul_f64(fraction), sigint) {
            Ending::Killed => return,
            Ending::Finished => std::fs::remove_dir_all(out).unwrap(),
        }
    }
    panic!(
        "every render into {} finished before its kill",
        out.display()
    );
}

#[test]
fn killed_renders_leave_the_previous_outputs_or_none() {
    let root = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let scenes = scene_folder(root.path());
    let (first, second) = (scenes.join("scene-1.toml"), scenes.join("scene-2.toml"));
    let out = root.path().join("out");

    // The previous outputs: one complete render.
    let t = Instant::now();
    let mut child = start(&first, &out);
    assert!(child.wait().unwrap().success(), "{}", stderr_of(&mut child));
    let run = t.elapsed();
    let mut previous = final_files(&out);
    assert_eq!(previous.len(), 19, "12 and the 7 truth files: {previous:?}");

    // Another seed, killed at five points spread over a run, SIGINT and SIGKILL in turn.
    for (k, fraction) in [0.05, 0.25, 0.5, 0.75, 0.95].into_iter().enumerate() {
        let sigint = k % 2 == 0;
        let ending = kill_after(&second, &out, run.mul_f64(fraction), sigint);
        let now = final_files(&out);
        match ending {
            Ending::Finished => previous = now,
            Ending::Killed => assert_eq!(
                now,
                previous,
                "{} at {fraction} of the run changed a final-name file",
                if sigint { "SIGINT" } else { "SIGKILL" }
            ),
        }
    }

    // The next complete render removes what the SIGKILLs left and replaces the whole set.
    let left = temp_files(&out);
    let mut child = start(&second, &out);
    let status = child.wait().unwrap();
    let err = stderr_of(&mut child);
    assert!(status.success(), "{err}");
    assert!(temp_files(&out).is_empty(), "{:?}", temp_files(&out));
    if !left.is_empty() {
        assert!(
            err.contains("temporary file(s) of an earlier, killed render"),
            "{left:?}: {err}"
        );
    }
    let report = std::fs::read_to_string(out.join("report.json")).unwrap();
    assert!(report.contains("\"seed\": 2"), "{report}");

    // A fresh folder killed mid-run holds no final-name output; after SIGINT, nothing at all.
    let fresh = root.path().join("fresh");
    kill_mid_run(&second, &fresh, run, false);
    assert!(final_files(&fresh).is_empty(), "{:?}", final_files(&fresh));
    let fresh2 = root.path().join("fresh2");
    kill_mid_run(&second, &fresh2, run, true);
    assert_eq!(std::fs::read_dir(&fresh2).map_or(0, |d| d.count()), 0);
}
