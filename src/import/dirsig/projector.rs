//! DIRSIG projector options (`origin`, `flipx`, `flipy`, `extendx`, `extendy`, insert point and
//! GSD) turned into mottle's [`ProjectorConfig`]. The scene XML gives them as attributes of
//! `<projector>`, the material database as tags of `DRAPE_PROJECTOR { }` / `UV_PROJECTOR { }`;
//! both spellings land here. The mapping is documented in `docs/dirsig.md`.

use crate::project::{DrapeConfig, Extend, Origin, ProjectorConfig, UvConfig};

/// Which projector, with what only a drape has.
#[derive(Debug, Clone, PartialEq)]
pub enum ProjectorKind {
    /// `insert` = world x, y (a z is accepted and ignored), `gsd` = one value or x and y.
    Drape {
        insert: Vec<f64>,
        gsd: Vec<f64>,
    },
    Uv,
}

/// The options common to both projectors, as written (case does not matter).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProjectorOptions<'a> {
    pub origin: Option<&'a str>,
    pub flip_x: Option<&'a str>,
    pub flip_y: Option<&'a str>,
    pub extend_x: Option<&'a str>,
    pub extend_y: Option<&'a str>,
}

/// Build the mottle projector; the error text names the offending option and what it accepts.
///
/// `origin`: `image` puts the image's upper-left corner at the insert point (rows grow
/// southwards, DIRSIG 3's tiling rule, the default of a drape); `cartesian` puts its lower-left
/// corner there (rows grow northwards). For UV projectors `cartesian` is the OBJ convention
/// (v up, the default) and `image` flips the rows (v down).
pub fn projector_config(
    kind: ProjectorKind,
    o: &ProjectorOptions,
) -> std::result::Result<ProjectorConfig, String> {
    let flip_x = boolean("flipx", o.flip_x)?;
    let flip_y = boolean("flipy", o.flip_y)?;
    let extend_x = extend("extendx", o.extend_x)?;
    let extend_y = extend("extendy", o.extend_y)?;
    let cartesian = match o.origin.map(str::to_ascii_lowercase).as_deref() {
        None => None,
        Some("image") => Some(false),
        Some("cartesian") => Some(true),
        Some(other) => {
            return Err(format!(
                "origin = '{other}': expected 'image' or 'cartesian'"
            ));
        }
    };
    // One value for both axes when they agree, as a user would write it.
    let (extend, extend_x, extend_y) = if extend_x == extend_y {
        (extend_x, None, None)
    } else {
        (None, extend_x, extend_y)
    };
    Ok(match kind {
        ProjectorKind::Drape { insert, gsd } => {
            if !(2..=3).contains(&insert.len()) {
                return Err(format!(
                    "insert point {insert:?}: expected x, y or x, y, z (world coordinates)"
                ));
            }
            let (gsd, gsd_x, gsd_y) = match gsd.as_slice() {
                [g] => (Some(*g), None, None),
                [x, y] if x == y => (Some(*x), None, None),
                [x, y] => (None, Some(*x), Some(*y)),
                _ => return Err(format!("gsd {gsd:?}: expected one value or x, y")),
            };
            if let Some(g) = [gsd, gsd_x, gsd_y]
                .into_iter()
                .flatten()
                .find(|g| g.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
            {
                return Err(format!("gsd = {g}: expected a texel size > 0"));
            }
            ProjectorConfig::Drape(DrapeConfig {
                insert,
                georeferenced: false,
                gsd,
                gsd_x,
                gsd_y,
                origin: if cartesian == Some(true) {
                    Origin::LowerLeft
                } else {
                    Origin::UpperLeft
                },
                flip_x,
                flip_y,
                extend,
                extend_x,
                extend_y,
            })
        }
        ProjectorKind::Uv => ProjectorConfig::Uv(UvConfig {
            flip_x,
            flip_y: flip_y != (cartesian == Some(false)),
            extend,
            extend_x,
            extend_y,
        }),
    })
}

/// `true`/`false` (any case, DIRSIG writes both `TRUE` and `true`); absent = false.
pub fn boolean(what: &str, v: Option<&str>) -> std::result::Result<bool, String> {
    match v.map(str::to_ascii_lowercase).as_deref() {
        None | Some("false") => Ok(false),
        Some("true") => Ok(true),
        Some(other) => Err(format!("{what} = '{other}': expected true or false")),
    }
}

/// `repeat` (also `tile`), `mirror`, `clamp` (also `edge`) or `none`; absent = mottle's default
/// (`repeat`).
fn extend(what: &str, v: Option<&str>) -> std::result::Result<Option<Extend>, String> {
    Ok(match v.map(str::to_ascii_lowercase).as_deref() {
        None => None,
        Some("repeat") | Some("tile") => Some(Extend::Repeat),
        Some("mirror") => Some(Extend::Mirror),
        Some("clamp") | Some("edge") => Some(Extend::Clamp),
        Some("none") => Some(Extend::None),
        Some(other) => {
            return Err(format!(
                "{what} = '{other}': expected repeat, mirror, clamp (edge) or none"
            ));
        }
    })
}

/// Comma- or space-separated numbers (`-5, -5, 0`).
pub fn numbers(text: &str) -> std::result::Result<Vec<f64>, String> {
    text.split([',', ' ', '\t'])
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("'{s}' in '{text}' is not a number"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drape_options_map_one_by_one() {
        let o = ProjectorOptions {
            origin: Some("cartesian"),
            flip_x: Some("TRUE"),
            flip_y: Some("false"),
            extend_x: Some("mirror"),
            extend_y: Some("none"),
        };
        let p = projector_config(
            ProjectorKind::Drape {
                insert: vec![-5.0, -5.0, 0.0],
                gsd: vec![0.1],
            },
            &o,
        )
        .unwrap();
        let ProjectorConfig::Drape(d) = p else {
            panic!("a drape")
        };
        assert_eq!(d.insert, [-5.0, -5.0, 0.0]);
        assert_eq!(d.gsd, Some(0.1));
        assert_eq!(d.origin, Origin::LowerLeft);
        assert!(d.flip_x && !d.flip_y);
        assert_eq!(
            (d.extend, d.extend_x, d.extend_y),
            (None, Some(Extend::Mirror), Some(Extend::None))
        );
    }

    #[test]
    fn uv_image_origin_flips_rows() {
        let o = ProjectorOptions {
            origin: Some("image"),
            extend_x: Some("repeat"),
            extend_y: Some("repeat"),
            ..Default::default()
        };
        let ProjectorConfig::Uv(u) = projector_config(ProjectorKind::Uv, &o).unwrap() else {
            panic!("uv")
        };
        assert!(!u.flip_x && u.flip_y);
        assert_eq!(u.extend, Some(Extend::Repeat));
    }

    #[test]
    fn bad_values_say_what_is_accepted() {
        let o = ProjectorOptions {
            extend_y: Some("wrap"),
            ..Default::default()
        };
        assert_eq!(
            projector_config(ProjectorKind::Uv, &o).unwrap_err(),
            "extendy = 'wrap': expected repeat, mirror, clamp (edge) or none"
        );
        let o = ProjectorOptions::default();
        let e = projector_config(
            ProjectorKind::Drape {
                insert: vec![0.0, 0.0],
                gsd: vec![0.0],
            },
            &o,
        )
        .unwrap_err();
        assert_eq!(e, "gsd = 0: expected a texel size > 0");
        assert_eq!(
            numbers("1, x").unwrap_err(),
            "'x' in '1, x' is not a number"
        );
    }
}
