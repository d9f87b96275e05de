//! A DIRSIG material database (`.mat`): its `MATERIAL_ENTRY { }` sections as
//! [`MaterialEntry`]s — ID, name, emissivity file — and, for everything mottle cannot carry, a
//! note naming the entry and the line (`docs/dirsig.md` lists every tag and what becomes of it).

use std::path::{Path, PathBuf};

use super::projector::{ProjectorKind, ProjectorOptions, numbers, projector_config};
use super::tagvalue::{Section, parse_tag_value};
use crate::error::{Error, Result};
use crate::project::ProjectorConfig;

/// One `MATERIAL_ENTRY`.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialEntry {
    pub id: i64,
    /// `NAME` (default `material <ID>`).
    pub name: String,
    /// Line of the `MATERIAL_ENTRY {`.
    pub line: usize,
    /// `SURFACE_PROPERTIES { EMISSIVITY_PROP { FILENAME } }` as written, with its line; `None`
    /// for an entry without one (a parent that a material map re-maps).
    pub emissivity: Option<(String, usize)>,
    /// A `TEMP_SOLVER_NAME = Map` temperature map: its `IMAGE_FILENAME` and projector.
    pub temperature_map: Option<TemperatureMap>,
}

/// The temperature `Map` solver of an entry (mottle has no temperature maps yet: reported).
#[derive(Debug, Clone, PartialEq)]
pub struct TemperatureMap {
    pub image: String,
    pub projector: Option<ProjectorConfig>,
    pub line: usize,
}

/// A parsed material database.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialDatabase {
    pub path: PathBuf,
    pub entries: Vec<MaterialEntry>,
    /// What the database holds that mottle cannot carry, one sentence each.
    pub not_carried: Vec<String>,
}

impl MaterialDatabase {
    pub fn read(path: &Path) -> Result<MaterialDatabase> {
        let text = crate::io::text::read_text(path)?;
        MaterialDatabase::parse(&text, path)
    }

    /// Parse `.mat` text; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<MaterialDatabase> {
        let file = parse_tag_value(text, path)?;
        let mut db = MaterialDatabase {
            path: path.to_path_buf(),
            entries: Vec::new(),
            not_carried: Vec::new(),
        };
        let at = |line: usize, msg: String| Error::parse(path, Some(line), msg);
        for item in &file.items {
            let s = match item {
                super::tagvalue::Item::Section(s)
                    if s.name.eq_ignore_ascii_case("MATERIAL_ENTRY") =>
                {
                    s
                }
                super::tagvalue::Item::Section(s) => {
                    db.not_carried.push(format!(
                        "{}:{}: section {} (only MATERIAL_ENTRY sections are read)",
                        path.display(),
                        s.line,
                        s.name
                    ));
                    continue;
                }
                super::tagvalue::Item::Tag(t) => {
                    db.not_carried.push(format!(
                        "{}:{}: top-level tag {} = {}",
                        path.display(),
                        t.line,
                        t.name,
                        t.value
                    ));
                    continue;
                }
            };
            let entry = db.entry(s).map_err(|(line, msg)| at(line, msg))?;
            if let Some(prev) = db.entries.iter().find(|e| e.id == entry.id) {
                return Err(at(
                    entry.line,
                    format!(
                        "material ID {} is used twice: by '{}' (line {}) and by '{}'; every MATERIAL_ENTRY needs its own ID",
                        entry.id, prev.name, prev.line, entry.name
                    ),
                ));
            }
            db.entries.push(entry);
        }
        if db.entries.is_empty() {
            return Err(Error::parse(
                path,
                None,
                "no MATERIAL_ENTRY section: expected a DIRSIG material database",
            ));
        }
        Ok(db)
    }

    /// Interpret one `MATERIAL_ENTRY`; an error is (line, message).
    fn entry(&mut self, s: &Section) -> std::result::Result<MaterialEntry, (usize, String)> {
        let id_tag = s.tag("ID").ok_or((
            s.line,
            "MATERIAL_ENTRY without ID: expected `ID = <integer>`".to_string(),
        ))?;
        let id: i64 = id_tag.value.parse().map_err(|_| {
            (
                id_tag.line,
                format!("ID = '{}': expected an integer", id_tag.value),
            )
        })?;
        let name = s
            .tag("NAME")
            .map(|t| t.value.clone())
            .filter(|n| !n.is_empty())
            .unwrap_or_else(|| format!("material {id}"));
        let who = format!("{}:{}: material {id} '{name}'", self.path.display(), s.line);
        let emissivity_section = s.section("SURFACE_PROPERTIES").and_then(|sp| {
            if let Some(t) = sp.tag("EMISSIVITY_PROP_NAME")
                && !t.value.eq_ignore_ascii_case("ClassicEmissivity")
            {
                self.not_carried.push(format!(
                    "{who}: emissivity property {} (read as a ClassicEmissivity file)",
                    t.value
                ));
            }
            for other in sp.sections() {
                if !other.name.eq_ignore_ascii_case("EMISSIVITY_PROP") {
                    self.not_carried.push(format!(
                        "{who}: surface property section {} (line {})",
                        other.name, other.line
                    ));
                }
            }
            sp.section("EMISSIVITY_PROP")
        });
        let emissivity = emissivity_section
            .and_then(|e| {
                if let Some(f) = e.tag("SPECULAR_FRACTION")
                    && f.value.parse::<f64>().is_ok_and(|v| v != 0.0)
                {
                    self.not_carried.push(format!(
                        "{who}: SPECULAR_FRACTION = {} (mottle's surfaces are Lambertian)",
                        f.value
                    ));
                }
                e.tag("FILENAME")
            })
            .filter(|t| !t.value.is_empty())
            .map(|t| (t.value.clone(), t.line));
        if let Some(b) = s.tag("BUNDLE_FILENAME") {
            self.not_carried.push(format!(
                "{who}: BUNDLE_FILENAME = {} (bundled material files are not read)",
                b.value
            ));
        }
        if let Some(r) = s.tag("RAD_SOLVER_NAME")
            && !["classic", "null"].contains(&r.value.to_ascii_lowercase().as_str())
        {
            self.not_carried.push(format!(
                "{who}: radiometry solver {} (mottle shades every surface like the Classic solver)",
                r.value
            ));
        }
        let mut temperature_map = None;
        if let Some(t) = s.tag("TEMP_SOLVER_NAME") {
            let solver = t.value.to_ascii_lowercase();
            if solver == "map" {
                let ts = s.section("TEMP_SOLVER").ok_or((
                    t.line,
                    "TEMP_SOLVER_NAME = Map without a TEMP_SOLVER { } section".to_string(),
                ))?;
                let image = ts.tag("IMAGE_FILENAME").ok_or((
                    ts.line,
                    "temperature Map solver without IMAGE_FILENAME".to_string(),
                ))?;
                let projector = mat_projector(ts)?;
                self.not_carried.push(format!(
                    "{who}: temperature map {} (temperatures need the radiometry mottle does not have yet)",
                    image.value
                ));
                temperature_map = Some(TemperatureMap {
                    image: image.value.clone(),
                    projector,
                    line: ts.line,
                });
            } else if solver != "null" {
                self.not_carried.push(format!(
                    "{who}: temperature solver {} (mottle renders reflectance, not temperature)",
                    t.value
                ));
            }
        }
        Ok(MaterialEntry {
            id,
            name,
            line: s.line,
            emissivity,
            temperature_map,
        })
    }
}

/// The `DRAPE_PROJECTOR { }` or `UV_PROJECTOR { }` block of a section, if any.
fn mat_projector(s: &Section) -> std::result::Result<Option<ProjectorConfig>, (usize, String)> {
    let (block, kind) = if let Some(d) = s.section("DRAPE_PROJECTOR") {
        let num = |tag: &str| -> std::result::Result<Vec<f64>, (usize, String)> {
            let t = d
                .tag(tag)
                .ok_or((d.line, format!("DRAPE_PROJECTOR without {tag}")))?;
            numbers(&t.value).map_err(|m| (t.line, format!("{tag}: {m}")))
        };
        (
            d,
            ProjectorKind::Drape {
                insert: num("INSERT_POINT")?,
                gsd: num("GSD")?,
            },
        )
    } else if let Some(u) = s.section("UV_PROJECTOR") {
        (u, ProjectorKind::Uv)
    } else {
        return Ok(None);
    };
    let v = |tag: &str| block.tag(tag).map(|t| t.value.as_str());
    let options = ProjectorOptions {
        origin: v("ORIGIN"),
        flip_x: v("FLIPX"),
        flip_y: v("FLIPY"),
        extend_x: v("EXTENDX"),
        extend_y: v("EXTENDY"),
    };
    projector_config(kind, &options)
        .map(Some)
        .map_err(|m| (block.line, format!("{}: {m}", block.name)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::project::{Extend, Origin};

    fn parse(t: &str) -> Result<MaterialDatabase> {
        MaterialDatabase::parse(t, Path::new("db.mat"))
    }

    #[test]
    fn temperature_map_with_drape_projector() {
        let db = parse(
            "MATERIAL_ENTRY {\n ID = 7\n NAME = pond\n TEMP_SOLVER_NAME = Map\n TEMP_SOLVER {\n  IMAGE_FILENAME = t.img\n  DRAPE_PROJECTOR {\n   INSERT_POINT = -5, -5, 0\n   GSD = 0.10\n   ORIGIN = IMAGE\n   FLIPX = FALSE\n   FLIPY = TRUE\n   EXTENDX = MIRROR\n   EXTENDY = MIRROR\n  }\n }\n}\n",
        )
        .unwrap();
        let e = &db.entries[0];
        assert_eq!(
            (e.id, e.name.as_str(), e.emissivity.clone()),
            (7, "pond", None)
        );
        let t = e.temperature_map.as_ref().unwrap();
        assert_eq!(t.image, "t.img");
        let Some(ProjectorConfig::Drape(d)) = &t.projector else {
            panic!("a drape")
        };
        assert_eq!(d.insert, [-5.0, -5.0, 0.0]);
        assert_eq!(d.gsd, Some(0.1));
        assert_eq!(d.origin, Origin::UpperLeft);
        assert!(!d.flip_x && d.flip_y);
        assert_eq!(d.extend, Some(Extend::Mirror));
        assert!(db.not_carried[0].contains("temperature map t.img"));
    }

    #[test]
    fn uv_projector_block() {
        let db = parse(
            "MATERIAL_ENTRY {\n ID = 1\n TEMP_SOLVER_NAME = Map\n TEMP_SOLVER {\n  IMAGE_FILENAME = b.img\n  UV_PROJECTOR {\n   FLIPX = TRUE\n   FLIPY = FALSE\n  }\n }\n}\n",
        )
        .unwrap();
        let t = db.entries[0].temperature_map.as_ref().unwrap();
        let Some(ProjectorConfig::Uv(u)) = &t.projector else {
            panic!("uv")
        };
        assert!(u.flip_x && !u.flip_y);
        assert_eq!(db.entries[0].name, "material 1");
    }

    #[test]
    fn bad_entries_name_the_line() {
        let twice =
            "MATERIAL_ENTRY {\n ID = 3\n NAME = a\n}\nMATERIAL_ENTRY {\n ID = 3\n NAME = b\n}\n";
        assert_eq!(
            parse(twice).unwrap_err().to_string(),
            "db.mat:5: material ID 3 is used twice: by 'a' (line 1) and by 'b'; every MATERIAL_ENTRY needs its own ID"
        );
        assert_eq!(
            parse("MATERIAL_ENTRY {\n ID = x\n}\n")
                .unwrap_err()
                .to_string(),
            "db.mat:2: ID = 'x': expected an integer"
        );
        assert_eq!(
            parse("MATERIAL_ENTRY {\n NAME = a\n}\n")
                .unwrap_err()
                .to_string(),
            "db.mat:1: MATERIAL_ENTRY without ID: expected `ID = <integer>`"
        );
        let bad_extend = "MATERIAL_ENTRY {\n ID = 1\n TEMP_SOLVER_NAME = Map\n TEMP_SOLVER {\n  IMAGE_FILENAME = b.img\n  UV_PROJECTOR {\n   EXTENDX = WRAP\n  }\n }\n}\n";
        assert_eq!(
            parse(bad_extend).unwrap_err().to_string(),
            "db.mat:6: UV_PROJECTOR: extendx = 'wrap': expected repeat, mirror, clamp (edge) or none"
        );
    }
}
