//! `essaim validate`: check a scenario (the same checks as a run) and say
//! what it holds. Owns this command's flags and printing.
//! It may hold no logic a library user would need.

use crate::cli::overrides::{Overrides, load};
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
    outln!(
        "{}: ok ({}x{} map, {} free cells, {} robots, strategy {}; a run needs {})",
        a.scenario.display(),
        s.grid.dims().width,
        s.grid.dims().height,
        s.grid.free_count(),
        s.starts.len(),
        s.strategy,
        s.footprint()
    );
    let walled = s.unreachable_free_cells();
    if walled > 0 {
        let (cells, them) = if walled == 1 {
            ("cell", "it")
        } else {
            ("cells", "them")
        };
        outln!(
            "warning: {walled} free {cells} no robot can reach (walled off from every start): a run counts {them} neither as reachable nor as explored"
        );
    }
    Ok(())
}
