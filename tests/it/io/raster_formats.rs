//! Real textures (data/textures/*.png) written as TIFF (u8, u16, f32; 1 and 3 samples; chunky and
//! planar; stripped and tiled; compressed) and PGM (P2/P5, 8/16-bit) read back sample for sample,
//! and the `BandSelection` rules on a multi-band image.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mottle::io::envi::{CubeWriter, DataType, EnviHeader, Interleave};
use mottle::io::raster::{BandSelection, Raster, Samples, read_raster};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

fn texture(name: &str) -> Raster {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/textures")
        .join(name);
    read_raster(&p, BandSelection::Single).unwrap()
}

fn u8s(r: &Raster) -> &[u8] {
    match r.samples() {
        Samples::U8(v) => v,
        other => panic!("expected u8 samples, got {other:?}"),
    }
}

/// 16-bit test values with distinct high and low bytes, so a byte-order slip cannot pass.
fn widen(v: u8) -> u16 {
    (v as u16) << 8 | (255 - v) as u16
}

/// Samples of one band in a TIFF test file.
#[derive(Clone)]
enum Plane {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

impl Plane {
    fn bits(&self) -> u16 {
        match self {
            Plane::U8(_) => 8,
            Plane::U16(_) => 16,
            Plane::F32(_) => 32,
        }
    }
    fn format(&self) -> u16 {
        if matches!(self, Plane::F32(_)) { 3 } else { 1 }
    }
    /// Little-endian bytes of sample `i` (the tiff encoder writes native order; this machine
    /// and every CI runner are little endian).
    fn sample(&self, i: usize, out: &mut Vec<u8>) {
        match self {
            Plane::U8(v) => out.push(v[i]),
            Plane::U16(v) => out.extend(v[i].to_le_bytes()),
            Plane::F32(v) => out.extend(v[i].to_le_bytes()),
        }
    }
    fn zero(&self, out: &mut Vec<u8>) {
        out.extend(std::iter::repeat_n(0u8, self.bits() as usize / 8));
    }
    fn to_samples(planes: &[Plane]) -> Samples {
        match &planes[0] {
            Plane::U8(_) => Samples::U8(
                planes
                    .iter()
                    .flat_map(|p| match p {
                        Plane::U8(v) => v.clone(),
                        _ => unreachable!(),
                    })
                    .collect(),
            ),
            Plane::U16(_) => Samples::U16(
                planes
                    .iter()
                    .flat_map(|p| match p {
                        Plane::U16(v) => v.clone(),
                        _ => unreachable!(),
                    })
                    .collect(),
            ),
            Plane::F32(_) => Samples::F32(
                planes
                    .iter()
                    .flat_map(|p| match p {
                        Plane::F32(v) => v.clone(),
                        _ => unreachable!(),
                    })
                    .collect(),
            ),
        }
    }
}

#[derive(Clone, Copy)]
enum Chunks {
    /// Strips of this many rows.
    Strips(usize),
    /// Tiles of this width and height (multiples of 16).
    Tiles(usize, usize),
}

/// Write an uncompressed TIFF through the tiff crate's low-level directory API, which (unlike its
/// high-level encoder) can write planar and tiled images.
fn write_tiff(path: &Path, w: usize, h: usize, planes: &[Plane], planar: bool, chunks: Chunks) {
    let spp = planes.len();
    let mut enc = TiffEncoder::new(BufWriter::new(File::create(path).unwrap())).unwrap();
    let mut dir = enc.image_directory().unwrap();
    // (x0, y0, cw, ch) of every chunk of one plane, and whether chunks are padded (tiles are).
    let (rects, padded): (Vec<(usize, usize, usize, usize)>, bool) = match chunks {
        Chunks::Strips(r) => (
            (0..h.div_ceil(r))
                .map(|s| (0, s * r, w, r.min(h - s * r)))
                .collect(),
            false,
        ),
        Chunks::Tiles(tw, th) => (
            (0..h.div_ceil(th))
                .flat_map(|ty| (0..w.div_ceil(tw)).map(move |tx| (tx * tw, ty * th, tw, th)))
                .collect(),
            true,
        ),
    };
    let plane_list: Vec<Vec<usize>> = if planar {
        (0..spp).map(|k| vec![k]).collect()
    } else {
        vec![(0..spp).collect()]
    };
    let (mut offsets, mut counts) = (Vec::new(), Vec::new());
    for bands in &plane_list {
        for &(x0, y0, cw, ch) in &rects {
            let mut bytes = Vec::new();
            for y in y0..y0 + ch {
                for x in x0..x0 + cw {
                    for &k in bands {
                        if x < w && y < h {
                            planes[k].sample(y * w + x, &mut bytes);
                        } else {
                            assert!(padded);
                            planes[k].zero(&mut bytes);
                        }
                    }
                }
            }
            offsets.push(dir.write_data(&bytes[..]).unwrap() as u32);
            counts.push(bytes.len() as u32);
        }
    }
    dir.write_tag(Tag::ImageWidth, w as u32).unwrap();
    dir.write_tag(Tag::ImageLength, h as u32).unwrap();
    dir.write_tag(Tag::BitsPerSample, &vec![planes[0].bits(); spp][..])
        .unwrap();
    dir.write_tag(Tag::SampleFormat, &vec![planes[0].format(); spp][..])
        .unwrap();
    dir.write_tag(Tag::SamplesPerPixel, spp as u16).unwrap();
    dir.write_tag(Tag::Compression, 1u16).unwrap();
    dir.write_tag(
        Tag::PhotometricInterpretation,
        if spp == 3 { 2u16 } else { 1u16 },
    )
    .unwrap();
    dir.write_tag(Tag::PlanarConfiguration, if planar { 2u16 } else { 1u16 })
        .unwrap();
    match chunks {
        Chunks::Strips(r) => {
            dir.write_tag(Tag::RowsPerStrip, r as u32).unwrap();
            dir.write_tag(Tag::StripOffsets, &offsets[..]).unwrap();
            dir.write_tag(Tag::StripByteCounts, &counts[..]).unwrap();
        }
        Chunks::Tiles(tw, th) => {
            dir.write_tag(Tag::TileWidth, tw as u32).unwrap();
            dir.write_tag(Tag::TileLength, th as u32).unwrap();
            dir.write_tag(Tag::TileOffsets, &offsets[..]).unwrap();
            dir.write_tag(Tag::TileByteCounts, &counts[..]).unwrap();
        }
    }
    dir.finish().unwrap();
}

/// The three 512×512 textures, as the bands of one test image.
fn three_textures() -> (usize, usize, Vec<Vec<u8>>) {
    let bands: Vec<Raster> = ["brick.png", "grass.png", "gravel.png"]
        .iter()
        .map(|n| texture(n))
        .collect();
    let (w, h) = (bands[0].width(), bands[0].height());
    assert!(bands.iter().all(|b| b.width() == w && b.height() == h));
    (w, h, bands.iter().map(|b| u8s(b).to_vec()).collect())
}

fn planes_of(kind: &str, bands: &[Vec<u8>]) -> Vec<Plane> {
    bands
        .iter()
        .map(|b| match kind {
            "u8" => Plane::U8(b.clone()),
            "u16" => Plane::U16(b.iter().map(|&v| widen(v)).collect()),
            "f32" => Plane::F32(b.iter().map(|&v| v as f32 / 255.0 + 0.125).collect()),
            _ => unreachable!(),
        })
        .collect()
}

#[test]
fn tiff_layouts_read_back_every_sample() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h, bands) = three_textures();
    let mut checked = 0;
    for kind in ["u8", "u16", "f32"] {
        for n_bands in [1, 3] {
            let planes = planes_of(kind, &bands[..n_bands]);
            for planar in [false, true] {
                if planar && n_bands == 1 {
                    continue;
                }
                // Rows per strip and tile sizes that do not divide 512: partial last chunks.
                for chunks in [Chunks::Strips(7), Chunks::Tiles(48, 80)] {
                    let name = format!(
                        "t_{kind}_{n_bands}_{planar}_{}.tif",
                        matches!(chunks, Chunks::Tiles(..))
                    );
                    let p = dir.path().join(&name);
                    write_tiff(&p, w, h, &planes, planar, chunks);
                    let r = read_raster(&p, BandSelection::All)
                        .unwrap_or_else(|e| panic!("{name}: {e}"));
                    assert_eq!(
                        (r.width(), r.height(), r.bands()),
                        (w, h, n_bands),
                        "{name}"
                    );
                    assert!(
                        r.samples() == &Plane::to_samples(&planes),
                        "{name}: samples differ"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 3 * (2 + 2 * 2));
}

#[test]
fn compressed_tiffs_from_the_crate_encoder_read_back() {
    use tiff::encoder::Compression;
    let dir = tempfile::tempdir().unwrap();
    let aerial = texture("aerial_landsat7_bahamas_gray.png");
    let (w, h) = (aerial.width() as u32, aerial.height() as u32);
    let v8 = u8s(&aerial).to_vec();
    let v16: Vec<u16> = v8.iter().map(|&v| widen(v)).collect();
    for (i, comp) in [
        Compression::Uncompressed,
        Compression::Lzw,
        Compression::Deflate(Default::default()),
    ]
    .into_iter()
    .enumerate()
    {
        let p8 = dir.path().join(format!("g8_{i}.tiff"));
        let mut e = TiffEncoder::new(File::create(&p8).unwrap())
            .unwrap()
            .with_compression(comp);
        e.write_image::<colortype::Gray8>(w, h, &v8).unwrap();
        drop(e);
        assert_eq!(
            read_raster(&p8, BandSelection::Single).unwrap().samples(),
            &Samples::U8(v8.clone())
        );

        let p16 = dir.path().join(format!("g16_{i}.tif"));
        let mut e = TiffEncoder::new(File::create(&p16).unwrap())
            .unwrap()
            .with_compression(comp);
        e.write_image::<colortype::Gray16>(w, h, &v16).unwrap();
        drop(e);
        let r = read_raster(&p16, BandSelection::Single).unwrap();
        assert_eq!(r.bit_depth(), Some(16));
        assert_eq!(r.samples(), &Samples::U16(v16.clone()));
    }
    // RGB8 through the encoder (chunky) equals three bands; GrayI16 and Gray64Float become f32.
    let (_, _, bands) = three_textures();
    let rgb: Vec<u8> = (0..512 * 512)
        .flat_map(|i| [bands[0][i], bands[1][i], bands[2][i]])
        .collect();
    let p = dir.path().join("rgb.tif");
    TiffEncoder::new(File::create(&p).unwrap())
        .unwrap()
        .write_image::<colortype::RGB8>(512, 512, &rgb)
        .unwrap();
    assert_eq!(
        read_raster(&p, BandSelection::All).unwrap().samples(),
        &Samples::U8(bands.concat())
    );

    let signed: Vec<i16> = v8.iter().map(|&v| v as i16 * 100 - 12800).collect();
    let p = dir.path().join("i16.tif");
    TiffEncoder::new(File::create(&p).unwrap())
        .unwrap()
        .write_image::<colortype::GrayI16>(w, h, &signed)
        .unwrap();
    let want: Vec<f32> = signed.iter().map(|&v| v as f32).collect();
    assert_eq!(
        read_raster(&p, BandSelection::Single).unwrap().samples(),
        &Samples::F32(want)
    );
}

/// Hand-written PGM encoder for the tests: ASCII lines stay under 70 characters (Netpbm rule).
fn write_pgm(path: &Path, w: usize, h: usize, maxval: u16, values: &[u16], ascii: bool) {
    let mut out = format!(
        "{}\n# written by mottle's tests\n{w} {h}\n{maxval}\n",
        if ascii { "P2" } else { "P5" }
    )
    .into_bytes();
    if ascii {
        let mut line = String::new();
        for v in values {
            if line.len() > 60 {
                out.extend(line.trim_end().as_bytes());
                out.push(b'\n');
                line.clear();
            }
            line.push_str(&format!("{v} "));
        }
        out.extend(line.trim_end().as_bytes());
        out.push(b'\n');
    } else if maxval > 255 {
        values.iter().for_each(|v| out.extend(v.to_be_bytes()));
    } else {
        out.extend(values.iter().map(|&v| v as u8));
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn pgm_ascii_and_binary_8_and_16_bit_match_the_png() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["aerial_landsat7_bahamas_gray.png", "brick.png"] {
        let png = texture(name);
        let (w, h) = (png.width(), png.height());
        let v8: Vec<u16> = u8s(&png).iter().map(|&v| v as u16).collect();
        let v16: Vec<u16> = u8s(&png).iter().map(|&v| widen(v)).collect();
        for ascii in [false, true] {
            let p = dir.path().join(format!("{name}_{ascii}_8.pgm"));
            write_pgm(&p, w, h, 255, &v8, ascii);
            let r = read_raster(&p, BandSelection::Single).unwrap();
            assert_eq!(r.samples(), png.samples(), "{}", p.display());

            let p = dir.path().join(format!("{name}_{ascii}_16.pgm"));
            write_pgm(&p, w, h, 65535, &v16, ascii);
            let r = read_raster(&p, BandSelection::Single).unwrap();
            assert_eq!((r.width(), r.height(), r.bit_depth()), (w, h, Some(16)));
            assert_eq!(r.samples(), &Samples::U16(v16.clone()), "{}", p.display());
        }
    }
}

#[test]
fn pgm_maxval_decides_the_sample_width_and_values_are_not_rescaled() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.pgm");
    // maxval 15 (4-bit counts stored in bytes): still U8, values as stored.
    write_pgm(&p, 4, 1, 15, &[0, 5, 10, 15], false);
    assert_eq!(
        read_raster(&p, BandSelection::Single).unwrap().samples(),
        &Samples::U8(vec![0, 5, 10, 15])
    );
    // maxval 256 already needs two bytes per sample.
    write_pgm(&p, 2, 1, 256, &[256, 1], false);
    assert_eq!(
        read_raster(&p, BandSelection::Single).unwrap().samples(),
        &Samples::U16(vec![256, 1])
    );
}

fn three_band_tiff(dir: &Path) -> PathBuf {
    let (w, h, bands) = three_textures();
    let p = dir.join("three.tif");
    write_tiff(
        &p,
        w,
        h,
        &planes_of("u8", &bands),
        false,
        Chunks::Strips(16),
    );
    p
}

#[test]
fn band_selection_single_one_all() {
    let dir = tempfile::tempdir().unwrap();
    let p = three_band_tiff(dir.path());
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("three.tif") && e.contains("3 bands") && e.contains("choose one"),
        "{e}"
    );
    let grass = texture("grass.png");
    let two = read_raster(&p, BandSelection::One(2)).unwrap();
    assert_eq!((two.bands(), two.samples()), (1, grass.samples()));
    let one = read_raster(&p, BandSelection::One(1)).unwrap();
    assert_eq!(one.samples(), texture("brick.png").samples());
    for bad in [0, 4] {
        let e = read_raster(&p, BandSelection::One(bad))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("band {bad} requested"))
                && e.contains("3 band(s)")
                && e.contains("1-based"),
            "{e}"
        );
    }
    let all = read_raster(&p, BandSelection::All).unwrap();
    assert_eq!(all.bands(), 3);
    assert_eq!(all.band(2).samples(), texture("gravel.png").samples());
    // Single on a one-band image is the image itself.
    assert_eq!(
        read_raster(&p, BandSelection::One(3))
            .unwrap()
            .select_bands(BandSelection::Single)
            .unwrap()
            .bands(),
        1
    );
}

#[test]
fn envi_rasters_keep_native_types_through_read_raster() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h, bands) = three_textures();
    let pixels = |f: &dyn Fn(u8) -> f32| -> Vec<f32> {
        (0..w * h)
            .flat_map(|i| bands.iter().map(move |b| b[i]).collect::<Vec<_>>())
            .map(f)
            .collect()
    };
    for (dt, il, ext) in [
        (DataType::U8, Interleave::Bil, "bil"),
        (DataType::U16, Interleave::Bsq, "bsq"),
        (DataType::I16, Interleave::Bip, "img"),
    ] {
        let p = dir.path().join(format!("cube.{ext}"));
        let mut cw = CubeWriter::create(&p, EnviHeader::new(w, h, 3, dt, il)).unwrap();
        let conv: Box<dyn Fn(u8) -> f32> = match dt {
            DataType::U8 => Box::new(|v| v as f32),
            DataType::U16 => Box::new(|v| widen(v) as f32),
            _ => Box::new(|v| v as f32 - 128.0),
        };
        cw.write_lines(&pixels(&*conv)).unwrap();
        cw.finish().unwrap();
        let r = read_raster(&p, BandSelection::All).unwrap();
        let want = match dt {
            DataType::U8 => Samples::U8(bands.concat()),
            DataType::U16 => Samples::U16(bands.concat().iter().map(|&v| widen(v)).collect()),
            _ => Samples::F32(bands.concat().iter().map(|&v| v as f32 - 128.0).collect()),
        };
        assert!(r.samples() == &want, "{ext}: samples differ");
        // Also through the header path, band 2 only.
        let hdr = dir.path().join("cube.hdr");
        assert_eq!(read_raster(&hdr, BandSelection::One(2)).unwrap().bands(), 1);
        std::fs::remove_file(&p).unwrap();
    }
}
