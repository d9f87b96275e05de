//! `[[material]]` entries: names, curve files read at their own resolution (and checked to
//! cover the sensor bands), `scale`, `expand` and the maps each carries.

use toml::Spanned;

use super::{Loader, list_names, list_paths};
use crate::error::Result;
use crate::io::curves::{ReadOptions, read_curve_set};
use crate::maps::NULL_MATERIAL;
use crate::scene::config::MaterialConfig;
use crate::scene::material::{ExpandRequest, MAX_CURVES, MapEntry, Material};
use crate::scene::sensor::Sensor;

/// The most values (curves × bands of the curve files) an expanded family may have: the
/// renderer draws `expand` curves at the files' own resolution (8 bytes a value) before the
/// sensor samples them, so this bounds what `expand` alone makes it allocate.
const MAX_EXPANDED_VALUES: u64 = 1 << 27;

impl Loader<'_> {
    pub(super) fn materials(
        &self,
        entries: &[Spanned<MaterialConfig>],
        sensor: &Sensor,
        maps: &[MapEntry],
        render_seed: u64,
    ) -> Result<Vec<Material>> {
        let mut out: Vec<Material> = Vec::with_capacity(entries.len());
        for entry in entries {
            let c = entry.get_ref();
            let line = self.line(entry.span());
            let name = c.name.get_ref().trim().to_string();
            let name_err = |msg: String| self.src.error_at(c.name.span(), msg);
            if name.is_empty() {
                return Err(name_err(
                    "a [[material]] needs a non-empty `name`".to_string(),
                ));
            }
            if name == NULL_MATERIAL {
                return Err(name_err(format!(
                    "'{NULL_MATERIAL}' is reserved for holes cut by material maps: choose another name"
                )));
            }
            if let Some(prev) = out.iter().find(|m| m.name == name) {
                return Err(name_err(format!(
                    "a [[material]] named '{name}' is already defined at line {}",
                    prev.line
                )));
            }
            let curves_span = c.curves.as_ref().map_or(entry.span(), |s| s.span());
            let files: &[String] = c.curves.as_ref().map_or(&[], |s| &s.get_ref().0);
            if files.is_empty() && c.curves.is_some() {
                return Err(self.src.error_at(
                    curves_span.clone(),
                    format!("material '{name}': `curves` lists no file"),
                ));
            }
            if c.curves.is_none() && c.scale.is_some() {
                return Err(self.src.error_at(
                    entry.span(),
                    format!("material '{name}': `scale` without `curves`"),
                ));
            }
            let mut sources = Vec::with_capacity(files.len());
            for f in files {
                let spanned = Spanned::new(curves_span.clone(), f.clone());
                sources.push(self.existing(&spanned, &format!("curve file of material '{name}'"))?);
            }
            // The family at its own resolution (files on different grids joined on the first
            // file's grid, as `mottle expand` joins them): expansion and the texture maps work
            // on it; the renderer applies the sensor last, to the curves the maps choose.
            // `None`: no `curves` key, a material that only material maps fill.
            let curves = if sources.is_empty() {
                None
            } else {
                let read = read_curve_set(
                    &sources,
                    &ReadOptions {
                        scale: c.scale,
                        ..Default::default()
                    },
                )?;
                // Its notes (units guessed, grids joined) are the reader's, not the scene's: a
                // render reports what it made, as before.
                let curves = read.family;
                // Every sensor band must be computable from the family: checked now, on the
                // measured curves (few), so that a band outside their range is reported at load.
                sensor.resample(&curves).map_err(|e| {
                    self.at(
                        curves_span.clone(),
                        e.context(format!(
                            "material '{name}': curves {}",
                            list_paths(&sources)
                        )),
                    )
                })?;
                Some(curves)
            };
            let n_measured = curves.as_ref().map_or(0, |f| f.n_curves());
            let n_bands = curves.as_ref().map_or(0, |f| f.n_bands());
            let expand = match c.expand {
                None => None,
                Some(0) => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!("material '{name}': expand = 0: expected at least 1 curve"),
                    ));
                }
                Some(n) if n_measured < 2 => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!(
                            "material '{name}': expand = {n} needs at least 2 measured curves, the files give {n_measured}"
                        ),
                    ));
                }
                // Checked before the renderer draws them: `expand` alone sizes that family.
                Some(n) if n as usize > MAX_CURVES => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!(
                            "material '{name}': expand = {n}: expected at most {MAX_CURVES} curves (the curve-index output is 16-bit)"
                        ),
                    ));
                }
                Some(n) if n as u64 * n_bands as u64 > MAX_EXPANDED_VALUES => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!(
                            "material '{name}': expand = {n} curves × {} bands of its curve files = {} values: expected at most {MAX_EXPANDED_VALUES} (1 GiB); lower `expand`",
                            n_bands,
                            n as u64 * n_bands as u64
                        ),
                    ));
                }
                Some(n) => Some(ExpandRequest {
                    count: n as usize,
                    seed: c.expand_seed.unwrap_or(render_seed),
                }),
            };
            if c.expand.is_none() && c.expand_seed.is_some() {
                return Err(self.src.error_at(
                    entry.span(),
                    format!("material '{name}': `expand_seed` without `expand`"),
                ));
            }
            let mut map_ids = Vec::with_capacity(c.maps.len());
            for m in &c.maps {
                match maps
                    .iter()
                    .position(|e| e.name.as_ref() == Some(m.get_ref()))
                {
                    Some(i) => map_ids.push(i),
                    None => {
                        return Err(self.src.error_at(
                            m.span(),
                            format!(
                                "material '{name}' uses map '{}', which no [[map]] defines (named maps: {})",
                                m.get_ref(),
                                list_names(maps.iter().filter_map(|e| e.name.as_deref()))
                            ),
                        ));
                    }
                }
            }
            for (i, e) in maps.iter().enumerate() {
                if e.attach_to.contains(&name) && !map_ids.contains(&i) {
                    map_ids.push(i);
                }
            }
            out.push(Material {
                name,
                curves,
                sources,
                expand,
                maps: map_ids,
                temperature: c.temperature.map(|t| t.0),
                line,
            });
        }
        Ok(out)
    }
}
