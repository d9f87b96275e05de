//! `mottle expand`: from a few measured curves of one material class, a family of many synthetic
//! curves with the same mean vector and covariance (docs/theory.md §2).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use super::Global;
use mottle::io::curves::{CurveFormat, ReadOptions, read_curve_set};
use mottle::spectral::CurveFamily;
use mottle::stats::{
    Clip, ClipCounts, DEFAULT_SEED, ExpandPlan, ExpandProgress, ExpandStage, Expansion,
    ExpansionOptions, Model, QualityReport,
};
use mottle::{Error, Result};

/// Expand measured curves of one class into a family of synthetic curves (docs/theory.md §2).
///
/// The family has the measured mean vector and covariance: mean (eq. 1), covariance with 1/(N−1)
/// (eq. 2), its eigen-basis (eq. 3; the thin SVD of the centred curves when N − 1 < B),
/// independent normal draws with the eigenvalues as variances (eq. 5) and the back-transform
/// (eq. 6). The output is a pure function of the inputs, --count and --seed (the same bytes on any
/// number of threads); the seed is written into the output's metadata.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Measured curve files of one class (.csv, .sli, .txt USGS splib07, .ems). Files on different
    /// grids are resampled onto the first file's grid, within the range they all cover.
    #[arg(required = true, value_name = "IN")]
    pub inputs: Vec<PathBuf>,

    /// Output family; the format follows the extension: .csv, .sli (with its .hdr) or .ems.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,

    /// Number of synthetic curves to generate.
    #[arg(long, default_value_t = 100)]
    pub count: usize,

    /// Seed of the random streams (ChaCha8, one stream per curve). The default, 1995, is fixed.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,

    /// What to do with values outside reflectance's range: zero (negatives set to 0, docs/theory.md
    /// eq. 7), unit (clamped to 0..1) or none (raw draws, for analysis).
    #[arg(long, default_value = "zero", value_parser = parse_clip)]
    pub clip: Clip,

    /// Distribution: gaussian (docs/theory.md §2) or lognormal (moment-matched log-normal: positive
    /// without clipping, so dark classes keep their mean and covariance; always an O(B³)
    /// eigensolve).
    #[arg(long, default_value = "gaussian", value_parser = parse_model)]
    pub model: Model,

    /// Decimal places kept in the written values (0.1 ppm of reflectance by default, far below
    /// any spectrometer's noise; a shorter file that writes faster).
    #[arg(long, default_value_t = 7, value_parser = clap::value_parser!(u32).range(1..=15),
          conflicts_with = "full_precision")]
    pub decimals: u32,

    /// Write every value with full f64 precision (shortest round-trip) instead of rounding.
    #[arg(long)]
    pub full_precision: bool,

    /// Multiply the input reflectance by this factor (0.01 for files in percent).
    #[arg(long)]
    pub scale: Option<f64>,

    /// Print the quality report (docs/theory.md §7) of the written family against the measured
    /// curves as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

fn parse_clip(s: &str) -> std::result::Result<Clip, String> {
    Clip::parse(s).map_err(|e| e.to_string())
}
fn parse_model(s: &str) -> std::result::Result<Model, String> {
    Model::parse(s).map_err(|e| e.to_string())
}

/// What `--json` prints.
#[derive(serde::Serialize)]
struct ExpandReport<'a> {
    output: String,
    inputs: Vec<String>,
    count: usize,
    seed: u64,
    model: Model,
    clip: Clip,
    decomposition: mottle::stats::DecompositionPath,
    expansion_rank: usize,
    decimals: Option<u32>,
    clipped: ClipCounts,
    quality: &'a QualityReport,
}

pub fn run(args: Args, g: Global) -> Result<()> {
    if args.count == 0 {
        return Err(Error::usage(
            "--count 0: expected at least 1 synthetic curve",
        ));
    }
    check_output(&args.output)?;
    let (measured, notes) = load_class(&args.inputs, args.scale)?;
    notes.iter().for_each(|n| g.note(n));

    let bar = spinner(g, "decomposing the covariance");
    let sources: Vec<String> = args
        .inputs
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let expansion = Expansion::with_options(
        &measured,
        &ExpansionOptions {
            model: args.model,
            ..Default::default()
        },
    )
    .map_err(|e| e.context(sources.join(" + ")))?;
    bar.finish_and_clear();
    if expansion.basis().negative_mass() > 1e-9 {
        g.note(format!(
            "the log-space covariance had negative eigenvalues ({:.3} % of its positive mass); \
             they were set to zero, so the covariance is matched only approximately",
            100.0 * expansion.basis().negative_mass()
        ));
    }
    if expansion.unmatched_pairs() > 0 {
        g.note(format!(
            "{} band pairs are too anti-correlated for a log-normal to match",
            expansion.unmatched_pairs()
        ));
    }

    let decimals = (!args.full_precision).then_some(args.decimals);
    let plan = ExpandPlan {
        output: args.output.clone(),
        sources,
        count: args.count,
        seed: args.seed,
        clip: args.clip,
        decimals,
        // --json reports on the written family: it is drawn in memory first.
        keep_family: args.json,
    };
    let description = plan.provenance(&expansion, measured.n_curves());
    let written = plan.write(&expansion, &description, &Bars::new(g))?;
    if let Some(sidecar) = &written.provenance_sidecar {
        g.note(format!(
            "provenance (seed …) written to {}",
            sidecar.display()
        ));
    }
    let clipped = written.clipped;

    if let (true, Some(family)) = (args.json, &written.family) {
        let quality = QualityReport::of(family, Some(&measured))?;
        let report = ExpandReport {
            output: args.output.display().to_string(),
            inputs: args
                .inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            count: args.count,
            seed: args.seed,
            model: args.model,
            clip: args.clip,
            decomposition: expansion.path(),
            expansion_rank: expansion.rank(),
            decimals,
            clipped,
            quality: &quality,
        };
        println!(
            "{}",
            serde_json::to_string(&report).expect("report serialises")
        );
    }
    g.note(format!(
        "wrote {} curves × {} bands to {} (seed {}, {}, rank {} by {}, {:.3} % of values clipped)",
        args.count,
        measured.n_bands(),
        args.output.display(),
        args.seed,
        args.model.name(),
        expansion.rank(),
        expansion.path().name(),
        100.0 * clipped.fraction()
    ));
    Ok(())
}

/// Refuse an output whose format mottle cannot write or whose folder is missing — before any
/// work is done.
pub(super) fn check_output(path: &Path) -> Result<()> {
    if CurveFormat::from_path(path)? == CurveFormat::UsgsAscii {
        return Err(Error::usage(format!(
            "{}: writing USGS ASCII is not supported: choose .csv, .sli or .ems",
            path.display()
        )));
    }
    check_folder(path)
}

/// The folder an output goes into must exist.
pub(super) fn check_folder(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if dir.is_dir() {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "cannot write {}: the folder {} does not exist",
            path.display(),
            dir.display()
        )))
    }
}

/// Read one or more curve files of one class and join them on the first file's grid (restricted
/// to the range all files cover), with a note for every band dropped or file resampled
/// ([`read_curve_set`], the same join as `mottle convert`).
pub(super) fn load_class(
    paths: &[PathBuf],
    scale: Option<f64>,
) -> Result<(CurveFamily, Vec<String>)> {
    let file = read_curve_set(
        paths,
        &ReadOptions {
            scale,
            ..Default::default()
        },
    )?;
    Ok((file.family, file.notes))
}

/// The progress display of [`ExpandPlan::write`]: a bar per stage on stderr (hidden like
/// [`progress`]).
struct Bars {
    g: Global,
    bar: Mutex<Option<ProgressBar>>,
}

impl Bars {
    fn new(g: Global) -> Self {
        Bars {
            g,
            bar: Mutex::new(None),
        }
    }
}

impl ExpandProgress for Bars {
    fn begin(&self, stage: ExpandStage, len: Option<u64>) {
        let bar = match (stage, len) {
            (ExpandStage::Drawing, Some(n)) => progress(self.g, n, "drawing curves"),
            (ExpandStage::DrawingAndWritingCurves, Some(n)) => {
                progress(self.g, n, "drawing and writing curves")
            }
            (ExpandStage::DrawingAndWritingBands, Some(n)) => {
                progress(self.g, n, "drawing and writing bands")
            }
            _ => spinner(self.g, "writing"),
        };
        if let Ok(mut current) = self.bar.lock()
            && let Some(old) = current.replace(bar)
        {
            old.finish_and_clear();
        }
    }
    fn advance(&self, n: u64) {
        if let Ok(current) = self.bar.lock()
            && let Some(bar) = current.as_ref()
        {
            bar.inc(n);
        }
    }
    fn end(&self) {
        if let Ok(mut current) = self.bar.lock()
            && let Some(bar) = current.take()
        {
            bar.finish_and_clear();
        }
    }
}

/// A progress bar on stderr (hidden with --quiet or when stderr is not a terminal).
pub(super) fn progress(g: Global, len: u64, msg: &'static str) -> ProgressBar {
    if g.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len).with_message(msg);
    bar.set_style(
        ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} ({eta})").expect("valid template"),
    );
    bar
}

/// A spinner for a phase of unknown length (hidden like [`progress`]).
pub(super) fn spinner(g: Global, msg: &'static str) -> ProgressBar {
    if g.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner().with_message(msg);
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}
