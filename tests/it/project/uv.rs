//! UV projector: hand-worked texture coordinates → texels, barycentric interpolation on the real
//! UV sphere, and geometry without UVs.

use crate::support::maps::*;
use glam::{DVec2, DVec3};
use mottle::geometry::MaterialId;
use mottle::maps::*;
use mottle::project::{Extend, Projector, ProjectorConfig, Texel, TexelFrame, UvProjector};
use mottle::trace::Hit;

/// A world (or UV) point and the grid texel it must land on.
type Case = ((f64, f64), (i64, i64));

/// An 8 × 4 image: (u, v) → grid texel (i, j) by col = u·8, row = (1 − v)·4, by hand.
const CASES: &[Case] = &[
    ((0.0, 1.0), (0, 0)),   // the image's upper-left corner
    ((0.25, 0.75), (2, 1)), // exactly a texel corner → right-below
    ((0.5, 0.5), (4, 2)),
    ((0.99, 0.01), (7, 3)), // col 7.92, row 3.96
    ((1.0, 0.0), (8, 4)),   // the far corner: first texel of the next tile
    ((-0.125, 1.25), (-1, -1)),
    ((1.5, -0.5), (12, 6)),
];

fn axis(e: Extend, k: i64, n: usize) -> Option<usize> {
    // By hand for n = 8 and n = 4 at the indices above.
    let v: Option<i64> = match (e, n, k) {
        (_, _, k) if (0..n as i64).contains(&k) => Some(k),
        (Extend::Repeat, 8, -1) => Some(7),
        (Extend::Repeat, 8, 8) => Some(0),
        (Extend::Repeat, 8, 12) => Some(4),
        (Extend::Repeat, 4, -1) => Some(3),
        (Extend::Repeat, 4, 4) => Some(0),
        (Extend::Repeat, 4, 6) => Some(2),
        (Extend::Mirror, 8, -1) => Some(0),
        (Extend::Mirror, 8, 8) => Some(7),
        (Extend::Mirror, 8, 12) => Some(3),
        (Extend::Mirror, 4, -1) => Some(0),
        (Extend::Mirror, 4, 4) => Some(3),
        (Extend::Mirror, 4, 6) => Some(1),
        (Extend::Clamp, n, k) => Some(if k < 0 { 0 } else { n as i64 - 1 }),
        (Extend::None, _, _) => None,
        other => panic!("no hand value for {other:?}"),
    };
    v.map(|v| v as usize)
}

#[test]
fn known_uvs_land_on_known_texels_for_every_flip_and_extend() {
    let extends = [Extend::Repeat, Extend::Mirror, Extend::Clamp, Extend::None];
    for flip_x in [false, true] {
        for flip_y in [false, true] {
            for ex in extends {
                for ey in extends {
                    let f = TexelFrame::new(8, 4)
                        .with_flips(flip_x, flip_y)
                        .with_extend(ex, ey);
                    let p = UvProjector::new(f);
                    for &((u, v), (i, j)) in CASES {
                        let want = match (axis(ex, i, 8), axis(ey, j, 4)) {
                            (Some(c), Some(r)) => Some(Texel {
                                col: if flip_x { 7 - c } else { c },
                                row: if flip_y { 3 - r } else { r },
                            }),
                            _ => None,
                        };
                        assert_eq!(
                            p.texel(DVec2::new(u, v)),
                            want,
                            "uv ({u}, {v}) {ex:?}/{ey:?} flip {flip_x}/{flip_y}"
                        );
                    }
                }
            }
        }
    }
}

/// The triangles of the real UV sphere, with their vertex UVs.
fn globe() -> Vec<[DVec2; 3]> {
    let (models, _) =
        tobj::load_obj(data("meshes/globe_uv_sphere.obj"), &tobj::GPU_LOAD_OPTIONS).unwrap();
    let mesh = &models[0].mesh;
    assert!(
        !mesh.texcoords.is_empty(),
        "the globe carries vt coordinates"
    );
    let vt = |i: u32| {
        DVec2::new(
            mesh.texcoords[2 * i as usize] as f64,
            mesh.texcoords[2 * i as usize + 1] as f64,
        )
    };
    mesh.indices
        .chunks(3)
        .map(|t| [vt(t[0]), vt(t[1]), vt(t[2])])
        .collect()
}

#[test]
fn a_hit_at_a_vertex_returns_that_vertexs_vt_and_interpolates_between() {
    let tris = globe();
    assert_eq!(tris.len(), 910);
    let p = UvProjector::new(TexelFrame::new(512, 256).with_extend(Extend::Clamp, Extend::Clamp));
    let projector = Projector::Uv(p);
    for (t, uvs) in tris.iter().enumerate() {
        for k in 0..3 {
            let mut b = DVec3::ZERO;
            b[k] = 1.0;
            let hit = Hit {
                triangle: t as u32,
                barycentric: b,
                ..Hit::at_point(DVec3::ZERO, MaterialId(0))
            }
            .with_uvs(*uvs);
            assert_eq!(hit.uv(), Some(uvs[k]), "triangle {t} vertex {k}");
            assert_eq!(projector.nearest(&hit), p.texel(uvs[k]));
        }
        // Barycentric (0.2, 0.3, 0.5) interpolates linearly.
        let hit = Hit {
            triangle: t as u32,
            barycentric: DVec3::new(0.2, 0.3, 0.5),
            ..Hit::at_point(DVec3::ZERO, MaterialId(0))
        }
        .with_uvs(*uvs);
        let want = uvs[0] * 0.2 + uvs[1] * 0.3 + uvs[2] * 0.5;
        assert!((hit.uv().unwrap() - want).abs().max_element() < 1e-15);
        let g = projector.grid(&hit).unwrap();
        assert!(
            (g - DVec2::new(want.x * 512.0, (1.0 - want.y) * 256.0))
                .abs()
                .max_element()
                < 1e-9
        );
    }
}

#[test]
fn a_uv_map_on_geometry_without_uvs_is_refused_at_load_and_unmapped_at_a_hit() {
    let dir = tempfile::tempdir().unwrap();
    write_gray_png(&dir.path().join("labels.png"), 2, 2, &[1, 1, 2, 2]);
    let mut reg = MaterialRegistry::new();
    let hull = reg.add("hull", 1).unwrap();
    let paint = reg.add("paint", 1).unwrap();
    let deck = reg.add("deck", 1).unwrap();
    let toml = r#"
        [[maps]]
        type = "material"
        name = "camouflage"
        attach_to = ["hull"]
        image = "labels.png"
        projector = { type = "uv" }
        lut = [{ dc = 1, material = "paint" }, { dc = 2, material = "hull" }]

        [[maps]]
        type = "material"
        name = "planks"
        attach_to = ["deck"]
        image = "labels.png"
        projector = { type = "drape", insert = [0, 0], gsd = 1 }
        lut = [{ dc = 1, material = "hull" }, { dc = 2, material = "deck" }]
    "#;
    #[derive(serde::Deserialize)]
    struct Scene {
        maps: Vec<MapConfig>,
    }
    let scene: Scene = toml::from_str(toml).unwrap();
    assert!(scene.maps[0].needs_uvs() && !scene.maps[1].needs_uvs());
    let set = load_maps(&scene.maps, &reg, dir.path()).unwrap();
    set.check_geometry(hull, "boat", true).unwrap();
    set.check_geometry(paint, "boat", false).unwrap();
    let e = set
        .check_geometry(hull, "boat", false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'boat'")
            && e.contains("'hull'")
            && e.contains("'camouflage'")
            && e.contains("vt"),
        "{e}"
    );
    // deck → hull (drape) → camouflage (UV): reached through the chain.
    let e = set
        .check_geometry(deck, "dock", false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'dock'") && e.contains("'camouflage'") && e.contains("through material 'hull'"),
        "{e}"
    );
    // At a hit without UVs the UV map does not apply (the surface keeps its material).
    let hit = Hit::at_point(DVec3::ZERO, hull);
    assert_eq!(set.evaluate(&hit).single(), Some((hull, 0)));
    let uv_hit = hit.with_uvs([DVec2::new(0.1, 0.9); 3]);
    assert_eq!(set.evaluate(&uv_hit).single(), Some((paint, 0)));
}

#[test]
fn uv_config_keys() {
    let c: ProjectorConfig =
        toml::from_str("type = \"uv\"\nflip_x = true\nextend = \"clamp\"\nextend_x = \"mirror\"")
            .unwrap();
    let f = *c.build(16, 8).unwrap().frame();
    assert_eq!(
        (
            f.flip_x,
            f.flip_y,
            f.extend_x,
            f.extend_y,
            f.width(),
            f.height()
        ),
        (true, false, Extend::Mirror, Extend::Clamp, 16, 8)
    );
    let e = toml::from_str::<ProjectorConfig>("type = \"uv\"\ngsd = 1.0")
        .unwrap_err()
        .to_string();
    assert!(e.contains("gsd"), "{e}");
    let e = toml::from_str::<ProjectorConfig>("type = \"planar\"")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("planar") && e.contains("drape") && e.contains("uv"),
        "{e}"
    );
}
