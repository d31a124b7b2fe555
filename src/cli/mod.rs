//! The `essaim` command line (feature `cli`): [`main`] parses and
//! dispatches; one file per command under `commands/` (its clap arguments
//! and its `exec`, which loads, calls the library and prints), as cargo
//! keeps `src/bin/cargo/commands/`, and what several commands share. Only
//! this part of essaim prints; the rest of the library may not depend on
//! it. A program of one's own that registers strategies, protocols or
//! sensors and then calls [`main`] is the whole command line with them:
//!
//! ```no_run
//! fn main() -> std::process::ExitCode {
//!     essaim::strategy::register("nearest-too", "nearest again", || {
//!         Box::new(essaim::strategy::Nearest)
//!     })
//!     .expect("a new name");
//!     essaim::cli::main() // `my-essaim run scenarios/maze.ron --strategy nearest-too`
//! }
//! ```

/// Writes a command's results to standard output, as `print!` does, but a
/// reader that has gone (`essaim run … | head`, `| true`) is no error: the
/// command stops there and exits quietly (see [`STDOUT_CLOSED`]). Any other
/// write error is the command's error. Use inside a function returning
/// `Result<_, String>`.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!($($t)*))?
    };
}

/// [`out!`] with a newline, as `println!`.
macro_rules! outln {
    () => {
        out!("\n")
    };
    ($($t:tt)*) => {
        out!("{}\n", format_args!($($t)*))
    };
}

pub(crate) mod commands;
pub(crate) mod outputs;
pub(crate) mod overrides;
pub(crate) mod progress;

use clap::{Parser, Subcommand};
use commands::{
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
/// help is the doc comment of its `Args` in `commands/`.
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

/// The command line: parses the process's arguments, runs the command,
/// prints its results and its error (`error: ...` on standard error).
pub fn main() -> ExitCode {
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
        Err(e) if e == STDOUT_CLOSED => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The error a command returns when its reader has gone: `main` exits
/// quietly (status 0, no message) on it, as `cat` or `ripgrep` do.
pub(crate) const STDOUT_CLOSED: &str = "standard output closed";

/// What [`out!`] calls.
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<(), String> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    match o.write_fmt(args).and_then(|_| o.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(STDOUT_CLOSED.into()),
        Err(e) => Err(format!("cannot write to standard output: {e}")),
    }
}
