//! The demo scene (every feature at once: material map, texture maps, UV maps, holes, sun),
//! rendered small on 1 and on 2 threads, gives byte-identical outputs (truth products too).

use std::path::Path;

use mottle::render::{RenderOptions, render_scene};
use mottle::scene::Scene;

fn render(threads: usize, out: &Path) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("demo/demo.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("width = 512\nheight = 512", "width = 72\nheight = 56");
    let scene = Scene::from_text(&text, &path).unwrap();
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: out.to_path_buf(),
            threads: Some(threads),
            load_seconds: 0.0,
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
}

#[test]
fn one_and_two_threads_give_identical_bytes() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("one"), d.path().join("two"));
    render(1, &a);
    render(2, &b);
    let mut names: Vec<String> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 23, "{names:?}");
    for name in names.iter().filter(|n| *n != "report.json") {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs between 1 and 2 threads");
    }
    // The report differs only in timings and thread count; its counts agree.
    let ra: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("report.json")).unwrap()).unwrap();
    let rb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("report.json")).unwrap()).unwrap();
    assert_eq!(ra["rays"], rb["rays"]);
    assert_eq!(ra["legend"], rb["legend"]);
    // Every demo material except the class-mapped terrain itself is seen.
    for entry in ra["legend"].as_array().unwrap() {
        let name = entry["name"].as_str().unwrap();
        let pixels = entry["pixels"].as_u64().unwrap();
        if !["terrain", "none", "pole"].contains(&name) {
            assert!(pixels > 0, "{name} is not in the picture");
        }
    }
}
