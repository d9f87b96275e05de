//! `mottle import dirsig`: the real material database converts and renders; a scene file with a
//! `<maplist>` written from the documented syntax (docs/dirsig.md) converts element by element;
//! zero-emissivity runs are reported (and bridged on request); bad input fails with its line
//! and writes nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

use mottle::import::dirsig::{ImportOptions, import_dirsig};
use mottle::io::curves::{ReadOptions, read_curves};
use mottle::maps::{DcSpec, MapConfig, UnlistedRule, WavelengthSpec};
use mottle::project::{Extend, Origin, ProjectorConfig};
use mottle::render::{RenderOptions, render_scene};
use mottle::scene::Scene;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/dirsig");

fn mottle() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mottle"))
}

/// The repository's copy of the real database, with the `.ems` files beside it (the database
/// names them `emissivity/…`; the importer falls back to the file name in its own folder).
fn real_mat() -> PathBuf {
    Path::new(DATA).join("anadirsig.mat")
}

fn import(
    inputs: &[PathBuf],
    out: &Path,
    gap: bool,
) -> mottle::Result<mottle::import::dirsig::Import> {
    import_dirsig(
        inputs,
        &ImportOptions {
            output: out.to_path_buf(),
            ems_zero_as_gap: gap,
        },
    )
}

fn render(scene: &Path, out: &Path) -> Scene {
    let scene = Scene::load(scene).unwrap();
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: out.to_path_buf(),
            threads: Some(1),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    scene
}

#[test]
fn the_real_database_converts_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.toml");
    let imp = import(&[real_mat()], &out, false).unwrap();
    imp.write().unwrap();
    assert_eq!(
        imp.materials,
        [
            (100, "Terrain (remapped)".to_string()),
            (2, "water".to_string()),
            (4, "grass".to_string()),
            (13, "dirt".to_string())
        ]
    );
    // What cannot be carried is listed, and written into the file's comments.
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("material 2 'water': temperature solver Therm"))
    );
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("SPECULAR_FRACTION = 0.1"))
    );
    let text = std::fs::read_to_string(&out).unwrap();
    for n in &imp.notes {
        assert!(text.contains(n.as_str()), "note missing from the file: {n}");
    }
    // The parent without an emissivity file is a material without curves.
    let table: toml::Table = text.parse().unwrap();
    let mats = table["material"].as_array().unwrap();
    assert_eq!(mats[0]["name"].as_str(), Some("Terrain (remapped)"));
    assert!(mats[0].get("curves").is_none());
    assert!(
        mats[1]["curves"]
            .as_str()
            .unwrap()
            .ends_with("muddy_water.ems")
    );

    // grass_dirt.ems has emissivity exactly 0 at 1.83–1.94 µm: reported with file, curve, range.
    let w = imp
        .warnings
        .iter()
        .find(|w| w.contains("grass_dirt.ems"))
        .expect("a warning for grass_dirt.ems");
    assert!(w.contains("curve 0 (grass_dirt_0) at 1.869159 µm"), "{w}");
    assert!(w.contains("within 1.834862–2.469136 µm"), "{w}");
    assert!(w.contains("kept as they are"), "{w}");
    let runs: Vec<_> = imp.zero_runs.iter().filter(|r| r.curve == 12).collect();
    assert_eq!(
        (runs[0].from_um, runs[0].to_um, runs[0].samples),
        (1.834862385321101, 1.941747572815534, 4)
    );
    assert!(
        imp.zero_runs
            .iter()
            .all(|r| r.file.ends_with("grass_dirt.ems"))
    );

    // It renders: the water swatch (the second plane) is the muddy-water curve on the bands.
    let scene = render(&out, &dir.path().join("render"));
    let cube =
        mottle::io::envi::read_envi_image(&dir.path().join("render/reflectance.hdr")).unwrap();
    let water = read_curves(
        Path::new(DATA).join("muddy_water.ems"),
        &ReadOptions::default(),
    )
    .unwrap()
    .family;
    let expected = scene.sensor.resample(&water).unwrap();
    let width = scene.camera.width() as usize;
    // Three swatches (the parent has none): water is the first.
    let (col, row) = (width / 6, 32);
    let pixel = cube.pixel(row, col);
    for (b, &v) in pixel.iter().enumerate() {
        assert_eq!(v, expected.curve(0)[b] as f32, "band {b}");
    }
}

#[test]
fn zero_runs_are_bridged_with_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.toml");
    let imp = import(&[real_mat()], &out, true).unwrap();
    imp.write().unwrap();
    let bridged = dir.path().join("s.grass_dirt.bridged.ems");
    assert_eq!(imp.extra_files[0].0, bridged);
    let before = read_curves(
        Path::new(DATA).join("grass_dirt.ems"),
        &ReadOptions::default(),
    )
    .unwrap()
    .family;
    let after = read_curves(&bridged, &ReadOptions::default())
        .unwrap()
        .family;
    let wl = before.wavelengths().as_slice();
    for r in &imp.zero_runs {
        let (a, b) = (
            wl.iter().position(|&w| w == r.from_um).unwrap(),
            wl.iter().position(|&w| w == r.to_um).unwrap(),
        );
        let (c0, c1) = (before.curve(r.curve), after.curve(r.curve));
        for i in a..=b {
            assert_eq!(c0[i], 1.0);
            let f = (wl[i] - wl[a - 1]) / (wl[b + 1] - wl[a - 1]);
            let line = c0[a - 1] + f * (c0[b + 1] - c0[a - 1]);
            assert!(
                (c1[i] - line).abs() < 1e-9,
                "curve {} at {}",
                r.curve,
                wl[i]
            );
        }
    }
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("curves = \"s.grass_dirt.bridged.ems\""),
        "{text}"
    );
    render(&out, &dir.path().join("render"));
}

/// A material database with a parent (ID 1, no emissivity file) and three children.
fn write_mat(dir: &Path) -> PathBuf {
    for f in ["muddy_water.ems", "grass_texture.ems", "background_1.ems"] {
        std::fs::create_dir_all(dir.join("emissivity")).unwrap();
        std::fs::copy(Path::new(DATA).join(f), dir.join("emissivity").join(f)).unwrap();
    }
    let entry = |id: u32, name: &str, ems: Option<&str>| {
        let props = ems
            .map(|e| format!("        EMISSIVITY_PROP_NAME = ClassicEmissivity\n        EMISSIVITY_PROP {{\n            FILENAME = emissivity/{e}\n        }}\n"))
            .unwrap_or_default();
        format!(
            "MATERIAL_ENTRY {{\n    ID = {id}\n    NAME = {name}\n    SURFACE_PROPERTIES {{\n{props}    }}\n}}\n\n"
        )
    };
    let text = [
        entry(1, "Terrain", None),
        entry(11, "water", Some("muddy_water.ems")),
        entry(12, "grass", Some("grass_texture.ems")),
        entry(13, "soil", Some("background_1.ems")),
    ]
    .concat();
    let p = dir.join("scene.mat");
    std::fs::write(&p, text).unwrap();
    p
}

fn write_png(path: &Path, w: u32, h: u32, gray: &[u8]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(gray).unwrap();
}

const SCENE_XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<scene>
  <mapdirectory>$SCENE_DIR/maps</mapdirectory>
  <geometrylist><filename>terrain.glist</filename></geometrylist>
  <maplist>
    <materialmap name="landcover" enabled="true" mixing="true">
      <matidlist><matid>1</matid></matidlist>
      <projector origin="image" flipx="false" flipy="true" extendx="mirror" extendy="repeat">
        <drapeprojector>
          <insertpoint><point><x>0</x><y>100</y><z>0</z></point></insertpoint>
          <gsd>25</gsd>
        </drapeprojector>
      </projector>
      <dcmatlut>
        <entry><dc>0</dc><matid>11</matid></entry>
        <entry><dc>128</dc><matid>12</matid></entry>
        <entry><dc>255</dc><matid>13</matid></entry>
      </dcmatlut>
      <image><filename>classes.png</filename></image>
    </materialmap>
    <texturemap name="grass texture">
      <matidlist><matid>12</matid></matidlist>
      <projector origin="cartesian" flipx="true" flipy="false" extendx="repeat" extendy="repeat">
        <uvprojector/>
      </projector>
      <bandlist>
        <band>
          <bandpass><min>0.4</min><max>0.7</max></bandpass>
          <image><filename>texture_visible.png</filename></image>
        </band>
        <band>
          <bandpass><min>0.75</min><max>0.9</max></bandpass>
          <image><filename>$SCENE_DIR/maps/texture_nir.png</filename></image>
        </band>
      </bandlist>
    </texturemap>
    <materialmap name="old" enabled="false" mixing="false">
      <matidlist><matid>13</matid></matidlist>
      <projector><uvprojector/></projector>
      <dcmatlut><entry><dc>7</dc><matid>11</matid></entry></dcmatlut>
      <image><filename>classes.png</filename></image>
    </materialmap>
    <bumpmap name="ripples"/>
  </maplist>
</scene>
"#;

fn write_scene(dir: &Path, xml: &str) -> PathBuf {
    write_png(
        &dir.join("maps/classes.png"),
        4,
        4,
        &[
            0, 0, 128, 128, 0, 60, 128, 255, 0, 128, 255, 255, 128, 128, 255, 255,
        ],
    );
    let tex: Vec<u8> = (0..64u32).map(|i| (i * 4) as u8).collect();
    write_png(&dir.join("maps/texture_visible.png"), 8, 8, &tex);
    write_png(
        &dir.join("maps/texture_nir.png"),
        8,
        8,
        &tex.iter().rev().copied().collect::<Vec<_>>(),
    );
    let p = dir.join("tahoe.scene");
    std::fs::write(&p, xml).unwrap();
    p
}

/// The `[[map]]` tables of a converted scene as mottle map configs.
fn maps_of(text: &str) -> Vec<MapConfig> {
    let table: toml::Table = text.parse().unwrap();
    table["map"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.clone().try_into().unwrap())
        .collect()
}

#[test]
fn a_maplist_converts_element_by_element_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    let mat = write_mat(dir.path());
    let scene = write_scene(dir.path(), SCENE_XML);
    let out = dir.path().join("converted/scene.toml");
    std::fs::create_dir(dir.path().join("converted")).unwrap();
    let imp = import(&[mat, scene], &out, false).unwrap();
    imp.write().unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let maps = maps_of(&text);
    assert_eq!(maps.len(), 2, "the disabled map is commented out");
    assert_eq!(imp.maps, 3);

    let MapConfig::Material(m) = &maps[0] else {
        panic!("a material map")
    };
    assert_eq!(m.name.as_deref(), Some("landcover"));
    assert_eq!(m.attach_to, ["Terrain"]);
    assert_eq!(m.image, Path::new("../maps/classes.png"));
    assert_eq!(m.unlisted, UnlistedRule::Mix, "mixing=\"true\"");
    let lut: Vec<(DcSpec, &str)> = m.lut.iter().map(|e| (e.dc, e.material.as_str())).collect();
    assert_eq!(
        lut,
        [
            (DcSpec::One(0), "water"),
            (DcSpec::One(128), "grass"),
            (DcSpec::One(255), "soil")
        ]
    );
    let ProjectorConfig::Drape(d) = &m.projector else {
        panic!("a drape")
    };
    assert_eq!(d.insert, [0.0, 100.0, 0.0]);
    assert_eq!(d.gsd, Some(25.0));
    assert_eq!(d.origin, Origin::UpperLeft, "origin=\"image\"");
    assert!(!d.flip_x && d.flip_y);
    assert_eq!(
        (d.extend, d.extend_x, d.extend_y),
        (None, Some(Extend::Mirror), Some(Extend::Repeat))
    );

    let MapConfig::Texture(t) = &maps[1] else {
        panic!("a texture map")
    };
    assert_eq!(t.name.as_deref(), Some("grass texture"));
    assert_eq!(t.attach_to, ["grass"]);
    let ProjectorConfig::Uv(u) = &t.projector else {
        panic!("uv")
    };
    assert!(
        u.flip_x && !u.flip_y,
        "origin=\"cartesian\" is the OBJ convention"
    );
    assert_eq!(u.extend, Some(Extend::Repeat));
    let bands: Vec<_> = t
        .bands
        .iter()
        .map(|b| (b.image.clone(), b.bandpass.clone()))
        .collect();
    assert_eq!(
        bands,
        [
            (
                PathBuf::from("../maps/texture_visible.png"),
                [
                    WavelengthSpec::Micrometres(0.4),
                    WavelengthSpec::Micrometres(0.7)
                ]
            ),
            (
                PathBuf::from("../maps/texture_nir.png"),
                [
                    WavelengthSpec::Micrometres(0.75),
                    WavelengthSpec::Micrometres(0.9)
                ]
            ),
        ]
    );
    // The disabled map is kept, commented out; the bump map and the geometry list are notes.
    assert!(text.contains("# enabled=\"false\" in DIRSIG"));
    assert!(text.contains("# name = \"old\""));
    assert!(imp.notes.iter().any(|n| n.contains("<bumpmap>")));
    assert!(imp.notes.iter().any(|n| n.contains("<geometrylist>")));

    // It renders; the parent's swatch shows only the materials its map assigns.
    let scene = render(&out, &dir.path().join("render"));
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("render/materials.json")).unwrap(),
    )
    .unwrap();
    let list = json["materials"].as_array().unwrap();
    let terrain = list.iter().find(|m| m["name"] == "Terrain").unwrap();
    assert_eq!(
        terrain["pixels"], 0,
        "the parent is never shaded itself: {json}"
    );
    let shown: u64 = list.iter().map(|m| m["pixels"].as_u64().unwrap()).sum();
    assert_eq!(shown, 4 * 64 * 64, "every pixel hits a swatch");
    assert_eq!(scene.materials[0].curves, None);
}

#[test]
fn bad_inputs_fail_with_their_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mat = write_mat(dir.path());
    let out = dir.path().join("out.toml");
    let case = |xml: &str| {
        let scene = write_scene(dir.path(), xml);
        import(&[mat.clone(), scene], &out, false)
            .unwrap_err()
            .to_string()
    };
    let tahoe = dir.path().join("tahoe.scene").display().to_string();
    // Not well-formed XML.
    let e = case("<scene>\n<maplist>\n<materialmap>\n</maplist>\n</scene>\n");
    assert!(
        e.starts_with(&format!("{tahoe}:4: not well-formed XML")),
        "{e}"
    );
    // A map naming an ID no material has.
    let e = case(&SCENE_XML.replace("<matid>13</matid></entry>", "<matid>99</matid></entry>"));
    assert_eq!(
        e,
        format!(
            "{tahoe}:17: material ID 99 is in no MATERIAL_ENTRY of {} (IDs: 1, 11, 12, 13)",
            mat.display()
        )
    );
    // A bad projector option.
    let e = case(&SCENE_XML.replace("extendx=\"mirror\"", "extendx=\"wrap\""));
    assert_eq!(
        e,
        format!(
            "{tahoe}:8: <projector>: extendx = 'wrap': expected repeat, mirror, clamp (edge) or none"
        )
    );
    // A missing image.
    let e = case(&SCENE_XML.replace("texture_visible.png", "nope.png"));
    assert!(
        e.starts_with(&format!("{tahoe}:21: map image ")) && e.contains("nope.png not found"),
        "{e}"
    );
    // A texture map on the parent, which has no curves.
    let e = case(&SCENE_XML.replace(
        "<matid>12</matid></matidlist>",
        "<matid>1</matid></matidlist>",
    ));
    assert!(e.contains("texture map 'grass texture' applies to material 1 'Terrain', which has no emissivity file"), "{e}");
    assert!(!out.exists());

    // An ID used twice, and a .mat line that does not parse.
    let twice = dir.path().join("twice.mat");
    std::fs::write(
        &twice,
        "MATERIAL_ENTRY {\n ID = 4\n NAME = a\n}\nMATERIAL_ENTRY {\n ID = 4\n NAME = b\n}\n",
    )
    .unwrap();
    let e = import(std::slice::from_ref(&twice), &out, false)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}:5: material ID 4 is used twice: by 'a' (line 1) and by 'b'; every MATERIAL_ENTRY needs its own ID",
            twice.display()
        )
    );
    std::fs::write(&twice, "MATERIAL_ENTRY {\n ID = 4\n NAME a\n}\n").unwrap();
    let e = import(std::slice::from_ref(&twice), &out, false)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}:3: `NAME a`: expected `TAG = value`, `SECTION {{` or `}}`",
            twice.display()
        )
    );
    // An emissivity file that is not there.
    std::fs::write(&twice, "MATERIAL_ENTRY {\n ID = 4\n SURFACE_PROPERTIES {\n  EMISSIVITY_PROP {\n   FILENAME = gone.ems\n  }\n }\n}\n").unwrap();
    let e = import(std::slice::from_ref(&twice), &out, false)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!(
            "{}:5: material 4 'material 4': emissivity file gone.ems not found",
            twice.display()
        )),
        "{e}"
    );

    // Through the CLI: exit code 1, the message on stderr, no output file.
    let o = mottle()
        .args(["import", "dirsig"])
        .arg(&twice)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("gone.ems not found"));
    assert!(!out.exists());
    // A scene file without its database is a usage error (exit code 2).
    let scene = write_scene(dir.path(), SCENE_XML);
    let o = mottle()
        .args(["import", "dirsig"])
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
}

#[test]
fn cli_json_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.toml");
    let o = mottle()
        .args(["import", "dirsig", "--json", "-q"])
        .arg(real_mat())
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stderr.is_empty(), "--quiet");
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["materials"][0]["id"], 100);
    assert_eq!(j["materials"][0]["name"], "Terrain (remapped)");
    assert_eq!(j["zero_runs"].as_array().unwrap().len(), 117);
    assert!(out.exists());
}

/// A scene with a curve-less parent material, in mottle's own syntax.
fn curveless_scene(dir: &Path, map: &str, object_material: &str) -> mottle::Result<()> {
    std::fs::copy(Path::new(DATA).join("muddy_water.ems"), dir.join("w.ems")).unwrap();
    write_png(&dir.join("c.png"), 2, 2, &[0, 0, 255, 255]);
    let text = format!(
        "[sensor]\nstart = 0.4\nstop = 0.5\nstep = 0.05\n\n[camera]\nkind = \"orthographic\"\ncentre = [0, 0]\ngsd = 1\nwidth = 4\nheight = 4\n\n\
         [[material]]\nname = \"parent\"\n\n[[material]]\nname = \"water\"\ncurves = \"w.ems\"\n\n{map}\n\
         [[object]]\nkind = \"plane\"\nsize = 8\nmaterial = \"{object_material}\"\n"
    );
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let scene = Scene::load(dir.join("s.toml"))?;
    let _ = std::fs::remove_dir_all(dir.join("out"));
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: dir.join("out"),
            threads: Some(1),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .map(|_| ())
}

#[test]
fn a_material_without_curves_is_filled_by_its_material_map_or_refused() {
    let dir = tempfile::tempdir().unwrap();
    let map = |extra: &str| {
        format!(
            "[[map]]\ntype = \"material\"\nname = \"m\"\nattach_to = [\"parent\"]\nimage = \"c.png\"\nprojector = {{ type = \"drape\", insert = [-4, 4], gsd = 4{extra} }}\nlut = [{{ dc = 0, material = \"water\" }}, {{ dc = 255, material = \"null\" }}]\n"
        )
    };
    curveless_scene(dir.path(), &map(""), "parent").unwrap();
    let s = dir.path().join("s.toml").display().to_string();
    let e = curveless_scene(dir.path(), &map(", extend = \"none\""), "parent").unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{s}:13: material 'parent' has no `curves`: its material map 'm' can leave it in place (a LUT entry naming it, unlisted = \"keep\" or extend = \"none\"), and it has no curves to show there"
        )
    );
    let e = curveless_scene(dir.path(), "", "parent").unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{s}:13: material 'parent' has no `curves`: object 'plane #1' uses it, and no material map attached to it assigns other materials"
        )
    );
    // Unused, it is harmless.
    curveless_scene(dir.path(), "", "water").unwrap();
}
