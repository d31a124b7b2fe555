//! `essaim validate` and `essaim render`: check a scenario, or run it and
//! show the final known map. Owns these commands' flags and printing.

use crate::cli::outputs::{Outputs, simulate};
use crate::cli::overrides::{Overrides, load};
use essaim::report;
use std::path::PathBuf;

/// Check a scenario and exit 0, or print what is wrong and exit 1.
#[derive(clap::Args)]
pub struct Args {
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
}

pub fn exec(a: Args) -> Result<(), String> {
    let s = load(&a.scenario, &a.overrides)?;
    println!(
        "{}: ok ({}x{} map, {} free cells, {} robots, strategy {})",
        a.scenario.display(),
        s.grid.dims().width,
        s.grid.dims().height,
        s.grid.free_count(),
        s.starts.len(),
        s.strategy
    );
    Ok(())
}

/// Run a scenario and print the final known map (ASCII, robots as digits), or draw it with --png.
#[derive(clap::Args)]
pub struct RenderArgs {
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
    /// Write the picture to FILE (PNG) instead of printing ASCII.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

pub fn exec_render(a: RenderArgs) -> Result<(), String> {
    let s = load(&a.scenario, &a.overrides)?;
    let outputs = Outputs {
        png: a.png.clone(),
        ..Outputs::default()
    };
    let run = simulate(&s, &outputs)?;
    if a.png.is_none() {
        print!("{}", report::ascii_map(&run));
    }
    Ok(())
}
