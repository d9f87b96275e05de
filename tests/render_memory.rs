//! Bounded memory: a render whose reflectance cube is 3.36 GB succeeds under a
//! 512 MiB address-space limit (`ulimit -v`, 6.25× below the cube), writing every byte (and as
//! many of the radiance cube, `[radiometry]` with emission, beside it); and
//! every kind of file a scene loads fails at once, with a message naming it, when its header
//! declares about 10¹² samples (under a 256 MiB limit: nothing is allocated from the claim).
//! The sensor stage (PSF and noise) streams under the same limit.

use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// 4096 × 4096 pixels × 50 bands float32 = 3.36 GB (about 30–50 s on the 2-core VM, most of it
/// writing; 8192² would take 4× that).
const SIDE: usize = 4096;
const BANDS: usize = 50;
const LIMIT_KIB: u64 = 512 * 1024;

fn scene(side: usize) -> String {
    format!(
        "[sensor]\nstart = 0.40\nstop = 0.89\nstep = 0.01\nfwhm = 0.012\n\n\
         [camera]\nkind = \"orthographic\"\ncentre = [0.0, 0.0]\ngsd = {gsd}\nwidth = {side}\nheight = {side}\n\n\
         [render]\nrays_per_pixel = 1\n\n\
         [radiometry]\n\n\
         [[material]]\nname = \"ground\"\ncurves = \"ground.csv\"\ntemperature = 2000.0\n\n\
         [[object]]\nkind = \"plane\"\nsize = [100.0, 100.0]\nmaterial = \"ground\"\n",
        gsd = 40.96 / side as f64
    )
}

/// `mottle ARGS` with the address space limited to `limit_kib`.
fn mottle_limited(limit_kib: u64, args: &[&Path]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {limit_kib} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_mottle"))
        .args(args)
        .output()
        .unwrap()
}

/// The `BANDS` values of pixel (x, y) of a `side`-wide BIL float32 cube.
fn pixel(file: &mut std::fs::File, side: usize, x: usize, y: usize) -> Vec<f32> {
    (0..BANDS)
        .map(|b| {
            let offset = (((y * BANDS + b) * side + x) * 4) as u64;
            file.seek(SeekFrom::Start(offset)).unwrap();
            let mut v = [0u8; 4];
            file.read_exact(&mut v).unwrap();
            f32::from_le_bytes(v)
        })
        .collect()
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    // On disk under target/ (not /dev/shm, which is RAM).
    let root = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let mut csv = String::from("wavelength_um,sloped\n");
    for i in 36..100 {
        let w = i as f64 / 100.0;
        csv.push_str(&format!("{w:.2},{:.4}\n", 0.1 + 0.5 * (w - 0.36)));
    }
    std::fs::write(root.path().join("ground.csv"), csv).unwrap();
    let p = root.path().to_path_buf();
    (root, p)
}

#[test]
fn a_cube_far_larger_than_the_memory_limit_is_written_in_full() {
    let (_root, dir) = setup();
    // A small reference render, unlimited: every pixel of this scene is the same curve.
    std::fs::write(dir.join("small.toml"), scene(64)).unwrap();
    let out = mottle_limited(
        16 << 30,
        &[
            Path::new("render"),
            &dir.join("small.toml"),
            Path::new("-o"),
            &dir.join("small"),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut small = std::fs::File::open(dir.join("small/reflectance.bil")).unwrap();
    let reference = pixel(&mut small, 64, 0, 0);
    assert!((reference[0] - 0.12).abs() < 0.01, "{reference:?}");
    // No sun: the radiance is the emission of a 2000 K surface (positive in every band).
    let mut small_radiance = std::fs::File::open(dir.join("small/radiance.bil")).unwrap();
    let reference_radiance = pixel(&mut small_radiance, 64, 0, 0);
    assert!(
        reference_radiance.iter().all(|&l| l > 0.0),
        "{reference_radiance:?}"
    );

    std::fs::write(dir.join("big.toml"), scene(SIDE)).unwrap();
    let big = dir.join("big");
    let out = mottle_limited(
        LIMIT_KIB,
        &[
            Path::new("render"),
            &dir.join("big.toml"),
            Path::new("-o"),
            &big,
            Path::new("--threads"),
            Path::new("2"),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let size = |name: &str| std::fs::metadata(big.join(name)).unwrap().len();
    let cube_bytes = (SIDE * SIDE * BANDS * 4) as u64;
    assert_eq!(size("reflectance.bil"), cube_bytes);
    assert_eq!(size("radiance.bil"), cube_bytes);
    assert!(
        cube_bytes > 6 * LIMIT_KIB * 1024,
        "the cube must dwarf the limit"
    );
    assert_eq!(size("mask.img"), (SIDE * SIDE) as u64);
    assert_eq!(size("curve-index.img"), (SIDE * SIDE * 2) as u64);
    // The truth streams like the cube: one material and `none` (float32), the object ids.
    assert_eq!(size("abundance.bil"), (SIDE * SIDE * 2 * 4) as u64);
    assert_eq!(size("object-id.img"), (SIDE * SIDE * 2) as u64);
    let mut cube = std::fs::File::open(big.join("reflectance.bil")).unwrap();
    for (x, y) in [
        (0, 0),
        (SIDE - 1, 0),
        (1234, 2345),
        (0, SIDE - 1),
        (SIDE - 1, SIDE - 1),
    ] {
        assert_eq!(pixel(&mut cube, SIDE, x, y), reference, "pixel ({x}, {y})");
    }
    let mut radiance = std::fs::File::open(big.join("radiance.bil")).unwrap();
    for (x, y) in [(0, 0), (SIDE - 1, SIDE - 1), (1234, 2345)] {
        let got = pixel(&mut radiance, SIDE, x, y);
        assert_eq!(got, reference_radiance, "radiance pixel ({x}, {y})");
    }
    // The preview is decimated to at most 2048 pixels a side.
    let png = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(big.join("preview.png")).unwrap(),
    ))
    .read_info()
    .unwrap();
    assert_eq!((png.info().width, png.info().height), (2048, 2048));
}

#[test]
fn the_sensor_stage_streams_too_psf_and_noise_on() {
    // 4096 × 2048 × 50 bands: the sensed and the ideal cube 1.68 GB each, 6.4× the limit
    // together; the PSF's ring of rows and the noise add nothing that grows with the image.
    let (_root, dir) = setup();
    let (w, h) = (SIDE, SIDE / 2);
    let text = scene(SIDE)
        .replace(
            "fwhm = 0.012\n",
            "fwhm = 0.012\npsf = { fwhm = 2.0 }\nnoise = { nedl = 0.001 }\n",
        )
        .replace(&format!("height = {SIDE}"), &format!("height = {h}"))
        + "[output]\nproducts = [\"reflectance\"]\n";
    std::fs::write(dir.join("small.toml"), scene(64)).unwrap();
    std::fs::write(dir.join("sensed.toml"), text).unwrap();
    let run = |name: &str, limit: u64| {
        let out = mottle_limited(
            limit,
            &[
                Path::new("render"),
                &dir.join(format!("{name}.toml")),
                Path::new("-o"),
                &dir.join(name),
                Path::new("--threads"),
                Path::new("2"),
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run("small", 16 << 30);
    let mut small = std::fs::File::open(dir.join("small/reflectance.bil")).unwrap();
    let reference = pixel(&mut small, 64, 0, 0);
    run("sensed", LIMIT_KIB);
    let out = dir.join("sensed");
    let cube_bytes = (w * h * BANDS * 4) as u64;
    for name in ["reflectance.bil", "reflectance-ideal.bil"] {
        assert_eq!(std::fs::metadata(out.join(name)).unwrap().len(), cube_bytes);
    }
    assert!(2 * cube_bytes > 6 * LIMIT_KIB * 1024);
    let mut ideal = std::fs::File::open(out.join("reflectance-ideal.bil")).unwrap();
    let mut sensed = std::fs::File::open(out.join("reflectance.bil")).unwrap();
    for (x, y) in [(0, 0), (w - 1, 0), (1234, 1345), (0, h - 1), (w - 1, h - 1)] {
        assert_eq!(pixel(&mut ideal, SIDE, x, y), reference, "pixel ({x}, {y})");
        // A flat field blurred is the same field; the noise (σ 0.001) stays within 6σ.
        let s = pixel(&mut sensed, SIDE, x, y);
        assert_ne!(s, reference, "pixel ({x}, {y}) has noise");
        for (a, b) in s.iter().zip(&reference) {
            assert!((a - b).abs() < 0.006, "pixel ({x}, {y}): {a} vs {b}");
        }
    }
}

/// A scene that loads `file` (copied from tests/bad_inputs) as `role`.
fn claim_scene(role: &str, file: &str) -> String {
    let base = "[sensor]\nstart = 0.40\nstop = 0.89\nstep = 0.01\n\n\
                [camera]\nkind = \"orthographic\"\ncentre = [0.0, 0.0]\ngsd = 1.0\nwidth = 8\nheight = 8\n\n";
    let ground = |curves: &str, maps: &str| {
        format!("[[material]]\nname = \"ground\"\ncurves = \"{curves}\"\n{maps}\n")
    };
    let plane = "[[object]]\nkind = \"plane\"\nsize = [100.0, 100.0]\nmaterial = \"ground\"\n";
    match role {
        "curves" => format!("{base}{}{plane}", ground(file, "")),
        "dem" => format!(
            "{base}{}[[object]]\nkind = \"heightfield\"\ndem = \"{file}\"\ncell_size = 1.0\nmaterial = \"ground\"\n",
            ground("ground.csv", "")
        ),
        "map" => format!(
            "{base}{}[[map]]\nname = \"m\"\ntype = \"material\"\nimage = \"{file}\"\n\
             projector = {{ type = \"drape\", insert = [-4.0, 4.0], gsd = 1.0 }}\n\
             lut = [{{ dc = 0, material = \"ground\" }}]\n{plane}",
            ground("ground.csv", "maps = [\"m\"]")
        ),
        _ => unreachable!(),
    }
}

#[test]
fn inputs_declaring_a_trillion_samples_fail_at_once_naming_the_file() {
    let (_root, dir) = setup();
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs");
    for f in [
        "rasters/huge_claim.png",
        "rasters/huge_claim.pgm",
        "sli/huge_claim.sli",
        "sli/huge_claim.hdr",
    ] {
        std::fs::copy(bad.join(f), dir.join(Path::new(f).file_name().unwrap())).unwrap();
    }
    // An ENVI image declaring 10⁶ × 10⁶ one-byte samples, with 16 bytes of data.
    std::fs::write(
        dir.join("huge_envi.hdr"),
        "ENVI\nsamples = 1000000\nlines = 1000000\nbands = 1\ndata type = 1\ninterleave = bsq\n",
    )
    .unwrap();
    std::fs::write(dir.join("huge_envi.img"), [0u8; 16]).unwrap();
    let cases = [
        ("curves", "huge_claim.sli", "huge_claim.hdr"),
        ("dem", "huge_claim.pgm", "huge_claim.pgm"),
        ("dem", "huge_envi.img", "huge_envi"),
        ("map", "huge_claim.png", "huge_claim.png"),
        ("map", "huge_claim.pgm", "huge_claim.pgm"),
        ("map", "huge_envi.img", "huge_envi"),
    ];
    for (role, file, named) in cases {
        let scene = dir.join("claim.toml");
        std::fs::write(&scene, claim_scene(role, file)).unwrap();
        let out = mottle_limited(
            256 * 1024,
            &[
                Path::new("render"),
                &scene,
                Path::new("-o"),
                &dir.join("out"),
            ],
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{role} {file}: {err}");
        assert!(err.contains(named), "{role} {file}: {err}");
        assert_eq!(err.matches("error:").count(), 1, "{role} {file}: {err}");
        assert!(!err.contains("memory allocation"), "{role} {file}: {err}");
        assert!(
            !dir.join("out").exists(),
            "{role} {file}: an output folder was made"
        );
    }
}
