//! The GeoTIFF writer read back by mottle's own readers: the pixels through the `tiff` crate's
//! decoder (`io::raster::read_raster`), the registration through the geokey reader
//! (`io::raster::read_georef`), for both layouts, classic and BigTIFF, every sample type a
//! product writes, and images of partial edge tiles. Then the layout itself (a COG's directory
//! first, tiles in table order), the memory bound, and bad input.

use std::path::Path;

use mottle::io::envi::{DataType, EnviHeader, Interleave};
use mottle::io::georef::{Crs, Datum, GeoTransform, Georef};
use mottle::io::geotiff::{GeoTiffWriter, STRIP_BUDGET, TiffLayout};
use mottle::io::raster::{BandSelection, read_georef, read_raster};

/// A distinct value for (line, sample, band), exact in every type written here.
fn value(l: usize, x: usize, k: usize) -> f32 {
    ((l * 31 + x * 7 + k * 101) % 250) as f32
}

fn header(w: usize, h: usize, b: usize, dt: DataType) -> EnviHeader {
    let mut hd = EnviHeader::new(w, h, b, dt, Interleave::Bil);
    hd.band_names = Some((0..b).map(|k| format!("band {k}")).collect());
    hd.data_ignore_value = Some(0.0);
    hd
}

fn utm() -> Georef {
    Georef {
        transform: GeoTransform::new([356_000.0, 3_985_000.0], [1.5, 2.5], "t").unwrap(),
        crs: Crs::Utm {
            datum: Datum::Wgs84,
            zone: 11,
            north: true,
        },
    }
}

/// Write a `w × h × b` image of [`value`]s in blocks of 7 lines, then 100, then the rest.
fn write(path: &Path, w: usize, h: usize, b: usize, dt: DataType, layout: TiffLayout, big: bool) {
    let hd = header(w, h, b, dt);
    let mut t = if big {
        GeoTiffWriter::create_bigtiff(path, &hd, layout).unwrap()
    } else {
        GeoTiffWriter::create(path, &hd, layout).unwrap()
    };
    t.set_georef(&utm());
    let px: Vec<f32> = (0..h)
        .flat_map(|l| (0..w).flat_map(move |x| (0..b).map(move |k| value(l, x, k))))
        .collect();
    let mut scratch = Vec::new();
    let mut line = 0;
    for n in [7, 100, usize::MAX] {
        let n = n.min(h - line);
        let block = &px[line * w * b..(line + n) * w * b];
        t.write_pixels_with(block.chunks_exact(b), &mut scratch)
            .unwrap();
        line += n;
    }
    assert_eq!(t.is_bigtiff(), big);
    t.stage().unwrap().commit().unwrap();
}

#[test]
fn every_layout_and_type_reads_back_with_the_same_values_and_registration() {
    let dir = tempfile::tempdir().unwrap();
    // 300 × 270: two tiles across and down, the second ones partial.
    let (w, h) = (300, 270);
    for layout in [TiffLayout::Streamed, TiffLayout::CloudOptimized] {
        for big in [false, true] {
            for (dt, b) in [(DataType::F32, 5), (DataType::U16, 1), (DataType::U8, 2)] {
                let p = dir.path().join(format!("{layout:?}-{big}-{dt:?}.tif"));
                write(&p, w, h, b, dt, layout, big);
                let r = read_raster(&p, BandSelection::All).unwrap();
                assert_eq!((r.width(), r.height(), r.bands()), (w, h, b));
                for l in 0..h {
                    for x in 0..w {
                        for k in 0..b {
                            assert_eq!(
                                r.value(k, x, l),
                                value(l, x, k) as f64,
                                "{layout:?} bigtiff {big} {dt:?}: line {l} sample {x} band {k}"
                            );
                        }
                    }
                }
                assert_eq!(read_georef(&p).unwrap(), utm(), "{layout:?} {big} {dt:?}");
            }
        }
    }
}

/// A TIFF's little-endian u16/u32/u64 at `at`.
fn le(bytes: &[u8], at: usize, n: usize) -> u64 {
    let mut v = [0u8; 8];
    v[..n].copy_from_slice(&bytes[at..at + n]);
    u64::from_le_bytes(v)
}

/// The values of a LONG array tag of the classic TIFF's first IFD.
fn long_tag(bytes: &[u8], tag: u16) -> Vec<u64> {
    let ifd = le(bytes, 4, 4) as usize;
    let n = le(bytes, ifd, 2) as usize;
    for e in 0..n {
        let at = ifd + 2 + 12 * e;
        if le(bytes, at, 2) == tag as u64 {
            let count = le(bytes, at + 4, 4) as usize;
            let data = if count == 1 {
                at + 8
            } else {
                le(bytes, at + 8, 4) as usize
            };
            return (0..count).map(|i| le(bytes, data + 4 * i, 4)).collect();
        }
    }
    panic!("no tag {tag}");
}

#[test]
fn a_cog_has_its_directory_first_and_its_tiles_in_table_order() {
    let dir = tempfile::tempdir().unwrap();
    let (cog, plain) = (dir.path().join("c.tif"), dir.path().join("s.tif"));
    write(
        &cog,
        300,
        270,
        3,
        DataType::F32,
        TiffLayout::CloudOptimized,
        false,
    );
    write(
        &plain,
        300,
        270,
        3,
        DataType::F32,
        TiffLayout::Streamed,
        false,
    );
    let c = std::fs::read(&cog).unwrap();
    assert_eq!(le(&c, 4, 4), 8, "the directory follows the header");
    let offsets = long_tag(&c, 324);
    let counts = long_tag(&c, 325);
    assert_eq!(offsets.len(), 2 * 2 * 3, "2 × 2 tiles × 3 bands");
    let ifd_entries = le(&c, 8, 2) as u64;
    assert!(
        offsets[0] > 8 + 2 + 12 * ifd_entries,
        "tiles after the directory"
    );
    for i in 1..offsets.len() {
        assert_eq!(
            offsets[i],
            offsets[i - 1] + counts[i - 1],
            "tile {i} follows tile {}",
            i - 1
        );
    }
    assert_eq!(
        offsets.last().unwrap() + counts.last().unwrap(),
        c.len() as u64
    );
    // The streamed file: same tiles, directory at the end.
    let s = std::fs::read(&plain).unwrap();
    assert!(le(&s, 4, 4) > *long_tag(&s, 324).iter().max().unwrap());
    assert_eq!(c.len(), s.len(), "the same bytes, placed differently");
}

#[test]
fn memory_is_one_strip_of_tile_rows_whatever_the_height() {
    let dir = tempfile::tempdir().unwrap();
    let open = |w: usize, h: usize, b: usize| {
        GeoTiffWriter::create(
            dir.path().join("m.tif"),
            &header(w, h, b, DataType::F32),
            TiffLayout::Streamed,
        )
        .unwrap()
    };
    let short = open(300, 10, 50);
    let tall = open(300, 1_000_000, 50);
    assert_eq!(tall.tile_size(), 256);
    assert_eq!(tall.strip_bytes(), short.strip_bytes());
    assert_eq!(tall.strip_bytes(), 256 * 512 * 50 * 4);
    // A wide cube of many bands takes smaller tiles to stay within the budget.
    let wide = open(4000, 1000, 224);
    assert_eq!(wide.tile_size(), 32);
    assert!(wide.strip_bytes() <= STRIP_BUDGET);
    // A cube that may pass 4 GiB (60 GB here) is a BigTIFF from the start when streamed.
    assert!(tall.is_bigtiff() && !short.is_bigtiff() && !wide.is_bigtiff());
}

#[test]
fn bad_input_is_refused_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("b.tif");
    let e = GeoTiffWriter::create(&p, &header(0, 3, 1, DataType::U8), TiffLayout::Streamed)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("b.tif") && e.contains("0×3×1"), "{e}");
    let e = GeoTiffWriter::create(
        &p,
        &header(2, 2, 70_000, DataType::U8),
        TiffLayout::Streamed,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("65535 bands"), "{e}");

    for layout in [TiffLayout::Streamed, TiffLayout::CloudOptimized] {
        let mut t = GeoTiffWriter::create(&p, &header(4, 3, 2, DataType::F32), layout).unwrap();
        let mut scratch = Vec::new();
        let px = [1.0f32; 24];
        let e = t
            .write_pixels_with(px[..6].chunks_exact(3), &mut scratch)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a whole number of lines of 4"), "{e}");
        let e = t
            .write_pixels_with(px[..12].chunks_exact(3), &mut scratch)
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not have the image's 2 bands"), "{e}");
        t.write_pixels_with(px[..16].chunks_exact(2), &mut scratch)
            .unwrap();
        let e = t
            .write_pixels_with(px[..16].chunks_exact(2), &mut scratch)
            .unwrap_err()
            .to_string();
        assert!(e.contains("past the last of 3 lines"), "{e}");
        let e = t.stage().unwrap_err().to_string();
        assert!(e.contains("only 2 of 3 lines"), "{e}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{layout:?} left {left:?}");
    }
}
