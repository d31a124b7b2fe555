//! Scenario loading and the overrides every scenario-taking command shares
//! (`--strategy`, `--seed`, `--robots`, `--start`, `--loss`, ...). Owns how
//! a command-line flag changes a scenario; it may not run anything.

use crate::Scenario;
use crate::geom::Cell;
use crate::scenario::RobotsSpec;
use std::path::Path;

#[derive(clap::Args, Default)]
pub struct Overrides {
    /// Strategy to use instead of the scenario's (see the list in the error for a wrong name).
    #[arg(long)]
    pub strategy: Option<String>,
    /// Seed to use instead of the scenario's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of robots, placed on the free cells nearest --start in BFS order (default 4 for a bare map).
    #[arg(long)]
    pub robots: Option<usize>,
    /// Cell to place the robots around, as X,Y (x = column, y = row from the top; default for a bare map: the first cell of its largest free area).
    #[arg(long, value_parser = parse_cell)]
    pub start: Option<Cell>,
    /// Bare image maps (ROS .yaml, .png): pixels per cell side; a cell is an obstacle if any pixel in it is.
    #[arg(long, value_name = "K")]
    pub cell_size: Option<u32>,
    /// Radio: lose each reception with probability P (constant loss).
    #[arg(long, value_name = "P")]
    pub loss: Option<f64>,
    /// Radio range in cells.
    #[arg(long, value_name = "R")]
    pub range: Option<f64>,
    /// Dissemination protocol: delta, full, buffer, radius, nack, ack, anti-entropy (default parameters).
    #[arg(long, value_name = "NAME")]
    pub protocol: Option<String>,
    /// Stop the run at tick N (`max_ticks: N`; the outcome then says `max_ticks` unless it completed first).
    #[arg(long, value_name = "N")]
    pub max_ticks: Option<u64>,
    /// When robots run their strategy again: target_gone (default), on_arrival or every_step (`redecide: ...`).
    #[arg(long, value_name = "WHEN", value_parser = parse_redecide)]
    pub redecide: Option<crate::pilot::Redecide>,
    /// Ticks the radio keeps running once every robot has stopped.
    #[arg(long, value_name = "N")]
    pub settle_ticks: Option<u64>,
    /// Multi-hop relay: robots broadcast again each message they hear first, up to N hops (0: off).
    #[arg(long, value_name = "N")]
    pub relay_hops: Option<u8>,
    /// Isolation: after T silent ticks a robot heads back to the others (0: off; backoff from the scenario, default 2).
    #[arg(long, value_name = "T")]
    pub isolation_ticks: Option<u64>,
    /// Robots may share a cell and never stop each other (`traffic: (robots_block: false)`), as in the study's simulator.
    #[arg(long)]
    pub robots_overlap: bool,
    /// The order of a tick's events: simultaneous (default), sequential (robot by robot in id order, each acting on what the ones before it sent this tick), rounds (sequential moves, then every robot speaks, then every robot decides) or turns (each robot in id order plans, steps, senses and speaks in its own turn; targets chosen at the end of the round).
    #[arg(long, value_name = "NAME", value_parser = parse_schedule)]
    pub schedule: Option<crate::scenario::Schedule>,
    /// Plan around the cells where other robots said they stand (`planner: (robots_as_obstacles: true)`); `--robots-as-obstacles=false` turns it off.
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    pub robots_as_obstacles: Option<bool>,
    /// Optimistic planning: paths may cross unknown cells at K per step (`planner: (unknown_cost: Some(K))`); `none`: known free cells only.
    #[arg(long, value_name = "K|none", value_parser = parse_or_none)]
    pub unknown_cost: Option<OrNone>,
    /// At most K cells per move order: 1 looks after every cell before going on (`planner: (max_move: Some(K))`); `none`: a whole straight leg.
    #[arg(long, value_name = "K|none", value_parser = parse_or_none)]
    pub max_move: Option<OrNone>,
    /// Which of equally short paths robots walk: headings (default) or row-major (the path of a Dijkstra search ordering ties by row then column, as the peer's) (`planner: (path_ties: row_major)`).
    #[arg(long, value_name = "NAME", value_parser = parse_path_ties)]
    pub path_ties: Option<crate::cost::PathTies>,
    /// What strategies choose among: cells (frontier cells, default), segments, or unknown (the unknown cells next to the frontier; needs --unknown-cost).
    #[arg(long, value_name = "NAME", value_parser = parse_targets)]
    pub targets: Option<crate::strategy::Targets>,
    /// Sensor noise: each cell seen is misread with probability P, either way (`sensor: (noise: (false_free: P, false_obstacle: P))`).
    #[arg(long, value_name = "P")]
    pub sensor_noise: Option<f64>,
    /// Odometry drift: each cell step fails with probability P while the body believes it made it (`body: (slip: P)`).
    #[arg(long, value_name = "P")]
    pub slip: Option<f64>,
    /// Robot size: each body covers K×K cells (K odd), collides over all of them and plans with walls grown by (K − 1) / 2 (`body: (size: K)`).
    #[arg(long, value_name = "K")]
    pub size: Option<u32>,
    /// How maps count observations: ternary (each cell the join of its observations: one misread is a conflict for good) or occupancy (evidence counts thresholded, margin 1, cap 15) (`mapping: occupancy(margin: 1, cap: 15)`).
    #[arg(long, value_name = "NAME", value_parser = parse_mapping)]
    pub mapping: Option<crate::map::Mapping>,
}

fn parse_mapping(s: &str) -> Result<crate::map::Mapping, String> {
    match s {
        "ternary" => Ok(crate::map::Mapping::Ternary),
        "occupancy" => Ok(crate::map::Mapping::Occupancy {
            margin: crate::map::Occupancy::default().margin,
            cap: crate::map::Occupancy::default().cap,
        }),
        _ => Err(format!(
            "unknown mapping `{s}`; expected ternary or occupancy (for other thresholds write mapping: occupancy(margin: m, cap: c) in the scenario)"
        )),
    }
}

/// A number, or `none` for a scenario field's `None`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OrNone(pub Option<u32>);

pub fn parse_or_none(s: &str) -> Result<OrNone, String> {
    if s == "none" {
        return Ok(OrNone(None));
    }
    s.parse()
        .map(|k| OrNone(Some(k)))
        .map_err(|_| format!("expected a whole number or none, got {s:?}"))
}

pub fn parse_path_ties(s: &str) -> Result<crate::cost::PathTies, String> {
    use crate::cost::PathTies;
    match s {
        "headings" => Ok(PathTies::Headings),
        "row-major" | "row_major" => Ok(PathTies::RowMajor),
        _ => Err(format!("expected headings or row-major, got {s:?}")),
    }
}

pub fn parse_targets(s: &str) -> Result<crate::strategy::Targets, String> {
    use crate::strategy::Targets;
    match s {
        "cells" => Ok(Targets::Cells),
        "segments" => Ok(Targets::Segments),
        "unknown" => Ok(Targets::Unknown),
        _ => Err(format!("expected cells, segments or unknown, got {s:?}")),
    }
}

pub fn parse_schedule(s: &str) -> Result<crate::scenario::Schedule, String> {
    match s {
        "simultaneous" => Ok(crate::scenario::Schedule::Simultaneous),
        "sequential" => Ok(crate::scenario::Schedule::Sequential),
        "rounds" => Ok(crate::scenario::Schedule::Rounds),
        "turns" => Ok(crate::scenario::Schedule::Turns),
        _ => Err(format!(
            "expected simultaneous, sequential, rounds or turns, got {s:?}"
        )),
    }
}

pub fn parse_cell(s: &str) -> Result<Cell, String> {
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

/// Loads a scenario file (.ron) or a bare map, then applies the overrides.
pub fn load(path: &Path, o: &Overrides) -> Result<Scenario, String> {
    let is_ron = path.extension().and_then(|e| e.to_str()) == Some("ron");
    if o.cell_size == Some(0) {
        return Err("--cell-size 0: expected at least 1 pixel per cell side".into());
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if o.cell_size.is_some() && !["yaml", "yml", "png"].contains(&ext.as_str()) {
        return Err(format!(
            "--cell-size applies to bare image maps (ROS .yaml, .png); {} is not one (a scenario file sets it as map_import: (cell_size: K))",
            path.display()
        ));
    }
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
        let opts = crate::scenario::ImportOptions {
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
    if let Some(t) = o.max_ticks {
        s.max_ticks = t;
        s.recheck().map_err(|e| format!("--max-ticks {t}: {e}"))?;
    }
    if let Some(r) = o.redecide {
        s.redecide = r;
    }
    if let Some(p) = &o.protocol {
        // `--settle-ticks`, applied below, overrides the default this sets.
        s.comm.set_protocol(crate::net::ProtocolSpec::by_name(p)?);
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
    if o.robots_overlap {
        s.traffic.robots_block = false;
    }
    if let Some(k) = o.schedule {
        s.schedule = k;
    }
    if let Some(b) = o.robots_as_obstacles {
        s.planner.robots_as_obstacles = b;
    }
    // Checked once all are set: `--targets cells --unknown-cost none` is
    // fine on a scenario aiming at unknown cells, either alone is not.
    let mut recheck = false;
    if let Some(OrNone(k)) = o.unknown_cost {
        s.planner.unknown_cost = k;
        recheck = true;
    }
    if let Some(OrNone(k)) = o.max_move {
        s.planner.max_move = k;
        recheck = true;
    }
    if let Some(t) = o.path_ties {
        s.planner.path_ties = t;
    }
    if let Some(t) = o.targets {
        s.targets = t;
        recheck = true;
    }
    if recheck {
        s.recheck().map_err(|e| e.to_string())?;
    }
    if let Some(p) = o.slip {
        s.body.slip = p;
        s.recheck().map_err(|e| e.to_string())?;
    }
    if let Some(m) = o.mapping {
        s.mapping = m;
    }
    if let Some(k) = o.size {
        s.body.size = k;
        s.recheck().map_err(|e| e.to_string())?;
    }
    if let Some(p) = o.sensor_noise {
        s.sensor.noise.false_free = p;
        s.sensor.noise.false_obstacle = p;
        s.recheck().map_err(|e| e.to_string())?;
    }
    if o.loss.is_some() || o.range.is_some() || o.protocol.is_some() || o.settle_ticks.is_some() {
        if let Some(p) = o.loss {
            s.comm.loss = crate::world::Loss::Constant(p);
        }
        if let Some(r) = o.range {
            s.comm.range = r;
        }
        s.recheck().map_err(|e| e.to_string())?;
    }
    // What `validate` says and `run` refuses alike: a run this machine
    // cannot hold ends here, with its figure, instead of aborting.
    s.footprint()
        .fits(crate::scenario::available_memory())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(s)
}

fn parse_redecide(v: &str) -> Result<crate::pilot::Redecide, String> {
    use crate::pilot::Redecide;
    match v {
        "target_gone" => Ok(Redecide::TargetGone),
        "on_arrival" => Ok(Redecide::OnArrival),
        "every_step" => Ok(Redecide::EveryStep),
        _ => Err(format!(
            "expected target_gone, on_arrival or every_step, not {v:?} (a scenario file also takes every(K))"
        )),
    }
}
