//! The bad-input catalogue (`tests/bad_inputs/`, documented in `docs/errors.md`): every file there
//! is a small, deliberately broken input. Each CLI case runs the built `mottle` on one of them
//! and checks what a user would see:
//!
//! - the exit code (1 for bad input, 2 for a wrong call);
//! - exactly one `error:` line on stderr, naming the file (its name, or `names` when the problem
//!   is not a file) and containing every expected piece of the message; no panic;
//! - no file at all in the output folder afterwards (not even a temporary one).
//!
//! Map rasters (PNG, JPEG, WebP, PGM, TIFF, ENVI) are read by maps, DEMs and `mottle select`
//! through one reader, so their cases run it (`read_raster`) and check the message the CLI
//! prints.
//!
//! Adding a case: drop the file into `tests/bad_inputs/<format>/`, add one line to [`CLI_CASES`]
//! (or [`RASTER_CASES`]) and one row to the table in `docs/errors.md`;
//! [`every_catalogue_file_is_used_and_documented`] fails until all three agree.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use mottle::io::raster::{BandSelection, read_raster};

/// One run of the CLI on a catalogue file.
struct Case {
    /// The file under test, relative to `tests/bad_inputs/`.
    file: &'static str,
    /// Command line. `@x` is the catalogue file `x`; `%x` is the file `x` in a fresh, empty
    /// output folder (which must still be empty afterwards); `{}` is `file`.
    args: &'static [&'static str],
    /// Expected exit code: 1 bad input, 2 wrong call.
    code: i32,
    /// Pieces the error message must contain (besides the file name).
    expect: &'static [&'static str],
    /// What the message must name instead of the file's name (a flag, another file), if not it.
    names: Option<&'static str>,
}

const fn case(
    file: &'static str,
    args: &'static [&'static str],
    code: i32,
    expect: &'static [&'static str],
) -> Case {
    Case {
        file,
        args,
        code,
        expect,
        names: None,
    }
}

/// `mottle convert FILE -o OUT.csv`: the everyday call.
const CONVERT: &[&str] = &["convert", "{}", "-o", "%out.csv"];
/// `mottle render SCENE -o OUT`: the render folder `out` must not be created.
const RENDER: &[&str] = &["render", "{}", "-o", "%out"];

#[rustfmt::skip]
const CLI_CASES: &[Case] = &[
    // ---- CSV curve files
    case("csv/empty.csv", CONVERT, 1, &["the file is empty: expected a header row"]),
    case("csv/no_header.csv", CONVERT, 1, &["no_header.csv:1:", "starts with the number '0.4'", "expected a header row of names"]),
    case("csv/one_column.csv", CONVERT, 1, &["one_column.csv:1:", "the header has one column"]),
    case("csv/empty_name.csv", CONVERT, 1, &["empty_name.csv:1:", "column 3 has an empty name"]),
    case("csv/short_row.csv", CONVERT, 1, &["short_row.csv:3:", "row has 2 cells, but the header has 3"]),
    case("csv/not_a_number.csv", CONVERT, 1, &["not_a_number.csv:3:", "column 2 ('soil'): 'abc' is not a number"]),
    case("csv/empty_cell.csv", CONVERT, 1, &["empty_cell.csv:3:", "column 2 ('soil') is empty"]),
    case("csv/nan_value.csv", CONVERT, 1, &["nan_value.csv:3:", "is NaN: expected a finite number"]),
    case("csv/infinite_wavelength.csv", CONVERT, 1, &["infinite_wavelength.csv:3:", "column 1 (wavelength) is inf"]),
    case("csv/duplicate_wavelength.csv", CONVERT, 1, &["duplicate_wavelength.csv:4:", "wavelength 0.5 does not increase", "strictly increasing"]),
    case("csv/decreasing_after_comment.csv", CONVERT, 1, &["decreasing_after_comment.csv:6:", "wavelength 0.4 does not increase (previous row: 0.5)"]),
    case("csv/no_data_rows.csv", CONVERT, 1, &["no data rows after the header"]),
    case("csv/percent.csv", CONVERT, 1, &["reflectance reaches 20.1", "looks like percent", "--scale 0.01"]),
    case("csv/ambiguous_units.csv", CONVERT, 1, &["wavelengths from 50 to 150", "declare the unit"]),
    case("csv/negative_wavelength.csv", CONVERT, 1, &["wavelength #1 is -0.4: expected a finite positive number"]),
    case("csv/latin1_header.csv", CONVERT, 1, &["latin1_header.csv:1:", "byte 0xE9 at byte offset 19 is not valid UTF-8"]),
    case("csv/latin1_row.csv", CONVERT, 1, &["latin1_row.csv:3:", "byte 0xE9 at byte offset 38 is not valid UTF-8", "expected a UTF-8 text file"]),
    case("csv/missing.csv", CONVERT, 1, &["No such file or directory"]),
    Case { file: "csv/visible.csv", args: &["convert", "{}", "@csv/thermal.csv", "-o", "%out.csv"], code: 1,
        expect: &["no wavelength range in common", "0.4–0.6 µm", "8–9 µm"], names: Some("thermal.csv") },
    Case { file: "csv/visible.csv", args: &["convert", "{}", "-o", "%out.csv", "--scale", "0"], code: 2,
        expect: &["expected a finite positive factor"], names: Some("--scale 0") },
    Case { file: "csv/visible.csv", args: &["convert", "{}", "-o", "%out.csv", "--wavelengths", "@usgs/splib07a_Wavelengths_TEST_0.4-0.8_microns_5_ch.txt"], code: 2,
        expect: &["was given, but no input is a USGS splib07 ASCII record"], names: Some("splib07a_Wavelengths_TEST_0.4-0.8_microns_5_ch.txt") },
    // ---- extensions and the output path
    case("misc/spectrum.xyz", CONVERT, 2, &["unknown curve-file extension 'xyz'", "expected .csv, .sli, .ems or .txt"]),
    Case { file: "csv/visible.csv", args: &["convert", "{}", "-o", "%out.txt"], code: 2,
        expect: &["writing USGS ASCII is not supported"], names: Some("out.txt") },
    Case { file: "csv/visible.csv", args: &["convert", "{}", "-o", "%no/such/folder/out.csv"], code: 1,
        expect: &["does not exist"], names: Some("no/such/folder") },
    // ---- ENVI spectral libraries (.sli + .hdr)
    case("sli/no_header.sli", CONVERT, 1, &["no ENVI header found beside the data file", "no_header.hdr"]),
    case("sli/not_envi.sli", CONVERT, 1, &["not_envi.hdr:1:", "must start with the line 'ENVI'"]),
    case("sli/image_cube.sli", CONVERT, 1, &["image_cube.hdr", "'file type = ENVI Standard': expected 'ENVI Spectral Library'"]),
    case("sli/two_bands.sli", CONVERT, 1, &["two_bands.hdr", "'bands = 2': a spectral library has 1 band"]),
    case("sli/integer_type.sli", CONVERT, 1, &["integer_type.hdr", "'data type = 1': a spectral library must be 4 (f32) or 5 (f64)"]),
    case("sli/unknown_type.sli", CONVERT, 1, &["unknown_type.hdr:7:", "'data type = 9': expected 1, 2, 4, 5 or 12"]),
    case("sli/missing_samples.sli", CONVERT, 1, &["missing_samples.hdr", "required key 'samples' is missing"]),
    case("sli/negative_samples.sli", CONVERT, 1, &["negative_samples.hdr:2:", "'samples = -3': expected a non-negative integer"]),
    case("sli/no_wavelengths.sli", CONVERT, 1, &["no_wavelengths.hdr", "no 'wavelength' list"]),
    case("sli/wavelength_count.sli", CONVERT, 1, &["wavelength_count.hdr:11:", "'wavelength' has 2 values, but the header declares 3"]),
    case("sli/names_count.sli", CONVERT, 1, &["names_count.hdr:12:", "'spectra names' has 1 names, but the header declares 2"]),
    case("sli/truncated_data.sli", CONVERT, 1, &["truncated_data.hdr", "= 24 bytes, but the data file", "truncated_data.sli has 20 bytes"]),
    case("sli/huge_claim.sli", CONVERT, 1, &["huge_claim.hdr", "3 samples × 1000000000000000 lines", "= 12000000000000000 bytes", "has 24 bytes"]),
    case("sli/unclosed_brace.sli", CONVERT, 1, &["unclosed_brace.hdr:12:", "the value of 'wavelength' opens '{' but never closes it"]),
    case("sli/brace_swallows_keys.sli", CONVERT, 1, &["brace_swallows_keys.hdr:9:", "the value of 'description' opens '{' on line 9 but line 10 sets 'byte order' before any '}'"]),
    case("sli/nan_value.sli", CONVERT, 1, &["nan_value.sli", "curve 'soil' has a non-finite value (NaN) at 0.6 µm"]),
    case("sli/decreasing_wavelengths.sli", CONVERT, 1, &["decreasing_wavelengths.hdr", "wavelength #3 (0.5) is not greater than wavelength #2 (0.6)"]),
    case("sli/bad_units.sli", CONVERT, 1, &["bad_units.hdr:10:", "'wavelength units = Furlongs': expected Micrometers or Nanometers"]),
    case("sli/bad_byte_order.sli", CONVERT, 1, &["bad_byte_order.hdr:9:", "'byte order = 2': expected 0 or 1"]),
    case("sli/bad_interleave.sli", CONVERT, 1, &["bad_interleave.hdr:8:", "'interleave = zigzag': expected bsq, bil or bip"]),
    case("sli/bad_scale_factor.sli", CONVERT, 1, &["bad_scale_factor.hdr", "'reflectance scale factor = 0': expected a finite positive number"]),
    case("sli/no_equals.sli", CONVERT, 1, &["no_equals.hdr:13:", "expected 'key = value', found 'this line has no equals sign'"]),
    case("sli/bad_wavelength_number.sli", CONVERT, 1, &["bad_wavelength_number.hdr:11:", "'wavelength': '0.5x' is not a finite number"]),
    case("sli/zero_lines.sli", CONVERT, 1, &["zero_lines.hdr", "declares 3 samples × 0 lines × 1 bands: expected at least 1 of each"]),
    case("sli/percent_values.sli", CONVERT, 1, &["percent_values.sli", "looks like percent", "--scale 0.01"]),
    // ---- DIRSIG .ems emissivity files
    case("ems/empty.ems", CONVERT, 1, &["the file is empty: expected a curve count"]),
    case("ems/bad_count.ems", CONVERT, 1, &["bad_count.ems:1:", "'two' is not a curve count"]),
    case("ems/few_weights.ems", CONVERT, 1, &["the file ends after 10 of the 91 angular weights"]),
    case("ems/bad_weight.ems", CONVERT, 1, &["bad_weight.ems:42:", "'heavy' is not an angular weight", "this is number 41"]),
    case("ems/count_mismatch.ems", CONVERT, 1, &["count_mismatch.ems:1:", "the curve count says 2 curves, but the file holds 1"]),
    case("ems/no_curve.ems", CONVERT, 1, &["no curve follows the 91 angular weights"]),
    case("ems/bad_emissivity.ems", CONVERT, 1, &["bad_emissivity.ems:95:", "emissivity 'high' is not a number"]),
    case("ems/decreasing_wavelength.ems", CONVERT, 1, &["decreasing_wavelength.ems:95:", "wavelength 0.4 does not follow 0.5", "strictly increasing within a curve"]),
    case("ems/increasing_wavenumber.ems", CONVERT, 1, &["increasing_wavenumber.ems:95:", "wavenumber 450 does not follow 350", "strictly decreasing"]),
    case("ems/grids_differ.ems", CONVERT, 1, &["grids_differ.ems:98:", "curve 1 has 0.6 where curve 0 has 0.5", "share one grid"]),
    case("ems/row_outside_curve.ems", CONVERT, 1, &["row_outside_curve.ems:93:", "data row '0.4 0.9' is outside a curve"]),
    case("ems/three_values.ems", CONVERT, 1, &["three_values.ems:94:", "'0.4 0.9 0.1' has more than two values"]),
    case("ems/empty_curve.ems", CONVERT, 1, &["empty_curve.ems:93:", "curve 0 has no data rows before line 94"]),
    case("ems/mixed_layouts.ems", CONVERT, 1, &["mixed_layouts.ems:95:", "unexpected line '1'", "expected CURVE_BEGIN, CURVE_END"]),
    case("ems/emissivity_above_one.ems", CONVERT, 1, &["emissivity_above_one.ems:95:", "emissivity 1.2 > 1 on line 95: expected 0 ≤ ε ≤ 1"]),
    case("ems/negative_wavelength.ems", CONVERT, 1, &["negative_wavelength.ems:94:", "'-0.4' is not a wavelength in µm: expected a positive number"]),
    // ---- USGS splib07 ASCII (usgs/ holds wavelength files of 5 and 4 channels)
    case("usgs/no_title.txt", CONVERT, 1, &["no_title.txt:1:", "'0.1' is not a USGS title line"]),
    case("usgs/bad_value.txt", CONVERT, 1, &["bad_value.txt:4:", "'abc' is not a finite number"]),
    case("usgs/no_values.txt", CONVERT, 1, &["no values after the title line"]),
    case("usgs/empty.txt", CONVERT, 1, &["the file is empty"]),
    case("usgs/three_values.txt", CONVERT, 1, &["has 3 values, but no wavelength file with 3 values was found", "(5 values)", "(4 values)", "--wavelengths"]),
    case("usgs/all_deleted.txt", CONVERT, 1, &["every channel is deleted (−1.23e34)"]),
    Case { file: "usgs/disordered_grid.txt", args: CONVERT, code: 1,
        expect: &[":4:", "wavelength 0.5 does not increase (previous: 0.6)"], names: Some("splib07a_Wavelengths_TEST_disorder_microns_4_ch.txt") },
    case("usgs/good_five.txt", &["convert", "{}", "-o", "%out.csv", "--wavelengths", "@usgs/splib07a_Wavelengths_TEST_disorder_microns_4_ch.txt"], 1,
        &["good_five.txt has 5 values, but the wavelength file", "has 4"]),
    case("usgs/splib07a_Wavelengths_TEST_0.4-0.8_microns_5_ch.txt", CONVERT, 2, &["is a USGS wavelength file, not a spectrum", "--wavelengths"]),
    case("usgs_lonely/record_without_wavelengths.txt", CONVERT, 1, &["no wavelength file with 2 values was found", "no file there has 'Wavelengths' in its name"]),
    // usgs_broken/ also holds a good 5-channel wavelength file: a malformed one no longer stops
    // the search for others, but here it is the one named for the record's 3 channels.
    case("usgs_broken/three_channels.txt", CONVERT, 1, &["has 3 values; the wavelength file", "splib07a_Wavelengths_TEST_broken_3_ch.txt (named for 3 channels) cannot be read", ":3: 'zero point five' is not a finite number"]),
    // ---- scene files (`mottle render`; scene_assets/ holds the files they refer to)
    case("scene/syntax_error.toml", RENDER, 1, &["syntax_error.toml:10:", "extra `=`"]),
    case("scene/unknown_key.toml", RENDER, 1, &["unknown_key.toml:10:", "unknown field `widht`", "expected one of `kind`, `width`"]),
    case("scene/wrong_type.toml", RENDER, 1, &["wrong_type.toml:10:", "invalid type: string \"four\", expected u32"]),
    case("scene/missing_width.toml", RENDER, 1, &["missing_width.toml:6:", "missing field `width`"]),
    case("scene/missing_curve_file.toml", RENDER, 1, &["missing_curve_file.toml:15:", "curve file of material 'soil' '../scene_assets/no_such_soil.csv' not found", "paths are relative to the scene file"]),
    case("scene/undefined_material.toml", RENDER, 1, &["undefined_material.toml:20:", "refers to material 'sand', which no [[material]] defines (defined: 'soil')"]),
    case("scene/map_band_count.toml", RENDER, 1, &["material map 'classes'", "mix.png has 3 bands: this map reads one, so set band = k"]),
    case("scene/dc_outside_bit_depth.toml", RENDER, 1, &["material map 'classes'", "LUT entry dc = 300 is outside the 8-bit range 0–255"]),
    case("scene/gsd_zero.toml", RENDER, 1, &["gsd_zero.toml:6:", "[camera]: camera gsd 0 × 0: expected finite positive lengths"]),
    case("scene/uv_map_without_vt.toml", RENDER, 1, &["object 'pole' has no texture coordinates (OBJ vt)", "uses the UV-projected map 'skin'"]),
    case("scene/map_cycle.toml", RENDER, 1, &["maps form a cycle: 'soil' (map 'forth') → 'grass' (map 'back') → 'soil' again"]),
    case("scene/band_outside_curves.toml", RENDER, 1, &["band_outside_curves.toml:15:", "sand.csv: cannot resample curves defined on 0.4–2.45 µm", "onto 0.25–0.85 µm", "extrapolate"]),
    case("scene/absurd_size.toml", RENDER, 1, &["absurd_size.toml:6:", "camera size 1000000×1000000 = 1000000000000 pixels: expected at most 268435456"]),
    case("scene/expand_too_many.toml", RENDER, 1, &["expand_too_many.toml:13:", "expand = 4000000000: expected at most 65535 curves"]),
    case("scene/too_many_threads.toml", RENDER, 1, &["too_many_threads.toml:22:", "[render] threads = 100000: expected 0 (one per core) to 1024"]),
    case("scene/no_objects.toml", RENDER, 1, &["no_objects.toml: the scene has no triangles: add an [[object]]"]),
    case("scene/latin1_comment.toml", RENDER, 1, &["latin1_comment.toml:13:", "byte 0xE9 at byte offset 138 is not valid UTF-8"]),
    case("scene/noise_snr_zero.toml", RENDER, 1, &["noise_snr_zero.toml:5:", "[sensor] noise: snr = 0: expected a finite signal-to-noise ratio > 0"]),
    case("scene/noise_nedl_negative.toml", RENDER, 1, &["noise_nedl_negative.toml:5:", "nedl = -0.1: expected a finite noise-equivalent value ≥ 0"]),
    Case { file: "scene/noise_table_short.toml", args: RENDER, code: 1,
        expect: &["the noise table covers 0.5–0.7 µm but the sensor bands span 0.45–0.85 µm"], names: Some("noise_short.csv") },
    case("scene/psf_wider_than_image.toml", RENDER, 1, &["psf_wider_than_image.toml:5:", "spans 137×137 pixels, wider than the 4×4 image"]),
    case("scene/temperature_negative.toml", RENDER, 1, &["temperature_negative.toml:16:", "temperature = -5 K: expected a finite temperature above 0 K"]),
    case("scene/temperature_units.toml", RENDER, 1, &["temperature_units.toml:16:", "temperature \"27F\": expected kelvin (300.0) or a string such as \"300K\" or \"27C\""]),
    case("scene/date_out_of_range.toml", RENDER, 1, &["date_out_of_range.toml:23:", "the year 1850 is outside 1900–2100"]),
    case("scene/atmosphere_short.toml", RENDER, 1, &["atmosphere_short.toml:22:", "covers 0.5–0.7 µm, but the sensor bands need 0.45–0.85 µm"]),
    Case { file: "scene/obj_face_out_of_range.toml", args: RENDER, code: 1,
        expect: &[":5: face references vertex 4, but 3 vertex(s) are defined so far"], names: Some("face_out_of_range.obj") },
    case("scene/obj_far_vertex.toml", RENDER, 1, &["obj_far_vertex.toml: the scene spans x 0…1, y -2e209…0", "every vertex must lie within 1e15 of it"]),
    Case { file: "scene/obj_bad_vertex.toml", args: RENDER, code: 1,
        expect: &[":4: 'one' in a 'v' statement is not a finite number"], names: Some("bad_vertex.obj") },
];

/// A map raster read through `read_raster`, the reader behind maps, DEMs and `mottle select`.
struct RasterCase {
    file: &'static str,
    expect: &'static [&'static str],
}

#[rustfmt::skip]
const RASTER_CASES: &[RasterCase] = &[
    RasterCase { file: "rasters/not_png.png", expect: &["not a readable PNG"] },
    RasterCase { file: "rasters/truncated.png", expect: &["PNG data is corrupt"] },
    RasterCase { file: "rasters/huge_claim.png", expect: &["PNG declares 30000×30000 pixels (7200030000 bytes of image data)", "more than the 68-byte file can hold"] },
    RasterCase { file: "rasters/bad_magic.pgm", expect: &["bad_magic.pgm:1:", "expected the magic number P2 (ASCII) or P5 (binary)"] },
    RasterCase { file: "rasters/truncated.pgm", expect: &["PGM 16×16 (maxval 255) is truncated", "256 bytes of pixel data are needed, the file has 100"] },
    RasterCase { file: "rasters/above_maxval.pgm", expect: &["above_maxval.pgm:6:", "is 101, above the maxval 100"] },
    RasterCase { file: "rasters/huge_claim.pgm", expect: &["truncated", "1000000000000 bytes of pixel data are needed"] },
    RasterCase { file: "rasters/not_tiff.tif", expect: &["not a readable TIFF"] },
    RasterCase { file: "rasters/truncated.tif", expect: &["truncated"] },
    RasterCase { file: "rasters/huge_tag_count.tif", expect: &["TIFF tag 273 claims 4194304 values of 4 bytes at byte 8", "but the file has 138 bytes"] },
    RasterCase { file: "rasters/int32.tif", expect: &["signed integer samples of 32 bits", "are not supported"] },
    RasterCase { file: "rasters/nan_float.tif", expect: &["pixel (col 1, row 1) of band 1 is NaN: expected a finite value"] },
    RasterCase { file: "rasters/cube_short.hdr", expect: &["= 96 bytes, but the data file", "cube_short.img has 92 bytes"] },
    RasterCase { file: "rasters/unknown_format.bmp", expect: &["not an image mottle reads", "JPEG (.jpg, .jpeg), WebP (.webp)", "ENVI (the .hdr header, or a data file with its .hdr beside it)"] },
    RasterCase { file: "rasters/not_jpeg.jpg", expect: &["not a readable JPEG file"] },
    RasterCase { file: "rasters/not_webp.webp", expect: &["not a readable WebP file"] },
];

fn catalogue() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs")
}

fn file_name(p: &str) -> &str {
    p.rsplit('/').next().unwrap_or(p)
}

/// Run one CLI case; returns a description of what went wrong, if anything.
fn run_cli_case(c: &Case) -> Option<String> {
    let out_dir = tempfile::tempdir().unwrap();
    let input = catalogue().join(c.file);
    let args: Vec<PathBuf> = c
        .args
        .iter()
        .map(|a| match *a {
            "{}" => input.clone(),
            a if a.starts_with('@') => catalogue().join(&a[1..]),
            a if a.starts_with('%') => out_dir.path().join(&a[1..]),
            a => PathBuf::from(a),
        })
        .collect();
    let o = Command::new(env!("CARGO_BIN_EXE_mottle"))
        .args(&args)
        .output()
        .expect("run mottle");
    let err = String::from_utf8_lossy(&o.stderr);
    if std::env::var_os("MOTTLE_CATALOGUE_ROWS").is_some() {
        print_row(c, o.status.code(), &err, out_dir.path());
    }
    let mut problems = Vec::new();
    if o.status.code() != Some(c.code) {
        problems.push(format!(
            "exit code {:?}, expected {}",
            o.status.code(),
            c.code
        ));
    }
    let error_lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    if error_lines.len() != 1 {
        problems.push(format!("{} 'error:' lines, expected 1", error_lines.len()));
    }
    if err.contains("panicked") {
        problems.push("panicked".into());
    }
    // The file is named by its own name or, for an ENVI data file, its header's.
    let own = file_name(c.file);
    let header = own.strip_suffix(".sli").map(|stem| format!("{stem}.hdr"));
    let named = match c.names {
        Some(n) => err.contains(n),
        None => err.contains(own) || header.is_some_and(|h| err.contains(&h)),
    };
    if !named {
        problems.push(format!("stderr names neither {own:?} nor its header"));
    }
    for want in c.expect {
        if !err.contains(want) {
            problems.push(format!("stderr lacks {want:?}"));
        }
    }
    let left: Vec<_> = fs::read_dir(out_dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    if !left.is_empty() {
        problems.push(format!("left behind {left:?}"));
    }
    (!problems.is_empty()).then(|| {
        format!(
            "{} {:?}: {}\n    stderr: {}",
            c.file,
            c.args,
            problems.join("; "),
            err.trim()
        )
    })
}

/// With `MOTTLE_CATALOGUE_ROWS=1` (and `--nocapture`), each case prints its row of the table in
/// `docs/errors.md`: input, command, exit code, message (paths shortened to the catalogue's).
fn print_row(c: &Case, code: Option<i32>, err: &str, out_dir: &Path) {
    let root = format!("{}/", catalogue().display());
    let msg = err
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect::<Vec<_>>()
        .join(" ")
        .replace(&root, "")
        .replace(root.trim_end_matches('/'), "tests/bad_inputs")
        .replace(&format!("{}/", out_dir.display()), "OUT/")
        .replace('|', "\\|");
    let args: Vec<String> = c
        .args
        .iter()
        .map(|a| match *a {
            "{}" => "IN".to_string(),
            a => a.replace('%', "OUT/").replace('@', ""),
        })
        .collect();
    println!(
        "| `{}` | `mottle {}` | {} | {} |",
        c.file,
        args.join(" "),
        code.unwrap_or(-1),
        msg.trim_start_matches("error: ")
    );
}

#[test]
fn every_cli_case_fails_cleanly_with_its_message() {
    assert!(CLI_CASES.len() >= 40, "{} cases", CLI_CASES.len());
    let failures: Vec<String> = CLI_CASES.iter().filter_map(run_cli_case).collect();
    assert!(
        failures.is_empty(),
        "{} of {} catalogue cases failed:\n{}",
        failures.len(),
        CLI_CASES.len(),
        failures.join("\n")
    );
}

#[test]
fn every_raster_case_is_refused_with_its_message() {
    let mut failures = Vec::new();
    for c in RASTER_CASES {
        let path = catalogue().join(c.file);
        let msg = match std::panic::catch_unwind(|| read_raster(&path, BandSelection::Single)) {
            Ok(Ok(_)) => {
                failures.push(format!("{}: was read without error", c.file));
                continue;
            }
            Ok(Err(e)) => e.to_string(),
            Err(_) => {
                failures.push(format!("{}: panicked", c.file));
                continue;
            }
        };
        if std::env::var_os("MOTTLE_CATALOGUE_ROWS").is_some() {
            let root = format!("{}/", catalogue().display());
            println!("| `{}` | {} |", c.file, msg.replace(&root, ""));
        }
        let name = file_name(c.file);
        let missing: Vec<&&str> = std::iter::once(&name)
            .chain(c.expect)
            .filter(|w| !msg.contains(**w))
            .collect();
        if !missing.is_empty() {
            failures.push(format!("{}: message lacks {missing:?}\n    {msg}", c.file));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The catalogue folder, the case tables and `docs/errors.md` must agree: every file is the
/// subject (or an argument) of some case, every case's file exists (except the one deliberately
/// missing), and every subject has its row in the documentation's tables.
#[test]
fn every_catalogue_file_is_used_and_documented() {
    let root = catalogue();
    let mut on_disk = BTreeSet::new();
    for dir in fs::read_dir(&root).unwrap() {
        let dir = dir.unwrap().path();
        for f in fs::read_dir(&dir).unwrap() {
            let f = f.unwrap().path();
            let rel = f
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            on_disk.insert(rel);
        }
    }
    let mut used = BTreeSet::new();
    for c in CLI_CASES {
        used.insert(c.file.to_string());
        for a in c.args.iter().filter(|a| a.starts_with('@')) {
            used.insert(a[1..].to_string());
        }
    }
    used.extend(RASTER_CASES.iter().map(|c| c.file.to_string()));
    // A data file read through its header (or the header of a data file) is used with it.
    let partner = |f: &str| -> Vec<String> {
        let (stem, _) = f.rsplit_once('.').unwrap_or((f, ""));
        ["hdr", "sli", "img"]
            .iter()
            .map(|e| format!("{stem}.{e}"))
            .collect()
    };
    let unused: Vec<&String> = on_disk
        .iter()
        .filter(|f| !used.contains(*f) && !partner(f).iter().any(|p| used.contains(p)))
        .filter(|f| !f.contains("Wavelengths")) // found by the USGS reader itself
        .filter(|f| !f.starts_with("scene_assets/")) // named by the scene files
        .collect();
    assert!(
        unused.is_empty(),
        "catalogue files no case uses: {unused:?}"
    );
    let missing: Vec<&String> = used
        .iter()
        .filter(|f| !on_disk.contains(*f) && f.as_str() != "csv/missing.csv")
        .collect();
    assert!(missing.is_empty(), "cases name absent files: {missing:?}");

    let docs = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/errors.md"))
        .expect("docs/errors.md");
    let subjects = CLI_CASES
        .iter()
        .map(|c| c.file)
        .chain(RASTER_CASES.iter().map(|c| c.file));
    let undocumented: BTreeSet<&str> = subjects
        .filter(|f| !docs.contains(&format!("| `{f}` |")))
        .collect();
    assert!(
        undocumented.is_empty(),
        "catalogue files missing from the table in docs/errors.md: {undocumented:?}"
    );
}
