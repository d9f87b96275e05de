//! `mottle view`: the server started in-process on port 0 over a hand-made folder whose every
//! value is known, and the CLI started as a child process.
//!
//! The folder holds cubes in all three interleaves, three data types and both byte orders,
//! written byte by byte here (not by mottle's writer), so the expected values are independent
//! of the code under test:
//! - `reflectance` (f32 BIL, little endian, µm): value `band·100 + row·10 + col + 0.25`;
//! - `radiance` (f64 BIP, big endian, nm): value `1000 − (band + 1)·(row·5 + col)`;
//! - `truth` (u16 BSQ, big endian, 2 named bands, no wavelengths: a label product): band 0 =
//!   `row·5 + col`, band 1 = `1000 − row·5 − col`;
//! - `small` (1×1, another size): skipped;
//! - `material.png` (8-bit gray): value `(row + col) % 3`, with `materials.json`.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;

use mottle::view::stretch::Stretch;
use mottle::view::{SceneFolder, ViewServer};

const W: usize = 5;
const H: usize = 3;

fn refl(b: usize, r: usize, c: usize) -> f32 {
    (b * 100 + r * 10 + c) as f32 + 0.25
}
fn radiance(b: usize, r: usize, c: usize) -> f64 {
    1000.0 - ((b + 1) * (r * 5 + c)) as f64
}
fn truth(b: usize, r: usize, c: usize) -> u16 {
    let v = (r * 5 + c) as u16;
    if b == 0 { v } else { 1000 - v }
}

fn header(bands: usize, dt: u32, interleave: &str, byte_order: u8, extra: &str) -> String {
    format!(
        "ENVI\nsamples = {W}\nlines = {H}\nbands = {bands}\nheader offset = 0\n\
         file type = ENVI Standard\ndata type = {dt}\ninterleave = {interleave}\n\
         byte order = {byte_order}\n{extra}"
    )
}

/// Write the folder described in the module documentation into `dir`.
fn make_folder(dir: &Path) {
    let w = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    // reflectance: BIL = for each row, for each band, the row's samples.
    let mut bil = Vec::new();
    for r in 0..H {
        for b in 0..4 {
            for c in 0..W {
                bil.extend(refl(b, r, c).to_le_bytes());
            }
        }
    }
    w("reflectance.bil", &bil);
    let wl = "wavelength units = Micrometers\nwavelength = {0.5, 0.6, 0.7, 0.8}\n\
              data ignore value = -9999\n";
    w("reflectance.hdr", header(4, 4, "bil", 0, wl).as_bytes());
    // radiance: BIP = for each pixel, its spectrum.
    let mut bip = Vec::new();
    for r in 0..H {
        for c in 0..W {
            for b in 0..3 {
                bip.extend(radiance(b, r, c).to_be_bytes());
            }
        }
    }
    w("radiance.bip", &bip);
    let nm = "wavelength units = Nanometers\nwavelength = {500, 650, 800}\n";
    w("radiance.hdr", header(3, 5, "bip", 1, nm).as_bytes());
    // truth: BSQ = each band a whole image.
    let mut bsq = Vec::new();
    for b in 0..2 {
        for r in 0..H {
            for c in 0..W {
                bsq.extend(truth(b, r, c).to_be_bytes());
            }
        }
    }
    w("truth.bsq", &bsq);
    w(
        "truth.hdr",
        header(2, 12, "bsq", 1, "band names = {soil, grass}\n").as_bytes(),
    );
    w(
        "small.hdr",
        "ENVI\nsamples = 1\nlines = 1\nbands = 1\ndata type = 1\ninterleave = bsq\n".as_bytes(),
    );
    w("small.img", &[7]);
    let material: Vec<u8> = (0..H)
        .flat_map(|r| (0..W).map(move |c| ((r + c) % 3) as u8))
        .collect();
    mottle::io::raster::png_write::write_png_gray8(dir.join("material.png"), W, H, &material)
        .unwrap();
    w(
        "materials.json",
        br#"{"materials": [
            {"value": 0, "name": "none", "colour": [0, 0, 0], "pixels": 5},
            {"value": 1, "name": "soil", "colour": [200, 150, 90], "pixels": 5},
            {"value": 2, "name": "grass", "colour": [40, 160, 40], "pixels": 5}]}"#,
    );
    w("report.json", br#"{"width": 5, "height": 3}"#);
}

/// A folder with a scene inside it and files and links outside it.
struct Fixture {
    _tmp: tempfile::TempDir,
    scene: std::path::PathBuf,
}

fn fixture() -> Fixture {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("scene");
    std::fs::create_dir(&scene).unwrap();
    make_folder(&scene);
    std::fs::write(tmp.path().join("secret.txt"), "outside the folder").unwrap();
    std::os::unix::fs::symlink(tmp.path().join("secret.txt"), scene.join("link.txt")).unwrap();
    std::os::unix::fs::symlink(tmp.path(), scene.join("up")).unwrap();
    // A header inside whose data file is a link out of the folder.
    std::fs::write(tmp.path().join("leak.img"), [1u8; W * H]).unwrap();
    std::os::unix::fs::symlink(tmp.path().join("leak.img"), scene.join("leak.img")).unwrap();
    std::fs::write(
        scene.join("leak.hdr"),
        header(1, 1, "bsq", 0, "").as_bytes(),
    )
    .unwrap();
    Fixture { _tmp: tmp, scene }
}

/// One raw HTTP/1.1 request (the target exactly as given); returns status, headers, body.
fn request(port: u16, method: &str, target: &str, host: &str) -> (u16, String, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(
        s,
        "{method} {target} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    (status, head, raw[split + 4..].to_vec())
}

fn get(port: u16, target: &str) -> (u16, Vec<u8>) {
    let (s, _, b) = request(port, "GET", target, &format!("127.0.0.1:{port}"));
    (s, b)
}

fn get_json(port: u16, target: &str) -> (u16, serde_json::Value) {
    let (s, b) = get(port, target);
    (s, serde_json::from_slice(&b).unwrap())
}

fn serve(dir: &Path) -> mottle::view::RunningServer {
    let folder = SceneFolder::open(dir).unwrap();
    ViewServer::bind(folder, 0).unwrap().spawn()
}

#[test]
fn info_lists_every_cube_by_kind_and_skips_what_does_not_fit() {
    let f = fixture();
    let server = serve(&f.scene);
    let (status, info) = get_json(server.port(), "/api/info");
    assert_eq!(status, 200);
    assert_eq!(
        (info["width"].as_u64(), info["height"].as_u64()),
        (Some(5), Some(3))
    );
    assert_eq!(info["primary"], "reflectance");
    assert_eq!(info["bands"], 4);
    assert_eq!(info["wavelength"], serde_json::json!([0.5, 0.6, 0.7, 0.8]));
    let kinds: Vec<(String, String)> = info["products"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().into(),
                p["kind"].as_str().unwrap().into(),
            )
        })
        .collect();
    let expect = [
        ("radiance", "spectrum"),
        ("reflectance", "spectrum"),
        ("truth", "label"),
    ];
    assert_eq!(
        kinds,
        expect.map(|(a, b)| (a.to_string(), b.to_string())).to_vec()
    );
    // nm converted to µm.
    assert_eq!(
        info["products"][0]["wavelength"],
        serde_json::json!([0.5, 0.65, 0.8])
    );
    let skipped: Vec<&str> = info["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["file"].as_str().unwrap())
        .collect();
    assert_eq!(skipped, ["leak.hdr", "small.hdr"]);
    assert_eq!(info["materials"][2]["name"], "grass");
    assert_eq!(info["files"]["report.json"], true);
}

#[test]
fn pixel_returns_every_products_values_exactly() {
    let f = fixture();
    let server = serve(&f.scene);
    for r in 0..H {
        for c in 0..W {
            let (status, p) = get_json(server.port(), &format!("/api/pixel?col={c}&row={r}"));
            assert_eq!(status, 200);
            assert_eq!(
                (p["col"].as_u64(), p["row"].as_u64()),
                (Some(c as u64), Some(r as u64))
            );
            let got: Vec<f64> = serde_json::from_value(p["reflectance"].clone()).unwrap();
            let want: Vec<f64> = (0..4).map(|b| refl(b, r, c) as f64).collect();
            assert_eq!(got, want, "reflectance at ({c}, {r})");
            let got: Vec<f64> = serde_json::from_value(p["radiance"].clone()).unwrap();
            assert_eq!(got, (0..3).map(|b| radiance(b, r, c)).collect::<Vec<_>>());
            assert_eq!(p["truth"]["bands"], serde_json::json!(["soil", "grass"]));
            let got: Vec<u16> = serde_json::from_value(p["truth"]["values"].clone()).unwrap();
            assert_eq!(got, [truth(0, r, c), truth(1, r, c)]);
            let m = ((r + c) % 3) as u64;
            assert_eq!(p["material"]["value"].as_u64(), Some(m));
            assert_eq!(p["material"]["name"], ["none", "soil", "grass"][m as usize]);
            assert_eq!(p["wavelength"], serde_json::json!([0.5, 0.6, 0.7, 0.8]));
        }
    }
}

#[test]
fn band_png_is_the_band_stretched_between_its_limits() {
    let f = fixture();
    let server = serve(&f.scene);
    for (product, band, stretch, lo, hi) in [
        ("reflectance", 2, "minmax", 200.25, 224.25),
        ("reflectance", 1, "range:100.25:112.25", 100.25, 112.25),
        ("radiance", 2, "minmax", 958.0, 1000.0),
        ("truth", 1, "minmax", 986.0, 1000.0),
    ] {
        let target = format!("/api/band/{band}.png?product={product}&stretch={stretch}");
        let (status, head, body) = request(
            server.port(),
            "GET",
            &target,
            &format!("127.0.0.1:{}", server.port()),
        );
        assert_eq!(status, 200, "{target}");
        assert!(
            head.contains(&format!("X-Stretch-Limits: {lo},{hi}")),
            "{head}"
        );
        let raster = mottle::io::raster::png::parse_png(&body, Path::new("band.png")).unwrap();
        assert_eq!((raster.width(), raster.height(), raster.bands()), (W, H, 1));
        for r in 0..H {
            for c in 0..W {
                let v = match product {
                    "reflectance" => refl(band, r, c) as f64,
                    "radiance" => radiance(band, r, c),
                    _ => truth(band, r, c) as f64,
                };
                let grey = (255.0 * ((v - lo) / (hi - lo)).clamp(0.0, 1.0)).round();
                assert_eq!(raster.value(0, c, r), grey, "{target} at ({c}, {r})");
            }
        }
    }
}

#[test]
fn percent_stretch_takes_nearest_rank_percentiles_of_valid_values() {
    // 0..=100 and two invalid values: the 2 % and 98 % ranks are 2 and 98.
    let mut v: Vec<f32> = (0..=100).map(|i| i as f32).collect();
    v.extend([f32::NAN, -9999.0]);
    let valid = |x: f32| x.is_finite() && x != -9999.0;
    assert_eq!(Stretch::Percent(2.0).limits(&v, valid), Some((2.0, 98.0)));
    assert_eq!(
        Stretch::parse("minmax").unwrap().limits(&v, valid),
        Some((0.0, 100.0))
    );
    assert_eq!(Stretch::Percent(2.0).limits(&[f32::NAN], valid), None);
    assert_eq!(
        Stretch::parse("range:-1:2.5").unwrap(),
        Stretch::Range(-1.0, 2.5)
    );
    for bad in [
        "percent:50",
        "percent:-1",
        "percent:x",
        "range:1",
        "range:2:1",
        "range:0:inf",
        "gamma",
    ] {
        let e = Stretch::parse(bad).unwrap_err().to_string();
        assert!(e.starts_with(&format!("stretch '{bad}':")), "{e}");
    }
}

#[test]
fn traversal_and_links_out_of_the_folder_get_404() {
    let f = fixture();
    let server = serve(&f.scene);
    let port = server.port();
    let secret = f.scene.parent().unwrap().join("secret.txt");
    let abs = secret.display().to_string();
    for target in [
        "/files/../secret.txt".to_string(),
        "/files/%2e%2e/secret.txt".into(),
        "/files/%2E%2E/secret.txt".into(),
        "/files/..%2fsecret.txt".into(),
        "/files/..%2Fsecret.txt".into(),
        "/files/scene/../../secret.txt".into(),
        "/files/%252e%252e/secret.txt".into(),
        format!("/files/{abs}"),
        format!("/files/%2F{}", abs.trim_start_matches('/')),
        "/files/..\\secret.txt".into(),
        "/files/link.txt".into(),
        "/files/up/secret.txt".into(),
        "/files/leak.img".into(),
        "/files/./report.json".into(),
        "/files/report.json%00.png".into(),
        "/../secret.txt".into(),
        "/files/".into(),
        "/files/%zz".into(),
        "/nothing".into(),
    ] {
        let (status, body) = get(port, &target);
        assert_eq!(status, 404, "{target}");
        assert!(
            !String::from_utf8_lossy(&body).contains("outside the folder"),
            "{target}"
        );
    }
    let (status, body) = get(port, "/files/report.json");
    assert_eq!(
        (status, body.as_slice()),
        (200, br#"{"width": 5, "height": 3}"#.as_slice())
    );
}

#[test]
fn malformed_queries_get_400_with_a_message() {
    let f = fixture();
    let server = serve(&f.scene);
    for (target, message) in [
        (
            "/api/pixel?col=5&row=0",
            "'col=5' is out of range: expected a column 0–4",
        ),
        (
            "/api/pixel?col=0&row=3",
            "'row=3' is out of range: expected a row 0–2",
        ),
        (
            "/api/pixel?col=-1&row=0",
            "'col=-1': expected a whole number, a column 0–4",
        ),
        (
            "/api/pixel?col=1e0&row=0",
            "'col=1e0': expected a whole number, a column 0–4",
        ),
        ("/api/pixel?row=0", "missing 'col': expected a column 0–4"),
        ("/api/pixel?col=%G1&row=0", "query 'col=%G1': bad % escape"),
        (
            "/api/band/4.png",
            "band '4': expected a whole number 0–3 (reflectance has 4 bands)",
        ),
        (
            "/api/band/-1.png",
            "band '-1': expected a whole number 0–3 (reflectance has 4 bands)",
        ),
        (
            "/api/band/2.png?product=truth",
            "band '2': expected a whole number 0–1 (truth has 2 bands)",
        ),
        (
            "/api/band/0.png?product=small",
            "'product=small': no such cube here (expected one of: radiance, reflectance, truth)",
        ),
    ] {
        let (status, body) = get_json(server.port(), target);
        assert_eq!(status, 400, "{target}");
        assert_eq!(body["error"], message, "{target}");
    }
    let (status, body) = get_json(server.port(), "/api/band/0.png?stretch=percent:77");
    assert_eq!(status, 400);
    assert!(
        body["error"]
            .as_str()
            .unwrap()
            .starts_with("stretch 'percent:77': the percentage")
    );
}

/// Every file of `dir` with its size and modification time.
fn snapshot(dir: &Path) -> Vec<(String, u64, std::time::SystemTime)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let m = std::fs::symlink_metadata(e.path()).unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                m.len(),
                m.modified().unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn only_get_and_head_from_loopback_hosts_and_nothing_is_written() {
    let f = fixture();
    let before = snapshot(&f.scene);
    let server = serve(&f.scene);
    let port = server.port();
    let host = format!("127.0.0.1:{port}");
    for method in ["POST", "PUT", "DELETE", "PATCH"] {
        for target in ["/api/info", "/files/report.json", "/files/new.txt"] {
            let (status, _, _) = request(port, method, target, &host);
            assert_eq!(status, 405, "{method} {target}");
        }
    }
    let (status, head, body) = request(port, "HEAD", "/api/info", &host);
    assert_eq!(status, 200);
    assert!(head.contains("application/json") && body.is_empty());
    // DNS rebinding: a page served from evil.example resolving to 127.0.0.1.
    let (status, _, _) = request(port, "GET", "/api/info", &format!("evil.example:{port}"));
    assert_eq!(status, 403);
    let (status, _, _) = request(port, "GET", "/api/info", &format!("localhost:{port}"));
    assert_eq!(status, 200);
    let (status, _, page) = request(port, "GET", "/", &host);
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("<script src=\"/view.js\">"));
    drop(server);
    assert_eq!(snapshot(&f.scene), before);
}

#[test]
fn cli_prints_the_address_first_and_ends_with_0_on_sigint() {
    let f = fixture();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_mottle"))
        .args(["view", "--no-open", "--port", "0"])
        .arg(&f.scene)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut stdout, &mut line).unwrap();
    let port: u16 = line
        .trim()
        .strip_prefix("http://127.0.0.1:")
        .and_then(|p| p.strip_suffix('/'))
        .unwrap_or_else(|| panic!("first line {line:?}"))
        .parse()
        .unwrap();
    let (status, info) = get_json(port, "/api/info");
    assert_eq!(
        (status, info["primary"].as_str()),
        (200, Some("reflectance"))
    );
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The skipped cubes are named with their reasons.
    assert!(stderr.contains("small.hdr: not shown: 1×1 pixels, but the folder's image is 5×3"));
}

#[test]
fn cli_refuses_a_folder_with_nothing_to_show() {
    let tmp = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mottle"))
        .args(["view", "--no-open"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("nothing to show: no ENVI cube (*.hdr), material.png or preview.png"));
    assert!(out.stdout.is_empty());
}
