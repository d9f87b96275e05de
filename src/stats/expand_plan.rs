//! How an expanded family reaches its file: [`ExpandPlan`] chooses between streaming the curves
//! (no family in memory) and drawing the family first, writes the family in the output's format
//! with its provenance, and returns what was written ([`ExpandOutput`]).
//!
//! The output is a pure function of the expansion, the count, the seed, the clip rule and the
//! decimals: every path below writes the same bytes for the same family (docs/theory.md §2,
//! eqs. 5–7), on any number of threads.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::{Clip, ClipCounts, Expansion};
use crate::error::Result;
use crate::io::atomic::write_atomic;
use crate::io::curves::csv::write_csv_bands;
use crate::io::curves::ems::write_ems_blocks;
use crate::io::curves::numerals::{Precision, round_all_to_decimals};
use crate::io::curves::{CurveFormat, WriteOptions, write_curves};
use crate::io::envi::write_sli_blocks;
use crate::spectral::CurveFamily;

/// What to write, and where: a family of `count` curves drawn from an [`Expansion`] with `seed`.
#[derive(Debug, Clone)]
pub struct ExpandPlan {
    /// The output file; its extension chooses the format (.csv, .sli with its .hdr, .ems).
    pub output: PathBuf,
    /// The measured curve files, as the provenance names them.
    pub sources: Vec<String>,
    /// Number of synthetic curves.
    pub count: usize,
    /// Seed of the curve streams.
    pub seed: u64,
    /// What happens to values outside reflectance's range (docs/theory.md eq. 7).
    pub clip: Clip,
    /// Decimal places kept in the written values, or `None` for full precision.
    pub decimals: Option<u32>,
    /// The caller needs the written family back (for a quality report): it is drawn in memory
    /// first, then written. Otherwise every format streams.
    pub keep_family: bool,
}

/// How the family is written, the choice of [`ExpandPlan::route`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExpandRoute {
    /// The whole family is drawn into memory, then written (and returned).
    InMemory,
    /// `.sli` or `.ems`, both curve-major: blocks of whole curves are drawn (in parallel) and
    /// written as they come.
    CurveBlocks,
    /// CSV, one row per band: drawn band by band and written as it is formatted.
    BandRows,
}

/// The stage a progress display shows, with its length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExpandStage {
    /// Drawing the family into memory (length: curves).
    Drawing,
    /// Writing a family drawn before (no length).
    Writing,
    /// Drawing and writing blocks of curves (length: curves).
    DrawingAndWritingCurves,
    /// Drawing and writing rows of bands (length: bands).
    DrawingAndWritingBands,
}

/// Progress of [`ExpandPlan::write`]: `begin` each stage (with its length, if it has one), then
/// `advance` by curves or bands done (from any thread), `end` when it is over.
pub trait ExpandProgress: Sync {
    fn begin(&self, stage: ExpandStage, len: Option<u64>);
    fn advance(&self, n: u64);
    fn end(&self);
}

/// No progress display.
impl ExpandProgress for () {
    fn begin(&self, _: ExpandStage, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
    fn end(&self) {}
}

/// What [`ExpandPlan::write`] wrote.
#[derive(Debug)]
pub struct ExpandOutput {
    /// The family as written (its values rounded as in the file), with
    /// [`ExpandPlan::keep_family`].
    pub family: Option<CurveFamily>,
    /// Values clipped while drawing.
    pub clipped: ClipCounts,
    /// The provenance sidecar of an `.ems` (which holds numbers only), `name.ems.provenance.txt`.
    pub provenance_sidecar: Option<PathBuf>,
}

impl ExpandPlan {
    /// How the family will be written: in memory when the family is wanted back, else streamed
    /// in the order the format stores it.
    pub fn route(&self) -> Result<ExpandRoute> {
        Ok(match CurveFormat::from_path(&self.output)? {
            _ if self.keep_family => ExpandRoute::InMemory,
            CurveFormat::Sli | CurveFormat::Ems => ExpandRoute::CurveBlocks,
            CurveFormat::Csv => ExpandRoute::BandRows,
            CurveFormat::UsgsAscii => ExpandRoute::InMemory,
        })
    }

    /// The metadata line that makes a family traceable ([`provenance_line`] of this plan).
    /// `n_measured` is the number of measured curves.
    pub fn provenance(&self, expansion: &Expansion, n_measured: usize) -> String {
        provenance_line(
            &self.sources.join(", "),
            self.count,
            n_measured,
            expansion,
            self.clip,
            self.seed,
            self.decimals,
        )
    }

    /// Draw the family and write it with `description` as its provenance ([`ExpandPlan::route`]
    /// says how). A count too large for memory fails before any output exists; a failure
    /// leaves no output (every file is written under a temporary name and renamed).
    pub fn write(
        &self,
        expansion: &Expansion,
        description: &str,
        progress: &dyn ExpandProgress,
    ) -> Result<ExpandOutput> {
        let format = CurveFormat::from_path(&self.output)?;
        let names = Expansion::curve_names(self.count);
        let b = expansion.n_bands();
        let decimals = self.decimals;
        let round = |vals: &mut [f64]| {
            if let Some(d) = decimals {
                round_all_to_decimals(vals, d);
            }
        };
        let (family, clipped) = match self.route()? {
            ExpandRoute::InMemory => {
                progress.begin(ExpandStage::Drawing, Some(self.count as u64));
                let mut values = expansion.allocate(self.count)?;
                let clipped =
                    expansion.draw_into(0, self.seed, self.clip, &mut values, &|block| {
                        round(block);
                        progress.advance((block.len() / b) as u64);
                    })?;
                progress.end();
                let family = CurveFamily::new(expansion.wavelengths().clone(), names, values)?;
                progress.begin(ExpandStage::Writing, None);
                write_curves(
                    &self.output,
                    &family,
                    &WriteOptions {
                        description: Some(description.to_string()),
                    },
                )?;
                (Some(family), clipped)
            }
            ExpandRoute::CurveBlocks => {
                progress.begin(
                    ExpandStage::DrawingAndWritingCurves,
                    Some(self.count as u64),
                );
                let total = Mutex::new(ClipCounts::default());
                let fill = |first: usize, block: &mut [f64]| -> Result<()> {
                    let c = expansion.draw_into(
                        first as u64,
                        self.seed,
                        self.clip,
                        block,
                        &|vals| {
                            round(vals);
                            progress.advance((vals.len() / b) as u64);
                        },
                    )?;
                    if let Ok(mut total) = total.lock() {
                        *total = *total + c;
                    }
                    Ok(())
                };
                if format == CurveFormat::Sli {
                    write_sli_blocks(
                        &self.output,
                        expansion.wavelengths(),
                        &names,
                        Some(description),
                        self.count,
                        &fill,
                    )?;
                } else {
                    write_ems_blocks(&self.output, expansion.wavelengths(), self.count, &fill)?;
                }
                let total = total.into_inner().unwrap_or_default();
                (None, total)
            }
            ExpandRoute::BandRows => {
                let draw = expansion.band_major(self.count, self.seed, self.clip)?;
                progress.begin(ExpandStage::DrawingAndWritingBands, Some(b as u64));
                let counts = Mutex::new(ClipCounts::default());
                write_csv_bands(
                    &self.output,
                    Some(description),
                    expansion.wavelengths(),
                    &names,
                    match decimals {
                        Some(d) => Precision::Decimals(d),
                        None => Precision::Shortest,
                    },
                    &|bands, tile| {
                        let n = bands.len() as u64;
                        let c = draw.fill_bands(bands, tile);
                        if let Ok(mut total) = counts.lock() {
                            *total = *total + c;
                        }
                        progress.advance(n);
                    },
                )?;
                (None, counts.into_inner().unwrap_or_default())
            }
        };
        let provenance_sidecar = if format == CurveFormat::Ems {
            let sidecar = provenance_sidecar(&self.output);
            write_atomic(&sidecar, format!("{description}\n").as_bytes())?;
            Some(sidecar)
        } else {
            None
        };
        progress.end();
        Ok(ExpandOutput {
            family,
            clipped,
            provenance_sidecar,
        })
    }
}

/// The metadata line that makes an expanded family traceable (the CSV comment, the `.sli`
/// header's `description`, the `.ems` sidecar): version, counts, sources, model, clip, seed,
/// decomposition and rank, rounding. `mottle expand` and the Python package's `expand` both
/// write it, so their files are equal byte for byte.
pub fn provenance_line(
    sources: &str,
    count: usize,
    n_measured: usize,
    expansion: &Expansion,
    clip: Clip,
    seed: u64,
    decimals: Option<u32>,
) -> String {
    format!(
        "mottle expand {}: {} synthetic curves from {} measured curves ({}); model {}, clip {}, \
         seed {}, {} (rank {}); {}",
        env!("CARGO_PKG_VERSION"),
        count,
        n_measured,
        sources,
        expansion.model().name(),
        clip.name(),
        seed,
        expansion.path().name(),
        expansion.rank(),
        match decimals {
            Some(d) => format!("values rounded to {d} decimals"),
            None => "full precision".to_string(),
        }
    )
}

/// `family.ems` → `family.ems.provenance.txt`.
pub fn provenance_sidecar(output: &Path) -> PathBuf {
    let mut name = output.as_os_str().to_owned();
    name.push(".provenance.txt");
    PathBuf::from(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_route_follows_the_format_and_the_need_for_the_family() {
        let plan = |out: &str, keep_family| ExpandPlan {
            output: out.into(),
            sources: vec![],
            count: 3,
            seed: 1,
            clip: Clip::Zero,
            decimals: Some(7),
            keep_family,
        };
        let route = |out, keep| plan(out, keep).route().unwrap();
        assert_eq!(route("f.csv", false), ExpandRoute::BandRows);
        assert_eq!(route("f.sli", false), ExpandRoute::CurveBlocks);
        assert_eq!(route("f.ems", false), ExpandRoute::CurveBlocks);
        for out in ["f.csv", "f.sli", "f.ems"] {
            assert_eq!(route(out, true), ExpandRoute::InMemory);
        }
        assert!(plan("f.xyz", false).route().is_err());
        assert_eq!(
            provenance_sidecar(Path::new("d/f.ems")),
            PathBuf::from("d/f.ems.provenance.txt")
        );
    }
}
