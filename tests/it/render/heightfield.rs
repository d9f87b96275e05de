//! The demo scene renders to the same bytes whether its heightfield is traced on its DEM grid
//! or as triangles in the BVH (the default under its pinhole camera), chosen by the scene's
//! `[render] heightfields`.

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
    render_to(&scene, out);
}

/// Render `scene` into `out` on two threads.
fn render_to(scene: &Scene, out: &Path) {
    render_scene(
        scene,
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

/// The demo (its pinhole view, whose shadow rays share the sun's direction) and the demo seen by
/// a nadir and a tilted orthographic camera (whose every ray shares one direction too) render to
/// the same bytes with their parallel rays on parallel-ray grids (the default) and all in the
/// BVH (`[render] parallel_rays = false`).
#[test]
fn parallel_ray_grids_give_identical_bytes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("demo/demo.toml");
    let demo = std::fs::read_to_string(&path)
        .unwrap()
        .replace("width = 512\nheight = 512", "width = 96\nheight = 80");
    let pinhole = "kind = \"pinhole\"\nposition = [256.0, -200.0, 600.0]\nlook_at = [256.0, \
                   205.0, 0.0]\nfov = 34.0\n";
    assert!(demo.contains(pinhole));
    let nadir = demo.replace(
        pinhole,
        "kind = \"orthographic\"\ncentre = [256.0, 250.0]\ngsd = 5.0\n",
    );
    let tilted = demo.replace(
        pinhole,
        "kind = \"orthographic\"\ncentre = [256.0, 250.0]\ngsd = 5.0\nzenith = 30.0\n\
         azimuth = 200.0\ngrid_height = 20.0\n",
    );
    let d = tempfile::tempdir().unwrap();
    for (view, text) in [
        ("pinhole", &demo),
        ("orthographic", &nadir),
        ("tilted", &tilted),
    ] {
        let (mut grid_bytes, mut pyramid_bytes) = (Vec::new(), Vec::new());
        let dirs = [false, true].map(|parallel| {
            let out = d.path().join(format!("{view}-{parallel}"));
            let text = text.replacen(
                "[render]\n",
                &format!("[render]\nparallel_rays = {parallel}\n"),
                1,
            );
            let scene = Scene::from_text(&text, &path).unwrap();
            grid_bytes.push(scene.tracer.parallel_memory_bytes());
            pyramid_bytes.push(scene.tracer.memory_bytes().1);
            render_to(&scene, &out);
            out
        });
        // No grid when turned off; the sun's (and the orthographic camera's) when on.
        assert_eq!(grid_bytes[0], 0, "{view}");
        assert!(grid_bytes[1] > 0, "{view}");
        // `heightfields = "auto"`: the island on its DEM grid only where every ray goes on a
        // parallel-ray grid (an orthographic camera with them on), else its triangles in the BVH.
        assert_eq!(pyramid_bytes[0], 0, "{view}");
        assert_eq!(pyramid_bytes[1] > 0, view != "pinhole", "{view}");
        let mut names: Vec<String> = std::fs::read_dir(&dirs[0])
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert!(names.len() > 20, "{names:?}");
        for name in names.iter().filter(|n| *n != "report.json") {
            let (x, y) = (
                std::fs::read(dirs[0].join(name)).unwrap(),
                std::fs::read(dirs[1].join(name)).unwrap(),
            );
            assert!(x == y, "{view}: {name} differs with parallel-ray grids");
        }
    }
}
