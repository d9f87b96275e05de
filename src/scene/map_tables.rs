//! The glue between the scene file's `[[map]]` tables and the property maps (`crate::maps`).
//!
//! In the scene file a material lists the maps it carries (`maps = ["landcover"]`), or a
//! `[[map]]` names its materials in `attach_to`; the table holds the map's own keys
//! (`docs/maps.md`). The loader has already merged both into each material's `maps`, so
//! [`type_maps`] sets `attach_to` to the materials that carry the map, turns every table into a
//! [`MapConfig`] and names the scene file and line of any bad key (from the parser's position
//! of that key, [`MapKeySpans`]). `kind` is accepted as a synonym of `type` (objects use `kind`).

use super::config::{MapKeySpans, SceneSource};
use super::material::{MapEntry, Material};
use crate::error::{Error, Result};
use crate::maps::{MapConfig, map_kinds_message};

/// Give every `[[map]]` entry that a material uses its [`MapConfig`], with `attach_to` set to
/// the materials that list it (in material order). A map that no material lists keeps no
/// config and is named in the returned warnings.
pub(super) fn type_maps(
    src: &SceneSource,
    entries: &mut [MapEntry],
    keys: &[MapKeySpans],
    materials: &[Material],
) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    for (i, entry) in entries.iter_mut().enumerate() {
        let users: Vec<String> = materials
            .iter()
            .filter(|m| m.maps.contains(&i))
            .map(|m| m.name.clone())
            .collect();
        if users.is_empty() {
            warnings.push(format!(
                "{}:{}: [[map]] {} is not listed in any material's `maps` nor attached to one, \
                 so it is not used",
                src.path.display(),
                entry.line,
                label(entry)
            ));
            continue;
        }
        let no_keys = MapKeySpans::default();
        let keys = keys.get(i).unwrap_or(&no_keys);
        entry.config = Some(map_config(src, entry, keys, users)?);
    }
    Ok(warnings)
}

/// One `[[map]]` table as a [`MapConfig`] attached to `users`.
fn map_config(
    src: &SceneSource,
    entry: &MapEntry,
    keys: &MapKeySpans,
    users: Vec<String>,
) -> Result<MapConfig> {
    let at_entry = |msg: String| Error::parse(src.path, Some(entry.line), msg);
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
                "[[map]] {name} needs `type`: {}",
                map_kinds_message()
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
            .and_then(|key| keys.first(key))
            .map_or(entry.line, |span| src.line_of(span.start));
        Error::parse(src.path, Some(line), format!("[[map]] {name}: {msg}"))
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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn the_offending_key_is_read_from_the_message() {
        assert_eq!(
            offending_key("unknown field `gsdx`, expected one of `insert`, `gsd`"),
            Some("gsdx")
        );
        assert_eq!(offending_key("missing field `lut`"), None);
    }

    #[test]
    fn an_unknown_nested_key_is_found_by_its_parsed_position() {
        // `gsdx` also appears in a string and a comment before the key itself: only the key's
        // own position counts.
        let text = "[sensor]\nwavelengths = [0.5]\n[camera]\nkind = \"orthographic\"\nwidth = 1\n\
                    height = 1\n[[material]]\nname = \"a\"\ncurves = \"a.csv\"\nmaps = [\"m\"]\n\
                    [[map]]\nname = \"m\" # gsdx = 1\ntype = \"curve\"\nimage = \"gsdx = 2.png\"\n\
                    [map.projector]\ntype = \"drape\"\ninsert = [0, 0]\ngsdx = 1.0\n";
        let src = SceneSource {
            path: Path::new("s.toml"),
            text,
        };
        let file = src.parse().unwrap();
        assert_eq!(file.map_keys.len(), 1);
        let span = file.map_keys[0].first("gsdx").unwrap();
        assert_eq!(src.line_of(span.start), 18);
        let mut entries = vec![MapEntry {
            name: Some("m".to_string()),
            attach_to: Vec::new(),
            table: file.maps[0].get_ref().clone(),
            line: 11,
            config: None,
        }];
        let users = [Material {
            name: "a".to_string(),
            curves: None,
            sources: Vec::new(),
            expand: None,
            maps: vec![0],
            temperature: None,
            line: 7,
        }];
        let e = type_maps(&src, &mut entries, &file.map_keys, &users).unwrap_err();
        let e = e.to_string();
        assert!(
            e.starts_with("s.toml:18: [[map]] 'm': unknown field `gsdx`"),
            "{e}"
        );
    }
}
