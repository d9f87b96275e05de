//! `mottle expand`: from a few measured curves of one material class, a family of many synthetic
//! curves with the same mean vector and covariance (docs/theory.md §2).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use super::Global;
use mottle::io::curves::csv::write_csv_bands;
use mottle::io::curves::numerals::{Precision, round_to_decimals};
use mottle::io::curves::{CurveFormat, ReadOptions, WriteOptions, read_curve_set, write_curves};
use mottle::spectral::CurveFamily;
use mottle::stats::{
    Clip, ClipCounts, DEFAULT_SEED, Expansion, ExpansionOptions, Model, QualityReport,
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
    let format = CurveFormat::from_path(&args.output)?;
    let description = provenance(&args, &measured, &expansion, decimals);
    let names = Expansion::curve_names(args.count);
    // The family of the written values, curve after curve: what the .ems writer takes, and what
    // --json reports on (a CSV or .sli with --json is then written from it too: the same bytes
    // as the streamed rows or curves below, drawn once). Drawn first, so a count too large for
    // memory fails before any output exists.
    let streamed = !args.json
        && matches!(
            format,
            CurveFormat::Csv | CurveFormat::Sli | CurveFormat::Ems
        );
    let (family, mut clipped) = if !streamed {
        let bar = progress(g, args.count as u64, "drawing curves");
        let mut values = expansion.allocate(args.count)?;
        let b = measured.n_bands();
        let clipped = expansion.draw_into(0, args.seed, args.clip, &mut values, &|block| {
            if let Some(d) = decimals {
                block.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
            }
            bar.inc((block.len() / b) as u64);
        })?;
        bar.finish_and_clear();
        let family = CurveFamily::new(expansion.wavelengths().clone(), names.clone(), values)?;
        (Some(family), clipped)
    } else {
        (None, ClipCounts::default())
    };
    if let Some(family) = &family {
        let bar = spinner(g, "writing");
        write_curves(
            &args.output,
            family,
            &WriteOptions {
                description: Some(description.clone()),
            },
        )?;
        if format == CurveFormat::Ems {
            write_ems_provenance(g, &args.output, &description)?;
        }
        bar.finish_and_clear();
    } else if matches!(format, CurveFormat::Sli | CurveFormat::Ems) {
        // An .sli or .ems without --json: both are curve-major, so blocks of whole curves are
        // drawn (in parallel) and written as they come — the bytes of the family written at
        // once, without the family in memory.
        let bar = progress(g, args.count as u64, "drawing and writing curves");
        let b = measured.n_bands();
        let mut total = ClipCounts::default();
        let mut fill = |first: usize, block: &mut [f64]| -> mottle::Result<()> {
            let c = expansion.draw_into(first as u64, args.seed, args.clip, block, &|vals| {
                if let Some(d) = decimals {
                    vals.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
                }
                bar.inc((vals.len() / b) as u64);
            })?;
            total = total + c;
            Ok(())
        };
        if format == CurveFormat::Sli {
            mottle::io::envi::write_sli_blocks(
                &args.output,
                expansion.wavelengths(),
                &names,
                Some(&description),
                args.count,
                &mut fill,
            )?;
        } else {
            mottle::io::curves::ems::write_ems_blocks(
                &args.output,
                expansion.wavelengths(),
                args.count,
                &mut fill,
            )?;
        }
        bar.finish_and_clear();
        clipped = total;
        if format == CurveFormat::Ems {
            write_ems_provenance(g, &args.output, &description)?;
        }
    } else {
        // A CSV without --json: one row per band, drawn band by band and written as it is
        // formatted (no family in memory).
        let draw = expansion.band_major(args.count, args.seed, args.clip)?;
        let bar = progress(g, measured.n_bands() as u64, "drawing and writing bands");
        let counts = Mutex::new(ClipCounts::default());
        write_csv_bands(
            &args.output,
            Some(&description),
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
                bar.inc(n);
            },
        )?;
        bar.finish_and_clear();
        clipped = counts.into_inner().unwrap_or_default();
    }

    if let (true, Some(family)) = (args.json, &family) {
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

/// `family.ems` → `family.ems.provenance.txt`.
/// `.ems` files hold numbers only: the provenance goes into a sidecar.
fn write_ems_provenance(g: Global, output: &Path, description: &str) -> Result<()> {
    let sidecar = provenance_sidecar(output);
    mottle::io::atomic::write_atomic(&sidecar, format!("{description}\n").as_bytes())?;
    g.note(format!(
        "provenance (seed …) written to {}",
        sidecar.display()
    ));
    Ok(())
}

fn provenance_sidecar(output: &Path) -> PathBuf {
    let mut name = output.as_os_str().to_owned();
    name.push(".provenance.txt");
    PathBuf::from(name)
}

/// The metadata line that makes a family traceable.
fn provenance(args: &Args, measured: &CurveFamily, e: &Expansion, decimals: Option<u32>) -> String {
    let files: Vec<String> = args
        .inputs
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    format!(
        "mottle expand {}: {} synthetic curves from {} measured curves ({}); model {}, clip {}, \
         seed {}, {} (rank {}); {}",
        env!("CARGO_PKG_VERSION"),
        args.count,
        measured.n_curves(),
        files.join(", "),
        args.model.name(),
        args.clip.name(),
        args.seed,
        e.path().name(),
        e.rank(),
        match decimals {
            Some(d) => format!("values rounded to {d} decimals"),
            None => "full precision".to_string(),
        }
    )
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
