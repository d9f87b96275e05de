//! `mottle stats`. (To be written by its issue.)

use super::Global;
use mottle::{Error, Result};

/// (Not yet implemented.)
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args, _g: Global) -> Result<()> {
    Err(Error::invalid("mottle stats is not implemented yet"))
}
