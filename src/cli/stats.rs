//! `mottle stats`: the quality report of docs/theory.md §7 for a curve family.

use std::path::PathBuf;

use super::Global;
use super::expand::spinner;
use mottle::Result;
use mottle::io::curves::{ReadOptions, onto_first_grid, read_curves};
use mottle::stats::QualityReport;

/// Report how faithful a curve family is (docs/theory.md §7).
///
/// Always: N and B, the effective rank (covariance eigenvalues above 1e-12 of the largest) and
/// the fractions of values at exactly 0 and 1 (what clipping produces). With --against: the
/// per-band mean error (max and RMS, and the max in units of the measured σ) and the relative
/// Frobenius error of the covariance. The measured curves are resampled onto the family's grid;
/// if the family reaches beyond them, only the range both cover is compared.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The family to report on (.csv, .sli, .txt USGS splib07, .ems).
    #[arg(value_name = "FAMILY")]
    pub family: PathBuf,

    /// Measured curves the family should reproduce (repeat for several files of one class).
    #[arg(long, value_name = "MEASURED")]
    pub against: Vec<PathBuf>,

    /// Multiply reflectance in all files by this factor (0.01 for files in percent).
    #[arg(long)]
    pub scale: Option<f64>,

    /// Print the report as one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let opts = ReadOptions {
        scale: args.scale,
        ..Default::default()
    };
    let fam = read_curves(&args.family, &opts)?;
    fam.notes.iter().for_each(|n| g.note(n));
    let mut files = vec![(args.family.clone(), fam.family)];
    for p in &args.against {
        let f = read_curves(p, &opts)?;
        f.notes.iter().for_each(|n| g.note(n));
        files.push((p.clone(), f.family));
    }
    let mut notes = Vec::new();
    let mut on_grid = onto_first_grid(files, &mut notes)?;
    notes.iter().for_each(|n| g.note(n));
    let family = on_grid.remove(0);
    let measured = match on_grid.len() {
        0 => None,
        _ => {
            let first = on_grid.remove(0);
            Some(on_grid.into_iter().try_fold(first, |a, f| a.concat(f))?)
        }
    };
    let bar = spinner(g, "computing moments");
    let report = QualityReport::of(&family, measured.as_ref())?;
    bar.finish_and_clear();
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).expect("report serialises")
        );
    } else {
        print!(
            "family                {}\n{}",
            args.family.display(),
            report.to_text()
        );
    }
    Ok(())
}
