//! A nadir orthographic render of a draped material map whose texels align with the camera's
//! pixels reproduces the map's labels exactly in `material.png`, and the texture map's curve
//! indices equal `mottle select` on the same texture and family.

use std::process::Command;

use crate::support::render::*;

const W: u32 = 40;
const H: u32 = 30;

fn label_dc(c: u32, r: u32) -> u8 {
    [10, 20, 30][((c / 7 + r / 5) % 3) as usize]
}

#[test]
fn material_png_and_curve_index_follow_the_maps_exactly() {
    let d = Dir::new();
    let labels: Vec<u8> = (0..H)
        .flat_map(|r| (0..W).map(move |c| label_dc(c, r)))
        .collect();
    d.write_png("labels.png", W, H, &labels);
    let grass_png = concat!(env!("CARGO_MANIFEST_DIR"), "/data/textures/grass.png");
    std::fs::copy(grass_png, d.path("grass.png")).unwrap();
    // Six grass curves at distinct levels with band-dependent shapes.
    d.write(
        "grass.csv",
        &family_csv(6, |i, w| {
            0.05 + 0.07 * i as f64 + 0.1 * (w - 0.4) * (i % 3) as f64
        }),
    );
    d.write("soil.csv", &family_csv(2, |i, w| 0.2 + 0.1 * i as f64 * w));
    d.write("rock.csv", &family_csv(1, |_, _| 0.3));
    let scene = format!(
        r#"{SENSOR}
[camera]
kind = "orthographic"
centre = [20.0, 15.0]
gsd = 1.0
width = {W}
height = {H}

[render]
rays_per_pixel = 4

[[material]]
name = "ground"
curves = "rock.csv"
maps = ["labels"]

[[material]]
name = "grass"
curves = "grass.csv"
maps = ["texture"]

[[material]]
name = "soil"
curves = "soil.csv"

[[material]]
name = "rock"
curves = "rock.csv"

[[map]]
name = "labels"
type = "material"
image = "labels.png"
projector = {{ type = "drape", insert = [0.0, 30.0], gsd = 1.0 }}
unlisted = "error"
lut = [
  {{ dc = 10, material = "grass" }},
  {{ dc = 20, material = "soil" }},
  {{ dc = 30, material = "rock" }},
]

[[map]]
name = "texture"
type = "texture"
projector = {{ type = "drape", insert = [0.0, 30.0], gsd = 1.0 }}
bands = [{{ image = "grass.png", bandpass = [0.5, 0.6] }}]

[[object]]
kind = "plane"
size = [40.0, 30.0]
translate = [20.0, 15.0, 0.0]
material = "ground"
"#
    );
    d.render(&scene, "out", 2).unwrap();

    // The same selection through `mottle select`.
    let status = Command::new(env!("CARGO_BIN_EXE_mottle"))
        .args(["-q", "select", "--family"])
        .arg(d.path("grass.csv"))
        .arg("--texture")
        .arg(d.path("grass.png"))
        .args(["--bandpass", "0.5:0.6", "-o"])
        .arg(d.path("sel.bil"))
        .arg("--index-map")
        .arg(d.path("sel_idx.hdr"))
        .status()
        .unwrap();
    assert!(status.success());
    let selected = envi(&d.path("sel_idx.hdr"));
    let (w, h, mat) = png_indices(&d.path("out/material.png"));
    assert_eq!((w, h), (W, H));
    let ci = envi(&d.path("out/curve-index.hdr"));
    let refl = envi(&d.path("out/reflectance.hdr"));
    let mut grass_pixels = 0;
    let mut distinct = std::collections::BTreeSet::new();
    for r in 0..H as usize {
        for c in 0..W as usize {
            let dc = label_dc(c as u32, r as u32);
            // Slots: ground 0, grass 1, soil 2, rock 3; material.png holds slot + 1.
            let expect = match dc {
                10 => 2,
                20 => 3,
                _ => 4,
            };
            assert_eq!(mat[r * W as usize + c], expect, "pixel ({c}, {r})");
            let idx = ci.pixel(r, c)[0];
            if dc == 10 {
                let sel = selected.pixel(r, c)[0];
                assert_eq!(idx, sel, "grass pixel ({c}, {r})");
                distinct.insert(idx as u32);
                grass_pixels += 1;
                // Every ray of the pixel lands in the same texel: the spectrum is that curve.
                let k = idx as usize;
                let w = 0.40;
                let expect = 0.05 + 0.07 * k as f64 + 0.1 * (w - 0.4) * (k % 3) as f64;
                assert!((refl.pixel(r, c)[0] as f64 - expect).abs() < 1e-6);
            } else {
                assert_eq!(idx, 0.0, "no curve-level map: curve 0 at ({c}, {r})");
            }
        }
    }
    assert!(grass_pixels > 300, "{grass_pixels}");
    assert!(
        distinct.len() >= 4,
        "the texture drives several curves: {distinct:?}"
    );
}
