//! Temperature maps (docs/theory.md eq. 45): a 16-bit map with gain, offset and °C draped 1:1
//! under an orthographic camera comes back exactly in the temperature truth; the emission of
//! the radiance follows the map's temperature (Planck's law at 10 µm) and the material's own
//! temperature off the map; bad maps are refused before anything is written.

use crate::support::render::*;
use mottle::spectral::planck_radiance;

const W: usize = 6;
const H: usize = 4;

/// A 16-bit gray PNG of `dcs` (row-major).
fn write_png16(d: &Dir, name: &str, dcs: &[u16]) {
    let file = std::fs::File::create(d.path(name)).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), W as u32, H as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let bytes: Vec<u8> = dcs.iter().flat_map(|v| v.to_be_bytes()).collect();
    enc.write_header()
        .unwrap()
        .write_image_data(&bytes)
        .unwrap();
}

/// A one-band float32 ENVI image `name.hdr`/`name.img` of `values` (row-major).
fn write_float(d: &Dir, name: &str, values: &[f32]) {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(d.path(&format!("{name}.img")), bytes).unwrap();
    d.write(
        &format!("{name}.hdr"),
        &format!(
            "ENVI\nsamples = {W}\nlines = {H}\nbands = 1\nheader offset = 0\n\
             file type = ENVI Standard\ndata type = 4\ninterleave = bsq\nbyte order = 0\n"
        ),
    );
}

/// The terrain (x ∈ [0, W], y ∈ [0, H]) of material `m` (`material` keys added), under a camera
/// of 1 m pixels, with `[radiometry]`, `sensor` and `maps`.
fn scene(sensor: &str, material: &str, maps: &str) -> String {
    format!(
        "{sensor}[camera]\nkind = \"orthographic\"\ncentre = [{}, {}]\ngsd = 1.0\nwidth = {W}\n\
         height = {H}\n\n[render]\nrays_per_pixel = 1\n\n[radiometry]\n\n\
         [[material]]\nname = \"m\"\ncurves = \"c.csv\"\n{material}\n\n\
         [[object]]\nkind = \"plane\"\nname = \"terrain\"\nmaterial = \"m\"\n\
         size = [{W}, {H}]\ntranslate = [{}, {}, 0.0]\n\n{maps}",
        W as f64 / 2.0,
        H as f64 / 2.0,
        W as f64 / 2.0,
        H as f64 / 2.0,
    )
}

/// A temperature map over texel columns 0..`cols` of the terrain (`extend = "none"`).
fn temperature_map(image: &str, keys: &str) -> String {
    format!(
        "[[map]]\ntype = \"temperature\"\nname = \"heat\"\nattach_to = [\"m\"]\nimage = \"{image}\"\n\
         {keys}\nprojector = {{ type = \"drape\", insert = [0.0, {H}.0], gsd = 1.0, extend = \"none\" }}\n"
    )
}

#[test]
fn a_draped_temperature_map_comes_back_exactly_in_the_truth_band() {
    let d = Dir::new();
    d.write("c.csv", &family_csv(1, |_, _| 0.3));
    let dcs: Vec<u16> = (0..W * H).map(|t| (t * 2731 % 6000) as u16).collect();
    write_png16(&d, "t.png", &dcs);
    let maps = temperature_map("t.png", "units = \"C\"\ngain = 0.01\noffset = 10.0");
    for (threads, out) in [(1, "one"), (2, "two")] {
        d.render(&scene(SENSOR, "", &maps), out, threads).unwrap();
        let truth = envi(&d.path(&format!("{out}/temperature.hdr")));
        for row in 0..H {
            for col in 0..W {
                let dc = dcs[row * W + col] as f64;
                let want = (0.01 * dc + 10.0 + 273.15) as f32;
                assert_eq!(truth.pixel(row, col), &[want], "({col}, {row})");
            }
        }
    }
}

/// A grey body (ρ = 0.3, ε = 0.7) at 300 K with a float temperature map over the left half of
/// the terrain: no sun, no atmosphere, a narrow band at 10 µm, so L = 0.7·B(10 µm, T) with the
/// map's T on the left and 300 K on the right; the truth says the same temperatures.
#[test]
fn the_emission_follows_the_map_and_the_material_off_it() {
    let d = Dir::new();
    d.write(
        "c.csv",
        "wavelength_um,c0\n9.0,0.3\n9.5,0.3\n10.0,0.3\n10.5,0.3\n11.0,0.3\n",
    );
    let half = W / 2;
    // A map of `half` columns: 250 K to 340 K.
    let values: Vec<f32> = (0..half * H).map(|t| 250.0 + 7.5 * t as f32).collect();
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(d.path("t.img"), bytes).unwrap();
    d.write(
        "t.hdr",
        &format!(
            "ENVI\nsamples = {half}\nlines = {H}\nbands = 1\nheader offset = 0\n\
             file type = ENVI Standard\ndata type = 4\ninterleave = bsq\nbyte order = 0\n"
        ),
    );
    let sensor = "[sensor]\nwavelengths = [10.0]\nfwhm = 0.001\n\n";
    let text = scene(sensor, "temperature = 300.0", &temperature_map("t.hdr", ""));
    d.render(&text, "out", 2).unwrap();
    let cube = envi(&d.path("out/radiance.hdr"));
    let truth = envi(&d.path("out/temperature.hdr"));
    for row in 0..H {
        for col in 0..W {
            let t = if col < half {
                values[row * half + col] as f64
            } else {
                300.0
            };
            let want = 0.7 * planck_radiance(10.0, t);
            let got = cube.pixel(row, col)[0] as f64;
            assert!(
                (got / want - 1.0).abs() < 1e-4,
                "({col}, {row}) at {t} K: {got} vs {want}"
            );
            assert_eq!(truth.pixel(row, col)[0] as f64, t, "({col}, {row})");
        }
    }
}

#[test]
fn bad_temperature_maps_are_refused_before_anything_is_written() {
    let d = Dir::new();
    d.write("c.csv", &family_csv(1, |_, _| 0.3));
    d.write_png("g.png", W as u32, H as u32, &[100; W * H]);
    let mut nan = vec![300f32; W * H];
    nan[7] = f32::NAN;
    write_float(&d, "nan", &nan);
    super::super::support::maps::write_png(&d.path("rgb.png"), W, H, 3, &[9; W * H * 3]);
    let cases = [
        (
            scene(SENSOR, "", &temperature_map("g.png", "offset = -300.0")),
            "texel (col 0, row 0) has DC 100 → -200 K (-200 K) with gain = 1 and offset = -300: \
             expected a finite temperature above 0 K",
        ),
        (
            scene(
                SENSOR,
                "",
                &temperature_map("g.png", "units = \"C\"\ngain = -3.0"),
            ),
            "has DC 100 → -300 °C (-26.850000000000023 K)",
        ),
        (
            scene(SENSOR, "", &temperature_map("nan.hdr", "")),
            "nan.img: pixel (col 1, row 1) of band 1 is NaN: expected a finite value",
        ),
        (
            scene(SENSOR, "", &temperature_map("rgb.png", "")),
            "temperature map 'heat': ",
        ),
        (
            scene(SENSOR, "", &temperature_map("g.png", "")).replace("[radiometry]\n", ""),
            "a temperature map (type = \"temperature\") needs [radiometry]",
        ),
    ];
    for (i, (text, message)) in cases.into_iter().enumerate() {
        let out = format!("out{i}");
        let e = d.render(&text, &out, 1).unwrap_err().to_string();
        assert!(e.contains(message), "case {i}: {e}");
        assert!(files_in(&d.path(&out)).is_empty(), "case {i}");
    }
    // The colour image's message says what to do.
    let e = d
        .render(&scene(SENSOR, "", &temperature_map("rgb.png", "")), "o", 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("has 3 bands: this map reads one, so set band = k"),
        "{e}"
    );
}
