//! `essaim render`: run a scenario and show the final known map, as ASCII
//! or a PNG. Owns this command's flags and printing.
//! It may hold no logic a library user would need.

use crate::cli::outputs::{Outputs, simulate};
use crate::cli::overrides::{Overrides, load};
use crate::report;
use std::path::PathBuf;

/// Run a scenario and print the final known map (ASCII, robots as digits), or draw it with --png.
#[derive(clap::Args)]
pub struct Args {
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
    /// Write the picture to FILE (PNG) instead of printing ASCII.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

pub fn exec(a: Args) -> Result<(), String> {
    let outputs = Outputs {
        png: a.png.clone(),
        every: 1,
        ..Outputs::default()
    };
    outputs.check(&[&a.scenario])?;
    let s = load(&a.scenario, &a.overrides)?;
    let run = simulate(&s, &outputs)?;
    if a.png.is_none() {
        out!("{}", report::ascii_map(&run));
    }
    Ok(())
}
