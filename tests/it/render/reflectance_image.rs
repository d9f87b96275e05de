//! Reflectance image maps: an ENVI reflectance image draped 1:1 under an orthographic camera
//! with the same bands comes back exactly (nearest and bilinear at texel centres), with maps
//! and objects on top; its scale factor and ignored texels; bad images refused before anything
//! is written.

use crate::support::render::*;

const W: usize = 6;
const H: usize = 4;
/// The bands of [`SENSOR`]: 0.40–0.90 µm in 0.05 µm steps.
const BANDS: usize = 11;

/// Texel t, band k of the test image: distinct, irregular reflectances.
fn value(t: usize, k: usize) -> f32 {
    0.05 + ((t * 37 + k * 11) % 83) as f32 / 100.0
}

/// Write `name.hdr`/`name.bsq`: a W × H image of `BANDS` bands, band-sequential, of data type
/// `dtype` (4 = float32, 12 = uint16), with `extra` header lines.
fn write_image(d: &Dir, name: &str, dtype: u32, sample: impl Fn(usize, usize) -> f64, extra: &str) {
    let mut bytes = Vec::new();
    for k in 0..BANDS {
        for t in 0..W * H {
            let v = sample(t, k);
            match dtype {
                4 => bytes.extend((v as f32).to_le_bytes()),
                _ => bytes.extend((v as u16).to_le_bytes()),
            }
        }
    }
    std::fs::write(d.path(&format!("{name}.bsq")), bytes).unwrap();
    let wl: Vec<String> = (0..BANDS)
        .map(|k| format!("{:.2}", 0.40 + 0.05 * k as f64))
        .collect();
    d.write(
        &format!("{name}.hdr"),
        &format!(
            "ENVI\nsamples = {W}\nlines = {H}\nbands = {BANDS}\nheader offset = 0\n\
             file type = ENVI Standard\ndata type = {dtype}\ninterleave = bsq\nbyte order = 0\n\
             {extra}"
        )
        .replace(
            "WAVELENGTHS",
            &format!(
                "wavelength units = Micrometers\nwavelength = {{{}}}\n",
                wl.join(", ")
            ),
        ),
    );
}

/// The terrain (x ∈ [0, W], y ∈ [0, H]) carrying `maps`, a camera of 1 m pixels over it, and
/// `more` (objects, materials).
fn scene(maps: &str, more: &str) -> String {
    format!(
        "{SENSOR}[camera]\nkind = \"orthographic\"\ncentre = [{}, {}]\ngsd = 1.0\nwidth = {W}\n\
         height = {H}\n\n[render]\nrays_per_pixel = 1\n\n\
         [[material]]\nname = \"terrain\"\ncurves = \"flat.csv\"\n\n\
         [[material]]\nname = \"road\"\ncurves = \"road.csv\"\n\n\
         [[object]]\nkind = \"plane\"\nname = \"terrain\"\nmaterial = \"terrain\"\n\
         size = [{W}, {H}]\ntranslate = [{}, {}, 0.0]\n\n{maps}\n{more}",
        W as f64 / 2.0,
        H as f64 / 2.0,
        W as f64 / 2.0,
        H as f64 / 2.0,
    )
}

fn dir() -> Dir {
    let d = Dir::new();
    d.write("flat.csv", &family_csv(1, |_, _| 0.3));
    d.write("road.csv", &family_csv(1, |_, w| w / 4.0));
    write_image(&d, "site", 4, |t, k| value(t, k) as f64, "WAVELENGTHS");
    d
}

fn reflectance_map(image: &str, sampling: &str) -> String {
    format!(
        "[[map]]\ntype = \"reflectance\"\nname = \"site\"\nattach_to = [\"terrain\"]\n\
         image = \"{image}\"\nsampling = \"{sampling}\"\n\
         projector = {{ type = \"drape\", insert = [0.0, {H}.0], gsd = 1.0, extend = \"none\" }}\n"
    )
}

/// The reflectance product's spectrum of pixel (col, row).
fn pixel(d: &Dir, out: &str, col: usize, row: usize) -> Vec<f32> {
    envi(&d.path(&format!("{out}/reflectance.hdr")))
        .pixel(row, col)
        .to_vec()
}

/// Every pixel of the cube `file` (in `d`) holds the image's texel spectrum exactly (a 1:1
/// drape of the image written by [`write_image`] with [`value`]).
fn assert_is_the_image(d: &Dir, file: &str) {
    let cube = envi(&d.path(file));
    for row in 0..H {
        for col in 0..W {
            let expect: Vec<f32> = (0..BANDS).map(|k| value(row * W + col, k)).collect();
            assert_eq!(cube.pixel(row, col), &expect[..], "{file} ({col}, {row})");
        }
    }
}

#[test]
fn a_draped_reflectance_image_comes_back_exactly() {
    let d = dir();
    for sampling in ["nearest", "bilinear"] {
        d.render(
            &scene(&reflectance_map("site.hdr", sampling), ""),
            sampling,
            2,
        )
        .unwrap();
        assert_is_the_image(&d, &format!("{sampling}/reflectance.hdr"));
    }
}

/// Maps and objects on top: a material map over the terrain puts a road in column 2 and keeps
/// the terrain (so its image) elsewhere; a roof above the terrain shows its own material.
#[test]
fn maps_and_objects_sit_on_top_of_the_image() {
    let d = dir();
    let labels: Vec<u8> = (0..H)
        .flat_map(|_| (0..W).map(|c| u8::from(c == 2)))
        .collect();
    d.write_png("labels.png", W as u32, H as u32, &labels);
    let maps = format!(
        "{}[[map]]\ntype = \"material\"\nattach_to = [\"terrain\"]\nimage = \"labels.png\"\n\
         projector = {{ type = \"drape\", insert = [0.0, {H}.0], gsd = 1.0 }}\nunlisted = \"keep\"\n\
         lut = [{{ dc = 1, material = \"road\" }}]\n",
        reflectance_map("site.hdr", "nearest")
    );
    let roof = "[[object]]\nkind = \"plane\"\nname = \"roof\"\nmaterial = \"road\"\n\
                size = [1.0, 1.0]\ntranslate = [4.5, 0.5, 3.0]\n";
    d.render(&scene(&maps, roof), "out", 1).unwrap();
    let road: Vec<f32> = (0..BANDS)
        .map(|k| ((0.40 + 0.05 * k as f64) / 4.0) as f32)
        .collect();
    for row in 0..H {
        for col in 0..W {
            let got = pixel(&d, "out", col, row);
            if col == 2 || (col, row) == (4, 3) {
                for (g, r) in got.iter().zip(&road) {
                    assert!((g - r).abs() < 1e-6, "({col}, {row}): {got:?}");
                }
            } else {
                let expect: Vec<f32> = (0..BANDS).map(|k| value(row * W + col, k)).collect();
                assert_eq!(got, expect, "({col}, {row})");
            }
        }
    }
}

/// uint16 values with `reflectance scale factor = 10000` are divided by it; a texel holding
/// the `data ignore value` carries no spectrum, so the material's own curve shows there.
#[test]
fn the_scale_factor_and_ignored_texels_are_honoured() {
    let d = dir();
    let dn = |t: usize, k: usize| {
        if t == 7 {
            65535.0
        } else {
            (value(t, k) * 10000.0).round() as f64
        }
    };
    write_image(
        &d,
        "scaled",
        12,
        dn,
        "WAVELENGTHSreflectance scale factor = 10000\ndata ignore value = 65535\n",
    );
    d.render(
        &scene(&reflectance_map("scaled.hdr", "nearest"), ""),
        "out",
        1,
    )
    .unwrap();
    for t in 0..W * H {
        let got = pixel(&d, "out", t % W, t / W);
        let expect: Vec<f32> = if t == 7 {
            vec![0.3; BANDS]
        } else {
            (0..BANDS).map(|k| (dn(t, k) / 10000.0) as f32).collect()
        };
        assert_eq!(got, expect, "texel {t}");
    }
}

#[test]
fn images_without_wavelengths_are_refused_before_anything_is_written() {
    let d = dir();
    write_image(&d, "bare", 4, |t, k| value(t, k) as f64, "");
    d.write_png("photo.png", W as u32, H as u32, &[0; W * H]);
    let cases = [
        ("bare.hdr", "bare.hdr: the header has no `wavelength` list"),
        (
            "photo.png",
            "photo.png has no band wavelengths: a spectrum image map needs an ENVI image",
        ),
    ];
    for (i, (image, detail)) in cases.iter().enumerate() {
        let out = format!("out{i}");
        let e = d
            .render(&scene(&reflectance_map(image, "nearest"), ""), &out, 1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("reflectance map 'site': ") && e.contains(detail),
            "{e}"
        );
        assert!(files_in(&d.path(&out)).is_empty());
    }
    // A sensor beyond the image's wavelengths (not the curves'): the map is named.
    for csv in ["flat.csv", "road.csv"] {
        d.write(csv, "wavelength_um,c0\n0.35,0.3\n1.05,0.3\n");
    }
    let wide =
        scene(&reflectance_map("site.hdr", "nearest"), "").replace("stop = 0.90", "stop = 1.00");
    let e = d.render(&wide, "out9", 1).unwrap_err().to_string();
    assert!(
        e.contains("reflectance map 'site': its wavelengths do not cover"),
        "{e}"
    );
    assert!(files_in(&d.path("out9")).is_empty());
}

/// With `[radiometry]` a texel's spectrum ρ_b is lit like a curve (docs/theory.md eq. 40, 44):
/// under a sun 30° from the zenith, an atmosphere table (τ_s = 0.8, τ_v = 0.9, L_path = 1,
/// E_sky = 10) and the terrain at 1500 K, pixel (col, row) of the flat scene is
/// τ_v·[ρ/π·(E_sun·τ_s·cos 30° + E_sky) + (1 − ρ)·B(λ, 1500 K)] + L_path per band, ρ the texel's
/// value (bands without FWHM: the centre wavelengths).
#[test]
fn a_reflectance_image_with_radiometry_gives_the_radiance_equation() {
    use mottle::scene::SolarSource;
    use mottle::spectral::planck_radiance;
    let d = dir();
    d.write(
        "atm.csv",
        "w,ts,tv,lp,es\n0.3,0.8,0.9,1,10\n1.0,0.8,0.9,1,10\n",
    );
    let text = scene(&reflectance_map("site.hdr", "nearest"), "").replace(
        "curves = \"flat.csv\"",
        "curves = \"flat.csv\"\ntemperature = 1500.0",
    ) + "\n[illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n\n\
           [radiometry]\natmosphere = \"atm.csv\"\n";
    d.render(&text, "out", 2).unwrap();
    let cube = envi(&d.path("out/radiance.hdr"));
    let sun = SolarSource::E490.read().unwrap();
    let pi = std::f64::consts::PI;
    for row in 0..H {
        for col in 0..W {
            for k in 0..BANDS {
                let w = 0.40 + 0.05 * k as f64;
                let rho = value(row * W + col, k) as f64;
                let want = 0.9
                    * (rho / pi * (sun.at(w) * 0.8 * 30f64.to_radians().cos() + 10.0)
                        + (1.0 - rho) * planck_radiance(w, 1500.0))
                    + 1.0;
                let got = cube.pixel(row, col)[k] as f64;
                assert!(
                    (got / want - 1.0).abs() < 2e-6,
                    "({col}, {row}) band {k}: {got} vs {want}"
                );
            }
        }
    }
    // The reflectance cube is still the image.
    assert_eq!(
        pixel(&d, "out", 1, 2),
        (0..BANDS).map(|k| value(2 * W + 1, k)).collect::<Vec<_>>()
    );
}

/// A radiance image map (docs/theory.md eq. 46): draped 1:1 with the sensor's bands, its texels
/// come back exactly in `radiance.hdr` (nearest and bilinear at texel centres) — with a sun and an
/// atmosphere table whose path radiance is not added again — and the reflectance cubes are
/// nodata where it covers.
#[test]
fn a_draped_radiance_image_comes_back_exactly_in_radiance() {
    let d = dir();
    d.write(
        "atm.csv",
        "w,ts,tv,lp,es\n0.3,0.8,0.9,1,10\n1.0,0.8,0.9,1,10\n",
    );
    for sampling in ["nearest", "bilinear"] {
        let text = scene(
            &reflectance_map("site.hdr", sampling).replace("\"reflectance\"", "\"radiance\""),
            "",
        ) + "\n[illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n\n\
             [radiometry]\natmosphere = \"atm.csv\"\n";
        d.render(&text, sampling, 2).unwrap();
        assert_is_the_image(&d, &format!("{sampling}/radiance.hdr"));
        let nodata = envi(&d.path(&format!("{sampling}/reflectance.hdr")))
            .header
            .data_ignore_value
            .unwrap() as f32;
        for row in 0..H {
            for col in 0..W {
                assert_eq!(
                    pixel(&d, sampling, col, row),
                    vec![nodata; BANDS],
                    "{sampling} ({col}, {row})"
                );
            }
        }
    }
}

#[test]
fn bad_radiance_images_are_refused_before_anything_is_written() {
    let d = dir();
    write_image(&d, "bare", 4, |t, k| value(t, k) as f64, "");
    let radiance =
        |image: &str| reflectance_map(image, "nearest").replace("\"reflectance\"", "\"radiance\"");
    let cases = [
        (
            scene(&radiance("bare.hdr"), "") + "\n[radiometry]\n",
            "radiance map 'site': ",
            "bare.hdr: the header has no `wavelength` list",
        ),
        (
            scene(&radiance("site.hdr"), ""),
            "scene.toml:",
            "a radiance image map (type = \"radiance\") needs [radiometry]",
        ),
    ];
    for (i, (text, what, detail)) in cases.iter().enumerate() {
        let out = format!("out{i}");
        let e = d.render(text, &out, 1).unwrap_err().to_string();
        assert!(e.contains(what) && e.contains(detail), "{e}");
        assert!(files_in(&d.path(&out)).is_empty());
    }
}
