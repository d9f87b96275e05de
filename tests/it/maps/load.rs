//! Loading maps from the scene file's configuration: every bad input is found at load time, with
//! a message naming the map and the value.

use std::path::Path;

use crate::support::maps::*;
use mottle::geometry::MaterialId;
use mottle::maps::*;

#[derive(serde::Deserialize)]
struct Scene {
    maps: Vec<MapConfig>,
}

fn registry() -> MaterialRegistry {
    let mut r = MaterialRegistry::new();
    for (name, n) in [
        ("terrain", 1),
        ("water", 1),
        ("grass", 19),
        ("soil", 17),
        ("rock", 3),
    ] {
        r.add(name, n).unwrap();
    }
    r
}

/// A folder with small test images: `labels.png` (4 × 2 gray, DCs 0, 10, 20, 30, …),
/// `rgb.png` (2 × 2 RGB) and `rgba.png` (2 × 2 RGBA).
fn images() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write_gray_png(
        &dir.path().join("labels.png"),
        4,
        2,
        &[0, 10, 20, 30, 0, 10, 20, 30],
    );
    write_png(
        &dir.path().join("rgb.png"),
        2,
        2,
        3,
        &[255, 0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0],
    );
    write_png(&dir.path().join("rgba.png"), 2, 2, 4, &[1; 16]);
    let mut zero = [1u8; 16];
    zero[..4].fill(0);
    write_png(&dir.path().join("rgba_zero.png"), 2, 2, 4, &zero);
    std::fs::write(dir.path().join("broken.png"), b"not a png").unwrap();
    dir
}

fn load(toml: &str, dir: &Path) -> mottle::Result<MapSet> {
    let scene: Scene = toml::from_str(toml).unwrap_or_else(|e| panic!("{e}"));
    load_maps(&scene.maps, &registry(), dir)
}

fn load_err(toml: &str) -> String {
    let dir = images();
    match load(toml, dir.path()) {
        Ok(_) => panic!("loading should fail:\n{toml}"),
        Err(e) => e.to_string(),
    }
}

fn assert_has(e: &str, parts: &[&str]) {
    for p in parts {
        assert!(e.contains(p), "message lacks {p:?}:\n{e}");
    }
}

const GOOD_LUT: &str =
    r#"lut = [{ dc = 0, material = "water" }, { dc = [10, 30], material = "grass" }]"#;
const DRAPE: &str = r#"projector = { type = "drape", insert = [0, 0], gsd = 1 }"#;

fn material_map(extra: &str) -> String {
    format!(
        "[[maps]]\ntype = \"material\"\nname = \"landcover\"\nattach_to = [\"terrain\"]\n{extra}\n"
    )
}

#[test]
fn a_good_material_map_loads() {
    let dir = images();
    let set = load(
        &material_map(&format!("image = \"labels.png\"\n{DRAPE}\n{GOOD_LUT}")),
        dir.path(),
    )
    .unwrap();
    let hit = mottle::trace::Hit::at_point(glam::DVec3::new(1.5, -0.5, 0.0), MaterialId(0));
    assert_eq!(set.evaluate(&hit).single(), Some((MaterialId(2), 0)));
}

#[test]
fn an_unreadable_image_names_the_map_and_the_file() {
    let e = load_err(&material_map(&format!(
        "image = \"missing.png\"\n{DRAPE}\n{GOOD_LUT}"
    )));
    assert_has(&e, &["material map 'landcover'", "missing.png"]);
    let e = load_err(&material_map(&format!(
        "image = \"broken.png\"\n{DRAPE}\n{GOOD_LUT}"
    )));
    assert_has(&e, &["material map 'landcover'", "broken.png", "PNG"]);
}

#[test]
fn a_multi_band_image_needs_a_band_choice_and_the_band_must_exist() {
    let e = load_err(&material_map(&format!(
        "image = \"rgb.png\"\n{DRAPE}\n{GOOD_LUT}"
    )));
    assert_has(
        &e,
        &["material map 'landcover'", "rgb.png", "3 bands", "band = k"],
    );
    let e = load_err(&material_map(&format!(
        "image = \"rgb.png\"\nband = 4\n{DRAPE}\n{GOOD_LUT}"
    )));
    assert_has(&e, &["material map 'landcover'", "band 4", "3 band(s)"]);
    let dir = images();
    // Band 2 (green) of the RGB image: DCs 0 and 255 → water everywhere it is 0.
    let lut = r#"lut = [{ dc = 0, material = "water" }, { dc = 255, material = "rock" }]"#;
    load(
        &material_map(&format!("image = \"rgb.png\"\nband = 2\n{DRAPE}\n{lut}")),
        dir.path(),
    )
    .unwrap();
}

#[test]
fn gsd_not_above_zero_names_the_map_and_the_value() {
    for gsd in ["0", "-30"] {
        let e = load_err(&material_map(&format!(
            "image = \"labels.png\"\nprojector = {{ type = \"drape\", insert = [0, 0], gsd = {gsd} }}\n{GOOD_LUT}"
        )));
        assert_has(
            &e,
            &["material map 'landcover'", &format!("gsd_x = {gsd}"), "> 0"],
        );
    }
}

#[test]
fn a_lut_naming_an_unknown_material_names_entry_and_material() {
    let lut = r#"lut = [{ dc = 0, material = "water" }, { dc = 10, material = "gras" }]"#;
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{lut}"
    )));
    assert_has(
        &e,
        &[
            "material map 'landcover'",
            "dc = 10",
            "'gras'",
            "not defined",
            "grass",
        ],
    );
    let e = load_err(
        "[[maps]]\ntype = \"material\"\nattach_to = [\"terain\"]\nimage = \"labels.png\"\nprojector = { type = \"uv\" }\nlut = [{ dc = 0, material = \"water\" }]",
    );
    assert_has(&e, &["material map 'maps[0]'", "attach_to", "'terain'"]);
}

#[test]
fn dcs_outside_the_bit_depth_and_bad_ranges_are_refused() {
    let lut = r#"lut = [{ dc = 0, material = "water" }, { dc = 300, material = "grass" }]"#;
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{lut}"
    )));
    assert_has(
        &e,
        &[
            "material map 'landcover'",
            "dc = 300",
            "8-bit range 0–255",
            "labels.png",
        ],
    );
    let lut = r#"lut = [{ dc = -1, material = "water" }]"#;
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{lut}"
    )));
    assert_has(&e, &["material map 'landcover'", "DC -1", "0–255"]);
    let lut = r#"lut = [{ dc = [20, 10], material = "water" }]"#;
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{lut}"
    )));
    assert_has(
        &e,
        &["material map 'landcover'", "dc = [20, 10]", "low ≤ high"],
    );
    let lut = r#"lut = [{ dc = [0, 10], material = "water" }, { dc = 10, material = "rock" }]"#;
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{lut}"
    )));
    assert_has(
        &e,
        &[
            "material map 'landcover'",
            "dc = [0, 10]",
            "dc = 10",
            "overlap",
        ],
    );
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\nlut = []"
    )));
    assert_has(&e, &["material map 'landcover'", "LUT is empty"]);
}

#[test]
fn the_error_rule_reports_the_first_unlisted_dc_and_its_texel() {
    let lut = r#"unlisted = "error"
lut = [{ dc = 0, material = "water" }, { dc = 20, material = "grass" }, { dc = 30, material = "rock" }]"#;
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{lut}"
    )));
    assert_has(
        &e,
        &[
            "material map 'landcover'",
            "DC 10",
            "(col 1, row 0)",
            "labels.png",
            "listed: 0, 20, 30",
        ],
    );
}

#[test]
fn a_mixture_map_whose_band_count_differs_from_its_materials_is_refused() {
    let m = |image: &str, materials: &str| {
        format!(
            "[[maps]]\ntype = \"mixture\"\nname = \"fractions\"\nattach_to = [\"terrain\"]\nimage = \"{image}\"\n{DRAPE}\nmaterials = {materials}"
        )
    };
    let e = load_err(&m("rgb.png", r#"["grass", "soil"]"#));
    assert_has(
        &e,
        &[
            "mixture map 'fractions'",
            "rgb.png",
            "3 band(s)",
            "2 materials",
        ],
    );
    let e = load_err(&m("rgb.png", r#"["grass", "soil", "null"]"#));
    assert_has(&e, &["mixture map 'fractions'", "'null'", "not allowed"]);
    let dir = images();
    load(&m("rgb.png", r#"["grass", "soil", "rock"]"#), dir.path()).unwrap();
    load(
        &m("rgba.png", r#"["grass", "soil", "rock", "water"]"#),
        dir.path(),
    )
    .unwrap();
}

#[test]
fn a_chaining_cycle_is_refused_and_names_the_chain() {
    let toml = format!(
        "{}\n[[maps]]\ntype = \"material\"\nname = \"back\"\nattach_to = [\"grass\"]\nimage = \"labels.png\"\n{DRAPE}\nlut = [{{ dc = [0, 255], material = \"terrain\" }}]",
        material_map(&format!("image = \"labels.png\"\n{DRAPE}\n{GOOD_LUT}"))
    );
    let e = load_err(&toml);
    assert_has(
        &e,
        &[
            "cycle",
            "'terrain' (map 'landcover')",
            "'grass' (map 'back')",
        ],
    );
}

#[test]
fn a_chain_deeper_than_the_limit_is_refused() {
    let mut reg = MaterialRegistry::new();
    let names: Vec<String> = (0..=MAX_CHAIN_DEPTH + 1).map(|i| format!("m{i}")).collect();
    for n in &names {
        reg.add(n, 1).unwrap();
    }
    let dir = images();
    let mut toml = String::new();
    for i in 0..=MAX_CHAIN_DEPTH {
        toml += &format!(
            "[[maps]]\ntype = \"material\"\nname = \"step{i}\"\nattach_to = [\"m{i}\"]\nimage = \"labels.png\"\n{DRAPE}\nlut = [{{ dc = 0, material = \"m{}\" }}]\n",
            i + 1
        );
    }
    let scene: Scene = toml::from_str(&toml).unwrap();
    let e = load_maps(&scene.maps, &reg, dir.path())
        .unwrap_err()
        .to_string();
    assert_has(&e, &["'m0'", "more than 8 material-level maps"]);
    // One step fewer (without the map on m0) is fine.
    let mut scene: Scene = toml::from_str(&toml).unwrap();
    scene.maps.remove(0);
    load_maps(&scene.maps, &reg, dir.path()).unwrap();
}

#[test]
fn a_chain_that_could_exceed_the_contribution_capacity_is_refused() {
    // A 4-material mixture with a zero texel (kept by `s`) whose materials each `mix` two
    // others: up to 4 × 2 + 1 = 9 entries.
    let mut reg = MaterialRegistry::new();
    for n in ["s", "a", "b", "c", "d", "x", "y"] {
        reg.add(n, 1).unwrap();
    }
    let dir = images();
    let mut toml = format!(
        "[[maps]]\ntype = \"mixture\"\nname = \"mix4\"\nattach_to = [\"s\"]\nimage = \"rgba_zero.png\"\n{DRAPE}\nmaterials = [\"a\", \"b\", \"c\", \"d\"]\n"
    );
    toml += &format!(
        "[[maps]]\ntype = \"material\"\nname = \"split\"\nattach_to = [\"a\", \"b\", \"c\", \"d\"]\nimage = \"labels.png\"\n{DRAPE}\nunlisted = \"mix\"\nlut = [{{ dc = 0, material = \"x\" }}, {{ dc = 30, material = \"y\" }}]\n"
    );
    let scene: Scene = toml::from_str(&toml).unwrap();
    let e = load_maps(&scene.maps, &reg, dir.path())
        .unwrap_err()
        .to_string();
    assert_has(&e, &["material 's'", "map 'mix4'", "up to 9", "at most 8"]);
    // Without the zero texel it is exactly 8, which fits; so does `nearest`, with 5.
    let scene: Scene = toml::from_str(&toml.replace("rgba_zero", "rgba")).unwrap();
    load_maps(&scene.maps, &reg, dir.path()).unwrap();
    let scene: Scene = toml::from_str(&toml.replace("\"mix\"", "\"nearest\"")).unwrap();
    load_maps(&scene.maps, &reg, dir.path()).unwrap();
}

#[test]
fn two_material_level_maps_on_one_material_are_refused() {
    let one = material_map(&format!("image = \"labels.png\"\n{DRAPE}\n{GOOD_LUT}"));
    let two = one.replace("landcover", "second");
    let e = load_err(&format!("{one}\n{two}"));
    assert_has(
        &e,
        &[
            "material 'terrain'",
            "'landcover'",
            "'second'",
            "at most one",
        ],
    );
}

#[test]
fn curve_map_dcs_must_index_the_family() {
    let m = |on: &str| {
        format!(
            "[[maps]]\ntype = \"curve\"\nname = \"library\"\nattach_to = [\"{on}\"]\nimage = \"labels.png\"\n{DRAPE}"
        )
    };
    let e = load_err(&m("rock"));
    assert_has(
        &e,
        &[
            "curve map 'library'",
            "DC 30",
            "(col 3, row 0)",
            "'rock'",
            "3 curves",
            "0–2",
        ],
    );
    let dir = images();
    let mut reg = registry();
    reg.add("library31", 31).unwrap();
    let scene: Scene = toml::from_str(&m("library31")).unwrap();
    let set = load_maps(&scene.maps, &reg, dir.path()).unwrap();
    let id = reg.id("library31").unwrap();
    let hit = mottle::trace::Hit::at_point(glam::DVec3::new(2.5, -1.5, 0.0), id);
    assert_eq!(set.evaluate(&hit).single(), Some((id, 20)));
}

#[test]
fn texture_map_configuration_errors() {
    let t = |extra: &str| {
        format!(
            "[[maps]]\ntype = \"texture\"\nname = \"grassy\"\nattach_to = [\"grass\"]\n{DRAPE}\n{extra}"
        )
    };
    let e = load_err(&t(""));
    assert_has(&e, &["texture map 'grassy'", "no bands"]);
    let e = load_err(&t(
        "random = { seed = 1, width = 4, height = 4 }\nbands = [{ image = \"labels.png\", bandpass = [0.4, 0.7] }]",
    ));
    assert_has(&e, &["texture map 'grassy'", "both bands and random"]);
    let e = load_err(&t("random = { seed = 1, width = 0, height = 4 }"));
    assert_has(&e, &["texture map 'grassy'", "0×4"]);
    let e = load_err(&t("random = { seed = 1, width = 4, height = 9999999999 }"));
    assert_has(&e, &["texture map 'grassy'", "4×9999999999", "4294967295"]);
    // The registry knows only grass's size, not its curves.
    let e = load_err(&t(
        "bands = [{ image = \"labels.png\", bandpass = [\"400nm\", \"700nm\"] }]",
    ));
    assert_has(&e, &["texture map 'grassy'", "'grass'", "curve family"]);
    let e = load_err(&t(
        "sampling = \"bilinear\"\nrandom = { seed = 1, width = 4, height = 4 }",
    ));
    assert_has(&e, &["texture map 'grassy'", "bilinear", "nearest"]);
}

#[test]
fn texture_band_errors_name_the_map_and_bandpass() {
    let mut reg = MaterialRegistry::new();
    reg.add_family(
        "grass",
        family("spectra/usgs_splib07/vegetation_marsh_canopy.csv"),
    )
    .unwrap();
    let dir = images();
    let t = |bp: &str| {
        format!(
            "[[maps]]\ntype = \"texture\"\nname = \"grassy\"\nattach_to = [\"grass\"]\n{DRAPE}\nbands = [{{ image = \"labels.png\", bandpass = {bp} }}]"
        )
    };
    let run = |bp: &str| {
        let scene: Scene = toml::from_str(&t(bp)).unwrap();
        load_maps(&scene.maps, &reg, dir.path())
    };
    run("[0.4, 0.7]").unwrap();
    run("[\"400nm\", \"0.7um\"]").unwrap();
    let e = run("[3.0, 3.5]").unwrap_err().to_string();
    assert_has(
        &e,
        &[
            "texture map 'grassy' on material 'grass'",
            "3–3.5 µm",
            "outside",
        ],
    );
    let e = run("[\"blue\", 0.5]").unwrap_err().to_string();
    assert_has(&e, &["texture map 'grassy'", "'blue'", "wavelength"]);
    let e = run("[-0.5, 0.5]").unwrap_err().to_string();
    assert_has(&e, &["texture map 'grassy'", "-0.5"]);
}

#[test]
fn unknown_keys_and_wrong_types_are_caught_by_the_scene_parser() {
    let bad = |toml: &str| {
        toml::from_str::<Scene>(toml)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = bad(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\n{GOOD_LUT}\nmixing = true"
    )));
    assert_has(&e, &["mixing"]);
    let e = bad(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\nlut = [{{ dc = \"ten\", material = \"water\" }}]"
    )));
    assert_has(&e, &["a DC (an integer ≥ 0) or a DC range [low, high]"]);
    let e = bad(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\nunlisted = \"pure\"\n{GOOD_LUT}"
    )));
    assert_has(&e, &["pure", "nearest", "mix", "keep", "error"]);
    let e = bad("[[maps]]\ntype = \"displacement\"\n");
    assert_has(
        &e,
        &[
            "displacement",
            "material",
            "texture",
            "mixture",
            "curve",
            "bump",
            "normal",
            "reflectance",
        ],
    );
}

#[test]
fn bilinear_sampling_on_a_categorical_map_is_refused() {
    let e = load_err(&material_map(&format!(
        "image = \"labels.png\"\n{DRAPE}\nsampling = \"bilinear\"\n{GOOD_LUT}"
    )));
    assert_has(&e, &["material map 'landcover'", "bilinear", "not allowed"]);
}

#[test]
fn the_registry_refuses_the_reserved_and_duplicate_names() {
    let mut r = MaterialRegistry::new();
    r.add("grass", 3).unwrap();
    assert_has(
        &r.add("grass", 3).unwrap_err().to_string(),
        &["'grass'", "twice"],
    );
    assert_has(
        &r.add(NULL_MATERIAL, 3).unwrap_err().to_string(),
        &["'null'", "reserved"],
    );
    assert_has(
        &r.add("empty", 0).unwrap_err().to_string(),
        &["'empty'", "0 curves"],
    );
}

/// The example of `docs/maps.md` loads against the repository data and does what the text says.
#[test]
fn the_documented_example_loads_and_behaves_as_described() {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/maps.md")).unwrap();
    let start = doc.find("```toml\n").expect("a toml example") + 8;
    let end = start + doc[start..].find("```").unwrap();
    let scene: Scene = toml::from_str(&doc[start..end]).unwrap();
    let mut reg = MaterialRegistry::new();
    let island = reg.add("island", 1).unwrap();
    let water = reg.add("water", 1).unwrap();
    let veg = reg
        .add_family(
            "vegetation",
            family("spectra/usgs_splib07/vegetation_marsh_canopy.csv"),
        )
        .unwrap();
    let bare = reg.add("bare", 17).unwrap();
    let set = load_maps(&scene.maps, &reg, &data("")).unwrap();
    let classes = read_single(CLASSES_PNG);
    let mut seen = [0usize; 4];
    for row in 0..classes.height() {
        for col in 0..classes.width() {
            let p = glam::DVec3::new(
                500_000.0 + col as f64 * 30.0 + 15.0,
                4_200_000.0 - row as f64 * 30.0 - 15.0,
                0.0,
            );
            let e = set.evaluate(&mottle::trace::Hit::at_point(p, island));
            let (kind, ok) = match classes.value(0, col, row) as u8 {
                0 => (0, e.single().map(|s| s.0) == Some(water)),
                85 => (
                    1,
                    e.single()
                        .is_some_and(|(m, c)| m == veg && (c as usize) < reg.n_curves(veg)),
                ),
                170 => (2, e.single().is_some_and(|(m, c)| m == bare && c < 17)),
                _ => (3, e.is_hole()),
            };
            assert!(ok, "texel ({col}, {row}): {e:?}");
            seen[kind] += 1;
        }
    }
    assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
}
