//! `mottle demo` on a first run prints only its result lines: no warning (its globe has no
//! zero-area triangles) and no note (its inputs lie inside its scene folder).

use std::process::Command;

#[test]
fn the_demo_runs_without_warnings_or_notes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let o = Command::new(env!("CARGO_BIN_EXE_mottle"))
        .args(["demo", "-o"])
        .arg(&out)
        .args(["--threads", "2"])
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stderr}");
    for line in stdout.lines().chain(stderr.lines()) {
        let l = line.trim_start().to_ascii_lowercase();
        assert!(
            !(l.starts_with("warning") || l.starts_with("note")),
            "the demo printed {line:?}\nstderr:\n{stderr}"
        );
    }
    // Its result lines are there.
    assert!(stderr.contains("demo scene written to"), "{stderr}");
    assert!(stderr.contains("outputs in"), "{stderr}");

    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["warnings"], serde_json::json!([]), "{report}");
    assert_eq!(
        report["inputs_outside_scene_folder"],
        serde_json::json!([]),
        "{report}"
    );
    // The scene file sits at the top of its folder, beside the data it reads.
    let scene = std::fs::read_to_string(out.join("scene/demo.toml")).unwrap();
    assert!(!scene.contains("\"../"), "a path leaves the scene folder");
    assert!(out.join("scene/data/meshes/globe_uv_sphere.obj").is_file());
    assert!(out.join("scene/pole.obj").is_file());
}
