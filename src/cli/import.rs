//! `mottle import dirsig FILE... -o scene.toml`: a DIRSIG material database (and a scene file's
//! `<maplist>`) as a mottle scene file. The library does the work (`mottle::import::dirsig`).

use std::path::PathBuf;

use super::Global;
use mottle::import::dirsig::{ImportOptions, import_dirsig};
use mottle::{Error, Result};

/// Convert another simulator's input files into a mottle scene.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub source: Source,
}

#[derive(clap::Subcommand, Debug)]
pub enum Source {
    Dirsig(DirsigArgs),
}

/// Convert a DIRSIG material database (.mat), and optionally the <maplist> of a DIRSIG scene
/// file, into a mottle scene file.
///
/// Materials keep their names (IDs are mapped to names) and read their .ems files directly
/// (reflectance = 1 − emissivity); an entry without an emissivity file becomes a material
/// without curves that only material maps fill. <materialmap> and <texturemap> entries become
/// [[map]] tables with their projectors, LUTs and bandpasses. DIRSIG's geometry, platform and
/// sensor are not converted: the scene gets placeholder sensor, camera and one plane per
/// material, so that it renders as it is. What cannot be carried (geometry lists, radiometry and
/// temperature solvers, bundles …) is printed as notes and written into the file's comments.
/// Runs of emissivity exactly 0 inside a curve are reported as warnings. See docs/dirsig.md.
#[derive(clap::Args, Debug)]
pub struct DirsigArgs {
    /// The material database (.mat) and, optionally, a scene file (XML) with a <maplist>.
    #[arg(required = true, value_name = "FILE")]
    pub inputs: Vec<PathBuf>,

    /// The scene file to write (TOML). Written atomically; relative paths in it are relative
    /// to its folder.
    #[arg(short, long, value_name = "SCENE")]
    pub output: PathBuf,

    /// Bridge runs of emissivity exactly 0 (missing data in many .ems files, which would
    /// otherwise be reflectance 1) by linear interpolation between their neighbours; the
    /// bridged curves are written beside the scene as <scene>.<file>.bridged.ems.
    #[arg(long)]
    pub ems_zero_as_gap: bool,

    /// Print a summary (materials, maps, notes, warnings, zero runs) as one JSON object on
    /// stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let Source::Dirsig(args) = args.source;
    if let Some(dir) = args.output.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(Error::invalid(format!(
            "cannot write {}: the folder {} does not exist",
            args.output.display(),
            dir.display()
        )));
    }
    let import = import_dirsig(
        &args.inputs,
        &ImportOptions {
            output: args.output.clone(),
            ems_zero_as_gap: args.ems_zero_as_gap,
        },
    )?;
    import.write()?;
    for n in &import.notes {
        g.note(format!("not carried: {n}"));
    }
    for w in &import.warnings {
        g.warn(w);
    }
    g.note(format!(
        "wrote {}: {} material{}, {} map{}",
        args.output.display(),
        import.materials.len(),
        if import.materials.len() == 1 { "" } else { "s" },
        import.maps,
        if import.maps == 1 { "" } else { "s" }
    ));
    if args.json {
        let summary = serde_json::json!({
            "output": args.output.display().to_string(),
            "inputs": args.inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "materials": import.materials.iter().map(|(id, name)| serde_json::json!({"id": id, "name": name})).collect::<Vec<_>>(),
            "maps": import.maps,
            "extra_files": import.extra_files.iter().map(|(p, _)| p.display().to_string()).collect::<Vec<_>>(),
            "not_carried": import.notes,
            "warnings": import.warnings,
            "zero_runs": import.zero_runs,
        });
        println!("{summary}");
    }
    Ok(())
}
