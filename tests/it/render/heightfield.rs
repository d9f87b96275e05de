//! The demo scene renders to the same bytes whether its heightfield is traced on its DEM grid
//! or as triangles in the BVH (the default), chosen by the scene's `[render] heightfields`.

use std::path::Path;

use mottle::render::{RenderOptions, render_scene};
use mottle::scene::Scene;
use mottle::trace::HeightfieldTracing;

fn render(heightfields: HeightfieldTracing, out: &Path) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("demo/demo.toml");
    let key = match heightfields {
        HeightfieldTracing::Grid => "heightfields = \"grid\"\n",
        HeightfieldTracing::Triangles => "",
    };
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("width = 512\nheight = 512", "width = 96\nheight = 80")
        .replacen("[render]\n", &format!("[render]\n{key}"), 1);
    let scene = Scene::from_text(&text, &path).unwrap();
    let on_grid = scene.tracer.memory_bytes().1 > 0;
    assert_eq!(on_grid, heightfields == HeightfieldTracing::Grid);
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: out.to_path_buf(),
            threads: Some(2),
            load_seconds: 0.0,
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
}

#[test]
fn grid_and_bvh_heightfields_give_identical_bytes() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("grid"), d.path().join("bvh"));
    render(HeightfieldTracing::Grid, &a);
    render(HeightfieldTracing::Triangles, &b);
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
        assert!(x == y, "{name} differs between the grid and the BVH");
    }
    let report = |dir: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap()
    };
    let (ra, rb) = (report(&a), report(&b));
    assert_eq!(ra["rays"], rb["rays"]);
    assert_eq!(ra["legend"], rb["legend"]);
}
