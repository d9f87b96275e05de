//! `[[map]]` entries: their names and `attach_to` lists checked, then — once the materials
//! are known — each typed into its map configuration (`scene/map_tables.rs`), attached to the
//! materials that carry it, and a georeferenced drape's image joined to the scene's map frame.

use toml::Spanned;

use super::{Loader, list_names};
use crate::error::Result;
use crate::scene::SceneFile;
use crate::scene::map_tables::type_maps;
use crate::scene::material::{MapEntry, Material};

impl Loader<'_> {
    pub(super) fn maps(&self, entries: &[Spanned<toml::Table>]) -> Result<Vec<MapEntry>> {
        let mut maps: Vec<MapEntry> = Vec::with_capacity(entries.len());
        for e in entries {
            let table = e.get_ref();
            let err = |msg: String| self.src.error_at(e.span(), msg);
            let name = match table.get("name") {
                None => None,
                Some(toml::Value::String(s)) if !s.trim().is_empty() => Some(s.trim().to_string()),
                Some(v) => {
                    return Err(err(format!(
                        "[[map]] `name` is {v}: expected a non-empty string"
                    )));
                }
            };
            if let Some(n) = &name
                && let Some(prev) = maps.iter().find(|m| m.name.as_ref() == Some(n))
            {
                return Err(err(format!(
                    "a [[map]] named '{n}' is already defined at line {}",
                    prev.line
                )));
            }
            let attach_to = match table.get("attach_to") {
                None => Vec::new(),
                Some(toml::Value::Array(a)) if a.iter().all(|v| v.is_str()) => a
                    .iter()
                    .filter_map(|v| v.as_str().map(str::to_string))
                    .collect(),
                Some(v) => {
                    return Err(err(format!(
                        "[[map]] `attach_to` is {v}: expected an array of material names"
                    )));
                }
            };
            maps.push(MapEntry {
                name,
                attach_to,
                table: table.clone(),
                line: self.line(e.span()),
                config: None,
            });
        }
        Ok(maps)
    }

    /// Check that every material an `attach_to` names exists, type every map a material
    /// uses, and join the georeferenced ones to the map frame. Returns the warnings about maps
    /// that no material uses.
    pub(super) fn type_maps(
        &self,
        file: &SceneFile,
        maps: &mut [MapEntry],
        materials: &[Material],
    ) -> Result<Vec<String>> {
        for (e, m) in file.maps.iter().zip(maps.iter()) {
            if let Some(missing) = m
                .attach_to
                .iter()
                .find(|a| !materials.iter().any(|mat| &mat.name == *a))
            {
                return Err(self.src.error_at(
                    e.span(),
                    format!(
                        "[[map]] {}attaches to material '{missing}', which no [[material]] defines (defined: {})",
                        m.name.as_ref().map(|n| format!("'{n}' ")).unwrap_or_default(),
                        list_names(materials.iter().map(|m| m.name.as_str()))
                    ),
                ));
            }
        }
        let warnings = type_maps(&self.src, maps, &file.map_keys, materials)?;
        for (entry, spanned) in maps.iter().zip(&file.maps) {
            if let Some(config) = &entry.config {
                self.frame
                    .borrow_mut()
                    .join_map(config, &self.base_dir)
                    .map_err(|e| self.at(spanned.span(), e))?;
            }
        }
        Ok(warnings)
    }
}
