//! `essaim serve`: the scenario's robot bodies behind TCP for external
//! pilots, until Ctrl-C or an idle timeout, then the outcome. Owns this
//! command's flags and printing; the server is [`crate::serve`].
//! It may hold no logic a library user would need.

use crate::cli::overrides::{Overrides, load};
use crate::{picture, report};
use std::path::{Path, PathBuf};

/// Serve the scenario's robot bodies over TCP to external pilots (the study's PIL protocol, port 4646).
///
/// Robot k listens on 127.0.0.(k+1):4646 (every 127.x address is loopback on Linux), or on
/// --host-base with port --port + k. Pilots speak the study's protocol (handshake, then
/// PILROBLCH/robord~move:d, turn:a, init:x,y,h, join:x,y) in their frame (y up, origin
/// bottom-left, CCW degrees, 0 = east). With --pilot, one process per robot is started and
/// their standard-output lines are relayed to the others' standard input through the
/// scenario's radio (range, latency).
///
/// The run is real time, so NOT deterministic: the world, the radio model and the trace
/// format are the simulator's, but when orders arrive depends on the pilots and the machine.
#[derive(clap::Args)]
pub struct Args {
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
    /// Listen on this address, robot k on port --port + k (default: 127.0.0.(k+1):--port).
    #[arg(long, value_name = "IP")]
    host_base: Option<std::net::IpAddr>,
    #[arg(long, default_value_t = 4646)]
    port: u16,
    /// Pilot command template, started once per robot after its body listens; {id}, {count}
    /// (robots; also spelt with the letter n in braces), {x}, {y} (start cell in the pilot's
    /// frame), {host}, {port} are replaced, e.g. "PIL --ident={id} --nbNode={count} --x={x}
    /// --y={y}".
    #[arg(long, value_name = "CMD")]
    pilot: Option<String>,
    /// Wall-clock milliseconds per tick (a cell step takes move_ticks ticks).
    #[arg(long, default_value_t = 5, value_name = "MS")]
    tick_ms: u64,
    /// Always end answers with a newline (default: only if the pilot does).
    #[arg(long)]
    newline: bool,
    /// Where a message with no newline ends: `read` at the end of a read that holds a whole order
    /// (else after 25 ms of quiet), `gap` only after 25 ms of quiet.
    #[arg(long, value_enum, default_value_t = FramingArg::Read)]
    framing: FramingArg,
    /// Exit when no order came for this many seconds (counted from the first order; radio lines do not count).
    #[arg(long, value_name = "SECS")]
    idle_exit: Option<f64>,
    /// Write every order, ack and relayed radio line (with wall time and tick) to FILE as JSON lines.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Stop writing the trace past this many MiB (the closing counts are still written).
    #[arg(long, value_name = "MIB", default_value_t = crate::serve::DEFAULT_TRACE_LIMIT >> 20)]
    trace_limit: u64,
    /// Write a picture of the end state to FILE (PNG).
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

/// `--framing` (see [`crate::serve::Framing`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FramingArg {
    Read,
    Gap,
}

pub fn exec(a: Args) -> Result<(), String> {
    let framing = match a.framing {
        FramingArg::Read => crate::serve::Framing::Read,
        FramingArg::Gap => crate::serve::Framing::Gap,
    };
    serve(
        &a.scenario,
        &a.overrides,
        a.host_base,
        a.port,
        a.pilot,
        a.tick_ms,
        a.newline,
        framing,
        a.idle_exit,
        a.trace,
        a.trace_limit,
        a.png,
    )
}

#[allow(clippy::too_many_arguments)]
fn serve(
    scenario: &Path,
    overrides: &Overrides,
    host_base: Option<std::net::IpAddr>,
    port: u16,
    pilot: Option<String>,
    tick_ms: u64,
    newline: bool,
    framing: crate::serve::Framing,
    idle_exit: Option<f64>,
    trace: Option<PathBuf>,
    trace_limit_mib: u64,
    png: Option<PathBuf>,
) -> Result<(), String> {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let s = load(scenario, overrides)?;
    // Bounded so that the deadline is a time the clock can hold.
    const MAX_IDLE_EXIT: f64 = 365.0 * 24.0 * 3600.0;
    if let Some(t) = idle_exit
        && !(t > 0.0 && t <= MAX_IDLE_EXIT)
    {
        return Err(format!(
            "--idle-exit {t:?}: expected a number of seconds above 0 and at most {MAX_IDLE_EXIT} (a year)"
        ));
    }
    let cfg = crate::serve::ServeConfig {
        host_base,
        port,
        tick_ms: tick_ms.max(1),
        newline: newline.then_some(true),
        framing,
        pilot,
        idle_exit: idle_exit.map(std::time::Duration::from_secs_f64),
        trace,
        trace_limit: trace_limit_mib.saturating_mul(1 << 20),
        status: true,
        ..Default::default()
    };
    let server = crate::serve::Server::start(&s, cfg).map_err(|e| e.to_string())?;
    for (k, a) in server.addrs().iter().enumerate() {
        eprintln!("robot {k}: listening on {a}");
    }
    eprintln!("real time: this run is not deterministic. Ctrl-C to stop.");
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| format!("cannot catch Ctrl-C: {e}"))?;
    server.wait(&stop);
    let report = server.finish();
    if report.junk > 0 {
        eprintln!(
            "{} inputs that were no orders (malformed, over-long or for no robot order) were ignored (see --trace)",
            report.junk
        );
    }
    if report.refused > 0 {
        eprintln!(
            "{} connections were closed at once: a robot's port holds {} at a time",
            report.refused,
            crate::serve::MAX_CONNECTIONS
        );
    }
    if report.trace_full {
        eprintln!("the trace stopped at --trace-limit {trace_limit_mib} MiB");
    }
    out!("{}", report::outcome_table(&report.outcome));
    if report.radio.iter().any(|c| c.sent > 0) {
        // Every line a pilot writes is offered to each other pilot; each
        // copy ends in exactly one of these columns.
        outln!("\n pilot  lines sent  delivered  lost  out of range  not read  undelivered");
        for (k, c) in report.radio.iter().enumerate() {
            outln!(
                "{k:>6}  {:>10}  {:>9}  {:>4}  {:>12}  {:>8}  {:>11}",
                c.sent,
                c.delivered,
                c.lost,
                c.out_of_range,
                c.not_read,
                c.undelivered
            );
        }
    }
    let stops: u64 = report.robot_stops.iter().sum();
    if stops > 0 {
        outln!(
            "\n{stops} steps were stopped by another robot (per robot: {:?}); a pilot may take such a cell for a wall (--robots-overlap lets robots share cells)",
            report.robot_stops
        );
    }
    if let Some(p) = png {
        picture::save_run_png(&s.grid, &report.finished, &p).map_err(|e| e.to_string())?;
    }
    Ok(())
}
