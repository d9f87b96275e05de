//! `mottle mosaic TILE_DIR... -o DIR`: put window renders together into the full image's cubes.

use std::path::PathBuf;

use super::Global;
use mottle::Result;

/// Put the output folders of window renders (`mottle render --window`) together.
///
/// Each folder's report.json says where its window sits; the windows must cover the image
/// exactly once and come from one scene (same bands, seed and rays per pixel). Writes into DIR
/// reflectance.hdr/.bil, shaded.hdr/.bil (when the tiles have it), curve-index.hdr/.img and
/// mask.hdr/.img of the full image: byte for byte the cubes of the full render, since a window
/// holds exactly the pixels of the same part of it. The pictures (material.png, preview.png) stay
/// per tile. Streams line by line (memory does not grow with the image); every file is written
/// under a temporary name and renamed when all are complete.
///
/// Example: mottle mosaic tiles/* -o full
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folders of `mottle render --window` (any order).
    #[arg(value_name = "TILE_DIR", required = true)]
    pub tiles: Vec<PathBuf>,

    /// Output folder (created if missing; its parent must exist).
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,

    /// Replace the cubes of an earlier mosaic in DIR.
    #[arg(long)]
    pub force: bool,

    /// Print what was made as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args, g: Global) -> Result<()> {
    let report = mottle::render::mosaic(&args.tiles, &args.output, args.force)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).expect("a report serialises")
        );
    }
    g.note(format!(
        "{} tiles → {}×{} pixels: {} in {}",
        report.tiles,
        report.width,
        report.height,
        report.cubes.join(", "),
        args.output.display()
    ));
    Ok(())
}
