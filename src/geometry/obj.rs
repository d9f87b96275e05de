//! Wavefront OBJ meshes: `v`, `vt`, `f` and `usemtl`, read into a [`Mesh`].
//!
//! Hand-written rather than through `tobj` (the tests use it as an independent reader) for two
//! reasons the scene file depends on: `tobj` drops `usemtl` names when no `.mtl` library is found — and mottle binds
//! `usemtl` names to its own materials, it has no use for `.mtl` files — and its errors carry no
//! line number. The format subset is small: positions (`v x y z`, extra values such as a `w` or
//! vertex colours ignored), texture coordinates (`vt u [v]`), faces (`f` with `i`, `i/t`, `i/t/n`
//! or `i//n` references, negative = relative, polygons fan-triangulated), and `usemtl`. Normals,
//! groups, smoothing and the other statements are accepted and ignored.

use std::collections::HashMap;
use std::path::Path;

use glam::{DVec2, DVec3};

use super::mesh::{MaterialGroup, Mesh, MeshTriangle};
use crate::error::{Error, Result};

/// Statements that are valid OBJ but carry nothing mottle uses.
const IGNORED: &[&str] = &[
    "vn",
    "vp",
    "o",
    "g",
    "s",
    "mg",
    "mtllib",
    "l",
    "p",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "lod",
    "usemap",
    "maplib",
    "shadow_obj",
    "trace_obj",
    "bevel",
    "c_interp",
    "d_interp",
    "ctech",
    "stech",
    "call",
    "csh",
];

/// Read an OBJ file.
pub fn read_obj(path: &Path) -> Result<Mesh> {
    let text = crate::io::text::read_text(path)?;
    parse_obj(&text, path)
}

/// Parse OBJ text; `path` names the source in messages (with 1-based line numbers).
pub fn parse_obj(text: &str, path: &Path) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    let mut group_ids: HashMap<String, u32> = HashMap::new();
    let mut group: Option<u32> = None;
    let mut corners: Vec<(u32, Option<u32>)> = Vec::with_capacity(8);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let err = |msg: String| Error::parse(path, Some(line), msg);
        let content = raw.split('#').next().unwrap_or("").trim();
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            "v" => {
                let values = numbers(tokens, "v", &err)?;
                if values.len() < 3 {
                    return Err(err(format!(
                        "vertex has {} coordinate(s): expected 'v x y z'",
                        values.len()
                    )));
                }
                mesh.positions
                    .push(DVec3::new(values[0], values[1], values[2]));
            }
            "vt" => {
                let values = numbers(tokens, "vt", &err)?;
                if values.is_empty() || values.len() > 3 {
                    return Err(err(format!(
                        "texture coordinate has {} value(s): expected 'vt u [v [w]]'",
                        values.len()
                    )));
                }
                mesh.uvs
                    .push(DVec2::new(values[0], values.get(1).copied().unwrap_or(0.0)));
            }
            "f" => {
                corners.clear();
                for token in tokens {
                    corners.push(face_corner(token, &mesh, &err)?);
                }
                if corners.len() < 3 {
                    return Err(err(format!(
                        "face has {} vertex reference(s): expected at least 3",
                        corners.len()
                    )));
                }
                let with_uv = corners.iter().filter(|c| c.1.is_some()).count();
                if with_uv != 0 && with_uv != corners.len() {
                    return Err(err(format!(
                        "face gives texture coordinates for {with_uv} of its {} vertices: \
                         expected all or none",
                        corners.len()
                    )));
                }
                // Fan triangulation (exact for the convex polygons exporters write).
                for k in 1..corners.len() - 1 {
                    let [a, b, c] = [corners[0], corners[k], corners[k + 1]];
                    mesh.triangles.push(MeshTriangle {
                        v: [a.0, b.0, c.0],
                        uv: a.1.map(|ua| [ua, b.1.unwrap_or(0), c.1.unwrap_or(0)]),
                        group,
                    });
                }
            }
            "usemtl" => {
                let name = content["usemtl".len()..].trim();
                if name.is_empty() {
                    return Err(err("usemtl without a name".to_string()));
                }
                let next = mesh.groups.len() as u32;
                let id = *group_ids.entry(name.to_string()).or_insert_with(|| {
                    mesh.groups.push(MaterialGroup {
                        name: name.to_string(),
                        line,
                    });
                    next
                });
                group = Some(id);
            }
            k if IGNORED.contains(&k) => {}
            other => {
                return Err(err(format!(
                    "unknown OBJ statement '{}': expected v, vt, vn, f, usemtl, o, g, s or mtllib",
                    shorten(other)
                )));
            }
        }
    }
    if mesh.triangles.is_empty() {
        return Err(Error::parse(
            path,
            None,
            "the OBJ file has no faces: expected at least one 'f'",
        ));
    }
    Ok(mesh)
}

/// Parse the numbers after `v`/`vt`; each must be finite.
fn numbers<'a>(
    tokens: impl Iterator<Item = &'a str>,
    what: &str,
    err: &impl Fn(String) -> Error,
) -> Result<Vec<f64>> {
    tokens
        .map(|t| match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(err(format!(
                "'{}' in a '{what}' statement is not a finite number",
                shorten(t)
            ))),
        })
        .collect()
}

/// Resolve one `i`, `i/t`, `i/t/n` or `i//n` reference to 0-based (position, uv) indices.
fn face_corner(
    token: &str,
    mesh: &Mesh,
    err: &impl Fn(String) -> Error,
) -> Result<(u32, Option<u32>)> {
    let mut parts = token.split('/');
    let v = parts.next().unwrap_or("");
    let t = parts.next().filter(|s| !s.is_empty());
    let v = resolve_index(v, mesh.positions.len(), "vertex", token, err)?;
    let t = match t {
        Some(t) => Some(resolve_index(
            t,
            mesh.uvs.len(),
            "texture coordinate",
            token,
            err,
        )?),
        None => None,
    };
    Ok((v, t))
}

/// OBJ indices are 1-based; negative ones count back from the last element defined so far.
fn resolve_index(
    text: &str,
    defined: usize,
    what: &str,
    token: &str,
    err: &impl Fn(String) -> Error,
) -> Result<u32> {
    let i: i64 = text.parse().map_err(|_| {
        err(format!(
            "face reference '{}' is not an index: expected forms i, i/t, i/t/n or i//n",
            shorten(token)
        ))
    })?;
    let resolved = if i > 0 { i - 1 } else { defined as i64 + i };
    if i == 0 || resolved < 0 || resolved >= defined as i64 {
        return Err(err(format!(
            "face references {what} {i}, but {defined} {what}(s) are defined so far"
        )));
    }
    u32::try_from(resolved).map_err(|_| err(format!("{what} index {i} exceeds 2³²")))
}

/// Keep messages short when a binary file is read by mistake.
fn shorten(s: &str) -> String {
    if s.chars().count() > 24 {
        format!("{}…", s.chars().take(24).collect::<String>())
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(t: &str) -> Result<Mesh> {
        parse_obj(t, Path::new("m.obj"))
    }

    #[test]
    fn quad_with_uvs_and_two_materials() {
        let m = parse(
            "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
             usemtl roof\nf 1/1 2/2 3/3 4/4\nusemtl wall\nf -4 -3 -2\nusemtl roof\nf 1 3 4\n",
        )
        .unwrap();
        assert_eq!(m.triangles.len(), 4);
        assert_eq!(m.triangles[0].v, [0, 1, 2]);
        assert_eq!(m.triangles[1].v, [0, 2, 3]);
        assert_eq!(m.triangles[1].uv, Some([0, 2, 3]));
        assert_eq!(m.triangles[2].v, [0, 1, 2]);
        assert_eq!(m.triangles[2].uv, None);
        assert_eq!(m.groups.len(), 2);
        assert_eq!((m.groups[0].name.as_str(), m.groups[0].line), ("roof", 10));
        assert_eq!(m.triangles[3].group, Some(0));
        assert_eq!(m.triangles[2].group, Some(1));
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m.obj:3:") && e.contains("'x'"), "{e}");
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.obj:4:") && e.contains("vertex 4") && e.contains("3 vertex"),
            "{e}"
        );
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.obj:5:") && e.contains("all or none"),
            "{e}"
        );
        let e = parse("v 0 0 0\n\u{1}garbage\n").unwrap_err().to_string();
        assert!(
            e.starts_with("m.obj:2:") && e.contains("unknown OBJ statement"),
            "{e}"
        );
        let e = parse("v 0 0 0\n").unwrap_err().to_string();
        assert!(e.contains("no faces"), "{e}");
    }
}
