//! The `essaim` command line: run, compare, sweep, serve, validate and
//! render scenarios.
//!
//! This file only parses and dispatches: each command lives in
//! `src/cli/commands/` (its arguments and its `exec`), the overrides that
//! several share in `src/cli/overrides.rs`. Only the command line prints;
//! everything it does is a library call.

mod cli;

use clap::{Parser, Subcommand};
use cli::commands::{
    compare, generate, merge, plot, render, run, serve, strategies, sweep, ui, validate,
};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "essaim",
    version,
    about = "Reproducible multi-robot exploration: a decentralised swarm maps an unknown grid.",
    long_about = "Reproducible multi-robot exploration: a decentralised swarm maps an unknown grid.\n\n\
        Every robot decides from its own map and what it heard over the radio. A run is a pure \
        function of its scenario and seed: the trace_hash in every result proves it.\n\n\
        With no command, runs a built-in four-room scenario and prints the outcome."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// The subcommands, in the order `essaim --help` lists them; each one's
/// help is the doc comment of its `Args` in `src/cli/commands/`.
#[derive(Subcommand)]
enum Command {
    Run(run::Args),
    Compare(compare::Args),
    Strategies(strategies::Args),
    Sweep(sweep::Args),
    Serve(serve::Args),
    Merge(merge::Args),
    Plot(plot::Args),
    Validate(validate::Args),
    Render(render::Args),
    Generate(generate::Args),
    Ui(ui::Args),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        None => run::exec_default(),
        Some(Command::Run(a)) => run::exec(a),
        Some(Command::Compare(a)) => compare::exec(a),
        Some(Command::Strategies(a)) => strategies::exec(a),
        Some(Command::Sweep(a)) => sweep::exec(a),
        Some(Command::Serve(a)) => serve::exec(a),
        Some(Command::Merge(a)) => merge::exec(a),
        Some(Command::Plot(a)) => plot::exec(a),
        Some(Command::Validate(a)) => validate::exec(a),
        Some(Command::Render(a)) => render::exec(a),
        Some(Command::Generate(a)) => generate::exec(a),
        Some(Command::Ui(a)) => ui::exec(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`| head`): what it read was right.
        Err(e) if e == cli::STDOUT_CLOSED => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
