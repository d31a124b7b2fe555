//! The `essaim` command line: run, compare, validate and render scenarios.
//!
//! Only this file prints; everything it does is a library call.

use clap::{Parser, Subcommand, ValueEnum};
use essaim::geom::Cell;
use essaim::picture::{self, Animation, Series};
use essaim::report::TimeSeries;
use essaim::scenario::RobotsSpec;
use essaim::trace::JsonLines;
use essaim::{Finished, Scenario, Simulation, experiment, report};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The scenario `essaim` runs when given no command (compiled in, so it
/// works from any directory).
const DEFAULT_SCENARIO: &str = include_str!("../scenarios/rooms.ron");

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

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Table,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum TableFormat {
    Table,
    Json,
    Csv,
}

#[derive(clap::Args, Default)]
struct Overrides {
    /// Strategy to use instead of the scenario's (see the list in the error for a wrong name).
    #[arg(long)]
    strategy: Option<String>,
    /// Seed to use instead of the scenario's.
    #[arg(long)]
    seed: Option<u64>,
    /// Number of robots, placed on the free cells nearest --start in BFS order (default 4 for a bare map).
    #[arg(long)]
    robots: Option<usize>,
    /// Cell to place the robots around, as X,Y (x = column, y = row from the top; default for a bare map: the first cell of its largest free area).
    #[arg(long, value_parser = parse_cell)]
    start: Option<Cell>,
    /// Bare image maps (ROS .yaml, .png): pixels per cell side; a cell is an obstacle if any pixel in it is.
    #[arg(long, value_name = "K")]
    cell_size: Option<u32>,
    /// Radio: lose each reception with probability P (constant loss).
    #[arg(long, value_name = "P")]
    loss: Option<f64>,
    /// Radio range in cells.
    #[arg(long, value_name = "R")]
    range: Option<f64>,
    /// Dissemination protocol: delta, full, buffer, radius, nack, ack, anti-entropy (default parameters).
    #[arg(long, value_name = "NAME")]
    protocol: Option<String>,
    /// Ticks the radio keeps running once every robot has stopped.
    #[arg(long, value_name = "N")]
    settle_ticks: Option<u64>,
    /// Multi-hop relay: robots broadcast again each message they hear first, up to N hops (0: off).
    #[arg(long, value_name = "N")]
    relay_hops: Option<u8>,
    /// Isolation: after T silent ticks a robot heads back to the others (0: off; backoff from the scenario, default 2).
    #[arg(long, value_name = "T")]
    isolation_ticks: Option<u64>,
}

/// Files a run can write besides its outcome.
#[derive(clap::Args, Default)]
struct Outputs {
    /// Write every event (orders, acks, observations, messages, decisions) to FILE as JSON lines.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Write the time series (tick, explored_fraction, messages_sent, bytes_sent, divergence, distance_0..) to FILE as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write a picture of the end state to FILE (PNG): the true map, explored area, trajectories, robots, frontiers left.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Write an animation of the run to FILE (GIF), a frame every --every ticks.
    #[arg(long, value_name = "FILE")]
    gif: Option<PathBuf>,
    /// Write the coverage plot (explored fraction against ticks) to FILE (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Sampling period in ticks for --csv, --gif and --plot.
    #[arg(long, default_value_t = 1, value_name = "K")]
    every: u64,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (.ron) or a bare map (.map Moving AI, .txt ASCII, .yaml ROS map_server, .png) and print the outcome.
    Run {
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
    },
    /// Run strategies on one scenario over seeds 1..N and compare makespan, distance and messages (mean ± 95% CI).
    Compare {
        scenario: PathBuf,
        /// Comma-separated strategy names (default: all; `essaim strategies` lists them).
        #[arg(long, value_delimiter = ',')]
        strategies: Option<Vec<String>>,
        /// Seeds 1..=N.
        #[arg(long, default_value_t = 10)]
        seeds: u64,
        /// Number of robots, placed around --start (or robot 0's start).
        #[arg(long)]
        robots: Option<usize>,
        /// Cell to place the robots around, as X,Y.
        #[arg(long, value_parser = parse_cell)]
        start: Option<Cell>,
        /// Output format.
        #[arg(long, value_enum, default_value = "table")]
        format: TableFormat,
        /// Write a coverage plot, one line per strategy (mean over the seeds), to FILE (.png or .svg).
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
        /// Compare dissemination protocols instead (comma-separated: delta, full, buffer, radius, nack, ack, anti-entropy).
        #[arg(long, visible_alias = "protocol", value_delimiter = ',')]
        protocols: Option<Vec<String>>,
        /// Constant loss rates to compare, e.g. 0,0.3,0.7 (with --protocols, or alone).
        #[arg(long, value_delimiter = ',')]
        loss: Option<Vec<f64>>,
        /// Ticks the radio keeps running once every robot stopped (default 200 for periodic protocols).
        #[arg(long)]
        settle_ticks: Option<u64>,
        /// Radio range in cells.
        #[arg(long, value_name = "R")]
        range: Option<f64>,
        /// Multi-hop relay up to N hops (0: off).
        #[arg(long, value_name = "N")]
        relay_hops: Option<u8>,
        /// Isolation: after T silent ticks a robot heads back to the others (0: off).
        #[arg(long, value_name = "T")]
        isolation_ticks: Option<u64>,
    },
    /// List the strategies, one line each.
    Strategies,
    /// Run a sweep (scenarios × strategies × robot counts × seeds) on every core; results.csv and summary.csv in --out.
    ///
    /// Runs already in DIR/results.csv are skipped, so an interrupted sweep resumes. Results are the same
    /// byte for byte whatever --jobs, and the union of --shard K/N for K = 1..N equals the unsharded sweep
    /// (combine the shards with `essaim merge`).
    Sweep {
        /// The sweep file (RON).
        sweep: PathBuf,
        /// Directory for results.csv and summary.csv (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long, default_value_t = 0, value_name = "N")]
        jobs: usize,
        /// Run only the K-th of N slices of the jobs (a cluster array task), e.g. 3/8.
        #[arg(long, value_name = "K/N")]
        shard: Option<essaim::sweep::Shard>,
        /// No progress bar, no summary table.
        #[arg(long)]
        quiet: bool,
        /// Write a coverage plot, one line per robot count (first scenario and strategy of the sweep), to FILE (.png or .svg).
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
    },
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
    Serve {
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
        /// Listen on this address, robot k on port --port + k (default: 127.0.0.(k+1):--port).
        #[arg(long, value_name = "IP")]
        host_base: Option<std::net::IpAddr>,
        #[arg(long, default_value_t = 4646)]
        port: u16,
        /// Pilot command template, started once per robot after its body listens; {id}, {n}, {x}, {y}
        /// (start cell in the pilot's frame), {host}, {port} are replaced, e.g.
        /// "PIL --ident={id} --nbNode={n} --x={x} --y={y}".
        #[arg(long, value_name = "CMD")]
        pilot: Option<String>,
        /// Wall-clock milliseconds per tick (a cell step takes move_ticks ticks).
        #[arg(long, default_value_t = 5, value_name = "MS")]
        tick_ms: u64,
        /// Always end answers with a newline (default: only if the pilot does).
        #[arg(long)]
        newline: bool,
        /// Exit when every pilot has been silent this many seconds (after the first order).
        #[arg(long, value_name = "SECS")]
        idle_exit: Option<f64>,
        /// Write every order, ack and relayed radio line (with wall time and tick) to FILE as JSON lines.
        #[arg(long, value_name = "FILE")]
        trace: Option<PathBuf>,
        /// Write a picture of the end state to FILE (PNG).
        #[arg(long, value_name = "FILE")]
        png: Option<PathBuf>,
    },
    /// Merge sweep directories (the shards of one sweep) into --out: results.csv and summary.csv.
    Merge {
        /// Directories written by `essaim sweep`.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Check a scenario and exit 0, or print what is wrong and exit 1.
    Validate {
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Run a scenario and print the final known map (ASCII, robots as digits), or draw it with --png.
    Render {
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
        /// Write the picture to FILE (PNG) instead of printing ASCII.
        #[arg(long, value_name = "FILE")]
        png: Option<PathBuf>,
    },
}

fn parse_cell(s: &str) -> Result<Cell, String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y (e.g. 3,4), got {s:?}"))?;
    let p = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("expected X,Y with whole numbers, got {s:?}"))
    };
    Ok(Cell::new(p(x)?, p(y)?))
}

fn load(path: &Path, o: &Overrides) -> Result<Scenario, String> {
    let is_ron = path.extension().and_then(|e| e.to_str()) == Some("ron");
    let mut s = if is_ron {
        let mut s = Scenario::from_file(path).map_err(|e| e.to_string())?;
        if o.robots.is_some() || o.start.is_some() {
            let count = o.robots.unwrap_or(s.starts.len());
            let start = o.start.unwrap_or(s.starts[0].cell);
            s.set_robots(RobotsSpec::Around {
                count,
                start: (start.x, start.y),
            })
            .map_err(|e| e.to_string())?;
        }
        s
    } else {
        let opts = essaim::scenario::ImportOptions {
            cell_size: o.cell_size.unwrap_or(1),
            ..Default::default()
        };
        Scenario::from_map_file_with(path, o.robots.unwrap_or(4), o.start, opts)
            .map_err(|e| e.to_string())?
    };
    if let Some(name) = &o.strategy {
        s.set_strategy(name).map_err(|e| e.to_string())?;
    }
    if let Some(seed) = o.seed {
        s.seed = seed;
    }
    if let Some(p) = &o.protocol {
        s.comm.protocol = essaim::net::ProtocolSpec::by_name(p)?;
        if s.comm.protocol.periodic() && o.settle_ticks.is_none() && s.comm.settle_ticks == 0 {
            // A periodic protocol never falls silent: give it time to settle.
            s.comm.settle_ticks = 200;
        }
    }
    if let Some(t) = o.settle_ticks {
        s.comm.settle_ticks = t;
    }
    if let Some(h) = o.relay_hops {
        s.comm.relay_hops = h;
    }
    if let Some(t) = o.isolation_ticks {
        s.isolation.ticks = t;
    }
    if o.loss.is_some() || o.range.is_some() || o.protocol.is_some() || o.settle_ticks.is_some() {
        if let Some(p) = o.loss {
            s.comm.loss = essaim::net::Loss::Constant(p);
        }
        if let Some(r) = o.range {
            s.comm.range = r;
        }
        s.recheck().map_err(|e| e.to_string())?;
    }
    Ok(s)
}

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Runs `s`, writing the outputs asked for.
fn simulate(s: &Scenario, out: &Outputs) -> Result<Finished, String> {
    let mut series = TimeSeries::new(out.every);
    let mut anim = Animation::new(s.grid.dims(), out.every);
    let mut sim = Simulation::new(s).map_err(|e| e.to_string())?;
    if out.csv.is_some() || out.plot.is_some() {
        sim = sim.with_probe(&mut series);
    }
    if out.gif.is_some() {
        sim = sim.with_probe(&mut anim);
    }
    let run = match &out.trace {
        None => sim.run(),
        Some(path) => {
            let file = std::fs::File::create(path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            let mut sink = JsonLines::new(std::io::BufWriter::new(file));
            let run = sim.with_trace(&mut sink).run();
            sink.finish()
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            run
        }
    };
    if let Some(p) = &out.csv {
        write_file(p, &series.to_csv())?;
    }
    if let Some(p) = &out.plot {
        let line = Series {
            label: format!("{} ({} robots)", run.outcome.strategy, run.outcome.robots),
            points: series.explored(),
        };
        picture::coverage_plot(&[line], &format!("{}: explored fraction", s.name), p)
            .map_err(|e| e.to_string())?;
    }
    if let Some(p) = &out.png {
        picture::save_run_png(&s.grid, &run, p).map_err(|e| e.to_string())?;
    }
    if let Some(p) = &out.gif {
        anim.save_gif(p, 80).map_err(|e| e.to_string())?;
    }
    Ok(run)
}

/// `compare --protocols ... --loss ...`: makespan, bytes and final
/// divergence per (protocol, loss) over the seeds, with the scenario's
/// strategy.
#[allow(clippy::too_many_arguments)]
fn compare_radio(
    scenario: &Path,
    protocols: Option<Vec<String>>,
    losses: Option<Vec<f64>>,
    settle_ticks: Option<u64>,
    seeds: u64,
    o: &Overrides,
    format: TableFormat,
) -> Result<(), String> {
    use essaim::experiment::{Stat, plus_minus};
    use essaim::net::{Loss, ProtocolSpec};
    if seeds == 0 {
        return Err("--seeds must be at least 1".to_string());
    }
    let base = load(scenario, o)?;
    let names = protocols.unwrap_or_else(|| vec!["delta".to_string()]);
    let specs: Vec<ProtocolSpec> = names
        .iter()
        .map(|n| ProtocolSpec::by_name(n))
        .collect::<Result<_, _>>()?;
    let losses = losses.unwrap_or_else(|| vec![0.0]);
    let mut rows = Vec::new();
    for (name, spec) in names.iter().zip(&specs) {
        for &loss in &losses {
            let mut s = base.clone();
            s.comm.protocol = *spec;
            s.comm.loss = Loss::Constant(loss);
            s.comm.settle_ticks = settle_ticks.unwrap_or(if spec.periodic() {
                200
            } else {
                s.comm.settle_ticks
            });
            s.recheck().map_err(|e| e.to_string())?;
            let runs = experiment::run_all(&s, std::slice::from_ref(&s.strategy), seeds)
                .map_err(|e| e.to_string())?;
            let stat = |f: &dyn Fn(&essaim::Outcome) -> Option<f64>| {
                Stat::of(&runs.iter().filter_map(f).collect::<Vec<_>>())
            };
            rows.push(serde_json::json!({
                "protocol": name,
                "loss": loss,
                "runs": runs.len(),
                "completed": runs.iter().filter(|o| o.completed).count(),
                "makespan_mean": stat(&|o| o.makespan_ticks.map(|t| t as f64)).mean,
                "makespan_ci95": stat(&|o| o.makespan_ticks.map(|t| t as f64)).ci95,
                "finished_mean": stat(&|o| Some(o.finished_ticks as f64)).mean,
                "bytes_mean": stat(&|o| Some(o.bytes_sent as f64)).mean,
                "dropped_mean": stat(&|o| Some(o.messages_dropped as f64)).mean,
                "final_divergence": stat(&|o| Some(o.final_divergence)).mean,
                "mean_divergence": stat(&|o| Some(o.mean_divergence)).mean,
            }));
        }
    }
    match format {
        TableFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
        ),
        TableFormat::Csv => {
            println!(
                "protocol,loss,runs,completed,makespan_mean,makespan_ci95,finished_mean,bytes_mean,dropped_mean,final_divergence,mean_divergence"
            );
            for r in &rows {
                println!(
                    "{},{},{},{},{:.3},{:.3},{:.3},{:.1},{:.1},{:.6},{:.6}",
                    r["protocol"].as_str().unwrap_or(""),
                    r["loss"],
                    r["runs"],
                    r["completed"],
                    r["makespan_mean"].as_f64().unwrap_or(f64::NAN),
                    r["makespan_ci95"].as_f64().unwrap_or(f64::NAN),
                    r["finished_mean"].as_f64().unwrap_or(f64::NAN),
                    r["bytes_mean"].as_f64().unwrap_or(f64::NAN),
                    r["dropped_mean"].as_f64().unwrap_or(f64::NAN),
                    r["final_divergence"].as_f64().unwrap_or(f64::NAN),
                    r["mean_divergence"].as_f64().unwrap_or(f64::NAN)
                );
            }
        }
        TableFormat::Table => {
            println!(
                "{} ({} robots, {}), seeds 1..={seeds}",
                base.name,
                base.starts.len(),
                base.strategy
            );
            println!(
                "{:<13} {:>5} {:>5} {:>16} {:>10} {:>12} {:>10} {:>9} {:>9}",
                "protocol",
                "loss",
                "done",
                "makespan",
                "finished",
                "bytes",
                "dropped",
                "final div",
                "mean div"
            );
            for r in &rows {
                let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
                println!(
                    "{:<13} {:>5} {:>5} {:>16} {:>10.1} {:>12.0} {:>10.0} {:>9.5} {:>9.5}",
                    r["protocol"].as_str().unwrap_or(""),
                    r["loss"],
                    format!("{}/{}", r["completed"], r["runs"]),
                    plus_minus(f("makespan_mean"), f("makespan_ci95")),
                    f("finished_mean"),
                    f("bytes_mean"),
                    f("dropped_mean"),
                    f("final_divergence"),
                    f("mean_divergence")
                );
            }
        }
    }
    Ok(())
}

fn compare(
    scenario: &Path,
    strategies: Option<Vec<String>>,
    seeds: u64,
    o: &Overrides,
    format: TableFormat,
    plot: Option<&Path>,
) -> Result<(), String> {
    if seeds == 0 {
        return Err("--seeds must be at least 1".to_string());
    }
    let s = load(scenario, o)?;
    let names: Vec<String> = strategies.unwrap_or_else(|| {
        essaim::strategy::names()
            .into_iter()
            .map(String::from)
            .collect()
    });
    let runs = experiment::run_all_with_series(&s, &names, seeds, plot.is_some())
        .map_err(|e| e.to_string())?;
    let outcomes: Vec<_> = runs.iter().map(|r| r.0.clone()).collect();
    let rows = experiment::summarise(&outcomes, &names);
    match format {
        TableFormat::Table => {
            println!("{} ({} robots), seeds 1..={seeds}", s.name, s.starts.len());
            print!("{}", experiment::summary_table(&rows));
        }
        TableFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
        ),
        TableFormat::Csv => print!("{}", experiment::summary_csv(&rows)),
    }
    if let Some(p) = plot {
        let lines: Vec<Series> = names
            .iter()
            .map(|n| {
                let mine: Vec<&TimeSeries> = runs
                    .iter()
                    .filter(|r| &r.0.strategy == n)
                    .filter_map(|r| r.1.as_ref())
                    .collect();
                Series {
                    label: n.clone(),
                    points: experiment::mean_explored(&mine),
                }
            })
            .collect();
        let title = format!(
            "{} ({} robots): explored fraction, mean of {seeds} seeds",
            s.name,
            s.starts.len()
        );
        picture::coverage_plot(&lines, &title, p).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn sweep(
    file: &Path,
    out: PathBuf,
    jobs: usize,
    shard: Option<essaim::sweep::Shard>,
    quiet: bool,
    plot: Option<&Path>,
) -> Result<(), String> {
    use indicatif::{ProgressBar, ProgressStyle};
    use std::io::IsTerminal;
    let sw = essaim::sweep::Sweep::from_file(file).map_err(|e| e.to_string())?;
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}")
                .map_err(|e| e.to_string())?,
        );
        b
    };
    let b2 = bar.clone();
    let opts = essaim::sweep::RunOptions {
        out: out.clone(),
        jobs,
        shard,
        on_progress: Some(Box::new(move |done, total| {
            b2.set_length(total);
            b2.set_position(done);
        })),
    };
    let report = essaim::sweep::run(&sw, &opts).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    if !quiet {
        print!("{}", essaim::sweep::summary_table(&report.summary));
        println!(
            "{} runs done, {} already in {}; results.csv and summary.csv written there",
            report.ran,
            report.skipped,
            out.display()
        );
    }
    if let Some(p) = plot {
        let lines: Vec<Series> = essaim::sweep::coverage_by_robots(&sw)
            .into_iter()
            .map(|(n, points)| Series {
                label: format!("{n} robots"),
                points,
            })
            .collect();
        let s0 = &sw.scenarios[sw.jobs[0].scenario];
        let title = format!(
            "{} with {}: explored fraction by team size",
            s0.name, sw.jobs[0].strategy
        );
        picture::coverage_plot(&lines, &title, p).map_err(|e| e.to_string())?;
    }
    Ok(())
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
    idle_exit: Option<f64>,
    trace: Option<PathBuf>,
    png: Option<PathBuf>,
) -> Result<(), String> {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let s = load(scenario, overrides)?;
    if idle_exit.is_some_and(|t| !(t > 0.0 && t.is_finite())) {
        return Err("--idle-exit must be a positive number of seconds".into());
    }
    let cfg = essaim::serve::ServeConfig {
        host_base,
        port,
        tick_ms: tick_ms.max(1),
        newline: newline.then_some(true),
        pilot,
        idle_exit: idle_exit.map(std::time::Duration::from_secs_f64),
        trace,
        status: true,
        ..Default::default()
    };
    let server = essaim::serve::Server::start(&s, cfg).map_err(|e| e.to_string())?;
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
            "{} malformed or over-long inputs were ignored (see --trace)",
            report.junk
        );
    }
    print!("{}", report::outcome_table(&report.outcome));
    if let Some(p) = png {
        picture::save_run_png(&s.grid, &report.finished, &p).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => Scenario::from_ron(DEFAULT_SCENARIO, "rooms.ron (built in)", Path::new("."))
            .map_err(|e| e.to_string())
            .and_then(|s| simulate(&s, &Outputs::default()))
            .map(|run| {
                print!("{}", report::outcome_table(&run.outcome));
                println!();
                print!("{}", report::ascii_map(&run));
                println!(
                    "\nTry `essaim run scenarios/maze.ron --format json`, or `essaim --help`."
                );
            }),
        Some(Command::Run {
            scenario,
            overrides,
            format,
            outputs,
            ascii,
        }) => load(&scenario, &overrides)
            .and_then(|s| simulate(&s, &outputs))
            .and_then(|run| {
                match format {
                    Format::Table => print!("{}", report::outcome_table(&run.outcome)),
                    Format::Json => {
                        println!(
                            "{}",
                            serde_json::to_string_pretty(&run.outcome).map_err(|e| e.to_string())?
                        )
                    }
                }
                if ascii {
                    print!("\n{}", report::ascii_map(&run));
                }
                Ok(())
            }),
        Some(Command::Compare {
            scenario,
            strategies,
            seeds,
            robots,
            start,
            format,
            plot,
            protocols,
            loss,
            settle_ticks,
            range,
            relay_hops,
            isolation_ticks,
        }) => {
            let o = Overrides {
                robots,
                start,
                range,
                relay_hops,
                isolation_ticks,
                ..Overrides::default()
            };
            if protocols.is_some() || loss.is_some() {
                compare_radio(&scenario, protocols, loss, settle_ticks, seeds, &o, format)
            } else {
                compare(&scenario, strategies, seeds, &o, format, plot.as_deref())
            }
        }
        Some(Command::Sweep {
            sweep: file,
            out,
            jobs,
            shard,
            quiet,
            plot,
        }) => sweep(&file, out, jobs, shard, quiet, plot.as_deref()),
        Some(Command::Serve {
            scenario,
            overrides,
            host_base,
            port,
            pilot,
            tick_ms,
            newline,
            idle_exit,
            trace,
            png,
        }) => serve(
            &scenario, &overrides, host_base, port, pilot, tick_ms, newline, idle_exit, trace, png,
        ),
        Some(Command::Merge { dirs, out }) => essaim::sweep::merge(&dirs, &out)
            .map_err(|e| e.to_string())
            .map(|r| {
                print!("{}", essaim::sweep::summary_table(&r.summary));
                println!("{} runs merged into {}", r.rows.len(), out.display());
            }),
        Some(Command::Strategies) => {
            for (name, about, _) in essaim::strategy::REGISTRY {
                println!("{name:<14} {about}");
            }
            Ok(())
        }
        Some(Command::Validate {
            scenario,
            overrides,
        }) => load(&scenario, &overrides).map(|s| {
            println!(
                "{}: ok ({}x{} map, {} free cells, {} robots, strategy {})",
                scenario.display(),
                s.grid.dims().width,
                s.grid.dims().height,
                s.grid.free_count(),
                s.starts.len(),
                s.strategy
            )
        }),
        Some(Command::Render {
            scenario,
            overrides,
            png,
        }) => load(&scenario, &overrides).and_then(|s| {
            let outputs = Outputs {
                png: png.clone(),
                ..Outputs::default()
            };
            let run = simulate(&s, &outputs)?;
            if png.is_none() {
                print!("{}", report::ascii_map(&run));
            }
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
