//! `mottle plot`: a family against wavelength — its mean with a ±2σ envelope, a few of its
//! curves and, with --against, the measured curves.

use std::path::PathBuf;

use super::Global;
use super::expand::{check_folder, load_class};
use mottle::io::curves::{ReadOptions, read_curves};
use mottle::plot::{FamilyKind, FamilyPlot};
use mottle::{Error, Result};

/// Plot a curve family as a PNG: measured curves, the family's mean with a ±2σ envelope and a
/// few of its curves against wavelength (µm), with labelled axes and a legend.
///
/// The legend calls the family's curves "synthetic" when the file says `mottle expand` wrote it
/// (the CSV's `#` comment, the .sli header's description, the .ems provenance sidecar), and
/// "measured" otherwise.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The family to plot (.csv, .sli, .txt USGS splib07, .ems).
    #[arg(value_name = "FAMILY")]
    pub family: PathBuf,

    /// Measured curves to draw as thin dark lines (repeat for several files).
    #[arg(long, value_name = "MEASURED")]
    pub against: Vec<PathBuf>,

    /// Output PNG.
    #[arg(short, long, value_name = "PNG")]
    pub output: PathBuf,

    /// How many of the family's curves to draw individually.
    #[arg(long, default_value_t = 5)]
    pub curves: usize,

    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1200x700", value_parser = parse_size)]
    pub size: (u32, u32),

    /// Caption (default: the family's file name, N and B).
    #[arg(long)]
    pub title: Option<String>,

    /// Multiply reflectance in all files by this factor (0.01 for files in percent).
    #[arg(long)]
    pub scale: Option<f64>,
}

fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let parse = || {
        let (w, h) = s.split_once(['x', 'X', '×'])?;
        Some((w.trim().parse().ok()?, h.trim().parse().ok()?))
    };
    parse().ok_or_else(|| format!("'{s}' is not a size: expected WIDTHxHEIGHT such as 1200x700"))
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let ext = args.output.extension().map(|e| e.to_ascii_lowercase());
    if ext.as_deref() != Some(std::ffi::OsStr::new("png")) {
        return Err(Error::usage(format!(
            "{}: plots are written as PNG: give an output ending in .png",
            args.output.display()
        )));
    }
    check_folder(&args.output)?;
    let fam = read_curves(
        &args.family,
        &ReadOptions {
            scale: args.scale,
            ..Default::default()
        },
    )?;
    fam.notes.iter().for_each(|n| g.note(n));
    let measured = if args.against.is_empty() {
        None
    } else {
        let (m, notes) = load_class(&args.against, args.scale)?;
        notes.iter().for_each(|n| g.note(n));
        Some(m)
    };
    let name = args
        .family
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut plot = FamilyPlot::new(&fam.family);
    plot.kind = FamilyKind::of_file(&args.family);
    plot.measured = measured.as_ref();
    plot.samples = args.curves;
    plot.size = args.size;
    plot.title = args.title.clone().unwrap_or_else(|| {
        format!(
            "{name}: {} curves × {} bands",
            fam.family.n_curves(),
            fam.family.n_bands()
        )
    });
    plot.write_png(&args.output)?;
    g.note(format!("wrote {}", args.output.display()));
    Ok(())
}
