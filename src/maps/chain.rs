//! `MapSet`: every map of a scene, attached to materials, and the evaluation of a hit through
//! them (docs/theory.md §5: "the material a map assigns may carry maps of its own, applied in
//! turn").
//!
//! # The chaining rule
//!
//! A material carries at most one *material-level* map (a [`MaterialMap`] or a [`MixtureMap`]:
//! it decides which materials are there) and at most one *curve-level* map (a [`TextureMap`] or
//! a [`CurveMap`]: it decides which curve of the material's family is used). A hit on material
//! `m`:
//!
//! 1. goes through `m`'s material-level map, if any. Each material it assigns, other than `m`
//!    itself, is evaluated in turn from step 1 with its share of the weight; a hole adds hole
//!    weight; `keep`, an unmapped point, or `m` itself go on to step 2 for `m`;
//! 2. takes its curve from `m`'s curve-level map (curve 0 without one, or off that map's image
//!    where its extend is `none`).
//!
//! Beside the chain, a material may carry one *normal-level* map (a bump or normal map: it
//! tilts the shading normal, [`MapSet::shading_normal`]) and one *spectrum-level* map (a
//! reflectance image: at step 2 it gives the texel's spectrum instead of a curve, or the
//! bilinear blend of four texels' spectra, and the curve-level map applies only off its image).
//!
//! Cycles (`a` assigns `b`, whose map assigns `a`) are refused when the set is built, as are
//! chains of more than [`MAX_CHAIN_DEPTH`] material-level maps and chains that could produce more
//! than [`MAX_CONTRIBUTIONS`] entries for one hit. So evaluation never allocates and never fails.

use super::evaluation::{Evaluation, MAX_CONTRIBUTIONS};
use super::kind::{
    BandWeights, Choice, CurveLevel, MaterialLevel, NormalLevel, SpectrumLevel, TemperatureLevel,
};
use super::lut::{Assignment, Target};
use super::mixture_map::Blend;
use super::registry::MaterialRegistry;
use super::{
    CurveLevelMap, MaterialLevelMap, NormalLevelMap, SpectrumLevelMap, TemperatureLevelMap,
};
use crate::error::{Error, Result};
use crate::geometry::MaterialId;
use crate::spectral::Wavelengths;
use crate::trace::Hit;

/// The most material-level maps one hit may pass through.
pub const MAX_CHAIN_DEPTH: usize = 8;

/// The maps attached to one material (indices into the set's map lists).
#[derive(Debug, Clone, Copy, Default)]
struct Slots {
    material_level: Option<usize>,
    curve_level: Option<usize>,
    normal_level: Option<usize>,
    spectrum_level: Option<usize>,
    temperature_level: Option<usize>,
}

/// Collects maps and their attachments, then checks the whole chain in [`MapSetBuilder::build`].
#[derive(Debug)]
pub struct MapSetBuilder<'r> {
    registry: &'r MaterialRegistry,
    slots: Vec<Slots>,
    material_level: Vec<MaterialLevelMap>,
    curve_level: Vec<CurveLevelMap>,
    normal_level: Vec<NormalLevelMap>,
    spectrum_level: Vec<SpectrumLevelMap>,
    temperature_level: Vec<TemperatureLevelMap>,
}

impl<'r> MapSetBuilder<'r> {
    pub fn new(registry: &'r MaterialRegistry) -> Self {
        MapSetBuilder {
            registry,
            slots: vec![Slots::default(); registry.len()],
            material_level: Vec::new(),
            curve_level: Vec::new(),
            normal_level: Vec::new(),
            spectrum_level: Vec::new(),
            temperature_level: Vec::new(),
        }
    }

    /// Attach a normal-level map (bump or normal map) to each of `materials`.
    pub fn add_normal_level(
        &mut self,
        map: impl Into<NormalLevelMap>,
        materials: &[MaterialId],
    ) -> Result<()> {
        let map = map.into();
        let index = self.normal_level.len();
        for &m in materials {
            let slot = &mut self.slots[m.index()];
            if let Some(other) = slot.normal_level {
                return Err(Error::invalid(format!(
                    "material '{}' gets two maps that tilt its normal, {} '{}' and {} '{}': a \
                     material carries at most one bump or normal map",
                    self.registry.name(m),
                    self.normal_level[other].label(),
                    self.normal_level[other].name(),
                    map.label(),
                    map.name()
                )));
            }
            slot.normal_level = Some(index);
        }
        self.normal_level.push(map);
        Ok(())
    }

    /// Attach a spectrum-level map (a reflectance image) to each of `materials`.
    pub fn add_spectrum_level(
        &mut self,
        map: impl Into<SpectrumLevelMap>,
        materials: &[MaterialId],
    ) -> Result<()> {
        let map = map.into();
        let index = self.spectrum_level.len();
        if index >= u16::MAX as usize {
            return Err(Error::invalid(format!(
                "too many image spectrum maps (at most {})",
                u16::MAX - 1
            )));
        }
        for &m in materials {
            let slot = &mut self.slots[m.index()];
            if let Some(other) = slot.spectrum_level {
                return Err(Error::invalid(format!(
                    "material '{}' gets two spectrum images, {} '{}' and {} '{}': a material \
                     carries at most one reflectance or radiance image map",
                    self.registry.name(m),
                    self.spectrum_level[other].label(),
                    self.spectrum_level[other].name(),
                    map.label(),
                    map.name()
                )));
            }
            slot.spectrum_level = Some(index);
        }
        self.spectrum_level.push(map);
        Ok(())
    }

    /// Attach a temperature-level map (a temperature map) to each of `materials`.
    pub fn add_temperature_level(
        &mut self,
        map: impl Into<TemperatureLevelMap>,
        materials: &[MaterialId],
    ) -> Result<()> {
        let map = map.into();
        let index = self.temperature_level.len();
        for &m in materials {
            let slot = &mut self.slots[m.index()];
            if let Some(other) = slot.temperature_level {
                return Err(Error::invalid(format!(
                    "material '{}' gets two temperature maps, '{}' and '{}': a material carries \
                     at most one",
                    self.registry.name(m),
                    self.temperature_level[other].name(),
                    map.name()
                )));
            }
            slot.temperature_level = Some(index);
        }
        self.temperature_level.push(map);
        Ok(())
    }

    /// Attach a material-level map to each of `materials` (one shared copy).
    pub fn add_material_level(
        &mut self,
        map: impl Into<MaterialLevelMap>,
        materials: &[MaterialId],
    ) -> Result<()> {
        let map = map.into();
        let index = self.material_level.len();
        for &m in materials {
            let slot = &mut self.slots[m.index()];
            if let Some(other) = slot.material_level {
                return Err(Error::invalid(format!(
                    "material '{}' gets two material-level maps, {} '{}' and {} '{}': a material \
                     carries at most one material or mixture map (chain further maps through the \
                     materials it assigns)",
                    self.registry.name(m),
                    self.material_level[other].label(),
                    self.material_level[other].name(),
                    map.label(),
                    map.name()
                )));
            }
            slot.material_level = Some(index);
        }
        self.material_level.push(map);
        Ok(())
    }

    /// Attach a curve-level map to `material`; the map's indices are checked against the
    /// material's family size.
    pub fn add_curve_level(
        &mut self,
        map: impl Into<CurveLevelMap>,
        material: MaterialId,
    ) -> Result<()> {
        let map = map.into();
        let name = self.registry.name(material);
        map.check_family(name, self.registry.n_curves(material))?;
        let slot = &mut self.slots[material.index()];
        if let Some(other) = slot.curve_level {
            return Err(Error::invalid(format!(
                "material '{name}' gets two curve-level maps, {} '{}' and {} '{}': a material \
                 carries at most one texture or curve map",
                self.curve_level[other].label(),
                self.curve_level[other].name(),
                map.label(),
                map.name()
            )));
        }
        slot.curve_level = Some(self.curve_level.len());
        self.curve_level.push(map);
        Ok(())
    }

    /// Check the chains (cycles, depth, capacity) and freeze the set.
    pub fn build(self) -> Result<MapSet> {
        let n = self.slots.len();
        let mut set = MapSet {
            names: self
                .registry
                .ids()
                .map(|m| self.registry.name(m).to_string())
                .collect(),
            slots: self.slots,
            material_level: self.material_level,
            curve_level: self.curve_level,
            normal_level: self.normal_level,
            spectrum_level: self.spectrum_level,
            temperature_level: self.temperature_level,
            uv_need: vec![None; n],
        };
        let mut state = vec![Visit::New; n];
        let mut path = Vec::new();
        for m in 0..n {
            set.analyse(MaterialId(m as u16), &mut state, &mut path)?;
        }
        set.uv_need = state
            .into_iter()
            .map(|s| match s {
                Visit::Done(info) => info.uv_map,
                _ => unreachable!("every material was analysed"),
            })
            .collect();
        Ok(set)
    }
}

/// What the chain analysis knows about a material.
#[derive(Debug, Clone, PartialEq)]
struct ChainInfo {
    /// Material-level maps on the longest chain from here.
    depth: usize,
    /// The most contributions one hit on this material can produce.
    leaves: usize,
    /// The first UV-projected map reachable from here (map name, material it is attached to).
    uv_map: Option<(String, String)>,
}

#[derive(Debug, Clone, PartialEq)]
enum Visit {
    New,
    InProgress,
    Done(ChainInfo),
}

/// Every map of a scene, by material; evaluates hits.
#[derive(Debug, Clone)]
pub struct MapSet {
    names: Vec<String>,
    slots: Vec<Slots>,
    material_level: Vec<MaterialLevelMap>,
    curve_level: Vec<CurveLevelMap>,
    normal_level: Vec<NormalLevelMap>,
    spectrum_level: Vec<SpectrumLevelMap>,
    temperature_level: Vec<TemperatureLevelMap>,
    /// Per material: the first UV map reachable from it (map, material).
    uv_need: Vec<Option<(String, String)>>,
}

impl MapSet {
    /// A set without maps: every hit keeps its material and uses curve 0.
    pub fn empty(registry: &MaterialRegistry) -> MapSet {
        MapSetBuilder::new(registry)
            .build()
            .expect("a set without maps has no chains to refuse")
    }

    /// Evaluate the maps at a hit (no allocation; see the module documentation for the rule).
    ///
    /// Most hits pass through material maps that assign one material each (or none) and end in
    /// one (material, curve) pair. That case is walked here as a plain loop down the chain and
    /// returns [`Evaluation::one`] directly; the first blend (a `mix` LUT rule or a mixture map)
    /// hands the rest of the chain to the general recursive walk, which then starts from the
    /// material reached with the whole weight 1 — exactly where the recursion would have been,
    /// since every step before it passed the full weight on.
    #[inline]
    pub fn evaluate(&self, hit: &Hit) -> Evaluation {
        let mut m = hit.material;
        // The chain from any material has at most MAX_CHAIN_DEPTH material-level maps and no
        // cycle (checked by `build`), so the loop always ends with a `break` or a `return`.
        for _ in 0..=MAX_CHAIN_DEPTH {
            let Some(i) = self.slots(m).material_level else {
                break;
            };
            let assignment = match self.material_level[i].choose(hit) {
                Choice::Assign(a) => a,
                Choice::Blend => return self.walk(hit, m, None),
            };
            match assignment {
                Assignment::Keep => break,
                Assignment::One(Target::Hole) => return Evaluation::HOLE,
                Assignment::One(Target::Material(t)) if t == m => break,
                Assignment::One(Target::Material(t)) => m = t,
                mix @ Assignment::Mix { .. } => return self.walk(hit, m, Some(mix)),
            }
        }
        if self.slots(m).spectrum_level.is_some() {
            let mut e = Evaluation::start();
            self.leaf(hit, m, 1.0, &mut e);
            e.finish();
            return e;
        }
        Evaluation::one(m, self.curve(hit, m))
    }

    /// The shading normal at a hit (docs/theory.md eq. 34): tilted by the bump or normal map of
    /// the surface's own material, or else of the material with the largest weight in
    /// `evaluation`; the hit's own shading normal where neither carries one or the map does
    /// not apply.
    #[inline]
    pub fn shading_normal(&self, hit: &Hit, evaluation: &Evaluation) -> glam::DVec3 {
        if self.normal_level.is_empty() {
            return hit.shading_normal;
        }
        let map = self.slots(hit.material).normal_level.or_else(|| {
            evaluation
                .largest()
                .and_then(|c| self.slots(c.material).normal_level)
        });
        map.and_then(|i| self.normal_level[i].normal_at(hit))
            .unwrap_or(hit.shading_normal)
    }

    /// Whether some material carries a temperature map.
    #[inline]
    pub fn has_temperature_maps(&self) -> bool {
        !self.temperature_level.is_empty()
    }

    /// The lowest and highest temperature (K) the temperature maps can give; `None` without
    /// temperature maps.
    pub fn temperature_range(&self) -> Option<(f64, f64)> {
        self.temperature_level
            .iter()
            .map(TemperatureLevel::range)
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    }

    /// The temperature (K) of `material`'s temperature map at a hit; `None` where it has none
    /// or the map does not apply there (the material's own `temperature` holds).
    #[inline]
    pub fn temperature(&self, material: MaterialId, hit: &Hit) -> Option<f32> {
        let i = self.slots(material).temperature_level?;
        self.temperature_level[i].temperature_at(hit)
    }

    /// The spectrum of texel `texel` of spectrum-level map `image` (a [`Contribution`]'s
    /// `image − 1` and `curve`), read in place.
    ///
    /// [`Contribution`]: super::Contribution
    #[inline]
    pub fn spectrum(&self, image: usize, texel: u32) -> &[f32] {
        self.spectrum_level[image].spectrum(texel)
    }

    /// The spectrum-level maps (reflectance images), in the order of [`Contribution::image`].
    ///
    /// [`Contribution::image`]: super::Contribution::image
    pub fn spectrum_maps(&self) -> &[SpectrumLevelMap] {
        &self.spectrum_level
    }

    /// Resample the texel spectra of every spectrum-level map onto the sensor's bands, once,
    /// when the scene is loaded: `bands(grid)` gives, for every sensor band, the indices into
    /// `grid` and their weights (the sensor's response, docs/theory.md eq. 26); `centres` are
    /// the band centres. Errors name the map.
    pub fn resample_spectra(
        &mut self,
        centres: &Wavelengths,
        bands: &dyn Fn(&Wavelengths) -> Result<BandWeights>,
    ) -> Result<()> {
        for map in &mut self.spectrum_level {
            let weights = bands(map.wavelengths()).map_err(|e| {
                Error::invalid(format!(
                    "{} '{}': its wavelengths do not cover the sensor's bands: {e}",
                    map.label(),
                    map.name()
                ))
            })?;
            map.resample(centres, &weights);
        }
        Ok(())
    }

    /// The general walk from material `m` with weight 1; `assignment` is what `m`'s material
    /// map gives at this hit when the caller has already computed it.
    #[inline(never)]
    fn walk(&self, hit: &Hit, m: MaterialId, assignment: Option<Assignment>) -> Evaluation {
        let mut e = Evaluation::start();
        match assignment {
            Some(a) => self.assigned(hit, m, a, 1.0, &mut e),
            None => self.visit(hit, m, 1.0, &mut e),
        }
        e.finish();
        e
    }

    /// The maps attached to `m` (none for an id outside the registry).
    #[inline]
    fn slots(&self, m: MaterialId) -> Slots {
        self.slots.get(m.index()).copied().unwrap_or_default()
    }

    /// Step 1 of the rule for material `m` reached with weight `w`.
    fn visit(&self, hit: &Hit, m: MaterialId, w: f64, acc: &mut Evaluation) {
        match self.slots(m).material_level {
            None => self.leaf(hit, m, w, acc),
            Some(i) => {
                let map = &self.material_level[i];
                match map.choose(hit) {
                    Choice::Assign(a) => self.assigned(hit, m, a, w, acc),
                    Choice::Blend => self.blended(hit, m, map.blend(hit), w, acc),
                }
            }
        }
    }

    /// Step 1 for material `m` whose material-level map gave the fractions `blend`.
    fn blended(&self, hit: &Hit, m: MaterialId, blend: Blend, w: f64, acc: &mut Evaluation) {
        for &(t, a) in blend.materials() {
            self.target(hit, m, Target::Material(t), w * a, acc);
        }
        if blend.keep > 0.0 {
            self.leaf(hit, m, w * blend.keep, acc);
        }
    }

    /// Step 1 for material `m` whose material map gave `assignment`.
    fn assigned(
        &self,
        hit: &Hit,
        m: MaterialId,
        assignment: Assignment,
        w: f64,
        acc: &mut Evaluation,
    ) {
        match assignment {
            Assignment::Keep => self.leaf(hit, m, w, acc),
            Assignment::One(t) => self.target(hit, m, t, w, acc),
            Assignment::Mix {
                low,
                high,
                weight_high,
            } => {
                self.target(hit, m, low, w * (1.0 - weight_high), acc);
                self.target(hit, m, high, w * weight_high, acc);
            }
        }
    }

    fn target(&self, hit: &Hit, m: MaterialId, t: Target, w: f64, acc: &mut Evaluation) {
        match t {
            Target::Hole => acc.add_hole(w),
            Target::Material(t) if t == m => self.leaf(hit, m, w, acc),
            Target::Material(t) => self.visit(hit, t, w, acc),
        }
    }

    /// Step 2: material `m` with weight `w` takes its texel spectra (a spectrum-level map on
    /// its image) or its curve.
    fn leaf(&self, hit: &Hit, m: MaterialId, w: f64, acc: &mut Evaluation) {
        if let Some(i) = self.slots(m).spectrum_level
            && let Some(texels) = self.spectrum_level[i].texels_at(hit)
        {
            for (texel, tw) in texels.iter() {
                acc.push_from(w * tw, m, i as u16 + 1, texel);
            }
            return;
        }
        acc.push(w, m, self.curve(hit, m));
    }

    /// The curve of material `m` at the hit: from its curve-level map, or curve 0 without one
    /// (or off that map's image where its extend is `none`).
    #[inline]
    fn curve(&self, hit: &Hit, m: MaterialId) -> u32 {
        self.slots(m)
            .curve_level
            .and_then(|i| self.curve_level[i].curve_at(hit))
            .unwrap_or(0)
    }

    /// Refuse geometry without texture coordinates when a UV-projected map can be reached from
    /// its material: call it for every object when the scene is loaded.
    pub fn check_geometry(&self, material: MaterialId, object: &str, has_uvs: bool) -> Result<()> {
        if has_uvs {
            return Ok(());
        }
        match self.uv_need.get(material.index()).and_then(Option::as_ref) {
            None => Ok(()),
            Some((map, on)) => {
                let via = if *on == self.names[material.index()] {
                    String::new()
                } else {
                    format!(" (through material '{on}', which a map of it assigns)")
                };
                Err(Error::invalid(format!(
                    "object '{object}' has no texture coordinates (OBJ vt), but its material '{}' \
                     uses the UV-projected map '{map}'{via}: give the object UVs or use a drape \
                     projector",
                    self.names[material.index()]
                )))
            }
        }
    }

    /// Depth-first analysis of the chain from `m`: cycle detection, depth, capacity, UV need.
    fn analyse(
        &self,
        m: MaterialId,
        state: &mut Vec<Visit>,
        path: &mut Vec<(MaterialId, String)>,
    ) -> Result<ChainInfo> {
        match &state[m.index()] {
            Visit::Done(info) => return Ok(info.clone()),
            Visit::InProgress => {
                let start = path.iter().position(|(p, _)| *p == m).unwrap_or(0);
                let cycle: Vec<String> = path[start..]
                    .iter()
                    .map(|(p, map)| format!("'{}' (map '{map}')", self.names[p.index()]))
                    .collect();
                return Err(Error::invalid(format!(
                    "maps form a cycle: {} → '{}' again: a material may not be assigned back \
                     by the maps it leads to",
                    cycle.join(" → "),
                    self.names[m.index()]
                )));
            }
            Visit::New => {}
        }
        state[m.index()] = Visit::InProgress;
        let slots = self.slots[m.index()];
        let own_uv = slots
            .curve_level
            .map(|i| &self.curve_level[i])
            .filter(|c| c.projector().needs_uvs())
            .map(|c| c.name().to_string())
            .or_else(|| {
                slots
                    .material_level
                    .map(|i| &self.material_level[i])
                    .filter(|c| c.projector().needs_uvs())
                    .map(|c| c.name().to_string())
            })
            .or_else(|| {
                let levels = slots.normal_level.map(|i| {
                    let map = &self.normal_level[i];
                    (map.projector().needs_uvs(), map.name())
                });
                let spectra = slots.spectrum_level.map(|i| {
                    let map = &self.spectrum_level[i];
                    (map.projector().needs_uvs(), map.name())
                });
                let temperatures = slots.temperature_level.map(|i| {
                    let map = &self.temperature_level[i];
                    (map.projector().needs_uvs(), map.name())
                });
                levels
                    .into_iter()
                    .chain(spectra)
                    .chain(temperatures)
                    .find(|(uv, _)| *uv)
                    .map(|(_, name)| name.to_string())
            })
            .map(|map| (map, self.names[m.index()].clone()));
        // The contributions of `m` itself at step 2: its texels where it carries a spectrum
        // image (four with bilinear sampling), else one curve.
        let own = slots
            .spectrum_level
            .map_or(1, |i| self.spectrum_level[i].max_texels());
        let mut info = ChainInfo {
            depth: 0,
            leaves: own,
            uv_map: own_uv,
        };
        if let Some(i) = slots.material_level {
            let map = &self.material_level[i];
            path.push((m, map.name().to_string()));
            // Leaves of one assigned target, and the chain below it.
            let mut child = |t: Target, info: &mut ChainInfo| -> Result<usize> {
                match t {
                    Target::Hole => Ok(0),
                    Target::Material(t) if t == m => Ok(own),
                    Target::Material(t) => {
                        let c = self.analyse(t, state, path)?;
                        info.depth = info.depth.max(c.depth);
                        if info.uv_map.is_none() {
                            info.uv_map = c.uv_map.clone();
                        }
                        Ok(c.leaves)
                    }
                }
            };
            let mut leaves = own; // `keep` or an unmapped point
            for outcome in map.outcomes() {
                let mut sum = if outcome.keeps { own } else { 0 };
                for t in outcome.targets {
                    sum += child(t, &mut info)?;
                }
                leaves = leaves.max(sum);
            }
            path.pop();
            info.depth += 1;
            info.leaves = leaves;
            if info.depth > MAX_CHAIN_DEPTH {
                return Err(Error::invalid(format!(
                    "the maps starting at material '{}' (map '{}') chain more than \
                     {MAX_CHAIN_DEPTH} material-level maps: shorten the chain",
                    self.names[m.index()],
                    map.name()
                )));
            }
            if info.leaves > MAX_CONTRIBUTIONS {
                return Err(Error::invalid(format!(
                    "a hit on material '{}' (map '{}') can blend up to {} material/curve pairs \
                     through its chain of maps: at most {MAX_CONTRIBUTIONS} are supported (use \
                     fewer mixture materials or the `nearest` rule instead of `mix`)",
                    self.names[m.index()],
                    map.name(),
                    info.leaves
                )));
            }
        }
        state[m.index()] = Visit::Done(info.clone());
        Ok(info)
    }
}

// A map set is shared by every render thread.
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<MapSet>();
};

#[cfg(test)]
mod tests {
    use glam::{DVec2, DVec3};

    use super::*;
    use crate::io::raster::{Raster, Samples};
    use crate::maps::{DcLut, LutEntry, MaterialMap, MixtureMap, TextureMap, UnlistedRule};
    use crate::project::{DrapeProjector, Extend, Origin, Projector, Sampling, TexelFrame};
    use crate::select::splitmix64;

    fn drape(w: usize, h: usize, gsd: f64, extend: Extend) -> Projector {
        let frame = TexelFrame::new(w, h).with_extend(extend, extend);
        let p = DrapeProjector::new(DVec2::ZERO, DVec2::splat(gsd), Origin::UpperLeft, frame);
        Projector::Drape(p.unwrap())
    }

    /// Every kind of step `evaluate`'s loop meets, at the top and one or two maps down the
    /// chain: single assignments, `keep`, a map assigning the surface's own material, a hole,
    /// `mix` (partly into a hole), and a mixture map (zero texels, off its image under `none`).
    fn every_step() -> (MapSet, MaterialId) {
        let mut reg = MaterialRegistry::new();
        let [top, a, b, c, d, e] = ["top", "a", "b", "c", "d", "e"].map(|n| reg.add(n, 5).unwrap());
        let dcs: Vec<u8> = (0..64u64).map(|i| (splitmix64(i) % 9) as u8 * 10).collect();
        let classes = Raster::new(8, 8, 1, Samples::U8(dcs), "classes.png").unwrap();
        let exact = |v: &[(u32, Target)]| v.iter().map(|&(dc, t)| LutEntry::exact(dc, t)).collect();
        let m = |id| Target::Material(id);
        // top: 0 → a, 20 → top itself, 40 → hole, 60 → b, 80 → c; the rest mix their neighbours.
        let top_lut = exact(&[
            (0, m(a)),
            (20, m(top)),
            (40, Target::Hole),
            (60, m(b)),
            (80, m(c)),
        ]);
        let top_lut = DcLut::new(top_lut, UnlistedRule::Mix, 8).unwrap();
        // a (one step down): d, e or a hole, blended in between; c: e or d, else kept.
        let a_lut = exact(&[(0, m(d)), (30, m(e)), (60, Target::Hole)]);
        let a_lut = DcLut::new(a_lut, UnlistedRule::Mix, 8).unwrap();
        let c_lut = DcLut::new(exact(&[(10, m(e)), (70, m(d))]), UnlistedRule::Keep, 8).unwrap();
        let fractions: Vec<f32> = (0..2 * 9)
            .map(|i| (splitmix64(100 + i) % 3) as f32)
            .collect();
        let mixture = Raster::new(3, 3, 2, Samples::F32(fractions), "mix.envi").unwrap();
        let mut builder = MapSetBuilder::new(&reg);
        let top_map = MaterialMap::new("top", &classes, drape(8, 8, 2.0, Extend::Repeat), &top_lut);
        builder
            .add_material_level(top_map.unwrap(), &[top])
            .unwrap();
        let a_map = MaterialMap::new("a", &classes, drape(8, 8, 0.7, Extend::Mirror), &a_lut);
        builder.add_material_level(a_map.unwrap(), &[a]).unwrap();
        let c_map = MaterialMap::new("c", &classes, drape(8, 8, 1.1, Extend::Clamp), &c_lut);
        builder.add_material_level(c_map.unwrap(), &[c]).unwrap();
        let mix_p = drape(3, 3, 1.5, Extend::None);
        let mix = MixtureMap::new("mix", &mixture, mix_p, Sampling::Bilinear, vec![d, e]);
        builder.add_material_level(mix.unwrap(), &[b]).unwrap();
        for (i, &on) in [c, d, e].iter().enumerate() {
            let p = drape(16, 16, 0.25 + i as f64, Extend::Repeat);
            let t = TextureMap::random("soil", p, i as u64, 77, 5);
            builder.add_curve_level(t, on).unwrap();
        }
        (builder.build().unwrap(), top)
    }

    #[test]
    fn the_single_material_loop_equals_the_general_walk_bit_for_bit() {
        let (set, top) = every_step();
        let (mut holes, mut blends, mut singles) = (0, 0, 0);
        for i in 0..20_000u64 {
            let h = splitmix64(i);
            let x = (h & 0xFFFF) as f64 / 256.0 - 64.0;
            let y = (h >> 48) as f64 / 256.0 - 64.0;
            let hit = Hit::at_point(DVec3::new(x, y, 0.0), top);
            let fast = set.evaluate(&hit);
            let general = set.walk(&hit, top, None);
            // Bit for bit: the same entries, in the same order, with the same f32 weights.
            let bits = |e: &Evaluation| {
                e.contributions()
                    .iter()
                    .map(|c| (c.weight.to_bits(), c.material, c.curve))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&fast), bits(&general), "hit at ({x}, {y})");
            assert_eq!(fast.is_hole(), general.is_hole());
            match fast.contributions().len() {
                0 => holes += 1,
                1 => singles += 1,
                _ => blends += 1,
            }
        }
        // The hits exercised every outcome.
        assert!(
            holes > 100 && blends > 100 && singles > 100,
            "{holes} {blends} {singles}"
        );
    }
}
