//! The `essaim` command line: run, validate and render scenarios.
//!
//! Only this file prints; everything it does is a library call.

use clap::{Parser, Subcommand, ValueEnum};
use essaim::geom::Cell;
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

#[derive(clap::Args)]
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
    /// Cell to place the robots around, as X,Y (x = column, y = row from the top; default: the first free cell for a bare map).
    #[arg(long, value_parser = parse_cell)]
    start: Option<Cell>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (.ron) or a bare map (.map Moving AI, .txt ASCII) and print the outcome.
    Run {
        /// Scenario file (.ron) or bare map (.map, .txt).
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
        /// Output format.
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
        /// Write every event (orders, acks, observations, messages, decisions) to FILE as JSON lines.
        #[arg(long, value_name = "FILE")]
        trace: Option<PathBuf>,
        /// Also print the final known map (ASCII, robots as digits).
        #[arg(long)]
        ascii: bool,
    },
    /// Check a scenario and exit 0, or print what is wrong and exit 1.
    Validate {
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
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
    },
    /// List the strategies, one line each.
    Strategies,
    /// Run a scenario and print the final known map (ASCII, robots as digits).
    Render {
        scenario: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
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
        Scenario::from_map_file(path, o.robots.unwrap_or(4), o.start).map_err(|e| e.to_string())?
    };
    if let Some(name) = &o.strategy {
        s.set_strategy(name).map_err(|e| e.to_string())?;
    }
    if let Some(seed) = o.seed {
        s.seed = seed;
    }
    Ok(s)
}

fn simulate(s: &Scenario, trace: Option<&Path>) -> Result<Finished, String> {
    let sim = Simulation::new(s).map_err(|e| e.to_string())?;
    match trace {
        None => Ok(sim.run()),
        Some(path) => {
            let file = std::fs::File::create(path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            let mut sink = JsonLines::new(std::io::BufWriter::new(file));
            let run = sim.with_trace(&mut sink).run();
            sink.finish()
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            Ok(run)
        }
    }
}

fn compare(
    scenario: &Path,
    strategies: Option<Vec<String>>,
    seeds: u64,
    robots: Option<usize>,
    start: Option<Cell>,
    format: TableFormat,
) -> Result<(), String> {
    if seeds == 0 {
        return Err("--seeds must be at least 1".to_string());
    }
    let o = Overrides {
        strategy: None,
        seed: None,
        robots,
        start,
    };
    let s = load(scenario, &o)?;
    let names: Vec<String> = strategies.unwrap_or_else(|| {
        essaim::strategy::names()
            .into_iter()
            .map(String::from)
            .collect()
    });
    let runs = experiment::run_all(&s, &names, seeds).map_err(|e| e.to_string())?;
    let rows = experiment::summarise(&runs, &names);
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
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => Scenario::from_ron(DEFAULT_SCENARIO, "rooms.ron (built in)", Path::new("."))
            .map_err(|e| e.to_string())
            .and_then(|s| simulate(&s, None))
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
            trace,
            ascii,
        }) => load(&scenario, &overrides)
            .and_then(|s| simulate(&s, trace.as_deref()))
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
        }) => load(&scenario, &overrides)
            .and_then(|s| simulate(&s, None))
            .map(|run| print!("{}", report::ascii_map(&run))),
        Some(Command::Compare {
            scenario,
            strategies,
            seeds,
            robots,
            start,
            format,
        }) => compare(&scenario, strategies, seeds, robots, start, format),
        Some(Command::Strategies) => {
            for (name, about, _) in essaim::strategy::REGISTRY {
                println!("{name:<14} {about}");
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
