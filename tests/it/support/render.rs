//! Helpers shared by the render tests: a scratch folder with small inputs, and readers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use mottle::io::envi::{EnviImage, read_envi_image};
use mottle::render::{RenderOptions, RenderReport, render_scene};
use mottle::scene::Scene;

pub struct Dir(pub tempfile::TempDir);

impl Dir {
    pub fn new() -> Dir {
        Dir(tempfile::tempdir().unwrap())
    }
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
    pub fn write(&self, name: &str, text: &str) {
        let p = self.path(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    /// An 8-bit gray PNG.
    pub fn write_png(&self, name: &str, w: u32, h: u32, gray: &[u8]) {
        let file = std::fs::File::create(self.path(name)).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header().unwrap().write_image_data(gray).unwrap();
    }
    /// Write `text` as `scene.toml`, load and render it into `out` with `threads`.
    pub fn render(&self, text: &str, out: &str, threads: usize) -> mottle::Result<RenderReport> {
        self.write("scene.toml", text);
        let scene = Scene::load(self.path("scene.toml"))?;
        render_scene(
            &scene,
            &RenderOptions {
                out_dir: self.path(out),
                threads: Some(threads),
                load_seconds: 0.0,
                ..Default::default()
            },
            &mut |_, _| {},
        )
    }
}

/// A CSV family on 0.40–0.90 µm in 0.05 µm steps (11 points): curve i is `f(i, λ)`.
pub fn family_csv(n: usize, f: impl Fn(usize, f64) -> f64) -> String {
    let mut s = String::from("wavelength_um");
    for i in 0..n {
        s.push_str(&format!(",c{i}"));
    }
    s.push('\n');
    for k in 0..=10 {
        let w = 0.40 + 0.05 * k as f64;
        s.push_str(&format!("{w:.2}"));
        for i in 0..n {
            s.push_str(&format!(",{}", f(i, w)));
        }
        s.push('\n');
    }
    s
}

/// The sensor matching [`family_csv`]'s grid exactly (resampling is the identity).
pub const SENSOR: &str = "[sensor]\nstart = 0.40\nstop = 0.90\nstep = 0.05\n";

pub fn envi(path: &Path) -> EnviImage {
    read_envi_image(path).unwrap()
}

/// The palette indices of an indexed PNG.
pub fn png_indices(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Indexed);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Files left in a folder (none if it does not exist).
pub fn files_in(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir) {
        Err(_) => Vec::new(),
        Ok(rd) => rd
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect(),
    }
}
