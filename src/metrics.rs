//! What a run measured: the [`Outcome`] and the bookkeeping that produces
//! it (who observed which cell, when the swarm's union of knowledge covered
//! the reachable area).
//!
//! Measures only. The engine feeds it true observations; nothing here can
//! change the course of a run.

use crate::geom::Dims;
use serde::{Deserialize, Serialize};

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every robot stopped: none has a reachable frontier left, and nothing
    /// is scheduled.
    Complete,
    /// `max_ticks` was reached first.
    MaxTicks,
    /// Nothing was scheduled any more, yet some robot had not stopped (or a
    /// single tick went on forever): a controller bug or a deadlock.
    Stalled,
    /// Every robot stopped, but the union of their maps never learnt every
    /// reachable free cell (`reachable_cells × (1 − explored_fraction)` of
    /// them): the frontiers left were cut off (by crashed robots, cells
    /// avoided, a sensor that cannot see past a robot) or given up.
    Unreachable,
    /// Every robot crashed before the reachable area was known.
    AllCrashed,
    /// Stopped from outside before the end (`essaim ui`'s Stop button,
    /// [`crate::Simulation::with_stop`]).
    Stopped,
}

impl std::fmt::Display for EndReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EndReason::Complete => "complete",
            EndReason::MaxTicks => "max_ticks",
            EndReason::Stalled => "stalled",
            EndReason::Unreachable => "unreachable",
            EndReason::AllCrashed => "all_crashed",
            EndReason::Stopped => "stopped",
        })
    }
}

/// Per-robot figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotOutcome {
    /// The robot's number.
    pub id: u32,
    /// Cells travelled.
    pub distance: u64,
    /// Ticks between 0 and `finished_ticks` when the body had no order.
    pub idle_ticks: u64,
    /// Strategy calls.
    pub decisions: u64,
    /// How often the chosen target changed.
    pub target_changes: u64,
    /// Target changes back to the target left at the change before, within
    /// [`crate::pilot::OSCILLATION_WINDOW`] ticks (A → B → A, study 6.2).
    #[serde(default)]
    pub oscillations: u64,
    /// Receptions handed to its pilot.
    pub messages_received: u64,
    /// Times it stepped aside for another robot.
    pub yields: u64,
    /// Cells its final map reads free that are obstacles (sensor noise).
    #[serde(default)]
    pub map_false_free: u64,
    /// Cells its final map reads as obstacles that are free.
    #[serde(default)]
    pub map_false_obstacle: u64,
    /// Cells its final map holds in conflict (seen both ways).
    #[serde(default)]
    pub map_conflicts: u64,
    /// Cells between where it believed it was at the end and where it was
    /// (odometry drift, `body: (slip: p)`; 0 without).
    #[serde(default)]
    pub pose_error: u32,
}

/// The result of one run. Every field is a pure function of the scenario
/// and its seed; `trace_hash` pins the whole event sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The scenario's name.
    pub scenario: String,
    /// The strategy's name.
    pub strategy: String,
    /// The scenario's seed.
    pub seed: u64,
    /// Robots in the run.
    pub robots: usize,
    /// `reason == complete`.
    pub completed: bool,
    /// Why the run ended.
    pub reason: EndReason,
    /// First tick at which the union of all robots' knowledge covered every
    /// free cell reachable from the starts (`null` if it never did).
    pub makespan_ticks: Option<u64>,
    /// Tick at which the last robot stopped (or the run was cut off).
    pub finished_ticks: u64,
    /// Fraction of the reachable free cells known to at least one robot.
    pub explored_fraction: f64,
    /// Free cells reachable from the starts.
    pub reachable_cells: u64,
    /// Free cells no robot can reach from where it starts (walled off):
    /// counted neither as reachable nor as explored.
    #[serde(default)]
    pub unreachable_cells: u64,
    /// Cells travelled by the whole team.
    pub total_distance: u64,
    /// Robot-ticks without an order between 0 and `finished_ticks`.
    pub idle_ticks: u64,
    /// Strategy calls, summed over robots.
    pub decisions: u64,
    /// Changes of chosen target, summed over robots.
    pub target_changes: u64,
    /// Sum of the robots' `oscillations`.
    #[serde(default)]
    pub oscillations: u64,
    /// Broadcasts.
    pub messages_sent: u64,
    /// Copies broadcast again by the multi-hop relay (`comm.relay_hops`);
    /// their bytes are in `bytes_sent`.
    pub messages_relayed: u64,
    /// Receptions (one broadcast heard by three robots counts three).
    pub messages_delivered: u64,
    /// Bytes of broadcasts and relayed copies, by the documented wire
    /// layout (`Message::wire_size`).
    pub bytes_sent: u64,
    /// Receptions lost by the channel (in range, but lost to walls, loss,
    /// bandwidth or a blackout).
    pub messages_dropped: u64,
    /// Receptions that carried map cells but taught the receiver nothing.
    pub duplicates_received: u64,
    /// When the run ended: mean over robots of the fraction of the cells the
    /// swarm knows that the robot does not (0: every map is the union).
    pub final_divergence: f64,
    /// The same fraction averaged over every tick before the swarm knew
    /// the whole area (to the end if it never did): how far behind the
    /// swarm a robot's map was while it explored. This is where protocols
    /// differ, since robots that finish exploring know the area anyway.
    pub mean_divergence: f64,
    /// Cells observed by more than one robot (duplicated sensing effort).
    pub overlap_cells: u64,
    /// Cells some robot's final map reads free that are obstacles (the
    /// union over robots; each robot's count is in `per_robot`).
    #[serde(default)]
    pub map_false_free: u64,
    /// Cells some robot's final map reads as obstacles that are free.
    #[serde(default)]
    pub map_false_obstacle: u64,
    /// Cells some robot's final map holds in conflict (seen both ways).
    #[serde(default)]
    pub map_conflicts: u64,
    /// Mean over robots of the cells between believed and true cell at the
    /// end (odometry drift; 0 without).
    #[serde(default)]
    pub pose_error_mean: f64,
    /// The most cells between a body's believed and true cell at any step
    /// of the run.
    #[serde(default)]
    pub pose_error_max: u32,
    /// Events in the trace.
    pub events: u64,
    /// FNV-1a 64 of the ordered event trace, in hex.
    pub trace_hash: String,
    /// Each robot's own figures, by id.
    pub per_robot: Vec<RobotOutcome>,
}

/// What a run measured besides its robots' own rows, from which
/// [`Outcome::new`] builds the outcome: the engine and `essaim serve` fill
/// this, and the totals that are sums over robots are summed in one place.
#[derive(Clone, Debug, PartialEq)]
pub struct RunMeasures {
    /// The scenario's name.
    pub scenario: String,
    /// The strategy's name (or who drove the robots).
    pub strategy: String,
    /// The scenario's seed.
    pub seed: u64,
    /// Why the run ended.
    pub reason: EndReason,
    /// See [`Outcome::makespan_ticks`].
    pub makespan_ticks: Option<u64>,
    /// See [`Outcome::finished_ticks`].
    pub finished_ticks: u64,
    /// See [`Outcome::explored_fraction`].
    pub explored_fraction: f64,
    /// See [`Outcome::reachable_cells`].
    pub reachable_cells: u64,
    /// See [`Outcome::unreachable_cells`].
    pub unreachable_cells: u64,
    /// See [`Outcome::messages_sent`].
    pub messages_sent: u64,
    /// See [`Outcome::messages_relayed`].
    pub messages_relayed: u64,
    /// See [`Outcome::messages_delivered`].
    pub messages_delivered: u64,
    /// See [`Outcome::bytes_sent`].
    pub bytes_sent: u64,
    /// See [`Outcome::messages_dropped`].
    pub messages_dropped: u64,
    /// See [`Outcome::duplicates_received`].
    pub duplicates_received: u64,
    /// See [`Outcome::final_divergence`].
    pub final_divergence: f64,
    /// See [`Outcome::mean_divergence`].
    pub mean_divergence: f64,
    /// See [`Outcome::overlap_cells`].
    pub overlap_cells: u64,
    /// Cells some robot's final map has wrong: false free, false obstacle,
    /// conflict (a union over robots, not a sum).
    pub map_wrong: [u64; 3],
    /// See [`Outcome::pose_error_max`].
    pub pose_error_max: u32,
    /// See [`Outcome::events`].
    pub events: u64,
    /// See [`Outcome::trace_hash`].
    pub trace_hash: String,
}

impl Outcome {
    /// The outcome of a run: `measures`, with the sums and means over
    /// `per_robot` (distance, idle ticks, decisions, target changes,
    /// oscillations, the mean pose error).
    pub fn new(measures: RunMeasures, per_robot: Vec<RobotOutcome>) -> Outcome {
        let m = measures;
        let sum = |f: fn(&RobotOutcome) -> u64| per_robot.iter().map(f).sum::<u64>();
        Outcome {
            scenario: m.scenario,
            strategy: m.strategy,
            seed: m.seed,
            robots: per_robot.len(),
            completed: m.reason == EndReason::Complete,
            reason: m.reason,
            makespan_ticks: m.makespan_ticks,
            finished_ticks: m.finished_ticks,
            explored_fraction: m.explored_fraction,
            reachable_cells: m.reachable_cells,
            unreachable_cells: m.unreachable_cells,
            total_distance: sum(|r| r.distance),
            idle_ticks: sum(|r| r.idle_ticks),
            decisions: sum(|r| r.decisions),
            target_changes: sum(|r| r.target_changes),
            oscillations: sum(|r| r.oscillations),
            messages_sent: m.messages_sent,
            messages_relayed: m.messages_relayed,
            messages_delivered: m.messages_delivered,
            bytes_sent: m.bytes_sent,
            messages_dropped: m.messages_dropped,
            duplicates_received: m.duplicates_received,
            final_divergence: m.final_divergence,
            mean_divergence: m.mean_divergence,
            overlap_cells: m.overlap_cells,
            map_false_free: m.map_wrong[0],
            map_false_obstacle: m.map_wrong[1],
            map_conflicts: m.map_wrong[2],
            pose_error_mean: if per_robot.is_empty() {
                0.0
            } else {
                per_robot.iter().map(|r| r.pose_error as f64).sum::<f64>() / per_robot.len() as f64
            },
            pose_error_max: m.pose_error_max,
            events: m.events,
            trace_hash: m.trace_hash,
            per_robot,
        }
    }
}

const UNSEEN: u32 = 0;
const PRIOR: u32 = 1;
const SEVERAL: u32 = u32::MAX;

/// Which robots observed which cells, and the swarm's coverage over time.
#[derive(Clone, Debug)]
pub struct Coverage {
    dims: Dims,
    reachable: Vec<bool>,
    reachable_total: u64,
    known_reachable: u64,
    /// Per cell, who observed it: [`UNSEEN`], [`PRIOR`] (known before the
    /// run, observed by nobody yet), the one robot that did (its index
    /// plus 2) or [`SEVERAL`]. One word a cell rather than one bitset per
    /// robot: 256 robots' bitsets of a 1024² map were 32 MiB, an eighth of
    /// the run's memory, to tell a robot seeing a cell again from a second
    /// robot seeing it.
    seen_by: Vec<u32>,
    /// The tick each cell was first observed by any robot (`u32::MAX`:
    /// never), for replays.
    first_seen: Vec<u32>,
    known_total: u64,
    /// Cells observed by more than one robot.
    pub overlap_cells: u64,
    /// The first tick at which the union knew every reachable cell.
    pub makespan: Option<u64>,
}

impl Coverage {
    /// Bookkeeping for a map of `dims` whose reachable cells are marked in
    /// `reachable` (`reachable_total` of them), for `robots` robots.
    pub fn new(dims: Dims, reachable: Vec<bool>, reachable_total: usize, robots: usize) -> Self {
        debug_assert!(robots < (SEVERAL - 2) as usize);
        Coverage {
            dims,
            reachable,
            reachable_total: reachable_total as u64,
            known_reachable: 0,
            seen_by: vec![UNSEEN; dims.len()],
            first_seen: vec![u32::MAX; dims.len()],
            known_total: 0,
            overlap_cells: 0,
            makespan: if reachable_total == 0 { Some(0) } else { None },
        }
    }

    /// Every robot knew the cell at flat index `i` before the run began.
    pub fn prior(&mut self, i: usize) {
        if self.seen_by[i] == UNSEEN {
            self.seen_by[i] = PRIOR;
            self.known_total += 1;
            if self.reachable[i] {
                self.known_reachable += 1;
                if self.known_reachable == self.reachable_total {
                    self.makespan = Some(0);
                }
            }
        }
    }

    /// Robot `r` observed the cell at flat index `i` at `tick`. Returns true
    /// if no robot had observed it before.
    pub fn observe(&mut self, r: usize, i: usize, tick: u64) -> bool {
        let me = r as u32 + 2;
        match self.seen_by[i] {
            UNSEEN => {
                self.seen_by[i] = me;
                self.known_total += 1;
                self.first_seen[i] = tick.min(u64::from(u32::MAX - 1)) as u32;
                if self.reachable[i] {
                    self.known_reachable += 1;
                    if self.known_reachable == self.reachable_total && self.makespan.is_none() {
                        self.makespan = Some(tick);
                    }
                }
                true
            }
            SEVERAL => false,
            first if first == me => false,
            _ => {
                // A second robot (or the first one, on a cell known from
                // the start): duplicated sensing effort.
                self.seen_by[i] = SEVERAL;
                self.overlap_cells += 1;
                false
            }
        }
    }

    /// The true world changed at `tick`: `reachable` (with `total` cells)
    /// is what the robots can reach now. Cells seen stay seen; the
    /// makespan is the first tick at which the union knew every cell
    /// reachable then, so a change that makes an unseen cell reachable
    /// takes it back until that cell is seen.
    pub fn set_reachable(&mut self, reachable: Vec<bool>, total: usize, tick: u64) {
        self.known_reachable = reachable
            .iter()
            .zip(&self.seen_by)
            .filter(|&(&r, &s)| r && s != UNSEEN)
            .count() as u64;
        self.reachable = reachable;
        self.reachable_total = total as u64;
        if self.known_reachable < self.reachable_total {
            self.makespan = None;
        } else if self.makespan.is_none() {
            self.makespan = Some(tick);
        }
    }

    /// Cells (reachable or not, free or obstacle) the swarm knows.
    pub fn known_total(&self) -> u64 {
        self.known_total
    }

    /// Does any robot know the cell at flat index `i`?
    /// The tick cell `i` was first observed by any robot, if it was.
    pub fn first_seen(&self, i: usize) -> Option<u64> {
        let t = self.first_seen[i];
        (t != u32::MAX).then_some(u64::from(t))
    }

    /// Whether the cell is reachable from the robots' starts.
    pub fn is_reachable(&self, i: usize) -> bool {
        self.reachable[i]
    }

    /// Whether some robot has observed flat index `i` (or knew it before).
    pub fn is_known(&self, i: usize) -> bool {
        self.seen_by[i] != UNSEEN
    }

    /// Known reachable cells over reachable cells.
    pub fn explored_fraction(&self) -> f64 {
        if self.reachable_total == 0 {
            1.0
        } else {
            self.known_reachable as f64 / self.reachable_total as f64
        }
    }

    /// Free cells reachable from the starts.
    pub fn reachable_total(&self) -> u64 {
        self.reachable_total
    }

    /// The map's width and height.
    pub fn dims(&self) -> Dims {
        self.dims
    }
}

/// Where final maps disagree with the truth: per map, and the union over
/// maps (cells wrong that way in at least one), as (false free, false
/// obstacle, conflict) counts.
pub fn map_errors(
    maps: &[&crate::map::LocalMap],
    grid: &crate::world::Grid,
) -> (Vec<[u64; 3]>, [u64; 3]) {
    // A word (32 cells) at a time: the states' low and high bits against
    // the truth's walls, since every robot's map is counted at the end of
    // every run and at each sample of a noisy one.
    const LOW: u64 = 0x5555_5555_5555_5555;
    let dims = grid.dims();
    let words = dims.len().div_ceil(32);
    let mut walls = vec![0u64; words];
    for i in 0..dims.len() {
        if grid.is_obstacle(dims.cell(i)) {
            walls[i / 32] |= 1 << (2 * (i % 32));
        }
    }
    let mut union = vec![[0u64; 3]; if maps.is_empty() { 0 } else { words }];
    let mut each = Vec::with_capacity(maps.len());
    for m in maps {
        let mut c = [0u64; 3];
        for ((&w, &t), u) in m.packed_words().iter().zip(&walls).zip(union.iter_mut()) {
            let (lo, hi) = (w & LOW, (w >> 1) & LOW);
            let kinds = [lo & !hi & t, hi & !lo & !t & LOW, lo & hi];
            for k in 0..3 {
                c[k] += u64::from(kinds[k].count_ones());
                u[k] |= kinds[k];
            }
        }
        each.push(c);
    }
    let mut total = [0u64; 3];
    for u in &union {
        for (t, w) in total.iter_mut().zip(u) {
            *t += u64::from(w.count_ones());
        }
    }
    (each, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Cell, Dims};
    use crate::map::{CellState, LocalMap};
    use rand::{RngExt, SeedableRng};

    #[test]
    fn map_errors_word_by_word_count_what_a_cell_by_cell_count_does() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (w, h) in [(1, 1), (7, 5), (33, 3), (64, 9)] {
            let dims = Dims::new(w, h);
            let walls: Vec<bool> = (0..dims.len()).map(|_| rng.random_bool(0.3)).collect();
            let grid = crate::world::Grid::from_cells(dims, &walls);
            let maps: Vec<LocalMap> = (0..3)
                .map(|_| {
                    let mut m = LocalMap::new(dims);
                    for i in 0..dims.len() {
                        for _ in 0..rng.random_range(0..3) {
                            let s = [CellState::Free, CellState::Obstacle][rng.random_range(0..2)];
                            m.observe(dims.cell(i), s);
                        }
                    }
                    m
                })
                .collect();
            let refs: Vec<&LocalMap> = maps.iter().collect();
            let mut union = [0u64; 3];
            let mut each = Vec::new();
            for (i, &wall) in walls.iter().enumerate() {
                let c: Cell = dims.cell(i);
                let mut seen = [false; 3];
                for (k, m) in maps.iter().enumerate() {
                    if each.len() <= k {
                        each.push([0u64; 3]);
                    }
                    let kind = match (m.get(c), wall) {
                        (CellState::Free, true) => 0,
                        (CellState::Obstacle, false) => 1,
                        (CellState::Conflict, _) => 2,
                        _ => continue,
                    };
                    each[k][kind] += 1;
                    seen[kind] = true;
                }
                for k in 0..3 {
                    union[k] += u64::from(seen[k]);
                }
            }
            assert_eq!(map_errors(&refs, &grid), (each, union), "{w}x{h}");
        }
    }

    /// Overlap counts cells seen by a second robot, once each; a robot
    /// seeing a cell again is no overlap, and a cell known before the run
    /// is overlap as soon as anyone observes it.
    #[test]
    fn overlap_is_a_second_observer() {
        let dims = Dims::new(4, 1);
        let mut c = Coverage::new(dims, vec![true; 4], 4, 3);
        c.prior(3);
        assert!(c.observe(0, 0, 1));
        assert!(!c.observe(0, 0, 2));
        assert_eq!(c.overlap_cells, 0);
        assert!(!c.observe(1, 0, 2));
        assert!(!c.observe(2, 0, 3));
        assert!(!c.observe(0, 0, 3));
        assert_eq!(c.overlap_cells, 1);
        assert!(c.observe(2, 1, 4));
        assert!(!c.observe(2, 3, 4));
        assert_eq!(c.overlap_cells, 2);
        assert!(!c.observe(1, 3, 5));
        assert_eq!(c.overlap_cells, 2);
        assert_eq!(c.first_seen(0), Some(1));
        assert_eq!(c.first_seen(3), None);
        assert_eq!(c.known_total(), 3);
        assert!(c.observe(1, 2, 6));
        assert_eq!(c.makespan, Some(6));
    }
}
