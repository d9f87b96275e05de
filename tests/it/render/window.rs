//! Windows of the image: rendered into memory or into files, a window holds exactly the values
//! of the same part of the full render (the property tiled renders rest on), and scene
//! overrides by dotted path behave as the same value written in the file.

use std::path::{Path, PathBuf};

use mottle::render::{
    RenderOptions, ShadingMaterials, StopFlag, Window, render_scene, render_window,
    render_window_prepared,
};
use mottle::scene::{Override, Scene, apply_overrides};

fn demo_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("demo/demo.toml")
}

/// The demo scene at 40 × 30 pixels (so the test is quick), through overrides.
fn small_demo() -> Scene {
    let sets = ["camera.width=40", "camera.height=30"].map(|s| Override::parse(s).unwrap());
    Scene::load_with(demo_path(), &sets).unwrap()
}

/// The bit patterns of `values`, for comparisons that must hold to the bit (NaN included).
fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|x| x.to_bits()).collect()
}

/// Read a little-endian float32 BIL cube as (row, column, band).
fn read_bil(path: &Path, w: usize, h: usize, b: usize) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes.len(), w * h * b * 4);
    let at = |i: usize| f32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap());
    let mut out = Vec::with_capacity(w * h * b);
    for r in 0..h {
        for c in 0..w {
            for k in 0..b {
                out.push(at((r * b + k) * w + c));
            }
        }
    }
    out
}

#[test]
fn memory_render_equals_the_files_and_windows_equal_crops() {
    let scene = small_demo();
    let (w, h) = (40usize, 30usize);
    let d = tempfile::tempdir().unwrap();
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: d.path().join("full"),
            threads: Some(2),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let full = render_window(&scene, None, Some(2), &StopFlag::new()).unwrap();
    let b = full.n_bands;
    let file = read_bil(&d.path().join("full/reflectance.bil"), w, h, b);
    assert!(
        full.reflectance
            .iter()
            .zip(&file)
            .all(|(a, f)| a.to_bits() == f.to_bits())
    );
    let shaded = read_bil(&d.path().join("full/shaded.bil"), w, h, b);
    assert_eq!(full.shaded.as_ref().unwrap().len(), shaded.len());
    assert!(
        full.shaded
            .unwrap()
            .iter()
            .zip(&shaded)
            .all(|(a, f)| a.to_bits() == f.to_bits())
    );
    let mask = std::fs::read(d.path().join("full/mask.img")).unwrap();
    assert_eq!(full.mask, mask);
    assert!(full.mask.contains(&1));

    // Windows of odd sizes and places, on one thread, equal the crops of the full render.
    for win in [
        (0, 0, 40, 30),
        (7, 3, 13, 11),
        (39, 29, 1, 1),
        (0, 17, 40, 13),
    ] {
        let win = Window {
            col: win.0,
            row: win.1,
            width: win.2,
            height: win.3,
        };
        let part = render_window(&scene, Some(win), Some(1), &StopFlag::new()).unwrap();
        for r in 0..win.height as usize {
            for c in 0..win.width as usize {
                let (fr, fc) = (win.row as usize + r, win.col as usize + c);
                let i = r * win.width as usize + c;
                let j = fr * w + fc;
                let got = &part.reflectance[i * b..(i + 1) * b];
                let want = &file[j * b..(j + 1) * b];
                assert!(
                    got.iter()
                        .zip(want)
                        .all(|(a, f)| a.to_bits() == f.to_bits())
                );
                assert_eq!(part.mask[i], mask[j]);
            }
        }
    }

    // The same window into files (the CLI's --window) writes the same bytes as in memory.
    let win = Window {
        col: 5,
        row: 6,
        width: 17,
        height: 9,
    };
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: d.path().join("win"),
            threads: Some(2),
            window: Some(win),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let part = render_window(&scene, Some(win), Some(2), &StopFlag::new()).unwrap();
    let file = read_bil(&d.path().join("win/reflectance.bil"), 17, 9, b);
    assert!(
        part.reflectance
            .iter()
            .zip(&file)
            .all(|(a, f)| a.to_bits() == f.to_bits())
    );
    let report = std::fs::read_to_string(d.path().join("win/report.json")).unwrap();
    assert!(report.contains("\"window\""), "{report}");
}

#[test]
fn a_window_outside_the_image_is_refused() {
    let scene = small_demo();
    let win = Window::parse("30,0,11,5").unwrap();
    let e = render_window(&scene, Some(win), Some(1), &StopFlag::new()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "window 30,0,11,5 (col,row,width,height) reaches column 41 and row 5, outside the 40×30 image: expected col + width ≤ 40 and row + height ≤ 30"
    );
    let e = Window::parse("1,2,3").unwrap_err();
    assert!(
        e.to_string().contains("expected COL,ROW,WIDTH,HEIGHT"),
        "{e}"
    );
    let e = render_window(
        &scene,
        Some(Window::parse("0,0,0,4").unwrap()),
        None,
        &StopFlag::new(),
    );
    assert!(e.unwrap_err().to_string().contains("is empty"));
}

#[test]
fn overrides_edit_the_text_in_place_and_are_type_checked() {
    let text = "# a scene\n[render]\nseed = 1 # keep\nnodata = -1.0\n\n[camera]\nkind = \"pinhole\"\nwidth = 4\nheight = 4\n\n[sensor]\nwavelengths = [0.5]\n\n[[object]]\nkind = \"plane\"\n\n[[object]]\nkind = \"plane\"\nsize = 2.0\n";
    let p = Path::new("s.toml");
    let set = |s: &[&str]| {
        let o: Vec<Override> = s.iter().map(|a| Override::parse(a).unwrap()).collect();
        apply_overrides(text, p, &o)
    };
    // Only the overridden values change; comments and lines stay where they were.
    let edited = set(&["render.seed=7", "render.nodata=3", "object.1.size=5.5"]).unwrap();
    assert_eq!(
        edited,
        text.replace("seed = 1 #", "seed = 7 #")
            .replace("nodata = -1.0", "nodata = 3")
            .replace("size = 2.0", "size = 5.5")
    );
    // A new key of an existing table goes in, and is checked as the file's keys are.
    assert!(set(&["render.threads=2"]).unwrap().contains("threads = 2"));
    let msg = |s: &[&str]| set(s).unwrap_err().to_string();
    assert_eq!(
        msg(&["render.seed=1.5"]),
        "--set render.seed=1.5: 'render.seed' is an integer in the scene file, got a number"
    );
    assert!(
        msg(&["render.threads=many"])
            .starts_with("--set render.threads=\"many\": invalid type: string \"many\""),
        "{}",
        msg(&["render.threads=many"])
    );
    assert!(msg(&["render.sed=3"]).starts_with("--set render.sed=3: unknown field `sed`"));
    assert_eq!(
        msg(&["object.2.size=1"]),
        "--set object.2.size=1: 'object' has 2 entries (0 to 1): there is no entry 2"
    );
    assert_eq!(
        msg(&["object.first.size=1"]),
        "--set object.first.size=1: 'object' is a list: expected an index 0 to 1 after it, got 'first'"
    );
    assert!(msg(&["illumination.sun_zenith=3"]).contains("the scene has no 'illumination'"));
    assert!(Override::parse("render.seed").is_err());
    assert!(Override::parse("render..seed=1").is_err());
}

#[test]
fn an_override_renders_as_the_edited_file_does() {
    // --set render.seed=7 gives the bytes of the file that says seed = 7.
    let text = std::fs::read_to_string(demo_path()).unwrap();
    let edited = text
        .replace("seed = 2024", "seed = 7")
        .replace("width = 512\nheight = 512", "width = 24\nheight = 16");
    let by_text = Scene::from_text(&edited, &demo_path()).unwrap();
    let sets = ["render.seed=7", "camera.width=24", "camera.height=16"]
        .map(|s| Override::parse(s).unwrap());
    let by_set = Scene::load_with(demo_path(), &sets).unwrap();
    let from_toml = Scene::from_toml(&edited, demo_path().parent().unwrap()).unwrap();
    let stop = StopFlag::new();
    let a = render_window(&by_text, None, Some(1), &stop).unwrap();
    let b = render_window(&by_set, None, Some(1), &stop).unwrap();
    let c = render_window(&from_toml, None, Some(1), &stop).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    let sets = ["camera.width=24", "camera.height=16"].map(|s| Override::parse(s).unwrap());
    let default_seed = Scene::load_with(demo_path(), &sets).unwrap();
    let default_seed = render_window(&default_seed, None, Some(1), &stop).unwrap();
    assert_ne!(default_seed.reflectance, a.reflectance);
}

/// `mottle render --window` tiles put together by `mottle mosaic` are the full render's cubes.
#[test]
fn cli_windows_and_mosaic_give_the_full_render() {
    let d = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_mottle");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(bin).args(args).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let demo = demo_path();
    let demo = demo.to_str().unwrap();
    let dir = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    let small = [
        "--set",
        "camera.width=30",
        "--set",
        "camera.height=20",
        "--quiet",
    ];
    let full = dir("full");
    assert_eq!(
        run(&[&["render", demo, "-o", &full][..], &small].concat()).0,
        Some(0)
    );
    // 3 tiles of unequal sizes, rendered by separate processes.
    let windows = ["0,0,30,7", "0,7,11,13", "11,7,19,13"];
    let mut tiles = Vec::new();
    for (i, w) in windows.iter().enumerate() {
        let t = dir(&format!("tile{i}"));
        let args = [&["render", demo, "-o", &t, "--window", w][..], &small].concat();
        assert_eq!(run(&args).0, Some(0));
        tiles.push(t);
    }
    let mos = dir("mosaic");
    let tile_refs: Vec<&str> = tiles.iter().map(String::as_str).collect();
    let (code, err) = run(&[&["mosaic"][..], &tile_refs, &["-o", &mos, "--quiet"]].concat());
    assert_eq!(code, Some(0), "{err}");
    for f in [
        "reflectance.bil",
        "shaded.bil",
        "curve-index.img",
        "mask.img",
        "abundance.bil",
        "object-id.img",
        "shadow.img",
    ] {
        let a = std::fs::read(Path::new(&full).join(f)).unwrap();
        let b = std::fs::read(Path::new(&mos).join(f)).unwrap();
        assert!(a == b, "{f} differs");
    }
    let hdr = std::fs::read_to_string(Path::new(&mos).join("reflectance.hdr")).unwrap();
    assert_eq!(
        hdr,
        std::fs::read_to_string(Path::new(&full).join("reflectance.hdr")).unwrap()
    );
    // The multi-band abundance truth keeps its band names.
    let hdr = std::fs::read_to_string(Path::new(&mos).join("abundance.hdr")).unwrap();
    assert!(hdr.contains("bands = 9"), "{hdr}");
    assert_eq!(
        hdr,
        std::fs::read_to_string(Path::new(&full).join("abundance.hdr")).unwrap()
    );

    // A missing tile and an overlapping one are refused, with nothing written.
    let (code, err) = run(&["mosaic", &tiles[0], &tiles[1], "-o", &dir("m2"), "--quiet"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("a window is missing"), "{err}");
    assert!(!d.path().join("m2").exists());
    let (code, err) = run(&["mosaic", &tiles[0], &tiles[0], "-o", &dir("m3"), "--quiet"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("overlap"), "{err}");
}

/// Asking for some products only (what Python's `render(products=…)` does) computes only those
/// parts of the record and gives the same values for them; the others are absent.
#[test]
fn a_window_of_some_products_has_their_values_only() {
    let scene = small_demo();
    let stop = StopFlag::new();
    let full = render_window(&scene, None, Some(2), &stop).unwrap();
    assert!(full.shaded.is_some() && full.radiance.is_some() && full.abundance.is_some());
    let shading = ShadingMaterials::prepare(&scene);
    for wanted in [
        &["radiance"][..],
        &["abundance", "curve_index"],
        &["shaded"],
    ] {
        let part =
            render_window_prepared(&scene, &shading, None, Some(2), Some(wanted), &stop).unwrap();
        assert_eq!(
            bits(&part.reflectance),
            bits(&full.reflectance),
            "{wanted:?}"
        );
        assert_eq!(part.curve_index, full.curve_index);
        assert_eq!(part.material, full.material);
        assert_eq!(part.hits, full.hits);
        for (name, got, all) in [
            ("shaded", &part.shaded, &full.shaded),
            ("radiance", &part.radiance, &full.radiance),
            ("abundance", &part.abundance, &full.abundance),
            ("shadow", &part.shadow, &full.shadow),
        ] {
            if wanted.contains(&name) {
                assert_eq!(
                    bits(got.as_ref().unwrap()),
                    bits(all.as_ref().unwrap()),
                    "{name}"
                );
            } else {
                assert!(got.is_none(), "{name} not asked for in {wanted:?}");
            }
        }
    }
}

/// The shading's band loops give the same bits in their AVX2 build as in the portable one
/// (reflectance, shaded and radiance sums of the demo: texture-mapped families, a sun, thermal
/// emission), so the bytes of a render do not depend on the CPU.
#[test]
fn the_band_loops_give_the_same_bits_on_every_build() {
    use mottle::render::normals::Lanes;
    let scene = small_demo();
    let stop = StopFlag::new();
    let render = |lanes| {
        let shading = ShadingMaterials::prepare(&scene).with_lanes(lanes)?;
        Some(render_window_prepared(&scene, &shading, None, Some(2), None, &stop).unwrap())
    };
    let portable = render(Lanes::Portable).expect("the portable build runs everywhere");
    let Some(avx2) = render(Lanes::Avx2) else {
        eprintln!("this CPU has no AVX2: only the portable build can run");
        return;
    };
    assert!(portable.shaded.is_some() && portable.radiance.is_some());
    assert_eq!(bits(&avx2.reflectance), bits(&portable.reflectance));
    assert_eq!(
        avx2.shaded.as_deref().map(bits),
        portable.shaded.as_deref().map(bits)
    );
    assert_eq!(
        avx2.radiance.as_deref().map(bits),
        portable.radiance.as_deref().map(bits)
    );
}
