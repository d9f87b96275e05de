//! Results a batch job can trust: a render whose camera sees nothing fails (exit 1) and writes
//! nothing unless `--allow-empty`; the report's times are measured where they happen (the
//! workers' CPU time, the wall time of the tracing and of the writer), never a zero made up by
//! subtraction.

use std::process::Command;

use crate::support::render::*;

const GRASS: &str = "[[material]]\nname = \"grass\"\ncurves = \"grass.csv\"\n";
const PLANE: &str = "[[object]]\nkind = \"plane\"\nsize = [10.0, 10.0]\nmaterial = \"grass\"\n";

fn camera(centre_x: f64, size: u32) -> String {
    format!(
        "[camera]\nkind = \"orthographic\"\ncentre = [{centre_x}, 0.0]\ngsd = {}\nwidth = {size}\nheight = {size}\n",
        10.0 / size as f64
    )
}

fn setup(camera: &str) -> Dir {
    let d = Dir::new();
    d.write("grass.csv", &family_csv(2, |i, w| 0.1 + 0.1 * i as f64 * w));
    d.write(
        "scene.toml",
        &format!("{SENSOR}{camera}[render]\nrays_per_pixel = 1\n{GRASS}{PLANE}"),
    );
    d
}

fn render(d: &Dir, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mottle"))
        .arg("render")
        .arg(d.path("scene.toml"))
        .arg("-o")
        .arg(d.path("out"))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn a_camera_that_sees_nothing_fails_and_writes_nothing() {
    // The plane spans x −5…5; the camera looks at x 95…105.
    let d = setup(&camera(100.0, 8));
    let out = render(&d, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the camera sees nothing")
            && stderr.contains("nothing was written")
            && stderr.contains("--allow-empty"),
        "{stderr}"
    );
    assert!(!d.path("out").exists(), "{:?}", files_in(&d.path("out")));

    // Into an existing folder: nothing of the render is left in it either.
    std::fs::create_dir(d.path("out")).unwrap();
    let out = render(&d, &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        files_in(&d.path("out")).is_empty(),
        "{:?}",
        files_in(&d.path("out"))
    );

    // --allow-empty writes the all-nodata outputs.
    let out = render(&d, &["--allow-empty", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["pixels"]["nodata"], 64);
    let mask = envi(&d.path("out/mask.hdr"));
    assert!((0..8).all(|r| (0..8).all(|c| mask.pixel(r, c)[0] == 0.0)));
}

#[test]
fn timings_are_measured_not_derived() {
    // Write-heavy: 256 × 256 pixels × 11 bands, one ray a pixel.
    let d = setup(&camera(0.0, 256));
    let out = render(&d, &["--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = &report["timings_s"];
    let get = |k: &str| t[k].as_f64().unwrap_or_else(|| panic!("{k}: {t}"));
    let (trace, cpu, write, total) = (
        get("trace_and_shade"),
        get("trace_and_shade_cpu"),
        get("write"),
        get("total"),
    );
    assert!(trace > 0.0 && cpu > 0.0 && write > 0.0, "{t}");
    assert!(trace + write <= total, "{t}");
    let rays = report["rays"]["total"].as_f64().unwrap();
    let mrays = report["mrays_per_s"].as_f64().unwrap();
    assert!(
        (mrays - rays / trace / 1e6).abs() <= 1e-9 * mrays,
        "{report}"
    );
    let per_cpu = report["mrays_per_cpu_s"].as_f64().unwrap();
    assert!(
        (per_cpu - rays / cpu / 1e6).abs() <= 1e-9 * per_cpu,
        "{report}"
    );
    // The note states the measured figures, never a "0.00 s (0.0 Mrays/s)".
    assert!(
        stderr.contains("s of worker CPU") && !stderr.contains("(0.0 Mrays/s)"),
        "{stderr}"
    );
}
