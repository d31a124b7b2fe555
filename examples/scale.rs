//! How a run's cost grows with the swarm and the map: one whole run per
//! (map, team size), printed as a table (wall time, µs per tick, µs per tick
//! per robot, peak RSS, events, makespan).
//!
//! ```text
//!  map (generated or a Moving AI file) ──▶ Scenario::from_grid, robots around a cell
//!      × team sizes ──▶ Simulation::run ──▶ wall clock, VmHWM, outcome ──▶ one row
//! ```
//!
//! Run (one configuration per process is the most exact for peak RSS; the
//! example resets the kernel's peak counter between rows where it can):
//!
//! ```sh
//! cargo run --release --example scale                                 # small: 4 and 16 robots, 128² rooms
//! cargo run --release --example scale -- --map 64room --robots 64 --range 1000
//! cargo run --release --example scale -- --map rooms:1024 --robots 256 --range 1000
//! cargo run --release --example scale -- --map rooms:256,rooms:512,rooms:1024 --robots 16,64,256
//! ```
//!
//! `--map` takes `64room` (Moving AI `64room_005`, 512², from tests/data),
//! `rooms:S`, `maze:S`, `cave:S`, `random:S` (an S×S map from `essaim
//! generate` with seed 1), or a path to a `.map` file. Other flags:
//! `--strategy NAME`, `--range R`, `--redecide every_step`, `--start X,Y`
//! (default 5,5), `--seed N`, `--max-ticks N` (stop there: a cost per tick
//! of the first N ticks). A run longer than 30 s prints where it stands
//! (tick, explored fraction) on standard error every 30 s.

use essaim::geom::Cell;
use essaim::pilot::Redecide;
use essaim::scenario::generate::{Kind, MapSpec, generate};
use essaim::world::Grid;
use essaim::{Scenario, Simulation};
use std::time::Instant;

const USAGE: &str = "\
usage: cargo run --release --example scale -- [--map M[,M..]] [--robots N[,N..]]
       [--strategy NAME] [--range R] [--redecide every_step|target_gone|on_arrival]
       [--start X,Y] [--seed N] [--max-ticks N]
  --map       64room (Moving AI 64room_005 from tests/data), rooms:S, maze:S, cave:S,
              random:S (an S x S generated map, seed 1), or a .map file; default rooms:128
  --robots    team sizes, default 4,16
  --max-ticks stop there (a cost per tick of the first N ticks)
prints one row per (map, team size): wall, us/tick, us/tick/robot, peak RSS, events, makespan;
a run longer than 30 s says where it stands on standard error every 30 s";

struct Options {
    maps: Vec<String>,
    robots: Vec<usize>,
    strategy: String,
    range: Option<f64>,
    redecide: Option<Redecide>,
    start: Cell,
    seed: u64,
    max_ticks: Option<u64>,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        maps: vec!["rooms:128".into()],
        robots: vec![4, 16],
        strategy: "nearest".into(),
        range: None,
        redecide: None,
        start: Cell::new(5, 5),
        seed: 1,
        max_ticks: None,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut k = 0;
    while k < args.len() {
        if args[k] == "--help" || args[k] == "-h" {
            // The module doc is the manual: print its usage part.
            println!("{USAGE}");
            std::process::exit(0);
        }
        let v = args
            .get(k + 1)
            .ok_or(format!("{} needs a value", args[k]))?;
        match args[k].as_str() {
            "--map" => o.maps = v.split(',').map(String::from).collect(),
            "--robots" => {
                o.robots = v
                    .split(',')
                    .map(|n| {
                        n.parse()
                            .map_err(|_| format!("--robots: not a number: {n}"))
                    })
                    .collect::<Result<_, _>>()?
            }
            "--strategy" => o.strategy = v.clone(),
            "--range" => o.range = Some(v.parse().map_err(|_| "--range: not a number")?),
            "--redecide" => {
                o.redecide = Some(match v.as_str() {
                    "every_step" => Redecide::EveryStep,
                    "target_gone" => Redecide::TargetGone,
                    "on_arrival" => Redecide::OnArrival,
                    _ => {
                        return Err(format!(
                            "--redecide: every_step, target_gone or on_arrival, not {v}"
                        ));
                    }
                })
            }
            "--start" => {
                let (x, y) = v.split_once(',').ok_or("--start X,Y")?;
                o.start = Cell::new(
                    x.parse().map_err(|_| "--start X,Y")?,
                    y.parse().map_err(|_| "--start X,Y")?,
                );
            }
            "--seed" => o.seed = v.parse().map_err(|_| "--seed: not a number")?,
            "--max-ticks" => {
                o.max_ticks = Some(v.parse().map_err(|_| "--max-ticks: not a number")?)
            }
            other => {
                return Err(format!(
                    "unknown flag {other} (see the doc comment of examples/scale.rs)"
                ));
            }
        }
        k += 2;
    }
    Ok(o)
}

fn load_map(spec: &str) -> Result<(String, Grid), Box<dyn std::error::Error>> {
    if spec == "64room" {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/movingai/64room_005.map"
        );
        let s = Scenario::from_map_file(path, 1, None)?;
        return Ok(("64room_005".into(), s.grid));
    }
    if let Some((kind, side)) = spec.split_once(':') {
        let side: u32 = side
            .parse()
            .map_err(|_| format!("{spec}: expected KIND:SIDE"))?;
        let grid = generate(&MapSpec {
            kind: Kind::by_name(kind)?,
            width: side,
            height: side,
            seed: 1,
            ..MapSpec::default()
        })?;
        return Ok((format!("{kind} {side}²"), grid));
    }
    let s = Scenario::from_map_file(spec, 1, None)?;
    Ok((s.name.clone(), s.grid))
}

/// Peak resident memory of this process so far, in KiB (Linux).
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resets the peak counter so that the next row's peak is its own (Linux
/// 4.0 and later; elsewhere peaks only grow, as the table then says).
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let o = parse()?;
    println!(
        "strategy {}, range {}, redecide {:?}, seed {}",
        o.strategy,
        o.range.map_or("default".to_string(), |r| r.to_string()),
        o.redecide.unwrap_or_default(),
        o.seed
    );
    println!(
        "| map | free cells | robots | wall s | ticks | µs/tick | µs/tick/robot | peak RSS MiB | events | makespan | explored |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for m in &o.maps {
        let (name, grid) = load_map(m)?;
        for &n in &o.robots {
            let mut s = Scenario::from_grid(grid.clone(), &name, m, n, Some(o.start))?;
            s.set_strategy(&o.strategy)?;
            s.seed = o.seed;
            if let Some(r) = o.range {
                s.comm.range = r;
            }
            if let Some(r) = o.redecide {
                s.redecide = r;
            }
            if let Some(t) = o.max_ticks {
                s.max_ticks = t;
            }
            s.recheck()?;
            let own_peak = reset_peak();
            let t0 = Instant::now();
            // A line on standard error every 30 s, so that a run of many
            // minutes is not silent (the table stays on standard output).
            let mut next = 30.0;
            let run = Simulation::new(&s)?
                .with_progress(16, |p| {
                    let t = t0.elapsed().as_secs_f64();
                    if t >= next {
                        next += 30.0;
                        eprintln!(
                            "  {name}, {n} robots: tick {}, {:.1}% explored after {t:.0} s",
                            p.tick,
                            100.0 * p.explored
                        );
                    }
                })
                .run();
            let wall = t0.elapsed().as_secs_f64();
            let out = &run.outcome;
            let ticks = out.finished_ticks.max(1);
            let us_tick = wall * 1e6 / ticks as f64;
            let peak = peak_rss_kib().map_or("?".to_string(), |k| {
                format!(
                    "{:.0}{}",
                    k as f64 / 1024.0,
                    if own_peak { "" } else { " (cumulative)" }
                )
            });
            println!(
                "| {name} | {} | {n} | {wall:.2} | {ticks} | {us_tick:.0} | {:.1} | {peak} | {} | {} | {:.1}% |",
                grid.free_count(),
                us_tick / n as f64,
                out.events,
                out.makespan_ticks.map_or("-".into(), |t| t.to_string()),
                100.0 * out.explored_fraction,
            );
            drop(run);
        }
    }
    Ok(())
}
