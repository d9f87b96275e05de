//! The scene file: a complete scene loads into consistent parts, and every kind of bad input
//! gives one message naming the file, the line and the value.

use std::path::{Path, PathBuf};

use mottle::geometry::ObjectKind;
use mottle::scene::Scene;

/// A scratch folder with small input files.
struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Dir {
        let d = Dir(tempfile::tempdir().unwrap());
        // Two curves on 0.40–0.90 µm, 0.01 µm apart: r = 0.1 + 0.2·λ and r = 0.3.
        let mut csv = String::from("wavelength_um,a,b\n");
        for k in 0..=50 {
            let w = 0.40 + 0.01 * k as f64;
            csv.push_str(&format!("{w:.2},{},{}\n", 0.1 + 0.2 * w, 0.3));
        }
        d.write("grass.csv", &csv);
        d.write("soil.csv", "wavelength_nm,s\n400,0.2\n650,0.25\n900,0.3\n");
        d.write_png(
            "dem.png",
            5,
            4,
            &(0..20).map(|i| (i * 10) as u8).collect::<Vec<_>>(),
        );
        d.write(
            "house.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nusemtl roof\nf 1 2 3\nusemtl wall\nf 1 3 4\nf 1 2 5\n",
        );
        d
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
    fn write(&self, name: &str, text: &str) {
        std::fs::write(self.path(name), text).unwrap();
    }
    fn write_png(&self, name: &str, w: u32, h: u32, gray: &[u8]) {
        let file = std::fs::File::create(self.path(name)).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header().unwrap().write_image_data(gray).unwrap();
    }
    /// Write `text` as scene.toml and load it.
    fn load(&self, text: &str) -> mottle::Result<Scene> {
        self.write("scene.toml", text);
        Scene::load(self.path("scene.toml"))
    }
    fn error(&self, text: &str) -> String {
        match self.load(text) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e.to_string(),
        }
    }
}

const SENSOR: &str = "[sensor]\nstart = 0.45\nstop = 0.85\nstep = 0.05\n";
const CAMERA: &str =
    "[camera]\nkind = \"orthographic\"\ncentre = [2.0, 1.5]\ngsd = 0.5\nwidth = 8\nheight = 6\n";
const GRASS: &str = "[[material]]\nname = \"grass\"\ncurves = \"grass.csv\"\n";
const PLANE: &str = "[[object]]\nkind = \"plane\"\nsize = [10.0, 10.0]\nmaterial = \"grass\"\n";

fn scene(parts: &[&str]) -> String {
    parts.join("\n")
}

/// `scene.toml:N` for the 1-based line of the first occurrence of `needle` in `text`.
fn at(text: &str, needle: &str) -> String {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("'{needle}' not in the scene"));
    format!("scene.toml:{}:", text[..offset].matches('\n').count() + 1)
}

#[test]
fn a_complete_scene_loads() {
    let d = Dir::new();
    let text = r#"
[sensor]
wavelengths = [0.45, "550nm", 0.65]
fwhm = "20nm"

[camera]
kind = "orthographic"
centre = [2.0, 1.5]
gsd = [0.5, 0.25]
rotation = 0
width = 8
height = 6

[[material]]
name = "grass"
curves = "grass.csv"
expand = 50
maps = ["grass_texture"]

[[material]]
name = "soil"
curves = ["soil.csv", "soil.csv"]

[[material]]
name = "roof"
curves = "soil.csv"

[[map]]
name = "grass_texture"
kind = "texture"
projector = { type = "drape", insert = [0.0, 6.0], gsd = 1.0 }
random = { seed = 1, width = 4, height = 4 }

[[map]]
type = "material"
attach_to = ["soil"]
image = "dem.png"
projector = { type = "drape", insert = [0.0, 6.0], gsd = 1.0 }
lut = [{ dc = 0, material = "soil" }]

[[object]]
kind = "heightfield"
name = "terrain"
dem = "dem.png"
cell_size = 1.0
height_scale = 0.01
material = "grass"

[[object]]
kind = "mesh"
file = "house.obj"
materials = { wall = "soil" }
translate = [1.0, 1.0, 5.0]
rotate = [0, 0, 90]
scale = 2.0

[render]
rays_per_pixel = 9
seed = 7
threads = 1
nodata = -1.0

[illumination]
sun_zenith = 30
sun_azimuth = 135
"#;
    let s = d.load(text).unwrap();
    // Sensor: three Gaussian bands, 20 nm wide.
    assert_eq!(s.sensor.wavelengths().as_slice(), &[0.45, 0.55, 0.65]);
    assert_eq!(s.sensor.fwhm().unwrap(), &[0.02, 0.02, 0.02]);
    // Materials: curves at the files' own resolution (the sensor is applied after the maps
    // choose); on the sensor bands, a Gaussian of a linear curve is the value at the centre
    // (symmetric window well inside the range).
    assert_eq!(s.materials.len(), 3);
    let grass = &s.materials[0];
    let curves = grass.curves.as_ref().unwrap();
    assert!(curves.n_bands() > 3, "{}", curves.n_bands());
    let seen = s.sensor.resample(curves).unwrap();
    for (b, w) in [0.45, 0.55, 0.65].iter().enumerate() {
        assert!(
            (seen.curve(0)[b] - (0.1 + 0.2 * w)).abs() < 1e-9,
            "{}",
            seen.curve(0)[b]
        );
        assert!((seen.curve(1)[b] - 0.3).abs() < 1e-12);
    }
    assert_eq!(grass.expand.unwrap().count, 50);
    assert_eq!(
        grass.expand.unwrap().seed,
        7,
        "expand_seed defaults to [render] seed"
    );
    assert_eq!(grass.maps, vec![0]);
    assert_eq!(
        s.materials[1].maps,
        vec![1],
        "attached by the map's attach_to"
    );
    assert_eq!(
        s.materials[1].curves.as_ref().unwrap().n_curves(),
        2,
        "two files joined"
    );
    assert_eq!(s.maps[0].name.as_deref(), Some("grass_texture"));
    assert_eq!(
        s.maps[0].table.get("kind").unwrap().as_str(),
        Some("texture")
    );
    assert_eq!(
        format!("scene.toml:{}:", s.maps[0].line),
        at(text, "[[map]]")
    );
    // Geometry: 4×3 cells × 2 triangles + 3 OBJ triangles.
    let g = s.geometry();
    assert_eq!(g.objects().len(), 2);
    assert_eq!(g.objects()[0].kind, ObjectKind::Heightfield);
    assert_eq!(g.objects()[0].n_triangles, 24);
    assert_eq!(g.objects()[1].name, "mesh #2");
    assert_eq!(g.n_triangles(), 27);
    // usemtl roof binds by name (slot 2), wall through the table (slot 1).
    let mats: Vec<u32> = g.triangles()[24..].iter().map(|t| t.material).collect();
    assert_eq!(mats, vec![2, 1, 1]);
    // Mesh vertex (1,0,0): scaled ×2, turned 90° about z, moved by (1,1,5) → (1,3,5).
    let [_, p1, _] = g.vertices(24);
    assert!(
        (p1 - glam::DVec3::new(1.0, 3.0, 5.0)).length() < 1e-12,
        "{p1}"
    );
    // Heightfield: DEM value 0 at the upper-left sample (col 0, row 0) → vertex (0, 3, 0).
    assert!(
        g.positions()
            .iter()
            .any(|p| (*p - glam::DVec3::new(0.0, 3.0, 0.0)).length() < 1e-12)
    );
    assert_eq!(s.render.rays_per_pixel, 9);
    assert_eq!(s.camera.rays_per_pixel(), 9);
    assert_eq!(s.render.nodata, -1.0);
    let sun = s.illumination.unwrap().sun_direction();
    assert!((sun.z - 30f64.to_radians().cos()).abs() < 1e-12);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn unknown_keys_name_the_key_and_line() {
    let d = Dir::new();
    let t = scene(&[SENSOR, CAMERA, GRASS, "colour = \"green\"", PLANE]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "colour")) && e.contains("unknown field `colour`"),
        "{e}"
    );
    let t = scene(&[SENSOR, "[camera]\nkind = \"orthographic\"\nzoom = 2\n"]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "zoom")) && e.contains("unknown field `zoom`"),
        "{e}"
    );
    let t = scene(&[SENSOR, CAMERA, "[extra]\na = 1\n"]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "extra")) && e.contains("unknown field `extra`"),
        "{e}"
    );
    let t = scene(&[SENSOR, CAMERA, GRASS, PLANE, "[render]\nrays = 4\n"]);
    let e = d.error(&t);
    assert!(e.contains(&at(&t, "rays =")) && e.contains("`rays`"), "{e}");
    // A key of another object kind is not silently ignored either.
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"plane\"\nsize = 1\nmaterial = \"grass\"\ndem = \"dem.png\"\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[[object]]"))
            && e.contains("`dem` applies to heightfield objects, not plane"),
        "{e}"
    );
}

#[test]
fn syntax_and_type_errors_name_the_line() {
    let d = Dir::new();
    let t = scene(&[SENSOR, "[camera\n"]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[camera")) && e.contains("unclosed table"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        "[camera]\nkind = \"orthographic\"\nwidth = \"wide\"\n",
    ]);
    let e = d.error(&t);
    assert!(e.contains(&at(&t, "width")) && e.contains("wide"), "{e}");
    let t = scene(&[SENSOR, "[camera]\nkind = \"fisheye\"\n"]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "kind")) && e.contains("fisheye") && e.contains("orthographic"),
        "{e}"
    );
    let e = d.error("[sensor]\nwavelengths = [0.5, \"blue\"]\n");
    assert!(
        e.contains("scene.toml:2") && e.contains("'blue' is not a wavelength"),
        "{e}"
    );
}

#[test]
fn missing_files_name_the_line_and_the_resolved_path() {
    let d = Dir::new();
    let t = scene(&[
        SENSOR,
        CAMERA,
        "[[material]]\nname = \"grass\"\ncurves = \"nope.csv\"\n",
        PLANE,
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "curves")) && e.contains("'nope.csv' not found"),
        "{e}"
    );
    assert!(e.contains(&d.path("nope.csv").display().to_string()), "{e}");
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"mesh\"\nfile = \"gone.obj\"\nmaterial = \"grass\"\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "file =")) && e.contains("OBJ file 'gone.obj' not found"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"heightfield\"\ndem = \"gone.png\"\ncell_size = 1\nmaterial = \"grass\"\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "dem =")) && e.contains("DEM raster 'gone.png' not found"),
        "{e}"
    );
}

#[test]
fn undefined_materials_and_maps_are_errors() {
    let d = Dir::new();
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"plane\"\nsize = 1\nmaterial = \"snow\"\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "\"snow\""))
            && e.contains("material 'snow'")
            && e.contains("(defined: 'grass')"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        CAMERA,
        "[[material]]\nname = \"grass\"\ncurves = \"grass.csv\"\nmaps = [\"stripes\"]\n",
        PLANE,
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "maps")) && e.contains("map 'stripes'"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        CAMERA,
        "[[material]]\nname = \"null\"\ncurves = \"grass.csv\"\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "name")) && e.contains("reserved for holes"),
        "{e}"
    );
    let t = scene(&[SENSOR, CAMERA, GRASS, GRASS]);
    let e = d.error(&t);
    let first = at(&t, "name");
    let first_line = first
        .trim_start_matches("scene.toml:")
        .trim_end_matches(':');
    assert!(
        e.contains(&format!(
            "already defined at line {}",
            first_line.parse::<usize>().unwrap() - 1
        )),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"plane\"\nsize = 1\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[[object]]")) && e.contains("needs `material`"),
        "{e}"
    );
}

#[test]
fn maps_may_be_spelled_maps_and_attach_to_defined_materials() {
    let d = Dir::new();
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        PLANE,
        "[[maps]]\ntype = \"texture\"\nattach_to = [\"grass\"]\nprojector = { type = \"drape\", insert = [0.0, 6.0], gsd = 1.0 }\nrandom = { seed = 1, width = 4, height = 4 }\n",
    ]);
    let s = d.load(&t).unwrap();
    assert_eq!(s.materials[0].maps, vec![0]);
    assert_eq!(s.maps[0].name, None);
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        PLANE,
        "[[maps]]\nname = \"m\"\nattach_to = [\"grass\", \"gras\"]\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[[maps]]")) && e.contains("[[map]] 'm' attaches to material 'gras'"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        PLANE,
        "[[map]]\nname = \"m\"\n[[map]]\nname = \"m\"\n",
    ]);
    let e = d.error(&t);
    assert!(e.contains("a [[map]] named 'm' is already defined"), "{e}");
}

#[test]
fn a_usemtl_without_material_names_the_obj_line() {
    let d = Dir::new();
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"mesh\"\nfile = \"house.obj\"\nmaterials = { roof = \"grass\" }\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains("house.obj:8:") && e.contains("usemtl 'wall' has no material"),
        "{e}"
    );
    assert!(
        e.contains(at(&t, "[[object]]").trim_end_matches(':')),
        "{e}"
    );
    // A binding to an undefined material names the scene line of the table.
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"mesh\"\nfile = \"house.obj\"\nmaterials = { roof = \"grass\", wall = \"stone\" }\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "materials =")) && e.contains("material 'stone'"),
        "{e}"
    );
}

#[test]
fn an_obj_that_fails_to_parse_names_its_line() {
    let d = Dir::new();
    d.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    let e = d.error(&scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        "[[object]]\nkind = \"mesh\"\nfile = \"bad.obj\"\nmaterial = \"grass\"\n",
    ]));
    assert!(e.contains("bad.obj:4:") && e.contains("vertex 9"), "{e}");
}

#[test]
fn a_sensor_band_outside_a_materials_range_names_both_ranges() {
    let d = Dir::new();
    // Linear bands up to 0.95 µm; grass covers 0.40–0.90 µm.
    let t = scene(&[
        "[sensor]\nstart = 0.5\nstop = 0.95\nstep = 0.05\n",
        CAMERA,
        GRASS,
        PLANE,
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "curves")) && e.contains("material 'grass'"),
        "{e}"
    );
    assert!(e.contains("0.4–0.9 µm") && e.contains("0.5–0.95 µm"), "{e}");
    // A Gaussian band whose ±1.5 FWHM window leaves the range, though its centre is inside.
    let e = d.error(&scene(&[
        "[sensor]\nwavelengths = [0.6, 0.88]\nfwhm = 0.02\n",
        CAMERA,
        GRASS,
        PLANE,
    ]));
    assert!(
        e.contains("sensor band 2") && e.contains("0.85–0.91") && e.contains("0.4–0.9 µm"),
        "{e}"
    );
}

#[test]
fn sensor_forms_are_exclusive_and_complete() {
    let d = Dir::new();
    let e = d.error(&scene(&["[sensor]\nstart = 0.5\nstop = 0.9\n", CAMERA]));
    assert!(
        e.contains("scene.toml:1:") && e.contains("`start`, `stop` and `step`"),
        "{e}"
    );
    let e = d.error(&scene(&[
        "[sensor]\nstart = 0.5\nstop = 0.9\nstep = 0.1\nwavelengths = [0.5]\n",
        CAMERA,
    ]));
    assert!(e.contains("exactly one of"), "{e}");
    let e = d.error(&scene(&[
        "[sensor]\nwavelengths = [0.5, 0.6]\nfwhm = [0.01, 0.01, 0.01]\n",
        CAMERA,
    ]));
    assert!(e.contains("`fwhm` has 3 values for 2 bands"), "{e}");
    // Bands from files, nm converted.
    d.write("bands.csv", "wavelength_nm,fwhm_nm\n500,10\n600,12\n");
    let s = d
        .load(&scene(&[
            "[sensor]\nbands = \"bands.csv\"\n",
            CAMERA,
            GRASS,
            PLANE,
        ]))
        .unwrap();
    let wl = s.sensor.wavelengths().as_slice();
    assert!(
        wl.len() == 2 && (wl[0] - 0.5).abs() < 1e-12 && (wl[1] - 0.6).abs() < 1e-12,
        "{wl:?}"
    );
    let f = s.sensor.fwhm().unwrap();
    assert!(
        (f[0] - 0.01).abs() < 1e-12 && (f[1] - 0.012).abs() < 1e-12,
        "{f:?}"
    );
    d.write("bands.hdr", "ENVI\nsamples = 1\nlines = 1\nbands = 2\ndata type = 4\ninterleave = bsq\nwavelength units = Nanometers\nwavelength = {500, 700}\n");
    let s = d
        .load(&scene(&[
            "[sensor]\nbands = \"bands.hdr\"\n",
            CAMERA,
            GRASS,
            PLANE,
        ]))
        .unwrap();
    let wl = s.sensor.wavelengths().as_slice();
    assert!(
        wl.len() == 2 && (wl[0] - 0.5).abs() < 1e-12 && (wl[1] - 0.7).abs() < 1e-12,
        "{wl:?}"
    );
    assert!(s.sensor.fwhm().is_none());
}

#[test]
fn a_camera_that_sees_nothing_warns() {
    let d = Dir::new();
    let away = "[camera]\nkind = \"orthographic\"\ncentre = [500.0, 500.0]\ngsd = 0.5\nwidth = 8\nheight = 6\n";
    let s = d.load(&scene(&[SENSOR, away, GRASS, PLANE])).unwrap();
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(
        s.warnings[0].contains("sees nothing") && s.warnings[0].contains("x -5…5"),
        "{}",
        s.warnings[0]
    );
    let up = "[camera]\nkind = \"pinhole\"\nposition = [0, 0, 10]\nlook_at = [0, 0, 20]\nfov = 40\nwidth = 8\nheight = 6\n";
    let s = d.load(&scene(&[SENSOR, up, GRASS, PLANE])).unwrap();
    assert!(
        s.warnings.iter().any(|w| w.contains("sees nothing")),
        "{:?}",
        s.warnings
    );
    let down = "[camera]\nkind = \"pinhole\"\nposition = [0, 0, 10]\nlook_at = [0, 0, 0]\nfov = 40\nwidth = 8\nheight = 6\n";
    let s = d.load(&scene(&[SENSOR, down, GRASS, PLANE])).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn camera_kind_keys_are_checked() {
    let d = Dir::new();
    let t = scene(&[
        SENSOR,
        "[camera]\nkind = \"orthographic\"\ncentre = [0, 0]\ngsd = 1\nfov = 30\nwidth = 2\nheight = 2\n",
        GRASS,
        PLANE,
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[camera]"))
            && e.contains("`fov` does not apply to an orthographic camera"),
        "{e}"
    );
    // A tilted orthographic camera names both angles; a pinhole takes neither.
    let ortho =
        "[camera]\nkind = \"orthographic\"\ncentre = [0, 0]\ngsd = 1\nwidth = 2\nheight = 2\n";
    for (extra, message) in [
        (
            "zenith = 30\n",
            "`zenith` needs `azimuth`: the direction from the ground towards the sensor",
        ),
        (
            "azimuth = 30\n",
            "`azimuth` needs `zenith`: the view's angle from nadir",
        ),
        (
            "grid_height = 3\n",
            "`grid_height` applies to a tilted camera: give `zenith` and `azimuth` too",
        ),
        (
            "zenith = 90\nazimuth = 0\n",
            "camera zenith = 90: expected the view's angle from nadir in degrees, 0 to 85",
        ),
        (
            "zenith = 30\nazimuth = 0\naltitude = 2\ngrid_height = 5\n",
            "camera altitude 2 is not above grid_height 5",
        ),
    ] {
        let t = scene(&[SENSOR, &format!("{ortho}{extra}"), GRASS, PLANE]);
        let e = d.error(&t);
        assert!(
            e.contains(&at(&t, "[camera]")) && e.contains(message),
            "{extra}: {e}"
        );
    }
    let t = scene(&[
        SENSOR,
        "[camera]\nkind = \"pinhole\"\nposition = [0, 0, 10]\nlook_at = [0, 0, 0]\nfov = 30\nzenith = 20\nwidth = 2\nheight = 2\n",
        GRASS,
        PLANE,
    ]);
    let e = d.error(&t);
    assert!(
        e.contains("`zenith` does not apply to a pinhole camera"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        "[camera]\nkind = \"pinhole\"\nposition = [0, 0, 1]\nlook_at = [0, 0, 1]\nfov = 30\nwidth = 2\nheight = 2\n",
        GRASS,
        PLANE,
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[camera]")) && e.contains("equals its position"),
        "{e}"
    );
    let t = scene(&[
        SENSOR,
        CAMERA,
        GRASS,
        PLANE,
        "[illumination]\nsun_zenith = 95\nsun_azimuth = 0\n",
    ]);
    let e = d.error(&t);
    assert!(
        e.contains(&at(&t, "[illumination]")) && e.contains("sun_zenith = 95"),
        "{e}"
    );
}

#[test]
fn paths_are_relative_to_the_scene_file() {
    let d = Dir::new();
    std::fs::create_dir(d.path("sub")).unwrap();
    d.write(
        "sub/scene.toml",
        &scene(&[
            SENSOR,
            CAMERA,
            "[[material]]\nname = \"grass\"\ncurves = \"../grass.csv\"\n",
            PLANE,
        ]),
    );
    let s = Scene::load(d.path("sub/scene.toml")).unwrap();
    assert_eq!(s.base_dir, d.path("sub"));
    assert_eq!(s.resolve_path("x.png"), d.path("sub").join("x.png"));
    assert!(Path::new(&s.materials[0].sources[0]).ends_with("sub/../grass.csv"));
}
