//! `essaim run` (and `essaim` with no command): one run, its outcome as a
//! table or JSON, and the files asked for. Owns this command's flags and
//! printing; the run itself is a library call.
//! It may hold no logic a library user would need.

use crate::cli::outputs::{Outputs, simulate};
use crate::cli::overrides::{Overrides, load};
use crate::{Scenario, report};
use std::path::{Path, PathBuf};

/// The scenario `essaim` runs when given no command (compiled in, so it
/// works from any directory).
const DEFAULT_SCENARIO: &str = include_str!("../../../scenarios/rooms.ron");

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

/// Run a scenario (.ron) or a bare map (.map Moving AI, .txt ASCII, .yaml ROS map_server, .png) and print the outcome.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (.ron) or bare map (.map, .txt).
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    #[command(flatten)]
    outputs: Outputs,
    /// Also print the final known map (ASCII, robots as digits).
    #[arg(long)]
    ascii: bool,
}

pub fn exec(args: Args) -> Result<(), String> {
    args.outputs.check(&[&args.scenario])?;
    let s = load(&args.scenario, &args.overrides)?;
    let run = simulate(&s, &args.outputs)?;
    match args.format {
        Format::Table => out!("{}", report::outcome_table(&run.outcome)),
        Format::Json => {
            outln!(
                "{}",
                serde_json::to_string_pretty(&run.outcome).map_err(|e| e.to_string())?
            )
        }
    }
    if args.ascii {
        out!("\n{}", report::ascii_map(&run));
    }
    Ok(())
}

/// `essaim` alone: the built-in four-room scenario, its outcome and map.
pub fn exec_default() -> Result<(), String> {
    let s = Scenario::from_ron(DEFAULT_SCENARIO, "rooms.ron (built in)", Path::new("."))
        .map_err(|e| e.to_string())?;
    let run = simulate(&s, &Outputs::default())?;
    out!("{}", report::outcome_table(&run.outcome));
    outln!();
    out!("{}", report::ascii_map(&run));
    outln!("\nTry `essaim run scenarios/maze.ron --format json`, or `essaim --help`.");
    Ok(())
}
