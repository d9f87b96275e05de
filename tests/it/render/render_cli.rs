//! `mottle render` on bad input: one message naming the file, line or value; exit code 1; no
//! output left behind. And a camera that sees nothing is a warning, not an error.

use std::process::{Command, Output};

use crate::support::render::*;

const CAMERA: &str =
    "[camera]\nkind = \"orthographic\"\ncentre = [0.0, 0.0]\ngsd = 1.0\nwidth = 4\nheight = 4\n";
const GROUND: &str = "[[material]]\nname = \"ground\"\ncurves = \"ground.csv\"\n";
const PLANE: &str = "[[object]]\nkind = \"plane\"\nsize = [10.0, 10.0]\nmaterial = \"ground\"\n";

fn setup() -> Dir {
    let d = Dir::new();
    d.write(
        "ground.csv",
        &family_csv(2, |i, w| 0.1 + 0.1 * i as f64 * w),
    );
    d.write_png("labels.png", 2, 2, &[0, 0, 1, 1]);
    d
}

fn run(d: &Dir, scene: &str) -> Output {
    d.write("scene.toml", scene);
    Command::new(env!("CARGO_BIN_EXE_mottle"))
        .arg("render")
        .arg(d.path("scene.toml"))
        .arg("-o")
        .arg(d.path("out"))
        // Tests render into the same folder again: replace the earlier outputs.
        .arg("--force")
        .output()
        .unwrap()
}

/// Render `scene`, expect failure with exit code 1, no outputs, and stderr containing `needles`.
fn fails(d: &Dir, scene: &str, needles: &[&str]) -> String {
    let out = run(d, scene);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
    assert_eq!(err.matches("error:").count(), 1, "one message: {err}");
    assert!(files_in(&d.path("out")).is_empty(), "outputs left behind");
    err
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn a_good_scene_renders_and_a_blind_camera_fails_leaving_the_folder_alone() {
    let d = setup();
    let ok = run(&d, &[SENSOR, CAMERA, GROUND, PLANE].join("\n"));
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_eq!(
        files_in(&d.path("out")).len(),
        15,
        "no sun: no shaded cube, no shadow truth"
    );
    let blind = [
        SENSOR,
        &CAMERA.replace("[0.0, 0.0]", "[500.0, 0.0]"),
        GROUND,
        PLANE,
    ]
    .join("\n");
    let before: Vec<Vec<u8>> = {
        let mut names = files_in(&d.path("out"));
        names.sort();
        names
            .iter()
            .map(|n| std::fs::read(d.path("out").join(n)).unwrap())
            .collect()
    };
    let out = run(&d, &blind);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("warning: the camera sees nothing"), "{err}");
    assert!(err.contains("nothing was written"), "{err}");
    // The earlier render's outputs are untouched (--force replaces only on success).
    let mut names = files_in(&d.path("out"));
    names.sort();
    let after: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(d.path("out").join(n)).unwrap())
        .collect();
    assert!(before == after, "the earlier outputs changed");
}

#[test]
fn an_unknown_key_in_a_map_names_its_line() {
    let d = setup();
    let map = "[[map]]\nname = \"classes\"\ntype = \"material\"\nimage = \"labels.png\"\nprojector = { type = \"drape\", insert = [-5.0, 5.0], gsd = 5.0 }\nlutt = []\n";
    let ground = GROUND.replace(
        "curves = \"ground.csv\"\n",
        "curves = \"ground.csv\"\nmaps = [\"classes\"]\n",
    );
    let scene = [SENSOR, CAMERA, &ground, PLANE, map].join("\n");
    let line = line_of(&scene, "lutt");
    fails(
        &d,
        &scene,
        &[&format!("scene.toml:{line}:"), "lutt", "classes"],
    );
}

#[test]
fn an_unknown_key_elsewhere_names_its_line() {
    let d = setup();
    let scene = [
        SENSOR,
        &CAMERA.replace("gsd = 1.0", "gsd = 1.0\nzoom = 2"),
        GROUND,
        PLANE,
    ]
    .join("\n");
    let line = line_of(&scene, "zoom");
    fails(&d, &scene, &[&format!("scene.toml:{line}:"), "zoom"]);
}

#[test]
fn a_missing_file_is_named() {
    let d = setup();
    let scene = [
        SENSOR,
        CAMERA,
        &GROUND.replace("ground.csv", "grund.csv"),
        PLANE,
    ]
    .join("\n");
    fails(&d, &scene, &["grund.csv", "not found"]);
}

#[test]
fn a_material_referenced_but_not_defined_is_named() {
    let d = setup();
    let scene = [
        SENSOR,
        CAMERA,
        GROUND,
        &PLANE.replace("\"ground\"", "\"gravel\""),
    ]
    .join("\n");
    fails(
        &d,
        &scene,
        &["'gravel'", "no [[material]] defines", "ground"],
    );
}

#[test]
fn a_map_naming_an_undefined_material_is_named() {
    let d = setup();
    let scene = [
        SENSOR,
        CAMERA,
        &GROUND.replace("curves = \"ground.csv\"\n", "curves = \"ground.csv\"\nmaps = [\"classes\"]\n"),
        PLANE,
        "[[map]]\nname = \"classes\"\ntype = \"material\"\nimage = \"labels.png\"\nprojector = { type = \"drape\", insert = [-5.0, 5.0], gsd = 5.0 }\nlut = [{ dc = 0, material = \"ground\" }, { dc = 1, material = \"wter\" }]\n",
    ]
    .join("\n");
    fails(&d, &scene, &["'wter'", "not defined", "classes"]);
}

#[test]
fn a_usemtl_without_material_names_the_obj_line() {
    let d = setup();
    d.write(
        "box.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl ground\nf 1 2 3\nusemtl roof\nf 1 3 2\n",
    );
    let mesh = "[[object]]\nkind = \"mesh\"\nfile = \"box.obj\"\n";
    let scene = [SENSOR, CAMERA, GROUND, PLANE, mesh].join("\n");
    fails(&d, &scene, &["box.obj:6:", "usemtl 'roof' has no material"]);
}

#[test]
fn an_obj_that_fails_to_parse_names_its_line() {
    let d = setup();
    d.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 one 0\nf 1 2 3\n");
    let mesh = "[[object]]\nkind = \"mesh\"\nfile = \"bad.obj\"\nmaterial = \"ground\"\n";
    let scene = [SENSOR, CAMERA, GROUND, PLANE, mesh].join("\n");
    fails(&d, &scene, &["bad.obj:3:"]);
}

#[test]
fn a_sensor_band_outside_the_curves_names_both_ranges() {
    let d = setup();
    let scene = [
        &SENSOR.replace("stop = 0.90", "stop = 1.20"),
        CAMERA,
        GROUND,
        PLANE,
    ]
    .join("\n");
    let err = fails(&d, &scene, &["ground"]);
    assert!(err.contains("1.2") && err.contains("0.9"), "{err}");
}

#[test]
fn an_output_folder_without_parent_is_refused() {
    let d = setup();
    d.write("scene.toml", &[SENSOR, CAMERA, GROUND, PLANE].join("\n"));
    let out = Command::new(env!("CARGO_BIN_EXE_mottle"))
        .arg("render")
        .arg(d.path("scene.toml"))
        .arg("-o")
        .arg(d.path("no/such/out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));
}
