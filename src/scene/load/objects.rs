//! `[[object]]` entries: meshes, planes and heightfields in world space, with their materials
//! bound (a default `material`, OBJ `usemtl` groups through `materials` or by name).

use std::collections::HashMap;
use std::ops::Range;

use toml::Spanned;

use super::{Loader, list_names};
use crate::error::{Error, Result};
use crate::geometry::{
    Geometry, HeightfieldGrid, HeightfieldParams, ObjectKind, Transform, heightfield_mesh,
    plane_mesh, read_obj,
};
use crate::io::raster::{BandSelection, Raster, read_raster};
use crate::maps::NULL_MATERIAL;
use crate::scene::config::{ObjectConfig, ObjectKindConfig, OneOrMany};
use crate::scene::material::Material;

impl Loader<'_> {
    pub(super) fn geometry(
        &mut self,
        objects: &[Spanned<ObjectConfig>],
        materials: &[Material],
    ) -> Result<Geometry> {
        let slots: HashMap<&str, u32> = materials
            .iter()
            .enumerate()
            .map(|(i, m)| (m.name.as_str(), i as u32))
            .collect();
        let defined = || list_names(materials.iter().map(|m| m.name.as_str()));
        let lookup = |name: &str, span: Range<usize>, what: String| -> Result<u32> {
            slots.get(name).copied().ok_or_else(|| {
                let hint = if name == NULL_MATERIAL {
                    format!(" ('{NULL_MATERIAL}' cuts holes only through material maps)")
                } else {
                    String::new()
                };
                self.src.error_at(
                    span,
                    format!("{what} refers to material '{name}', which no [[material]] defines{hint} (defined: {})", defined()),
                )
            })
        };
        let mut geometry = Geometry::new();
        for (k, entry) in objects.iter().enumerate() {
            let c = entry.get_ref();
            let span = entry.span();
            let err = |msg: String| self.src.error_at(span.clone(), msg);
            let kind = match c.kind {
                ObjectKindConfig::Mesh => ObjectKind::Mesh,
                ObjectKindConfig::Plane => ObjectKind::Plane,
                ObjectKindConfig::Heightfield => ObjectKind::Heightfield,
            };
            let kind_name = format!("{kind:?}").to_lowercase();
            let name = c
                .name
                .clone()
                .unwrap_or_else(|| format!("{kind_name} #{}", k + 1));
            let label = format!("object '{name}'");
            check_object_keys(c).map_err(|m| err(format!("{label}: {m}")))?;
            let mut transform = Transform::new(
                c.translate.unwrap_or([0.0; 3]),
                c.rotate.unwrap_or([0.0; 3]),
                match c.scale.as_ref().map(|s| s.0.as_slice()) {
                    None => [1.0; 3],
                    Some([s]) => [*s; 3],
                    Some([x, y, z]) => [*x, *y, *z],
                    Some(v) => {
                        return Err(err(format!(
                            "{label}: `scale` has {} values: expected 1 or 3",
                            v.len()
                        )));
                    }
                },
            )
            .map_err(|e| self.at(span.clone(), e.context(&label)))?;
            // The DEM's sample grid, for the tracer's heightfield intersector.
            let mut grid = None;
            let mesh = match c.kind {
                ObjectKindConfig::Mesh => {
                    let f = c.file.as_ref().ok_or_else(|| {
                        err(format!("{label}: a mesh needs `file` (an OBJ file)"))
                    })?;
                    read_obj(&self.existing(f, "OBJ file")?)?
                }
                ObjectKindConfig::Plane => {
                    let [sx, sy] =
                        pair(c.size.as_ref(), "size").map_err(|m| err(format!("{label}: {m}")))?;
                    plane_mesh(sx, sy).map_err(|e| self.at(span.clone(), e.context(&label)))?
                }
                ObjectKindConfig::Heightfield => {
                    let f = c.dem.as_ref().ok_or_else(|| {
                        err(format!("{label}: a heightfield needs `dem` (a raster)"))
                    })?;
                    let sel = c.band.map_or(BandSelection::Single, BandSelection::One);
                    let dem = read_raster(self.existing(f, "DEM raster")?, sel)?;
                    let cell = if c.georeferenced == Some(true) {
                        let (cell, placed) = self
                            .georeferenced_dem(c, &dem)
                            .map_err(|e| self.at(span.clone(), e.context(&label)))?;
                        transform = placed;
                        cell
                    } else {
                        pair(c.cell_size.as_ref(), "cell_size")
                            .map_err(|m| err(format!("{label}: {m}")))?
                    };
                    let params = HeightfieldParams {
                        cell,
                        height_scale: c.height_scale.unwrap_or(1.0),
                        height_offset: c.height_offset.unwrap_or(0.0),
                        nodata: c.nodata,
                    };
                    let mesh = heightfield_mesh(&dem, &params)
                        .map_err(|e| self.at(span.clone(), e.context(&label)))?;
                    grid = Some(HeightfieldGrid {
                        width: dem.width() as u32,
                        height: dem.height() as u32,
                        cell,
                        transform,
                    });
                    mesh
                }
            };
            let default = match &c.material {
                Some(m) => Some(lookup(m.get_ref(), m.span(), label.clone())?),
                None => None,
            };
            // usemtl names bind through `materials` first, then by equal name.
            let bindings = c.materials.as_ref();
            let mut group_material = Vec::with_capacity(mesh.groups.len());
            for g in &mesh.groups {
                let slot = match bindings.and_then(|b| b.get_ref().get(&g.name)) {
                    Some(target) => lookup(
                        target,
                        bindings.unwrap().span(),
                        format!("{label}: usemtl '{}'", g.name),
                    )?,
                    None => match slots.get(g.name.as_str()) {
                        Some(&s) => s,
                        None => {
                            let obj = c
                                .file
                                .as_ref()
                                .map(|f| self.base_dir.join(f.get_ref()))
                                .unwrap_or_default();
                            return Err(Error::parse(
                                &obj,
                                Some(g.line),
                                format!(
                                    "usemtl '{}' has no material: define a [[material]] named '{}' or bind it in the `materials` table of {label} ({}:{}) (defined: {})",
                                    g.name,
                                    g.name,
                                    self.src.path.display(),
                                    self.line(span.clone()),
                                    defined()
                                ),
                            ));
                        }
                    },
                };
                group_material.push(slot);
            }
            if let Some(b) = bindings {
                for key in b.get_ref().keys() {
                    if !mesh.groups.iter().any(|g| &g.name == key) {
                        self.warnings.push(format!(
                            "{}:{}: {label} binds usemtl '{key}', which its OBJ file never uses",
                            self.src.path.display(),
                            self.line(b.span())
                        ));
                    }
                }
            }
            if mesh.has_ungrouped() && default.is_none() {
                let why = match c.kind {
                    ObjectKindConfig::Mesh => "has faces before any usemtl, so it needs `material`",
                    _ => "needs `material`",
                };
                return Err(err(format!(
                    "{label} {why} (defined materials: {})",
                    defined()
                )));
            }
            let object = geometry
                .add_object(name, kind, &mesh, &transform, &group_material, default)
                .map_err(|e| self.at(span.clone(), e))?;
            if let Some(grid) = grid {
                geometry
                    .attach_grid(object, grid)
                    .map_err(|e| self.at(span.clone(), e))?;
            }
        }
        Ok(geometry)
    }

    /// The cell size and placement of a DEM that places itself (docs/theory.md eq. 31,
    /// docs/scene-format.md "Georeferenced scenes"): sample (col, row) stands for the centre of its texel, so the
    /// lower-left sample — the heightfield's origin — lies at (x₀ + Δx/2, y₀ − (H − ½)·Δy).
    pub(super) fn georeferenced_dem(
        &self,
        c: &ObjectConfig,
        dem: &Raster,
    ) -> Result<([f64; 2], Transform)> {
        for (key, given) in [
            ("cell_size", c.cell_size.is_some()),
            ("translate", c.translate.is_some()),
            ("rotate", c.rotate.is_some()),
            ("scale", c.scale.is_some()),
        ] {
            if given {
                return Err(Error::invalid(format!(
                    "has `georeferenced = true` and `{key}`: a georeferenced DEM places itself \
                     (cell size and position come from {}); remove `{key}`",
                    dem.source().display()
                )));
            }
        }
        let georef = dem.georef()?;
        self.frame.borrow_mut().join(&georef, dem.source())?;
        let t = georef.transform;
        let [x, y] = t.texel_centre(0.0, (dem.height() - 1) as f64);
        let placed = Transform::new([x, y, 0.0], [0.0; 3], [1.0; 3])?;
        Ok((t.pixel_size, placed))
    }
}

/// Keys that only some object kinds take.
fn check_object_keys(c: &ObjectConfig) -> std::result::Result<(), String> {
    let only = [
        ("file", c.file.is_some(), ObjectKindConfig::Mesh),
        ("materials", c.materials.is_some(), ObjectKindConfig::Mesh),
        ("size", c.size.is_some(), ObjectKindConfig::Plane),
        ("dem", c.dem.is_some(), ObjectKindConfig::Heightfield),
        ("band", c.band.is_some(), ObjectKindConfig::Heightfield),
        (
            "cell_size",
            c.cell_size.is_some(),
            ObjectKindConfig::Heightfield,
        ),
        (
            "height_scale",
            c.height_scale.is_some(),
            ObjectKindConfig::Heightfield,
        ),
        (
            "height_offset",
            c.height_offset.is_some(),
            ObjectKindConfig::Heightfield,
        ),
        ("nodata", c.nodata.is_some(), ObjectKindConfig::Heightfield),
        (
            "georeferenced",
            c.georeferenced.is_some(),
            ObjectKindConfig::Heightfield,
        ),
    ];
    match only.iter().find(|(_, set, kind)| *set && *kind != c.kind) {
        Some((key, _, kind)) => Err(format!(
            "`{key}` applies to {} objects, not {}",
            format!("{kind:?}").to_lowercase(),
            format!("{:?}", c.kind).to_lowercase()
        )),
        None => Ok(()),
    }
}

/// A length given as one number (both axes) or two.
pub(super) fn pair(v: Option<&OneOrMany<f64>>, key: &str) -> std::result::Result<[f64; 2], String> {
    match v.map(|v| v.0.as_slice()) {
        None => Err(format!("`{key}` is required")),
        Some([a]) => Ok([*a, *a]),
        Some([a, b]) => Ok([*a, *b]),
        Some(v) => Err(format!("`{key}` has {} values: expected 1 or 2", v.len())),
    }
}
