//! `MaterialRegistry`: the materials a scene defines, by name and small integer id.
//!
//! The scene loader fills it (one entry per material, with its curve family); the maps resolve the
//! material names of their configuration against it once, at load time, and work with
//! [`MaterialId`]s from then on.

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::geometry::MaterialId;
use crate::spectral::CurveFamily;

/// The reserved material name that cuts a hole in a surface (docs/theory.md §5, DIRSIG's "null"
/// material).
pub const NULL_MATERIAL: &str = "null";

#[derive(Debug, Clone)]
struct Entry {
    name: String,
    n_curves: usize,
    family: Option<Arc<CurveFamily>>,
}

/// Name → id, and the size (and, when known, the curves) of every material's curve family.
#[derive(Debug, Clone, Default)]
pub struct MaterialRegistry {
    entries: Vec<Entry>,
}

impl MaterialRegistry {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a material whose family holds `n_curves` curves (known only by size: enough for
    /// curve maps and random texture maps, not for texture maps driven by an image).
    pub fn add(&mut self, name: &str, n_curves: usize) -> Result<MaterialId> {
        self.push(name, n_curves, None)
    }

    /// Add a material with its curve family (needed by image-driven texture maps).
    pub fn add_family(&mut self, name: &str, family: Arc<CurveFamily>) -> Result<MaterialId> {
        let n = family.n_curves();
        self.push(name, n, Some(family))
    }

    fn push(
        &mut self,
        name: &str,
        n_curves: usize,
        family: Option<Arc<CurveFamily>>,
    ) -> Result<MaterialId> {
        if name == NULL_MATERIAL {
            return Err(Error::invalid(format!(
                "material name '{NULL_MATERIAL}' is reserved for holes: choose another name"
            )));
        }
        if name.is_empty() {
            return Err(Error::invalid("a material needs a non-empty name"));
        }
        if self.id(name).is_some() {
            return Err(Error::invalid(format!(
                "material '{name}' is defined twice"
            )));
        }
        if n_curves == 0 || n_curves > u32::MAX as usize {
            return Err(Error::invalid(format!(
                "material '{name}' has {n_curves} curves: expected 1 to {}",
                u32::MAX
            )));
        }
        let id = u16::try_from(self.entries.len())
            .map_err(|_| Error::invalid(format!("too many materials (at most {})", u16::MAX)))?;
        self.entries.push(Entry {
            name: name.to_string(),
            n_curves,
            family,
        });
        Ok(MaterialId(id))
    }

    /// The id of a material, if defined.
    pub fn id(&self, name: &str) -> Option<MaterialId> {
        self.entries
            .iter()
            .position(|e| e.name == name)
            .map(|i| MaterialId(i as u16))
    }

    /// Resolve a name from a map configuration: `Ok(None)` for the hole material `null`, an error
    /// naming `what` (e.g. "material map 'landcover': LUT entry dc = 12") for an unknown name.
    pub fn resolve(&self, name: &str, what: &str) -> Result<Option<MaterialId>> {
        if name == NULL_MATERIAL {
            return Ok(None);
        }
        self.id(name)
            .map(Some)
            .ok_or_else(|| self.unknown(name, what))
    }

    /// Resolve a name that must be a real material (not `null`).
    pub fn require(&self, name: &str, what: &str) -> Result<MaterialId> {
        match self.resolve(name, what)? {
            Some(id) => Ok(id),
            None => Err(Error::invalid(format!(
                "{what}: '{NULL_MATERIAL}' (a hole) is not allowed here: expected a material name"
            ))),
        }
    }

    fn unknown(&self, name: &str, what: &str) -> Error {
        let known: Vec<&str> = self.entries.iter().map(|e| e.name.as_str()).collect();
        Error::invalid(format!(
            "{what}: material '{name}' is not defined (defined: {}; '{NULL_MATERIAL}' makes a \
             hole)",
            if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            }
        ))
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
    /// Name of a material (panics on an id from another registry).
    pub fn name(&self, id: MaterialId) -> &str {
        &self.entries[id.index()].name
    }
    /// Number of curves in a material's family.
    pub fn n_curves(&self, id: MaterialId) -> usize {
        self.entries[id.index()].n_curves
    }
    /// A material's curve family, if it was registered with one.
    pub fn family(&self, id: MaterialId) -> Option<&Arc<CurveFamily>> {
        self.entries[id.index()].family.as_ref()
    }
    /// Every id, in registration order.
    pub fn ids(&self) -> impl Iterator<Item = MaterialId> + '_ {
        (0..self.entries.len()).map(|i| MaterialId(i as u16))
    }
}
