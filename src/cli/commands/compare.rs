//! `essaim compare`: strategies over seeds 1..N (mean ± 95% CI), or, with
//! `--protocols`/`--loss`, dissemination protocols and loss rates. Owns this
//! command's flags and tables; the runs are library calls.
//! It may hold no logic a library user would need.

use crate::cli::overrides::{Overrides, load, parse_cell};
use crate::cli::progress::RunCounter;
use crate::experiment;
use crate::geom::Cell;
use crate::picture::{self, Series};
use crate::report::TimeSeries;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum TableFormat {
    Table,
    Json,
    Csv,
}

/// Run strategies on one scenario over seeds 1..N and compare makespan, distance and messages (mean ± 95% CI).
#[derive(clap::Args)]
pub struct Args {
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
    /// Write the two strategies' runs of seed 1 side by side on one timeline to FILE (.html; needs exactly two --strategies).
    #[arg(long, value_name = "FILE")]
    html: Option<PathBuf>,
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
    /// The order of a tick's events: simultaneous (default), sequential, rounds or turns.
    #[arg(long, value_name = "NAME", value_parser = crate::cli::overrides::parse_schedule)]
    schedule: Option<crate::scenario::Schedule>,
    /// Robots may share a cell and never stop each other.
    #[arg(long)]
    robots_overlap: bool,
    /// Plan around the cells where other robots said they stand (`=false`: not).
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    robots_as_obstacles: Option<bool>,
    /// Optimistic planning: paths may cross unknown cells at K per step (none: known cells only).
    #[arg(long, value_name = "K|none", value_parser = crate::cli::overrides::parse_or_none)]
    unknown_cost: Option<crate::cli::overrides::OrNone>,
    /// At most K cells per move order (1: look after every cell; none: whole legs).
    #[arg(long, value_name = "K|none", value_parser = crate::cli::overrides::parse_or_none)]
    max_move: Option<crate::cli::overrides::OrNone>,
    /// Which of equally short paths robots walk: headings (default) or row-major.
    #[arg(long, value_name = "NAME", value_parser = crate::cli::overrides::parse_path_ties)]
    path_ties: Option<crate::cost::PathTies>,
    /// Candidate targets: cells, segments or unknown (needs --unknown-cost).
    #[arg(long, value_name = "NAME", value_parser = crate::cli::overrides::parse_targets)]
    targets: Option<crate::strategy::Targets>,
    /// Sensor noise: each cell seen is misread with probability P.
    #[arg(long, value_name = "P")]
    sensor_noise: Option<f64>,
    /// Odometry drift: each cell step fails with probability P, unknown to the body.
    #[arg(long, value_name = "P")]
    slip: Option<f64>,
}

pub fn exec(a: Args) -> Result<(), String> {
    let o = Overrides {
        robots: a.robots,
        start: a.start,
        range: a.range,
        relay_hops: a.relay_hops,
        isolation_ticks: a.isolation_ticks,
        schedule: a.schedule,
        robots_overlap: a.robots_overlap,
        robots_as_obstacles: a.robots_as_obstacles,
        unknown_cost: a.unknown_cost,
        max_move: a.max_move,
        path_ties: a.path_ties,
        targets: a.targets,
        sensor_noise: a.sensor_noise,
        slip: a.slip,
        ..Overrides::default()
    };
    crate::cli::outputs::check_plot(a.plot.as_deref(), &[&a.scenario])?;
    if let Some(h) = &a.html {
        let named: Vec<(&str, &Path)> =
            [("--plot", a.plot.as_deref()), ("--html", Some(h.as_path()))]
                .into_iter()
                .filter_map(|(f, p)| p.map(|p| (f, p)))
                .collect();
        crate::cli::outputs::check_paths(&named, &[&a.scenario])?;
        if !h
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("html") || e.eq_ignore_ascii_case("htm"))
        {
            return Err(format!("--html {}: expected a .html file", h.display()));
        }
        if a.protocols.is_some() || a.loss.is_some() {
            return Err("--html shows two strategies side by side; it does not go with --protocols or --loss".into());
        }
        if a.strategies.as_ref().is_none_or(|v| v.len() != 2) {
            return Err("--html shows two runs side by side: give exactly two --strategies (e.g. --strategies nearest,minpos)".into());
        }
    }
    if a.protocols.is_some() || a.loss.is_some() {
        compare_radio(
            &a.scenario,
            a.protocols,
            a.loss,
            a.settle_ticks,
            a.seeds,
            &o,
            a.format,
        )
    } else {
        compare(
            &a.scenario,
            a.strategies,
            a.seeds,
            &o,
            a.format,
            a.plot.as_deref(),
            a.html.as_deref(),
        )
    }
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
    use crate::experiment::plus_minus;
    check_seeds(seeds)?;
    let base = load(scenario, o)?;
    let names = protocols.unwrap_or_else(|| vec!["delta".to_string()]);
    let losses = losses.unwrap_or_else(|| vec![0.0]);
    let counter = RunCounter::new(seeds * (names.len() * losses.len()) as u64);
    let summaries = experiment::compare_radio(
        &base,
        &names,
        &losses,
        settle_ticks,
        seeds,
        &|name, loss, seed, o| {
            counter.done(&format!("{name}, loss {loss}, seed {seed}: {}", ended(o)))
        },
    )
    .map_err(|e| e.to_string())?;
    counter.finish();
    let rows: Vec<serde_json::Value> = summaries
        .iter()
        .map(|r| {
            serde_json::json!({
                "protocol": r.summary.protocol,
                "loss": r.summary.loss,
                "runs": r.summary.runs,
                "completed": r.summary.completed,
                "makespan_mean": r.summary.makespan.mean,
                "makespan_ci95": r.summary.makespan.ci95,
                "finished_mean": r.summary.finished.mean,
                "bytes_mean": r.summary.bytes.mean,
                "dropped_mean": r.dropped_mean,
                "final_divergence": r.final_divergence,
                "mean_divergence": r.mean_divergence,
            })
        })
        .collect();
    match format {
        TableFormat::Json => outln!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
        ),
        TableFormat::Csv => {
            let num = |v: &serde_json::Value| crate::report::Fixed(v.as_f64().unwrap_or(f64::NAN));
            outln!(
                "protocol,loss,runs,completed,makespan_mean,makespan_ci95,finished_mean,bytes_mean,dropped_mean,final_divergence,mean_divergence"
            );
            for r in &rows {
                outln!(
                    "{},{},{},{},{:.3},{:.3},{:.3},{:.1},{:.1},{:.6},{:.6}",
                    r["protocol"].as_str().unwrap_or(""),
                    r["loss"],
                    r["runs"],
                    r["completed"],
                    num(&r["makespan_mean"]),
                    num(&r["makespan_ci95"]),
                    num(&r["finished_mean"]),
                    num(&r["bytes_mean"]),
                    num(&r["dropped_mean"]),
                    num(&r["final_divergence"]),
                    num(&r["mean_divergence"])
                );
            }
        }
        TableFormat::Table => {
            outln!(
                "{} ({} robots, {}), seeds 1..={seeds}",
                base.name,
                base.starts.len(),
                base.strategy
            );
            outln!(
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
                outln!(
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
    html: Option<&Path>,
) -> Result<(), String> {
    check_seeds(seeds)?;
    let s = load(scenario, o)?;
    let names: Vec<String> = strategies.unwrap_or_else(crate::strategy::names);
    // A name twice would count its runs twice in every mean and interval.
    if let Some(k) = (1..names.len()).find(|&k| names[..k].contains(&names[k])) {
        return Err(format!(
            "--strategies lists `{}` twice; each strategy once, please",
            names[k]
        ));
    }
    let counter = RunCounter::new(names.len() as u64 * seeds);
    let runs = experiment::run_all_watched(&s, &names, seeds, plot.is_some(), &|name, seed, o| {
        counter.done(&format!("{name}, seed {seed}: {}", ended(o)))
    })
    .map_err(|e| e.to_string())?;
    counter.finish();
    let outcomes: Vec<_> = runs.iter().map(|r| r.0.clone()).collect();
    let rows = experiment::summarise(&s, &outcomes, &names);
    match format {
        TableFormat::Table => {
            outln!("{} ({} robots), seeds 1..={seeds}", s.name, s.starts.len());
            out!("{}", experiment::summary_table(&rows));
        }
        TableFormat::Json => outln!("{}", experiment::summary_json(&rows)),
        TableFormat::Csv => out!("{}", experiment::summary_csv(&rows)),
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
    if let Some(p) = html {
        let pages: Vec<String> = names
            .iter()
            .map(|n| {
                let mut one = s.clone();
                one.set_strategy(n).map_err(|e| e.to_string())?;
                one.seed = 1;
                let mut replay = crate::viewer::Replay::new(one.starts.len());
                let mut messages = crate::viewer::Messages::new();
                let run = crate::Simulation::new(&one)
                    .map_err(|e| e.to_string())?
                    .with_probe(&mut replay)
                    .with_trace(&mut messages)
                    .run();
                Ok(crate::viewer::to_html(&one, &replay, Some(&messages), &run))
            })
            .collect::<Result<_, String>>()?;
        let title = format!("{}: {} and {}, seed 1", s.name, names[0], names[1]);
        let page =
            crate::viewer::side_by_side(&title, [&names[0], &names[1]], [&pages[0], &pages[1]]);
        crate::cli::outputs::write_file(p, &page)?;
    }
    Ok(())
}

/// Most seeds one comparison runs: every run's outcome is kept for the
/// statistics (a sweep shards larger studies).
const MAX_SEEDS: u64 = 1_000_000;

fn check_seeds(seeds: u64) -> Result<(), String> {
    if !(1..=MAX_SEEDS).contains(&seeds) {
        return Err(format!(
            "--seeds {seeds}: expected a number of seeds from 1 to {MAX_SEEDS} (for more, use `essaim sweep`, which can be sharded)"
        ));
    }
    Ok(())
}

/// How a run ended, for a progress line.
fn ended(o: &crate::Outcome) -> String {
    match o.makespan_ticks {
        Some(m) => format!("makespan {m}"),
        None => format!(
            "{:.1}% explored ({})",
            100.0 * o.explored_fraction,
            o.reason
        ),
    }
}
