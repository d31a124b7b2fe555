//! The measured tables of `docs/results/`, each a function from its inputs
//! to Markdown. Shared by the `results` example, which writes the pages,
//! and by the test that pins the cheap ones.
//!
//! Every table is a pure function of the shipped scenarios and the seeds:
//! runs go in parallel, results come back in job order.

use essaim::experiment::{self, Stat};
use essaim::map::{Mapping, Occupancy};
use essaim::pilot::Note;
use essaim::scenario::{RobotsSpec, SensorModel};
use essaim::strategy::Targets;
use essaim::trace::TraceEvent;
use essaim::{Outcome, Scenario, Simulation};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;

#[path = "scale.rs"]
pub mod scale;

/// What a page may read besides the shipped scenarios.
pub struct Inputs {
    /// Sweep directories (`results.csv` in each), for pages made from sweeps.
    pub from: Vec<PathBuf>,
    /// What the `scale` page runs.
    pub scale: scale::Options,
}

/// One page of `docs/results/`.
pub struct Page {
    /// The name on the command line.
    pub name: &'static str,
    /// The page's title.
    pub title: &'static str,
    /// One line for `list`.
    pub about: &'static str,
    /// Computes the page's body.
    pub make: fn(&Inputs) -> Result<String, String>,
}

/// Every page, in the order of `docs/results/README.md`.
pub const PAGES: &[Page] = &[
    Page {
        name: "strategies",
        title: "Strategies on the shipped scenarios",
        about: "makespan of every strategy, 5 scenarios x 4 team sizes x 20 seeds (~20 s)",
        make: |_| strategies(20),
    },
    Page {
        name: "protocols",
        title: "Dissemination protocols under loss",
        about: "protocols x loss on rooms, 10 seeds (~2 s)",
        make: |_| protocols(10),
    },
    Page {
        name: "isolation",
        title: "Isolation at the radio's border",
        about: "border.ron with and without isolation and hysteresis (~1 s)",
        make: |_| isolation(),
    },
    Page {
        name: "sensing",
        title: "Imperfect sensing and odometry",
        about: "noise x slip, ternary and occupancy maps, 20 seeds (~20 s)",
        make: |_| sensing(20),
    },
    Page {
        name: "bodies",
        title: "Robots bigger than a cell",
        about: "k x k bodies on the TurtleBot3 world at 5 cm (~5 s)",
        make: |_| bodies(),
    },
    Page {
        name: "peers",
        title: "Against a peer simulator, step for step",
        about: "nearest under the peer's model against the peer's own figures (~2 s)",
        make: |_| peers(),
    },
    Page {
        name: "peer-settings",
        title: "Which of the peer's settings matters how much",
        about: "each setting of the peer's model switched off, 10 seeds (minutes)",
        make: |_| peer_settings(10),
    },
    Page {
        name: "peer-strategies",
        title: "Coordinated strategies on the peer's mazes",
        about: "every strategy under the peer's model and the rounds setting, 10 seeds (an hour)",
        make: |_| peer_strategies(10),
    },
    Page {
        name: "scale",
        title: "Large runs: 64 to 1 024 robots",
        about: "whole runs as processes of target/release/essaim (--rows, --repeat, --against OLD_BIN, --max-ticks; minutes to hours)",
        make: |i| scale::page(&i.scale),
    },
    Page {
        name: "team-size",
        title: "Makespan against team size",
        about: "from the sweeps of sweeps/scale/team-size*.ron (--from DIR,...; hours to run)",
        make: team_size,
    },
];

fn shipped(path: &str) -> Result<Scenario, String> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(path);
    Scenario::from_file(&p).map_err(|e| e.to_string())
}

fn run(s: &Scenario) -> Outcome {
    Simulation::new(s)
        .expect("strategies are checked before the runs")
        .run()
        .outcome
}

/// Runs every scenario in parallel, results in the order given.
fn run_each(scenarios: &[Scenario]) -> Vec<Outcome> {
    scenarios.par_iter().map(run).collect()
}

fn with_seeds(s: &Scenario, seeds: u64) -> Vec<Scenario> {
    (1..=seeds)
        .map(|k| {
            let mut c = s.clone();
            c.seed = k;
            c
        })
        .collect()
}

fn mean(runs: &[Outcome], f: impl Fn(&Outcome) -> f64) -> f64 {
    runs.iter().map(f).sum::<f64>() / runs.len().max(1) as f64
}

/// Mean makespan over the runs that reached it (`–` when none did) with
/// `decimals`, and how many did.
fn makespan(runs: &[Outcome], decimals: usize) -> (String, usize) {
    let reached: Vec<f64> = runs
        .iter()
        .filter_map(|o| o.makespan_ticks.map(|t| t as f64))
        .collect();
    if reached.is_empty() {
        ("–".into(), 0)
    } else {
        (
            format!("{:.*}", decimals, Stat::of(&reached).mean),
            reached.len(),
        )
    }
}

fn header(out: &mut String, columns: &[&str]) {
    let _ = writeln!(out, "| {} |", columns.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(columns.len()));
}

/// Makespan per strategy, mean ± 95% CI, on the five small scenarios.
pub fn strategies(seeds: u64) -> Result<String, String> {
    let names: Vec<String> = essaim::strategy::BUILT_IN
        .iter()
        .map(|b| b.0.to_string())
        .collect();
    let mut out = format!(
        "Makespan (ticks until the union of the robots' maps covers the area), mean ± 95% CI \
         over seeds 1..={seeds}, robots placed around robot 0's start in BFS order; bold is \
         the best mean of the row.\n\n"
    );
    let mut cols = vec!["scenario", "robots"];
    cols.extend(names.iter().map(String::as_str));
    header(&mut out, &cols);
    for scenario in ["corridor", "t_junction", "maze", "rooms", "open"] {
        let base = shipped(&format!("{scenario}.ron"))?;
        let start = base.starts[0].cell;
        for robots in [2usize, 4, 8, 16] {
            let mut s = base.clone();
            s.set_robots(RobotsSpec::Around {
                count: robots,
                start: (start.x, start.y),
            })
            .map_err(|e| e.to_string())?;
            let runs = experiment::run_all(&s, &names, seeds).map_err(|e| e.to_string())?;
            let rows = experiment::summarise(&s, &runs, &names);
            let best = rows
                .iter()
                .map(|r| r.makespan.mean)
                .fold(f64::INFINITY, f64::min);
            let cells: Vec<String> = rows
                .iter()
                .map(|r| {
                    let mut c = format!("{:.0} ± {:.0}", r.makespan.mean, r.makespan.ci95);
                    if r.completed < r.runs {
                        c.push_str(&format!(" ({}/{} done)", r.completed, r.runs));
                    }
                    if r.makespan.mean == best {
                        format!("**{c}**")
                    } else {
                        c
                    }
                })
                .collect();
            let _ = writeln!(out, "| {scenario} | {robots} | {} |", cells.join(" | "));
        }
    }
    Ok(out)
}

/// Every protocol at loss 0, 0.3 and 0.7 on `rooms`.
pub fn protocols(seeds: u64) -> Result<String, String> {
    let base = shipped("rooms.ron")?;
    let names: Vec<String> = essaim::net::ProtocolSpec::NAMES.map(String::from).to_vec();
    let rows = experiment::compare_radio(
        &base,
        &names,
        &[0.0, 0.3, 0.7],
        None,
        seeds,
        &|_, _, _, _| {},
    )
    .map_err(|e| e.to_string())?;
    let mut out = format!(
        "`rooms` ({} robots, {}), seeds 1..={seeds}, constant loss; a periodic protocol runs \
         {} ticks past the last robot's stop. Makespan mean ± 95% CI; the other columns are \
         means (`essaim compare scenarios/rooms.ron --protocols ... --loss 0,0.3,0.7 --seeds \
         {seeds}` prints the same).\n\n",
        base.starts.len(),
        base.strategy,
        essaim::net::ProtocolSpec::DEFAULT_SETTLE_TICKS
    );
    header(
        &mut out,
        &[
            "protocol",
            "loss",
            "complete",
            "makespan",
            "finished",
            "bytes",
            "dropped",
            "final divergence",
            "mean divergence",
        ],
    );
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {}/{} | {} | {:.1} | {:.0} | {:.0} | {:.5} | {:.5} |",
            r.summary.protocol,
            r.summary.loss.unwrap_or(0.0),
            r.summary.completed,
            r.summary.runs,
            experiment::plus_minus(r.summary.makespan.mean, r.summary.makespan.ci95),
            r.summary.finished.mean,
            r.summary.bytes.mean,
            r.dropped_mean,
            r.final_divergence,
            r.mean_divergence
        );
    }
    Ok(out)
}

/// `border.ron` with isolation off, without hysteresis and as shipped.
pub fn isolation() -> Result<String, String> {
    let base = shipped("border.ron")?;
    let mut out = format!(
        "`border.ron` ({}, seed {}): two robots in a long corridor at the edge of radio range. \
         *Returns* counts the `isolated` notes of the trace.\n\n",
        base.strategy, base.seed
    );
    header(
        &mut out,
        &[
            "isolation",
            "protocol",
            "returns",
            "makespan",
            "finished",
            "mean divergence",
        ],
    );
    let variants: [(&str, Option<u64>, Option<u32>); 3] = [
        ("off (`ticks: 0`)", Some(0), None),
        ("`backoff: 1` (no hysteresis)", None, Some(1)),
        ("as shipped", None, None),
    ];
    let mut jobs = Vec::new();
    for (label, ticks, backoff) in variants {
        for protocol in ["delta", "anti-entropy"] {
            let mut s = base.clone();
            if let Some(t) = ticks {
                s.isolation.ticks = t;
            }
            if let Some(b) = backoff {
                s.isolation.backoff = b;
            }
            s.comm
                .set_protocol(essaim::net::ProtocolSpec::by_name(protocol)?);
            s.recheck().map_err(|e| e.to_string())?;
            jobs.push((label, protocol, s));
        }
    }
    let results: Vec<(Outcome, usize)> = jobs
        .par_iter()
        .map(|(_, _, s)| {
            let mut trace = Vec::new();
            let o = Simulation::new(s)
                .expect("a shipped strategy")
                .with_trace(&mut trace)
                .run()
                .outcome;
            let returns = trace
                .iter()
                .filter(|e| {
                    matches!(
                        e,
                        TraceEvent::Note {
                            note: Note::Isolated { .. },
                            ..
                        }
                    )
                })
                .count();
            (o, returns)
        })
        .collect();
    for ((label, protocol, _), (o, returns)) in jobs.iter().zip(results) {
        let _ = writeln!(
            out,
            "| {label} | {protocol} | {returns} | {} | {} | {:.2} |",
            o.makespan_ticks.map_or("–".into(), |t| t.to_string()),
            o.finished_ticks,
            o.mean_divergence
        );
    }
    Ok(out)
}

const SENSING_MAPS: [&str; 2] = ["rooms", "movingai_maze"];
const SENSING_STRATEGIES: [&str; 2] = ["nearest", "minpos"];
const NOISE: [f64; 3] = [0.0, 0.01, 0.05];
const SLIP: [f64; 3] = [0.0, 0.01, 0.05];

/// Noise × slip with the ternary map, then ternary against occupancy.
pub fn sensing(seeds: u64) -> Result<String, String> {
    let occupancy = Mapping::Occupancy {
        margin: Occupancy::default().margin,
        cap: Occupancy::default().cap,
    };
    let mut settings = Vec::new();
    for map in SENSING_MAPS {
        let base = shipped(&format!("{map}.ron"))?;
        for strategy in SENSING_STRATEGIES {
            for noise in NOISE {
                for slip in SLIP {
                    settings.push((map, strategy, noise, slip, base.clone()));
                }
            }
        }
    }
    let mut jobs = Vec::new();
    for (_, strategy, noise, slip, base) in &settings {
        for mapping in [Mapping::Ternary, occupancy] {
            let mut s = base.clone();
            s.set_strategy(strategy).map_err(|e| e.to_string())?;
            s.sensor.noise.false_free = *noise;
            s.sensor.noise.false_obstacle = *noise;
            s.body.slip = *slip;
            s.mapping = mapping;
            s.recheck().map_err(|e| e.to_string())?;
            jobs.extend(with_seeds(&s, seeds));
        }
    }
    let outcomes = run_each(&jobs);
    let per = seeds as usize;
    let mut out = format!(
        "Seeds 1..={seeds} per row. Noise p: each cell seen is misread with probability p \
         (`false_free` = `false_obstacle` = p); slip: each cell step fails unknown to the body. \
         Makespan over the runs that reached it (their count in brackets); cells wrong are \
         means, counted in at least one robot's final map; pose error in cells.\n\n\
         ## The ternary map\n\n"
    );
    header(
        &mut out,
        &[
            "map",
            "strategy",
            "noise",
            "slip",
            "complete",
            "explored (union)",
            "makespan",
            "finished",
            "false free",
            "false obstacle",
            "conflicts",
            "pose error, mean at end",
            "pose error, max",
        ],
    );
    for (k, (map, strategy, noise, slip, _)) in settings.iter().enumerate() {
        let t = &outcomes[2 * k * per..(2 * k + 1) * per];
        let (m, n) = makespan(t, 1);
        let _ = writeln!(
            out,
            "| {map} | {strategy} | {noise} | {slip} | {}/{per} | {:.1}% | {m}{} | {:.0} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            t.iter().filter(|o| o.completed).count(),
            100.0 * mean(t, |o| o.explored_fraction),
            if n > 0 {
                format!(" ({n})")
            } else {
                String::new()
            },
            mean(t, |o| o.finished_ticks as f64),
            mean(t, |o| o.map_false_free as f64),
            mean(t, |o| o.map_false_obstacle as f64),
            mean(t, |o| o.map_conflicts as f64),
            mean(t, |o| o.pose_error_mean),
            mean(t, |o| o.pose_error_max as f64),
        );
    }
    let _ = write!(
        out,
        "\n## Ternary → occupancy\n\nEach cell: the ternary map → `occupancy(margin: {}, cap: {})`.\n\n",
        Occupancy::default().margin,
        Occupancy::default().cap
    );
    header(
        &mut out,
        &[
            "map",
            "strategy",
            "noise",
            "slip",
            "complete",
            "explored (union)",
            "makespan where reached",
            "cells wrong: false free / false obstacle / conflicts",
        ],
    );
    for (k, (map, strategy, noise, slip, _)) in settings.iter().enumerate() {
        let t = &outcomes[2 * k * per..(2 * k + 1) * per];
        let o = &outcomes[(2 * k + 1) * per..(2 * k + 2) * per];
        let short = |r: &[Outcome]| {
            let (m, _) = makespan(r, 0);
            (
                format!("{}/{per}", r.iter().filter(|o| o.completed).count()),
                format!("{:.1}%", 100.0 * mean(r, |o| o.explored_fraction)),
                m,
                format!(
                    "{:.0}/{:.0}/{:.0}",
                    mean(r, |o| o.map_false_free as f64),
                    mean(r, |o| o.map_false_obstacle as f64),
                    mean(r, |o| o.map_conflicts as f64)
                ),
            )
        };
        let (a, b) = (short(t), short(o));
        let _ = writeln!(
            out,
            "| {map} | {strategy} | {noise} | {slip} | {} → {} | {} → {} | {} → {} | {} → {} |",
            a.0, b.0, a.1, b.1, a.2, b.2, a.3, b.3
        );
    }
    Ok(out)
}

/// k×k bodies on the TurtleBot3 world at its own 5 cm resolution.
pub fn bodies() -> Result<String, String> {
    let base = shipped("ros_turtlebot3_wide.ron")?;
    let mut jobs = Vec::new();
    for size in [1u32, 3, 5, 7] {
        for strategy in ["nearest", "minpos"] {
            let mut s = base.clone();
            s.body.size = size;
            s.set_strategy(strategy).map_err(|e| e.to_string())?;
            s.recheck().map_err(|e| e.to_string())?;
            jobs.push((size, strategy, s));
        }
    }
    let scenarios: Vec<Scenario> = jobs.iter().map(|j| j.2.clone()).collect();
    let outcomes = run_each(&scenarios);
    let mut out = format!(
        "`scenarios/ros_turtlebot3_wide.ron`: {}×{} cells of 5 cm, {} robots, seed {} \
         (`essaim run scenarios/ros_turtlebot3_wide.ron --size K --strategy S` gives each row).\n\n",
        base.grid.dims().width,
        base.grid.dims().height,
        base.starts.len(),
        base.seed
    );
    header(
        &mut out,
        &[
            "body",
            "strategy",
            "result",
            "makespan",
            "finished",
            "cells walked",
        ],
    );
    for ((size, strategy, _), o) in jobs.iter().zip(&outcomes) {
        let result = if o.completed {
            o.reason.to_string()
        } else {
            let missing = (o.reachable_cells as f64 * (1.0 - o.explored_fraction)).round() as u64;
            format!("{}: {missing} cells never seen", o.reason)
        };
        let _ = writeln!(
            out,
            "| {size}×{size} ({} cm) | {strategy} | {result} | {} | {} | {} |",
            5 * size,
            o.makespan_ticks.map_or("–".into(), |t| t.to_string()),
            o.finished_ticks,
            o.total_distance
        );
    }
    Ok(out)
}

/// The peer's mazes and teams, with the peer's own figures: rounds to
/// explore and cells walked, from running its code on its seed-0 mazes
/// (scenarios/peers/SOURCES.md). They are measurements of another program,
/// so they are data here, not computed.
const PEER_FIGURES: [(&str, u32, u64, u64); 6] = [
    ("maze33-4", 33, 138, 542),
    ("maze33-8", 33, 89, 683),
    ("maze65-4", 65, 543, 2164),
    ("maze65-8", 65, 301, 2375),
    ("maze129-4", 129, 2314, 9210),
    ("maze129-8", 129, 1108, 8777),
];

fn peer(name: &str) -> Result<Scenario, String> {
    shipped(&format!("peers/{name}.ron"))
}

fn peer_label(side: u32, s: &Scenario) -> String {
    format!("{side}², {}", s.starts.len())
}

/// `nearest` under the peer's model against the peer's figures.
pub fn peers() -> Result<String, String> {
    let scenarios: Vec<Scenario> = PEER_FIGURES
        .iter()
        .map(|p| peer(p.0))
        .collect::<Result<_, _>>()?;
    let outcomes = run_each(&scenarios);
    let mut out = String::from(
        "`scenarios/peers/mazeN-k.ron` with `nearest` (any seed gives the same run) against \
         the peer multiagent-exploration's own code on the same mazes and start cells.\n\n",
    );
    header(
        &mut out,
        &[
            "maze, agents",
            "peer: rounds, cells walked",
            "essaim `nearest`: makespan, distance",
        ],
    );
    for ((_, side, rounds, walked), (s, o)) in
        PEER_FIGURES.iter().zip(scenarios.iter().zip(&outcomes))
    {
        let _ = writeln!(
            out,
            "| {} | {rounds}, {walked} | {}, {} |",
            peer_label(*side, s),
            o.makespan_ticks.map_or("–".into(), |t| t.to_string()),
            o.total_distance
        );
    }
    Ok(out)
}

/// One way of leaving the peer's model.
type Variant = (&'static str, fn(&mut Scenario));

const PEER_VARIANTS: [Variant; 10] = [
    ("as shipped (= peer)", |_| {}),
    ("`--schedule rounds`", |s| {
        s.schedule = essaim::scenario::Schedule::Rounds
    }),
    ("`--schedule sequential`", |s| {
        s.schedule = essaim::scenario::Schedule::Sequential
    }),
    ("`--path-ties headings`", |s| {
        s.planner.path_ties = essaim::cost::PathTies::Headings
    }),
    ("`--robots-as-obstacles=false`", |s| {
        s.planner.robots_as_obstacles = false
    }),
    ("`--targets cells`", |s| s.targets = Targets::Cells),
    ("`--targets cells --unknown-cost none`", |s| {
        s.targets = Targets::Cells;
        s.planner.unknown_cost = None;
    }),
    ("`--max-move none`", |s| s.planner.max_move = None),
    ("disc r 2", |s| {
        s.sensor.model = SensorModel::LineOfSight;
        s.sensor.radius = 2.0;
    }),
    ("wall unknown", |s| s.known.clear()),
];

/// Mean makespan of `nearest` with each setting of the peer's model undone.
pub fn peer_settings(seeds: u64) -> Result<String, String> {
    let mut jobs = Vec::new();
    for p in PEER_FIGURES {
        let base = peer(p.0)?;
        for (_, change) in PEER_VARIANTS {
            let mut s = base.clone();
            change(&mut s);
            s.recheck().map_err(|e| e.to_string())?;
            jobs.extend(with_seeds(&s, seeds));
        }
    }
    let outcomes = run_each(&jobs);
    let mut out = format!(
        "Mean makespan of `nearest` over seeds 1..={seeds} on the peer's mazes, each column \
         one setting of the peer's model switched off (the CLI flag named, or: the disc of \
         radius 2 instead of the rays; the outer wall not known). A column without decimals \
         is the same for every seed.\n\n"
    );
    let mut cols = vec!["maze, agents"];
    cols.extend(PEER_VARIANTS.iter().map(|v| v.0));
    header(&mut out, &cols);
    let per = seeds as usize;
    for (k, p) in PEER_FIGURES.iter().enumerate() {
        let s = peer(p.0)?;
        let mut row = format!("| {} |", peer_label(p.1, &s));
        for v in 0..PEER_VARIANTS.len() {
            let start = (k * PEER_VARIANTS.len() + v) * per;
            let runs = &outcomes[start..start + per];
            let values: Vec<u64> = runs.iter().filter_map(|o| o.makespan_ticks).collect();
            let cell = if values.len() < runs.len() {
                format!("{} of {} complete", values.len(), runs.len())
            } else if values.iter().all(|&m| m == values[0]) {
                values[0].to_string()
            } else {
                format!(
                    "{:.1}",
                    values.iter().sum::<u64>() as f64 / values.len() as f64
                )
            };
            let _ = write!(row, " {cell} |");
        }
        let _ = writeln!(out, "{row}");
    }
    Ok(out)
}

/// The best coordinated strategy against `nearest`, under the peer's model
/// and under the `rounds` setting.
pub fn peer_strategies(seeds: u64) -> Result<String, String> {
    let coordinated = [
        "greedy",
        "utility",
        "minpos",
        "hungarian",
        "auction",
        "dispersion",
    ];
    let settings: [Variant; 2] = [
        ("as shipped", |_| {}),
        ("`rounds` setting", |s| {
            s.schedule = essaim::scenario::Schedule::Rounds;
            s.planner.path_ties = essaim::cost::PathTies::Headings;
        }),
    ];
    let mut jobs = Vec::new();
    for p in PEER_FIGURES {
        let base = peer(p.0)?;
        for (_, change) in settings {
            for strategy in std::iter::once("nearest").chain(coordinated) {
                let mut s = base.clone();
                change(&mut s);
                s.set_strategy(strategy).map_err(|e| e.to_string())?;
                s.recheck().map_err(|e| e.to_string())?;
                jobs.extend(with_seeds(&s, seeds));
            }
        }
    }
    let outcomes = run_each(&jobs);
    let per = seeds as usize;
    let mut out = format!(
        "Mean makespan over seeds 1..={seeds}: `nearest` and the best of {} under the peer's \
         model (as shipped) and under `--schedule rounds --path-ties headings`; bold where the \
         best coordinated strategy beats the peer.\n\n",
        coordinated.join(", ")
    );
    header(
        &mut out,
        &[
            "maze, agents",
            "peer",
            "`nearest`, as shipped",
            "best coordinated, as shipped",
            "`nearest`, `rounds` setting",
            "best coordinated, `rounds` setting",
        ],
    );
    let group = 1 + coordinated.len();
    for (k, p) in PEER_FIGURES.iter().enumerate() {
        let s = peer(p.0)?;
        let mut row = format!("| {} | {} |", peer_label(p.1, &s), p.2);
        for set in 0..settings.len() {
            let means: Vec<f64> = (0..group)
                .map(|g| {
                    let start = ((k * settings.len() + set) * group + g) * per;
                    let runs = &outcomes[start..start + per];
                    let reached: Vec<f64> = runs
                        .iter()
                        .filter_map(|o| o.makespan_ticks.map(|t| t as f64))
                        .collect();
                    if reached.len() < runs.len() {
                        f64::INFINITY
                    } else {
                        reached.iter().sum::<f64>() / reached.len() as f64
                    }
                })
                .collect();
            let (best, which) = (1..group)
                .map(|g| (means[g], coordinated[g - 1]))
                .fold((f64::INFINITY, ""), |a, b| if b.0 < a.0 { b } else { a });
            let cell = format!("{best:.1} ({which})");
            let cell = if best < p.2 as f64 {
                format!("**{cell}**")
            } else {
                cell
            };
            let _ = write!(row, " {:.1} | {cell} |", means[0]);
        }
        let _ = writeln!(out, "{row}");
    }
    Ok(out)
}

/// Mean makespan by (range, strategy, team size) from sweep directories.
pub fn team_size(inputs: &Inputs) -> Result<String, String> {
    if inputs.from.is_empty() {
        return Err(
            "team-size reads sweep directories: --from DIR,DIR (written by `essaim sweep sweeps/scale/team-size*.ron --out DIR`)"
                .into(),
        );
    }
    let mut rows = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for dir in &inputs.from {
        let file = dir.join("results.csv");
        for r in essaim::sweep::read_results(&file).map_err(|e| e.to_string())? {
            if seen.insert(r.key()) {
                rows.push(r);
            }
        }
    }
    // (scenario, strategy) in order of appearance, then team sizes.
    let mut configs: Vec<(String, String)> = Vec::new();
    let mut sizes: Vec<usize> = Vec::new();
    for r in &rows {
        let c = (r.scenario.clone(), r.strategy.clone());
        if !configs.contains(&c) {
            configs.push(c);
        }
        if !sizes.contains(&r.robots) {
            sizes.push(r.robots);
        }
    }
    sizes.sort_unstable();
    let seeds = rows.iter().map(|r| r.seed).max().unwrap_or(0);
    let of = |c: &(String, String), n: usize| -> Vec<&essaim::sweep::Row> {
        rows.iter()
            .filter(|r| r.scenario == c.0 && r.strategy == c.1 && r.robots == n)
            .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let makespans = |g: &[&essaim::sweep::Row]| -> Vec<f64> {
        g.iter()
            .filter_map(|r| r.makespan_ticks.map(|t| t as f64))
            .collect()
    };
    let mut out = format!(
        "Mean makespan (ticks) over seeds 1..={seeds}, the number of runs in brackets where \
         fewer reached it; from {} runs.\n\n",
        rows.len()
    );
    let labels: Vec<String> = sizes
        .iter()
        .map(|n| format!("{n} robot{}", if *n == 1 { "" } else { "s" }))
        .collect();
    let mut cols = vec!["scenario", "strategy"];
    cols.extend(labels.iter().map(String::as_str));
    header(&mut out, &cols);
    for c in &configs {
        let mut row = format!("| {} | {} |", c.0, c.1);
        for &n in &sizes {
            let g = of(c, n);
            let m = makespans(&g);
            let cell = if m.is_empty() {
                "–".to_string()
            } else if (m.len() as u64) < seeds {
                format!("{:.0} ({})", mean(&m), m.len())
            } else {
                format!("{:.0}", mean(&m))
            };
            let _ = write!(row, " {cell} |");
        }
        let _ = writeln!(out, "{row}");
    }
    out.push_str(
        "\nWhat the extra robots spend their time on: the speedup of the mean makespan over \
         one robot's, the cells seen by more than one robot (`overlap_cells`) and how long the \
         last robot went on after the area was known (`finished_ticks` − `makespan_ticks`), \
         means over the runs.\n\n",
    );
    header(
        &mut out,
        &[
            "scenario",
            "strategy",
            "robots",
            "speedup over 1 robot",
            "cells seen by more than one robot",
            "finished − makespan (ticks)",
        ],
    );
    for c in &configs {
        let one = makespans(&of(c, 1));
        for &n in sizes.iter().filter(|&&n| n > 1) {
            let g = of(c, n);
            let m = makespans(&g);
            if g.is_empty() {
                continue;
            }
            let speedup = if one.is_empty() || m.is_empty() {
                "–".to_string()
            } else {
                format!("{:.2}", mean(&one) / mean(&m))
            };
            let overlap: Vec<f64> = g.iter().map(|r| r.overlap_cells as f64).collect();
            let tail: Vec<f64> = g
                .iter()
                .filter_map(|r| r.makespan_ticks.map(|t| r.finished_ticks as f64 - t as f64))
                .collect();
            let _ = writeln!(
                out,
                "| {} | {} | {n} | {speedup} | {:.0} | {} |",
                c.0,
                c.1,
                mean(&overlap),
                if tail.is_empty() {
                    "–".to_string()
                } else {
                    format!("{:.0}", mean(&tail))
                }
            );
        }
    }
    Ok(out)
}
