//! What every fuzz target checks, one function per target, shared by the fuzz targets
//! (`fuzz_targets/*.rs`) and the main crate's `tests/it/cli/fuzz_regressions.rs`, which replays the
//! crashers found and the committed corpora through the very same code on every `cargo test`.
//!
//! Each function feeds one input to a parser's byte-level entry point and panics only when mottle
//! misbehaves: a panic inside mottle, or a broken invariant asserted here. It returns the error
//! message when the input is refused (`None` when it is accepted or not applicable, e.g. not
//! UTF-8 for a text format whose reader refuses that before parsing).
//!
//! Two-file formats take one input split at its first NUL byte: ENVI `header NUL data`, USGS
//! `record NUL wavelengths` (without a NUL the record is its own wavelength file).

// Each fuzz target uses one function of this file.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use glam::{DVec3, Vec3A};
use mottle::geometry::{Geometry, ObjectKind, Transform, parse_obj};
use mottle::io::curves::csv::parse_csv;
use mottle::io::curves::ems::{format_ems, parse_ems};
use mottle::io::curves::usgs::parse_usgs;
use mottle::io::envi::{EnviHeader, read_envi_image, read_envi_raster, read_sli};
use mottle::io::raster::{pgm, png, tiff};
use mottle::render::{PixelScratch, PixelShader, ShadingMaterials};
use mottle::scene::Scene;
use mottle::trace::{Hit, Ray, ShearedRay, Tracer, intersect, local_triangle};

fn message<T>(r: mottle::Result<T>) -> Option<String> {
    r.err().map(|e| e.to_string())
}

fn split_at_nul(data: &[u8]) -> Option<(&[u8], &[u8])> {
    data.iter()
        .position(|&b| b == 0)
        .map(|i| (&data[..i], &data[i + 1..]))
}

/// CSV curve files, then the percent check every reader applies.
pub fn curves_csv(data: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(data).ok()?;
    let file = match parse_csv(text, Path::new("fuzz.csv")) {
        Ok(f) => f,
        Err(e) => return Some(e.to_string()),
    };
    message(file.family.apply_scale(None, "fuzz.csv"))
}

/// USGS splib07 ASCII: `record NUL wavelengths`.
pub fn curves_usgs(data: &[u8]) -> Option<String> {
    let (record, wavelengths) = split_at_nul(data).unwrap_or((data, data));
    let record = std::str::from_utf8(record).ok()?;
    let wavelengths = std::str::from_utf8(wavelengths).ok()?;
    message(parse_usgs(
        record,
        Path::new("fuzz_record.txt"),
        wavelengths,
        Path::new("fuzz_Wavelengths.txt"),
    ))
}

/// DIRSIG `.ems`. A family read must survive the writer bit for bit: `format_ems` then
/// `parse_ems` gives the same grid and values (the exact-decimal promise of `ems.rs`).
pub fn curves_ems(data: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(data).ok()?;
    let path = Path::new("fuzz.ems");
    let file = match parse_ems(text, path) {
        Ok(f) => f,
        Err(e) => return Some(e.to_string()),
    };
    let back = parse_ems(&format_ems(&file.family), path).expect("a written .ems reads back");
    assert_eq!(back.family.wavelengths(), file.family.wavelengths());
    for (a, b) in back.family.values().iter().zip(file.family.values()) {
        assert!(
            a.to_bits() == b.to_bits() || (*a == 0.0 && *b == 0.0),
            "{b} came back as {a}"
        );
    }
    None
}

/// ENVI headers (decoded lossily, as `EnviHeader::read` does). A header accepted must survive the
/// writer: `to_text` then `parse` keeps the layout and the spectral lists (names may have `,{}`
/// replaced, so only their count is compared).
pub fn envi_header(data: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.hdr");
    let h = match EnviHeader::parse(&text, path) {
        Ok(h) => h,
        Err(e) => return Some(e.to_string()),
    };
    let _ = h.data_bytes();
    let _ = h.wavelengths_um();
    let back = EnviHeader::parse(&h.to_text(), path).expect("a written header reads back");
    assert_eq!(
        (back.samples, back.lines, back.bands, back.header_offset),
        (h.samples, h.lines, h.bands, h.header_offset)
    );
    assert_eq!(
        (back.data_type, back.interleave, back.byte_order),
        (h.data_type, h.interleave, h.byte_order)
    );
    assert_eq!(back.file_type, h.file_type);
    assert_eq!(back.wavelength_units, h.wavelength_units);
    assert_eq!(back.wavelength, h.wavelength);
    assert_eq!(back.fwhm, h.fwhm);
    let count = |v: &Option<Vec<String>>| v.as_ref().map(Vec::len);
    assert_eq!(count(&back.band_names), count(&h.band_names));
    assert_eq!(count(&back.spectra_names), count(&h.spectra_names));
    None
}

/// Write `header NUL data` as `fuzz.hdr` + `fuzz.<ext>` in one temporary folder per process (in
/// /dev/shm when there is one); the ENVI readers take paths. Returns (header, data) paths.
pub fn write_envi_pair(data: &[u8], ext: &str) -> (PathBuf, PathBuf) {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let shm = Path::new("/dev/shm");
        if shm.is_dir() {
            tempfile::tempdir_in(shm)
        } else {
            tempfile::tempdir()
        }
        .expect("temporary folder")
    });
    let (header, body) = split_at_nul(data).unwrap_or((data, &[]));
    let hdr = dir.path().join("fuzz.hdr");
    let dat = dir.path().join(format!("fuzz.{ext}"));
    std::fs::write(&hdr, header).expect("write header");
    std::fs::write(&dat, body).expect("write data");
    (hdr, dat)
}

/// ENVI spectral libraries: `header NUL data` → `read_sli`.
pub fn envi_sli(data: &[u8]) -> Option<String> {
    let (_, sli) = write_envi_pair(data, "sli");
    message(read_sli(&sli))
}

/// ENVI images: `header NUL data`, read both ways. When both readers accept the file they agree
/// on every value (`read_envi_image`: BIP f32; `read_envi_raster`: band-sequential native
/// samples, which alone refuses non-finite floats).
pub fn envi_image(data: &[u8]) -> Option<String> {
    let (hdr, img) = write_envi_pair(data, "img");
    let image = read_envi_image(&hdr);
    let raster = read_envi_raster(&img);
    match (image, raster) {
        (Ok(image), Ok(raster)) => {
            let h = &image.header;
            assert_eq!(
                (raster.width(), raster.height(), raster.bands()),
                (h.samples, h.lines, h.bands)
            );
            for l in 0..h.lines {
                for x in 0..h.samples {
                    for (k, &v) in image.pixel(l, x).iter().enumerate() {
                        let r = raster.value(k, x, l) as f32;
                        assert_eq!(r, v, "line {l} sample {x} band {k}");
                    }
                }
            }
            None
        }
        (Err(e), _) | (_, Err(e)) => Some(e.to_string()),
    }
}

/// PGM rasters.
pub fn raster_pgm(data: &[u8]) -> Option<String> {
    message(pgm::parse_pgm(data, Path::new("fuzz.pgm")))
}

/// PNG rasters.
pub fn raster_png(data: &[u8]) -> Option<String> {
    message(png::parse_png(data, Path::new("fuzz.png")))
}

/// TIFF rasters.
pub fn raster_tiff(data: &[u8]) -> Option<String> {
    message(tiff::parse_tiff(data, Path::new("fuzz.tif")))
}

/// The folder `scene_toml` loads every scene from (`fuzz/scene_assets/`, made by
/// `make_scene_assets.py`), found from the fuzz crate and from the main crate's tests alike.
pub fn scene_assets() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        [root.join("scene_assets"), root.join("fuzz/scene_assets")]
            .into_iter()
            .find(|d| d.is_dir())
            .expect("fuzz/scene_assets")
    })
}

/// Render-time work the `scene_toml` target skips: a scene may legitimately ask for hours of
/// rendering, which is not a fuzzing finding. Loading is always done, whatever the file claims.
const MAX_FUZZ_EXPANDED_VALUES: u64 = 1 << 20;
const MAX_FUZZ_RAY_BANDS: u64 = 1 << 20;

/// An error of the scene target must name the scene file or the file it refers to.
fn names_a_file(msg: &str) -> bool {
    msg.contains("fuzz.toml") || msg.contains("scene_assets")
}

/// Scene files, loaded as `scene_assets/fuzz.toml` through the whole loader
/// (`Scene::from_text`: TOML, every section, every referenced file, the BVH, the view check),
/// then the render's preparation (expansions, map loading, UV checks) and 4 × 4 traced pixels.
///
/// Checked: every refusal names a file (the scene or the file it refers to); a loaded scene's
/// pixels are finite (or the nodata value), carry a material label that exists and no more hits
/// than rays. Inputs with `/` or `\` are skipped, so that every path stays inside the asset
/// folder (no `/dev/zero`, no escapes spelling one).
pub fn scene_toml(data: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(data).ok()?;
    if text.contains(['/', '\\']) {
        return None;
    }
    let path = scene_assets().join("fuzz.toml");
    let refused = |e: mottle::Error| {
        let msg = e.to_string();
        assert!(names_a_file(&msg), "the message names no file: {msg}");
        Some(msg)
    };
    let scene = match Scene::from_text(text, &path) {
        Ok(s) => s,
        Err(e) => return refused(e),
    };
    let n_bands = scene.sensor.n_bands();
    let expanded: u64 = scene
        .materials
        .iter()
        .map(|m| m.expand.map_or(0, |e| e.count as u64) * n_bands as u64)
        .sum();
    if expanded > MAX_FUZZ_EXPANDED_VALUES {
        return None;
    }
    let shading = ShadingMaterials::prepare(&scene);
    let camera = &scene.camera;
    if camera.rays_per_pixel() as u64 * n_bands as u64 > MAX_FUZZ_RAY_BANDS {
        return None;
    }
    let shader = PixelShader::for_scene(&scene, &shading);
    let layout = shader.layout;
    let mut scratch = PixelScratch::default();
    let mut out = vec![0f32; layout.values_per_pixel()];
    let (w, h) = (camera.width(), camera.height());
    let nodata = scene.render.nodata as f32;
    for j in 0..4u32 {
        for i in 0..4u32 {
            let (col, row) = (i * (w - 1) / 3, j * (h - 1) / 3);
            shader.shade(&mut scratch, col, row, &mut out);
            let px = layout.pixel(&out);
            let spectra = px.reflectance.iter().chain(px.shaded.into_iter().flatten());
            for (k, v) in spectra.enumerate() {
                assert!(
                    v.is_finite() || v.to_bits() == nodata.to_bits(),
                    "pixel ({col}, {row}) band {k} is {v}"
                );
            }
            let labels = px.labels;
            assert!(labels.material as usize <= scene.materials.len());
            assert!(labels.hits <= camera.rays_per_pixel());
        }
    }
    None
}

/// OBJ meshes as the scene loader uses them (text decoded lossily, as a reader of arbitrary
/// bytes would see them): `parse_obj`, the mesh placed as one object (every `usemtl` group and
/// the faces without one on material 0), the BVH built, then rays whose closest hit by the BVH
/// must be the one a brute-force loop over every triangle finds: the same triangle, one at the
/// same `f32` distance, or one no farther in true (f64) distance (see below). The loop uses the
/// tracer's own `f32` triangle test in the tracer's own frame, so any difference is the BVH's: a
/// box culled wrongly, a triangle left out.
pub fn obj_mesh(data: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(data);
    let mesh = match parse_obj(&text, Path::new("fuzz.obj")) {
        Ok(m) => m,
        Err(e) => return Some(e.to_string()),
    };
    let groups = vec![0; mesh.groups.len()];
    let mut geometry = Geometry::new();
    if let Err(e) = geometry.add_object(
        "fuzz",
        ObjectKind::Mesh,
        &mesh,
        &Transform::new([0.0; 3], [0.0; 3], [1.0; 3]).expect("the identity"),
        &groups,
        Some(0),
    ) {
        return Some(e.to_string());
    }
    let tracer = match Tracer::new(geometry) {
        Ok(t) => t,
        Err(e) => return Some(e.to_string()),
    };
    for ray in probe_rays(&tracer) {
        let bvh = tracer.closest_hit(&ray).map(|h| h.triangle);
        let brute = brute_force_closest(&tracer, &ray);
        match (bvh, brute) {
            (None, None) => {}
            (Some(a), Some((b, tb))) if a == b || brute_t(&tracer, &ray, a) == Some(tb) => {}
            // The f32 test's distances carry round-off that grows with a triangle's depth
            // range: on a 4 km sliver seen from 8 km it was 4 units (the loop below then ranks
            // a surface first that is truly 1.25 units behind another), and on overlapping
            // coplanar slivers it ranks one point's hits either way. So the BVH's answer is
            // compared by true (f64-refined) distance: never farther than the loop's, to a
            // small fraction of the ray's length. A box culled wrongly would lose a whole
            // surface in front, far beyond that.
            (Some(a), Some((b, tb)))
                if refined_t(&tracer, &ray, a)
                    <= refined_t_at(&tracer, &ray, b, tb)
                        + NEAR_TIE
                            * (refined_t_at(&tracer, &ray, b, tb) + tracer.bounds().extent()) => {}
            (a, b) => panic!("ray {ray:?}: the BVH finds {a:?}, every triangle tested finds {b:?}"),
        }
    }
    None
}

/// Relative distance within which two hits count as the same surface point (far above f64
/// round-off, far below any surface a BVH fault could wrongly put in front).
const NEAR_TIE: f64 = 1e-5;

/// The f64 distance of the hit on triangle `t` (by the tracer's own f32 test, then refined).
fn refined_t(tracer: &Tracer, ray: &Ray, t: u32) -> f64 {
    let t32 = brute_t(tracer, ray, t).expect("the BVH's triangle is hit");
    refined_t_at(tracer, ray, t, t32)
}

fn refined_t_at(tracer: &Tracer, ray: &Ray, t: u32, t32: f32) -> f64 {
    Hit::refine(tracer.geometry(), ray, t, t32).t
}

/// Rays from outside the bounds towards the centroid of a few triangles (each ray hits
/// something) and towards the bounds' centre, from six axis directions and two diagonals.
fn probe_rays(tracer: &Tracer) -> Vec<Ray> {
    let g = tracer.geometry();
    let b = tracer.bounds();
    let reach = 2.0 * b.extent().max(1.0);
    let n = g.n_triangles() as u32;
    let mut targets = vec![b.centre()];
    for t in [0, n / 3, n / 2, n - 1] {
        let [p, q, r] = g.vertices(t);
        targets.push((p + q + r) / 3.0);
    }
    let dirs = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
        DVec3::new(1.0, 2.0, 3.0).normalize(),
        DVec3::new(-0.3, 0.1, -1.0).normalize(),
    ];
    let mut rays = Vec::new();
    for target in targets {
        for d in dirs {
            let origin = target + d * reach;
            let dir = target - origin;
            if origin.is_finite() && dir.is_finite() && dir.length_squared() > 0.0 {
                rays.push(Ray::new(origin, dir));
            }
        }
    }
    rays
}

/// The ray as the tracer tests it: origin in its `f32` frame, near-zero direction components
/// set to ±`f32::EPSILON` (as `Tracer` does before its traversal).
fn sheared(tracer: &Tracer, ray: &Ray) -> (ShearedRay, f32) {
    let origin = Vec3A::from((ray.origin - tracer.frame()).as_vec3());
    let direction = Vec3A::from(ray.direction.as_vec3().to_array().map(|c| {
        if c.abs() <= f32::EPSILON {
            f32::EPSILON.copysign(c)
        } else {
            c
        }
    }));
    (
        ShearedRay::new(origin, direction, ray.t_min as f32),
        ray.t_max as f32,
    )
}

/// The `f32` distance at which `ray` hits triangle `t`, by the tracer's test.
fn brute_t(tracer: &Tracer, ray: &Ray, t: u32) -> Option<f32> {
    let (s, t_max) = sheared(tracer, ray);
    let v = tracer
        .geometry()
        .vertices(t)
        .map(|p| Vec3A::from((p - tracer.frame()).as_vec3()));
    if (v[1] - v[0]).cross(v[2] - v[0]).length_squared() == 0.0 {
        return None; // left out of the BVH: zero area
    }
    let d = intersect(&s, &local_triangle(v), t_max);
    (d != f32::INFINITY).then_some(d)
}

/// The closest hit over every triangle (ties: the lowest index, the tracer's rule).
fn brute_force_closest(tracer: &Tracer, ray: &Ray) -> Option<(u32, f32)> {
    let mut best: Option<(u32, f32)> = None;
    for t in 0..tracer.geometry().n_triangles() as u32 {
        if let Some(d) = brute_t(tracer, ray, t)
            && best.is_none_or(|(_, bd)| d < bd)
        {
            best = Some((t, d));
        }
    }
    best
}
