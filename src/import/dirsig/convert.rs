//! DIRSIG material database and map list → a mottle scene file.
//!
//! Materials keep their DIRSIG names (made unique with their ID where two share one) and read
//! their `.ems` files directly (reflectance = 1 − emissivity, as `docs/formats-curves.md` describes); maps become
//! `[[map]]` tables attached by name; what mottle cannot carry is listed in [`Import::notes`] and
//! in the generated file's comments. DIRSIG's geometry, platform and sensor files are not read,
//! so the scene gets placeholder sections that render: one square plane (a *swatch*) per
//! material side by side, seen by a nadir orthographic camera, and sensor bands every 10 nm over
//! 0.4–2.5 µm within the range every curve file covers. `docs/dirsig.md` is the reference.

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use serde::Serialize;

use super::maplist::{DirsigMap, MapKind, SceneMaps};
use super::material_db::MaterialDatabase;
use crate::error::{Error, Result};
use crate::io::atomic::stage_atomic;
use crate::io::curves::{ReadOptions, ems::format_ems, read_curves};
use crate::maps::{
    DcSpec, LutEntryConfig, MapConfig, MaterialMapConfig, TextureBandConfig, TextureMapConfig,
    UnlistedRule, WavelengthSpec,
};
use crate::project::Sampling;
use crate::spectral::CurveFamily;

/// World size of one material swatch (a square plane) in the placeholder geometry.
pub const SWATCH_SIZE: f64 = 100.0;
/// Camera pixels across one swatch.
const SWATCH_PIXELS: u32 = 64;
/// The placeholder sensor: this range, clipped to what every curve file covers.
const SENSOR_RANGE_UM: (f64, f64) = (0.4, 2.5);
const SENSOR_STEP_UM: f64 = 0.01;

/// What the caller asks of the conversion.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// The scene file to write (its folder anchors the relative paths written into it).
    pub output: PathBuf,
    /// Bridge runs of emissivity exactly 0 by linear interpolation instead of keeping them
    /// (as reflectance 1).
    pub ems_zero_as_gap: bool,
}

/// A run of emissivity exactly 0 inside a curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZeroRun {
    pub file: PathBuf,
    /// 0-based curve index (DIRSIG's numbering) and the curve's name.
    pub curve: usize,
    pub curve_name: String,
    pub from_um: f64,
    pub to_um: f64,
    pub samples: usize,
}

/// The converted scene, not yet written.
#[derive(Debug, Clone)]
pub struct Import {
    pub output: PathBuf,
    pub scene_toml: String,
    /// Curve files with bridged zero runs, written beside the scene (`--ems-zero-as-gap`).
    pub extra_files: Vec<(PathBuf, String)>,
    /// What the inputs hold that mottle cannot carry.
    pub notes: Vec<String>,
    /// Things to check (zero runs).
    pub warnings: Vec<String>,
    pub zero_runs: Vec<ZeroRun>,
    /// (DIRSIG ID, mottle material name), in database order.
    pub materials: Vec<(i64, String)>,
    /// Maps converted (disabled ones included, written commented out).
    pub maps: usize,
}

impl Import {
    /// Write the scene (and any bridged curve files) atomically: all are staged under temporary
    /// names first, then renamed, so a failure leaves no half-written output.
    pub fn write(&self) -> Result<()> {
        let mut staged = Vec::with_capacity(self.extra_files.len() + 1);
        for (p, text) in &self.extra_files {
            staged.push(stage_atomic(p, text.as_bytes())?);
        }
        staged.push(stage_atomic(&self.output, self.scene_toml.as_bytes())?);
        for s in staged {
            s.commit()?;
        }
        Ok(())
    }
}

/// Convert the inputs: one material database (`.mat`), optionally with one scene file (`.scene`
/// or `.xml`) whose `<maplist>` is converted against it.
pub fn import_dirsig(inputs: &[PathBuf], opts: &ImportOptions) -> Result<Import> {
    let mut db: Option<MaterialDatabase> = None;
    let mut scene: Option<SceneMaps> = None;
    for p in inputs {
        let text = crate::io::text::read_text(p)?;
        if text.trim_start().starts_with('<') {
            if scene.is_some() {
                return Err(Error::usage(format!(
                    "{}: a second scene file; give one scene file and one material database",
                    p.display()
                )));
            }
            scene = Some(SceneMaps::parse(&text, p)?);
        } else {
            if db.is_some() {
                return Err(Error::usage(format!(
                    "{}: a second material database; give one .mat file",
                    p.display()
                )));
            }
            db = Some(MaterialDatabase::parse(&text, p)?);
        }
    }
    let Some(db) = db else {
        return Err(Error::usage(
            "no material database: the map list names material IDs, give the scene's .mat file too",
        ));
    };
    Converter::new(&db, scene.as_ref(), opts)?.finish()
}

/// One material as it will be written.
struct Material {
    id: i64,
    name: String,
    line: usize,
    /// The curve file to reference (the `.ems` itself, or its bridged copy) and the family read.
    curves: Option<(PathBuf, CurveFamily)>,
    /// The `.ems` as written in the database.
    ems_written: Option<String>,
}

struct Converter<'a> {
    db: &'a MaterialDatabase,
    scene: Option<&'a SceneMaps>,
    opts: &'a ImportOptions,
    out_dir: PathBuf,
    materials: Vec<Material>,
    notes: Vec<String>,
    warnings: Vec<String>,
    zero_runs: Vec<ZeroRun>,
    extra_files: Vec<(PathBuf, String)>,
}

impl<'a> Converter<'a> {
    fn new(
        db: &'a MaterialDatabase,
        scene: Option<&'a SceneMaps>,
        opts: &'a ImportOptions,
    ) -> Result<Self> {
        let out_dir = match opts.output.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut c = Converter {
            db,
            scene,
            opts,
            out_dir,
            materials: Vec::new(),
            notes: db.not_carried.clone(),
            warnings: Vec::new(),
            zero_runs: Vec::new(),
            extra_files: Vec::new(),
        };
        if let Some(s) = scene {
            c.notes.extend(s.not_carried.iter().cloned());
        }
        c.read_materials()?;
        Ok(c)
    }

    fn read_materials(&mut self) -> Result<()> {
        let db_dir = self.db.path.parent().unwrap_or(Path::new(""));
        for e in &self.db.entries {
            // Unique, non-reserved names: a shared or reserved one gets its ID appended.
            let shared = self.db.entries.iter().filter(|o| o.name == e.name).count() > 1;
            let name = if shared || e.name == crate::maps::NULL_MATERIAL {
                let n = format!("{} (ID {})", e.name, e.id);
                self.notes.push(format!(
                    "{}:{}: material {} is written as '{n}' ('{}' is {})",
                    self.db.path.display(),
                    e.line,
                    e.id,
                    e.name,
                    if shared {
                        "shared by several IDs"
                    } else {
                        "reserved for holes"
                    }
                ));
                n
            } else {
                e.name.clone()
            };
            let curves = match &e.emissivity {
                None => None,
                Some((written, line)) => {
                    let as_written = db_dir.join(written);
                    let flat = Path::new(written).file_name().map(|f| db_dir.join(f));
                    let path = if as_written.is_file() {
                        as_written
                    } else if let Some(f) = flat.filter(|f| f.is_file()) {
                        f
                    } else {
                        return Err(Error::parse(
                            &self.db.path,
                            Some(*line),
                            format!(
                                "material {} '{}': emissivity file {written} not found (looked for {} and, by its name alone, in {})",
                                e.id,
                                e.name,
                                as_written.display(),
                                db_dir.display()
                            ),
                        ));
                    };
                    let family = read_curves(&path, &ReadOptions::default())?.family;
                    Some(self.zero_runs_of(path, family)?)
                }
            };
            self.materials.push(Material {
                id: e.id,
                name,
                line: e.line,
                curves,
                ems_written: e.emissivity.as_ref().map(|(w, _)| w.clone()),
            });
        }
        Ok(())
    }

    /// Report the runs of emissivity exactly 0 (reflectance exactly 1: the `.ems` reader takes
    /// the complement on the decimal text, so ε = 0 gives ρ = 1 bit for bit) and, with
    /// `--ems-zero-as-gap`, bridge them.
    fn zero_runs_of(
        &mut self,
        path: PathBuf,
        family: CurveFamily,
    ) -> Result<(PathBuf, CurveFamily)> {
        let wl = family.wavelengths().as_slice().to_vec();
        let mut values = family.values().to_vec();
        let n = wl.len();
        let mut found = false;
        for k in 0..family.n_curves() {
            let curve = &mut values[k * n..(k + 1) * n];
            let mut i = 0;
            while i < n {
                if curve[i] != 1.0 {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < n && curve[i] == 1.0 {
                    i += 1;
                }
                let run = ZeroRun {
                    file: path.clone(),
                    curve: k,
                    curve_name: family.names()[k].clone(),
                    from_um: wl[start],
                    to_um: wl[i - 1],
                    samples: i - start,
                };
                let whole = start == 0 && i == n;
                if self.opts.ems_zero_as_gap && !whole {
                    bridge(curve, &wl, start, i);
                    found = true;
                }
                self.zero_runs.push(run);
            }
        }
        let runs: Vec<&ZeroRun> = self.zero_runs.iter().filter(|r| r.file == path).collect();
        if !runs.is_empty() {
            self.warnings.push(zero_run_warning(
                &path,
                &runs,
                family.n_curves(),
                self.opts.ems_zero_as_gap,
            ));
        }
        if !found {
            return Ok((path, family));
        }
        let bridged = CurveFamily::new(
            family.wavelengths().clone(),
            family.names().to_vec(),
            values,
        )?;
        let stem = self
            .opts
            .output
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let file = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = self.out_dir.join(format!("{stem}.{file}.bridged.ems"));
        self.extra_files.push((out.clone(), format_ems(&bridged)));
        Ok((out, bridged))
    }

    fn name_of(&self, id: i64) -> Option<&str> {
        self.materials
            .iter()
            .find(|m| m.id == id)
            .map(|m| m.name.as_str())
    }

    fn id_list(&self) -> String {
        self.materials
            .iter()
            .map(|m| m.id.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// A material ID of the map list → its name, or an error at the line that names it.
    fn resolve(&self, scene: &SceneMaps, id: i64, line: usize) -> Result<String> {
        self.name_of(id).map(str::to_string).ok_or_else(|| {
            Error::parse(
                &scene.path,
                Some(line),
                format!(
                    "material ID {id} is in no MATERIAL_ENTRY of {} (IDs: {})",
                    self.db.path.display(),
                    self.id_list()
                ),
            )
        })
    }

    fn existing_image(&self, scene: &SceneMaps, image: &Path, line: usize) -> Result<PathBuf> {
        if image.is_file() {
            Ok(self.relative(image))
        } else {
            Err(Error::parse(
                &scene.path,
                Some(line),
                format!(
                    "map image {} not found (image paths are relative to the map directory {})",
                    image.display(),
                    scene.map_directory.display()
                ),
            ))
        }
    }

    /// One DIRSIG map as a mottle map config.
    fn map(&self, scene: &SceneMaps, m: &DirsigMap, index: usize) -> Result<MapConfig> {
        let name = m
            .name
            .clone()
            .unwrap_or_else(|| format!("dirsig map {}", index + 1));
        let attach_to = m
            .matids
            .iter()
            .map(|&(id, line)| self.resolve(scene, id, line))
            .collect::<Result<Vec<_>>>()?;
        Ok(match &m.kind {
            MapKind::Material { mixing, lut, image } => MapConfig::Material(MaterialMapConfig {
                name: Some(name),
                attach_to,
                image: self.existing_image(scene, image, m.line)?,
                band: None,
                projector: m.projector.clone(),
                sampling: Sampling::Nearest,
                unlisted: if *mixing {
                    UnlistedRule::Mix
                } else {
                    UnlistedRule::Nearest
                },
                lut: lut
                    .iter()
                    .map(|&(dc, id, line)| {
                        Ok(LutEntryConfig {
                            dc: DcSpec::One(dc),
                            material: self.resolve(scene, id, line)?,
                        })
                    })
                    .collect::<Result<Vec<_>>>()?,
            }),
            MapKind::Texture { bands } => {
                if let Some(&(id, line)) = m.matids.iter().find(|(id, _)| {
                    self.materials
                        .iter()
                        .any(|mat| mat.id == *id && mat.curves.is_none())
                }) {
                    return Err(Error::parse(
                        &scene.path,
                        Some(line),
                        format!(
                            "texture map '{name}' applies to material {id} '{}', which has no emissivity file: a texture map chooses among a material's curves",
                            self.name_of(id).unwrap_or_default()
                        ),
                    ));
                }
                MapConfig::Texture(TextureMapConfig {
                    name: Some(name),
                    attach_to,
                    projector: m.projector.clone(),
                    sampling: Sampling::Nearest,
                    bands: bands
                        .iter()
                        .map(|b| {
                            Ok(TextureBandConfig {
                                image: self.existing_image(scene, &b.image, m.line)?,
                                band: None,
                                bandpass: [
                                    WavelengthSpec::Micrometres(b.min_um),
                                    WavelengthSpec::Micrometres(b.max_um),
                                ],
                            })
                        })
                        .collect::<Result<Vec<_>>>()?,
                    random: None,
                })
            }
        })
    }

    /// `path` as the scene file should reference it: relative to the output folder.
    fn relative(&self, path: &Path) -> PathBuf {
        relative_path(path, &self.out_dir)
    }

    fn finish(self) -> Result<Import> {
        // Maps first: their errors stop the conversion before anything is composed.
        let mut maps = Vec::new();
        if let Some(scene) = self.scene {
            for (i, m) in scene.maps.iter().enumerate() {
                maps.push((m, self.map(scene, m, i)?));
            }
            // mottle applies one material-level and one curve-level map per material.
            for (i, (a, ca)) in maps.iter().enumerate() {
                for (b, cb) in &maps[..i] {
                    let level = |c: &MapConfig| matches!(c, MapConfig::Material(_));
                    if !(a.enabled && b.enabled) || level(ca) != level(cb) {
                        continue;
                    }
                    if let Some(&(id, line)) = a
                        .matids
                        .iter()
                        .find(|(id, _)| b.matids.iter().any(|(o, _)| o == id))
                    {
                        return Err(Error::parse(
                            &scene.path,
                            Some(line),
                            format!(
                                "material {id} gets a second {} (the first is at line {}): mottle applies one material map and one texture map per material",
                                ca.kind().label(),
                                b.line
                            ),
                        ));
                    }
                }
            }
        }
        let with_curves: Vec<&CurveFamily> = self
            .materials
            .iter()
            .filter_map(|m| m.curves.as_ref().map(|(_, f)| f))
            .collect();
        if with_curves.is_empty() {
            return Err(Error::parse(
                &self.db.path,
                None,
                "no MATERIAL_ENTRY has an emissivity file: there is nothing to render",
            ));
        }
        let lo = with_curves
            .iter()
            .map(|f| f.wavelengths().first())
            .fold(f64::MIN, f64::max);
        let hi = with_curves
            .iter()
            .map(|f| f.wavelengths().last())
            .fold(f64::MAX, f64::min);
        if lo >= hi {
            return Err(Error::invalid(format!(
                "the curve files of {} share no wavelength range (the common part would be {lo}–{hi} µm): a scene's sensor must lie within every material's curves",
                self.db.path.display()
            )));
        }
        let (start, stop, step) = sensor_range(lo, hi);

        // A swatch for every material that can show something: curves of its own, or a
        // (enabled) material map that fills it.
        let filled_by_map = |name: &str| {
            maps.iter().any(|(m, c)| {
                m.enabled
                    && matches!(c, MapConfig::Material(mm) if mm.attach_to.iter().any(|a| a == name))
            })
        };
        let swatches: Vec<&Material> = self
            .materials
            .iter()
            .filter(|m| m.curves.is_some() || filled_by_map(&m.name))
            .collect();

        let mut t = String::new();
        let sources: Vec<String> = std::iter::once(&self.db.path)
            .chain(self.scene.map(|s| &s.path))
            .map(|p| p.display().to_string())
            .collect();
        let _ = writeln!(
            t,
            "# Converted by `mottle import dirsig` from {}.",
            sources.join(" and ")
        );
        let _ = writeln!(
            t,
            "# docs/dirsig.md says how every DIRSIG element is mapped."
        );
        if self.notes.is_empty() {
            let _ = writeln!(t, "#\n# Everything the inputs hold was carried over.");
        } else {
            let _ = writeln!(t, "#\n# Not carried (mottle has no equivalent yet):");
            for n in &self.notes {
                let _ = writeln!(t, "#   - {n}");
            }
        }
        if !self.warnings.is_empty() {
            let _ = writeln!(t, "#\n# Warnings:");
            for w in &self.warnings {
                let _ = writeln!(t, "#   - {w}");
            }
        }
        let _ = writeln!(
            t,
            "#\n# DIRSIG's geometry, platform and sensor files are not converted: the [sensor], [camera]\n# and [[object]] sections below are placeholders that render every material on a {SWATCH_SIZE} m\n# square swatch, side by side along x. Replace them with the scene's own.\n"
        );
        let _ = writeln!(t, "[sensor]");
        let _ = writeln!(
            t,
            "# Every {} nm within {}–{} µm and the range all curve files cover ({}–{} µm).",
            round_um(step * 1000.0),
            SENSOR_RANGE_UM.0,
            SENSOR_RANGE_UM.1,
            round_um(lo),
            round_um(hi)
        );
        let _ = writeln!(
            t,
            "start = {}\nstop = {}\nstep = {}\n",
            round_um(start),
            round_um(stop),
            step
        );
        let n = swatches.len().max(1) as f64;
        let _ = writeln!(t, "[camera]\nkind = \"orthographic\"");
        let _ = writeln!(
            t,
            "centre = [{}, {}]",
            n * SWATCH_SIZE / 2.0,
            SWATCH_SIZE / 2.0
        );
        let _ = writeln!(t, "gsd = {}", SWATCH_SIZE / SWATCH_PIXELS as f64);
        let _ = writeln!(
            t,
            "width = {}\nheight = {SWATCH_PIXELS}\n",
            swatches.len().max(1) as u32 * SWATCH_PIXELS
        );
        for m in &self.materials {
            let _ = write!(
                t,
                "# DIRSIG material ID {} ({}:{})",
                m.id,
                self.db.path.display(),
                m.line
            );
            match &m.ems_written {
                Some(w) => {
                    let _ = writeln!(t, ", emissivity file {w} (reflectance = 1 − emissivity)");
                }
                None => {
                    let _ = writeln!(
                        t,
                        ": no emissivity file, so no curves of its own: only material maps fill it"
                    );
                }
            }
            let _ = writeln!(t, "[[material]]\nname = {}", quote(&m.name));
            if let Some((p, _)) = &m.curves {
                let _ = writeln!(
                    t,
                    "curves = {}",
                    quote(&self.relative(p).display().to_string())
                );
            }
            t.push('\n');
        }
        for (m, config) in &maps {
            let _ = writeln!(
                t,
                "# DIRSIG <{}> at {}:{}",
                match m.kind {
                    MapKind::Material { .. } => "materialmap",
                    MapKind::Texture { .. } => "texturemap",
                },
                self.scene
                    .map(|s| s.path.display().to_string())
                    .unwrap_or_default(),
                m.line
            );
            #[derive(Serialize)]
            struct One<'c> {
                map: [&'c MapConfig; 1],
            }
            let table = toml::to_string(&One { map: [config] }).map_err(|e| {
                Error::invalid(format!(
                    "writing map '{}': {e}",
                    config.name().unwrap_or_default()
                ))
            })?;
            if m.enabled {
                t.push_str(&table);
            } else {
                let _ = writeln!(
                    t,
                    "# enabled=\"false\" in DIRSIG: written commented out; uncomment to use it."
                );
                for l in table.lines() {
                    let _ = writeln!(t, "# {l}");
                }
            }
            t.push('\n');
        }
        for (i, m) in swatches.iter().enumerate() {
            let _ = writeln!(
                t,
                "[[object]]\nkind = \"plane\"\nname = {}\nsize = {SWATCH_SIZE}\nmaterial = {}\ntranslate = [{}, {}, 0.0]\n",
                quote(&format!("swatch {}", m.name)),
                quote(&m.name),
                (i as f64 + 0.5) * SWATCH_SIZE,
                SWATCH_SIZE / 2.0
            );
        }
        let no_swatch: Vec<String> = self
            .materials
            .iter()
            .filter(|m| m.curves.is_none() && !filled_by_map(&m.name))
            .map(|m| format!("{} '{}'", m.id, m.name))
            .collect();
        if !no_swatch.is_empty() {
            let _ = writeln!(
                t,
                "# No swatch for material(s) {}: no curves and no material map fills them.",
                no_swatch.join(", ")
            );
        }
        Ok(Import {
            output: self.opts.output.clone(),
            scene_toml: t,
            extra_files: self.extra_files,
            notes: self.notes,
            warnings: self.warnings,
            zero_runs: self.zero_runs,
            materials: self
                .materials
                .iter()
                .map(|m| (m.id, m.name.clone()))
                .collect(),
            maps: maps.len(),
        })
    }
}

/// One warning for the zero runs of a file: every run named by curve and range (the first
/// [`LISTED_RUNS`] of them; `--json` has all), and what was done with them.
fn zero_run_warning(path: &Path, runs: &[&ZeroRun], n_curves: usize, bridged: bool) -> String {
    let mut curves: Vec<usize> = runs.iter().map(|r| r.curve).collect();
    curves.dedup();
    let listed: Vec<String> = runs
        .iter()
        .take(LISTED_RUNS)
        .map(|r| {
            let range = if r.from_um == r.to_um {
                format!("{} µm", round_um(r.from_um))
            } else {
                format!("{}–{} µm", round_um(r.from_um), round_um(r.to_um))
            };
            format!("curve {} ({}) at {range}", r.curve, r.curve_name)
        })
        .collect();
    let lo = runs.iter().map(|r| r.from_um).fold(f64::MAX, f64::min);
    let hi = runs.iter().map(|r| r.to_um).fold(f64::MIN, f64::max);
    format!(
        "{}: emissivity is exactly 0 (reflectance 1) in {} run{} of {} of its {n_curves} curves, within {}–{} µm: {}{}; {}",
        path.display(),
        runs.len(),
        if runs.len() == 1 { "" } else { "s" },
        curves.len(),
        round_um(lo),
        round_um(hi),
        listed.join(", "),
        if runs.len() > LISTED_RUNS {
            format!(" and {} more (--json lists all)", runs.len() - LISTED_RUNS)
        } else {
            String::new()
        },
        if bridged {
            "bridged by linear interpolation between the neighbouring samples (--ems-zero-as-gap; a run at a curve end takes its one neighbour, a curve that is 0 throughout is kept)"
        } else {
            "kept as they are (--ems-zero-as-gap bridges them)"
        }
    )
}

/// Zero runs named one by one in a warning.
const LISTED_RUNS: usize = 6;

/// Replace `curve[start..end]` (all 1.0) by the straight line between its neighbours, or by
/// the one neighbour where the run touches an end of the curve.
fn bridge(curve: &mut [f64], wl: &[f64], start: usize, end: usize) {
    let left = start.checked_sub(1);
    let right = (end < curve.len()).then_some(end);
    for i in start..end {
        curve[i] = match (left, right) {
            (Some(a), Some(b)) => {
                let f = (wl[i] - wl[a]) / (wl[b] - wl[a]);
                curve[a] + f * (curve[b] - curve[a])
            }
            (Some(a), None) => curve[a],
            (None, Some(b)) => curve[b],
            (None, None) => unreachable!("a whole-curve run is kept"),
        };
    }
}

/// Bands every 10 nm over 0.4–2.5 µm clipped (inwards, to whole steps) to `lo..hi`; the whole
/// `lo..hi` in 100 steps where that range lies outside 0.4–2.5 µm.
fn sensor_range(lo: f64, hi: f64) -> (f64, f64, f64) {
    let step = SENSOR_STEP_UM;
    let start = (lo.max(SENSOR_RANGE_UM.0) / step - 1e-9).ceil() * step;
    let stop = (hi.min(SENSOR_RANGE_UM.1) / step + 1e-9).floor() * step;
    if stop > start && start >= lo && stop <= hi {
        (start, stop, step)
    } else {
        (lo, hi, (hi - lo) / 100.0)
    }
}

/// A wavelength printed without binary noise (0.40000000000000002 → 0.4).
fn round_um(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

fn quote(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// `path` relative to `base` (both made absolute through the file system where they exist),
/// with `..` steps where needed; as it is when the two share no root.
pub fn relative_path(path: &Path, base: &Path) -> PathBuf {
    let abs = |p: &Path| {
        std::fs::canonicalize(p).unwrap_or_else(|_| {
            std::env::current_dir()
                .map(|d| d.join(p))
                .unwrap_or_else(|_| p.to_path_buf())
        })
    };
    let (p, b) = (abs(path), abs(base));
    let pc: Vec<Component> = p.components().collect();
    let bc: Vec<Component> = b.components().collect();
    let common = pc.iter().zip(&bc).take_while(|(a, b)| a == b).count();
    // Sharing only the root (or nothing): the absolute path reads better than `../../..`.
    if common <= 1 {
        return p;
    }
    let mut out = PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &pc[common..] {
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bridge_interpolates_inside_and_holds_at_the_ends() {
        let wl = [1.0, 2.0, 3.0, 4.0, 5.0];
        let mut c = [0.2, 1.0, 1.0, 0.8, 1.0];
        bridge(&mut c, &wl, 1, 3);
        bridge(&mut c, &wl, 4, 5);
        assert_eq!(c, [0.2, 0.4, 0.6000000000000001, 0.8, 0.8]);
    }

    #[test]
    fn sensor_range_is_clipped_to_whole_steps() {
        assert_eq!(sensor_range(0.35, 28.0), (0.4, 2.5, 0.01));
        let (a, b, s) = sensor_range(0.4123, 2.0);
        assert!((a - 0.42).abs() < 1e-12 && (b - 2.0).abs() < 1e-12 && s == 0.01);
        assert_eq!(sensor_range(3.0, 13.0), (3.0, 13.0, 0.1));
    }
}
