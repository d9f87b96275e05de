//! The glue between the scene file's `[[map]]` tables and the property maps (`crate::maps`).
//!
//! In the scene file a material lists the maps it carries (`maps = ["landcover"]`), or a
//! `[[map]]` names its materials in `attach_to`; the table holds the map's own keys
//! (`docs/maps.md`). The loader has already merged both into each material's `maps`, so
//! [`map_configs`] sets `attach_to` to the materials that carry the map, turns every table into a
//! [`MapConfig`] and names the scene file and line of any bad key. `kind` is accepted as a
//! synonym of `type` (objects use `kind`).

use std::path::Path;

use super::load::Scene;
use super::material::MapEntry;
use crate::error::{Error, Result};
use crate::maps::MapConfig;

/// Every `[[map]]` of `scene` as a [`MapConfig`], in file order, with `attach_to` set to the
/// materials that list it (in material order). A map that no material lists is left out and
/// named in the returned warnings.
pub fn map_configs(scene: &Scene) -> Result<(Vec<MapConfig>, Vec<String>)> {
    let mut configs = Vec::with_capacity(scene.maps.len());
    let mut warnings = Vec::new();
    for (i, entry) in scene.maps.iter().enumerate() {
        let users: Vec<String> = scene
            .materials
            .iter()
            .filter(|m| m.maps.contains(&i))
            .map(|m| m.name.clone())
            .collect();
        if users.is_empty() {
            warnings.push(format!(
                "{}:{}: [[map]] {} is not listed in any material's `maps` nor attached to one, \
                 so it is not used",
                scene.path.display(),
                entry.line,
                label(entry)
            ));
            continue;
        }
        configs.push(map_config(&scene.path, entry, users)?);
    }
    Ok((configs, warnings))
}

/// One `[[map]]` table as a [`MapConfig`] attached to `users`.
fn map_config(scene_path: &Path, entry: &MapEntry, users: Vec<String>) -> Result<MapConfig> {
    let at_entry = |msg: String| Error::parse(scene_path, Some(entry.line), msg);
    let mut table = entry.table.clone();
    // The loader checked `attach_to` and folded it into the materials' `maps` (= `users`).
    table.remove("attach_to");
    let name = label(entry);
    match (table.remove("kind"), table.contains_key("type")) {
        (Some(_), true) => {
            return Err(at_entry(format!(
                "[[map]] {name} has both `kind` and `type`: give one"
            )));
        }
        (Some(k), false) => {
            table.insert("type".to_string(), k);
        }
        (None, true) => {}
        (None, false) => {
            return Err(at_entry(format!(
                "[[map]] {name} needs `type`: \"material\", \"texture\", \"mixture\" or \"curve\""
            )));
        }
    }
    table.insert(
        "attach_to".to_string(),
        toml::Value::Array(users.into_iter().map(toml::Value::String).collect()),
    );
    toml::Value::Table(table).try_into().map_err(|e| {
        let msg = e.message().trim_end().to_string();
        let line = offending_key(&msg)
            .and_then(|key| key_line(scene_path, entry.line, key))
            .unwrap_or(entry.line);
        Error::parse(scene_path, Some(line), format!("[[map]] {name}: {msg}"))
    })
}

/// How messages name a map: `'landcover'`, or `at line 12` when it has no name.
fn label(entry: &MapEntry) -> String {
    match &entry.name {
        Some(n) => format!("'{n}'"),
        None => format!("at line {}", entry.line),
    }
}

/// The key a serde message is about: "unknown field `gsdx`, expected …" → `gsdx`.
fn offending_key(msg: &str) -> Option<&str> {
    let rest = msg.strip_prefix("unknown field `")?;
    rest.split('`').next()
}

/// The 1-based line of the first line at or after `from` (the `[[map]]` header) that mentions
/// `key` as a key (`key =` or `key=`, also inside an inline table), before the next table header.
/// The TOML value of a `[[map]]` table keeps no positions, so the scene text is read again.
fn key_line(scene_path: &Path, from: usize, key: &str) -> Option<usize> {
    let text = std::fs::read_to_string(scene_path).ok()?;
    let patterns = [format!("{key} ="), format!("{key}=")];
    for (k, line) in text.lines().enumerate().skip(from.saturating_sub(1)) {
        let n = k + 1;
        if n > from && is_table_header(line) && !line.trim_start().starts_with("[map.") {
            return None;
        }
        let code = line.split('#').next().unwrap_or("");
        if patterns.iter().any(|p| {
            code.match_indices(p.as_str()).any(|(i, _)| {
                i == 0 || {
                    let before = code.as_bytes()[i - 1];
                    !(before.is_ascii_alphanumeric() || before == b'_')
                }
            })
        }) {
            return Some(n);
        }
    }
    None
}

/// `[name]` or `[[name]]` (not a line of a multi-line array such as `[0.4, 0.7],`).
fn is_table_header(line: &str) -> bool {
    let t = line.trim_start().trim_start_matches('[');
    line.trim_start().starts_with('[') && t.starts_with(|c: char| c.is_ascii_alphabetic())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offending_key_is_read_from_the_message() {
        assert_eq!(
            offending_key("unknown field `gsdx`, expected one of `insert`, `gsd`"),
            Some("gsdx")
        );
        assert_eq!(offending_key("missing field `lut`"), None);
    }
}
