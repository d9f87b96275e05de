//! The output-folder rules: outputs go only under `-o DIR`; a DIR already holding a
//! mottle output is refused (exit 2) unless `--force`, which replaces mottle's files and keeps
//! every other file; scene inputs outside the scene's folder are allowed but listed in
//! report.json and noted once on stderr; `--quiet` silences notes and warnings.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

use crate::support::render::*;

const SENSOR: &str = "[sensor]\nstart = 0.45\nstop = 0.85\nstep = 0.05\n";
const CAMERA: &str =
    "[camera]\nkind = \"orthographic\"\ncentre = [0.0, 0.0]\ngsd = 1.0\nwidth = 4\nheight = 4\n";
const SUN: &str = "[illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n";
const PLANE: &str = "[[object]]\nkind = \"plane\"\nsize = [10.0, 10.0]\nmaterial = \"ground\"\n";

fn ground(curves: &str) -> String {
    format!("[[material]]\nname = \"ground\"\ncurves = \"{curves}\"\n")
}

fn mottle(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mottle"))
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap()
}

/// Every file under `dir` (recursively) with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn setup() -> Dir {
    let d = Dir::new();
    d.write(
        "scene/ground.csv",
        &family_csv(2, |i, w| 0.1 + 0.1 * i as f64 * w),
    );
    d.write(
        "scene/with_sun.toml",
        &[SENSOR, CAMERA, SUN, &ground("ground.csv"), PLANE].join("\n"),
    );
    d.write(
        "scene/no_sun.toml",
        &[SENSOR, CAMERA, &ground("ground.csv"), PLANE].join("\n"),
    );
    std::fs::create_dir(d.path("cwd")).unwrap();
    d
}

#[test]
fn an_earlier_render_is_refused_without_force_and_only_its_files_replaced_with_it() {
    let d = setup();
    let cwd = d.path("cwd");
    let out = d.path("out");
    let scene_before = snapshot(&d.path("scene"));
    let outs = out.to_str().unwrap();
    let r = mottle(&cwd, &["render", "../scene/with_sun.toml", "-o", outs]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // Nothing was written outside DIR: not next to the scene, not in the working folder.
    assert_eq!(snapshot(&d.path("scene")), scene_before);
    assert!(snapshot(&cwd).is_empty());
    assert_eq!(files_in(&out).len(), 19, "12 and the 7 truth files");

    // The user's own files in DIR.
    d.write("out/notes.txt", "mine");
    d.write("out/sub/more.txt", "mine too");
    let before = snapshot(&out);
    let r = mottle(&cwd, &["render", "../scene/with_sun.toml", "-o", outs]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "{outs}: already holds reflectance.bil, an output of mottle: pass --force to replace mottle's outputs; other files in the folder are kept"
        )),
        "{err}"
    );
    assert_eq!(snapshot(&out), before, "a refused render changed DIR");

    // --force, and a scene without a sun: the earlier shaded cube goes with the rest of the set.
    let r = mottle(
        &cwd,
        &["render", "../scene/no_sun.toml", "-o", outs, "--force"],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let after = snapshot(&out);
    assert_eq!(after["notes.txt"], b"mine");
    assert_eq!(after["sub/more.txt"], b"mine too");
    assert!(!after.contains_key("shaded.bil") && !after.contains_key("shaded.hdr"));
    assert!(!after.contains_key("shadow.img") && !after.contains_key("shadow.hdr"));
    assert_eq!(after.len(), 15 + 2);
    let report = String::from_utf8_lossy(&after["report.json"]).into_owned();
    assert!(report.contains("\"sun\": null"), "{report}");
}

#[test]
fn an_existing_empty_folder_needs_no_force() {
    let d = setup();
    std::fs::create_dir(d.path("empty")).unwrap();
    let r = mottle(
        &d.path("cwd"),
        &[
            "render",
            "../scene/no_sun.toml",
            "-o",
            d.path("empty").to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

#[test]
fn inputs_outside_the_scene_folder_are_listed_and_noted_once() {
    let d = setup();
    // The scene one folder down; its curves one up (..) and its map by an absolute path.
    d.write_png("labels.png", 2, 2, &[0, 0, 0, 0]);
    let labels = d.path("labels.png");
    let map = format!(
        "[[map]]\nname = \"m\"\ntype = \"material\"\nimage = \"{}\"\n\
         projector = {{ type = \"drape\", insert = [-5.0, 5.0], gsd = 5.0 }}\n\
         lut = [{{ dc = 0, material = \"ground\" }}]\n",
        labels.display()
    );
    let text = [
        SENSOR,
        CAMERA,
        &ground("../ground.csv"),
        "maps = [\"m\"]\n",
        &map,
        PLANE,
    ]
    .join("\n");
    d.write("scene/inner/outside.toml", &text);
    d.write(
        "scene/inner/inside.toml",
        &text.replace("../ground.csv", "g.csv"),
    );
    d.write("scene/inner/g.csv", &family_csv(2, |_, _| 0.3));
    let cwd = d.path("cwd");
    let r = mottle(
        &cwd,
        &["render", "../scene/inner/outside.toml", "-o", "../o1"],
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert_eq!(
        err.matches("outside the scene file's folder").count(),
        1,
        "{err}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path("o1/report.json")).unwrap()).unwrap();
    let listed: Vec<&str> = report["inputs_outside_scene_folder"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        listed,
        ["../scene/inner/../ground.csv", labels.to_str().unwrap()],
        "{report}"
    );
    // --quiet: no note, the report still lists them.
    let r = mottle(
        &cwd,
        &["render", "../scene/inner/outside.toml", "-o", "../o2", "-q"],
    );
    assert!(r.status.success());
    assert!(
        r.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Inside the folder: listed only for the absolute map path.
    let r = mottle(
        &cwd,
        &["render", "../scene/inner/inside.toml", "-o", "../o3"],
    );
    assert!(r.status.success());
    let report = std::fs::read_to_string(d.path("o3/report.json")).unwrap();
    assert!(!report.contains("g.csv"), "{report}");
}

#[test]
fn the_demo_refuses_its_earlier_files_and_is_quiet_with_quiet() {
    let d = setup();
    let cwd = d.path("cwd");
    // An earlier demo's scene file alone is enough to refuse.
    d.write("demo/scene/demo.toml", "edited by the user");
    let r = mottle(&cwd, &["demo", "-o", "../demo"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("../demo: already holds scene/demo.toml, an output of mottle: pass --force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(d.path("demo/scene/demo.toml")).unwrap(),
        "edited by the user"
    );
    // With --force and --quiet: replaced, the user's other file kept, nothing on stderr.
    d.write("demo/notes.txt", "mine");
    let r = mottle(
        &cwd,
        &[
            "demo",
            "-o",
            "../demo",
            "--force",
            "--quiet",
            "--threads",
            "2",
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        r.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(d.path("demo/notes.txt")).unwrap(),
        "mine"
    );
    let report = std::fs::read_to_string(d.path("demo/report.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(report["warnings"], serde_json::json!([]), "{report}");
    assert!(snapshot(&cwd).is_empty());
}
