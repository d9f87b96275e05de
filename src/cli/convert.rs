//! `mottle convert IN... -o OUT`: curve files between CSV, ENVI spectral library and DIRSIG
//! `.ems` (reading also USGS splib07 ASCII), joining several inputs into one family.

use std::path::PathBuf;

use super::Global;
use mottle::io::curves::{
    ReadOptions, WriteOptions, read_curve_set, writable_format, write_curves,
};
use mottle::{Error, Result};

/// Convert spectral-curve files; the format of each file follows its extension.
///
/// Reads CSV (.csv), ENVI spectral libraries (.sli + .hdr), DIRSIG emissivity files (.ems, old
/// wavenumber or CURVE_BEGIN format; reflectance = 1 − emissivity) and USGS splib07 ASCII
/// records (.txt, with their wavelength file). Writes .csv, .sli or .ems. Several inputs are
/// joined into one family; inputs on different wavelength grids are resampled onto the first
/// input's grid within the range all of them cover. Notes on stderr say what was changed
/// (dropped deleted channels, unit conversions, resampling).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input curve files: .csv, .sli, .ems or USGS splib07 ASCII .txt.
    #[arg(required = true, value_name = "IN")]
    pub inputs: Vec<PathBuf>,

    /// Output file: .csv, .sli (with its .hdr beside it) or .ems. Written atomically.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,

    /// Multiply every reflectance by F (0.01 for files in percent). Without it, files whose
    /// values exceed 1.5 are refused as percent-looking.
    #[arg(long, value_name = "F")]
    pub scale: Option<f64>,

    /// The USGS wavelength file of the .txt inputs (e.g.
    /// splib07a_Wavelengths_ASD_0.35-2.5_microns_2151_ch.txt). Without it, the one file with
    /// 'Wavelengths' in its name and the record's value count is taken from the record's folder
    /// (or its parent).
    #[arg(long, value_name = "W")]
    pub wavelengths: Option<PathBuf>,

    /// Print a summary (output, curves, bands, range, notes) as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args, g: Global) -> Result<()> {
    // A wrong output extension or a missing output folder fails before any input is read.
    let format = writable_format(&args.output)?;
    if let Some(dir) = args.output.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(Error::invalid(format!(
            "cannot write {}: the folder {} does not exist",
            args.output.display(),
            dir.display()
        )));
    }
    let opts = ReadOptions {
        scale: args.scale,
        wavelengths: args.wavelengths.clone(),
    };
    let file = read_curve_set(&args.inputs, &opts)?;
    for n in &file.notes {
        g.note(n);
    }
    let family = &file.family;
    write_curves(&args.output, family, &WriteOptions::default())?;
    let wl = family.wavelengths();
    g.note(format!(
        "wrote {}: {} curve{} on {}",
        args.output.display(),
        family.n_curves(),
        if family.n_curves() == 1 { "" } else { "s" },
        wl.describe()
    ));
    if args.json {
        let summary = serde_json::json!({
            "output": args.output.display().to_string(),
            "format": format!("{format:?}").to_lowercase(),
            "inputs": args.inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "curves": family.n_curves(),
            "bands": family.n_bands(),
            "wavelength_min_um": wl.first(),
            "wavelength_max_um": wl.last(),
            "names": family.names(),
            "notes": file.notes,
        });
        println!("{summary}");
    }
    Ok(())
}
