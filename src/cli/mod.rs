//! Command-line front end: parses arguments (clap), runs one subcommand, maps errors to exit
//! codes (0 ok, 1 failed, 2 bad usage, 128 + signal when stopped by SIGINT/SIGTERM) and prints
//! one clear message on stderr.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use mottle::Error;

mod convert;
mod demo;
mod expand;
mod import;
mod mosaic;
mod plot;
mod render;
mod select;
mod signals;
mod stats;
mod view;

/// Spatially varying spectral properties for synthetic remote-sensing scenes.
///
/// mottle expands a few measured reflectance curves into a statistically faithful family,
/// chooses one curve per pixel from a real texture image, projects property maps onto scene
/// geometry and renders hyperspectral cubes (ENVI) that Spectral Python, GDAL and QGIS open.
/// Wavelengths are micrometres; a `nm` suffix (550nm) is accepted wherever one is given.
#[derive(Parser, Debug)]
#[command(name = "mottle", version, propagate_version = true)]
pub struct Cli {
    /// Print no progress bars, notes or warnings on stderr (errors are still printed; warnings
    /// also go into report files).
    #[arg(long, short, global = true)]
    pub quiet: bool,

    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    Convert(convert::Args),
    Expand(expand::Args),
    Stats(stats::Args),
    Plot(plot::Args),
    Select(select::Args),
    Render(render::Args),
    Mosaic(mosaic::Args),
    Demo(demo::Args),
    View(view::Args),
    Import(import::Args),
}

/// Options every subcommand sees.
#[derive(Debug, Clone, Copy)]
pub struct Global {
    pub quiet: bool,
}

impl Global {
    /// Print a note on stderr unless `--quiet`.
    pub fn note(&self, msg: impl std::fmt::Display) {
        if !self.quiet {
            eprintln!("note: {msg}");
        }
    }

    /// Print a result line (what a command did) on stderr unless `--quiet`: no prefix, since it
    /// is neither a note nor a warning.
    pub fn result(&self, msg: impl std::fmt::Display) {
        if !self.quiet {
            eprintln!("{msg}");
        }
    }

    /// Print a warning on stderr unless `--quiet`.
    pub fn warn(&self, msg: impl std::fmt::Display) {
        if !self.quiet {
            eprintln!("warning: {msg}");
        }
    }
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2).
            let code = e.exit_code();
            let _ = e.print();
            return ExitCode::from(code as u8);
        }
    };
    let g = Global { quiet: cli.quiet };
    let result = match cli.command {
        Command::Convert(a) => convert::run(a, g),
        Command::Expand(a) => expand::run(a, g),
        Command::Stats(a) => stats::run(a, g),
        Command::Plot(a) => plot::run(a, g),
        Command::Select(a) => select::run(a, g),
        Command::Render(a) => render::run(a, g),
        Command::Mosaic(a) => mosaic::run(a, g),
        Command::Demo(a) => demo::run(a, g),
        Command::View(a) => view::run(a, g),
        Command::Import(a) => import::run(a, g),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(match e {
                Error::Usage(_) => 2,
                Error::Interrupted { signal, .. } => signals::exit_code(signal),
                _ => 1,
            })
        }
    }
}
