//! Output for people: the outcome as a table, the final map as ASCII.
//!
//! Formats results; the library core never calls it.

use crate::engine::Finished;
use crate::geom::Cell;
use crate::map::CellState;
use crate::metrics::Outcome;
use std::fmt::Write;

/// A number for a CSV cell or a table, at the formatter's precision (3
/// by default), never written `-0.000`: a value that rounds to zero is
/// written as zero, whatever its sign.
///
/// ```
/// use essaim::report::Fixed;
/// assert_eq!(format!("{:.3}", Fixed(-0.0001)), "0.000");
/// assert_eq!(format!("{:.1}", Fixed(-2.25)), "-2.2");
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Fixed(pub f64);

impl std::fmt::Display for Fixed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = format!("{:.*}", f.precision().unwrap_or(3), self.0);
        match s.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => f.write_str(rest),
            _ => f.write_str(&s),
        }
    }
}

/// The outcome as a short aligned table.
pub fn outcome_table(o: &Outcome) -> String {
    let mut s = String::new();
    let makespan = o.makespan_ticks.map_or_else(
        || {
            let left = (o.reachable_cells as f64 * (1.0 - o.explored_fraction)).round();
            format!("never (the whole area was not known: {left} reachable cells never seen)")
        },
        |t| format!("{t} ticks (whole area known)"),
    );
    let rows: Vec<(&str, String)> = vec![
        ("scenario", o.scenario.clone()),
        ("strategy", o.strategy.clone()),
        ("seed", o.seed.to_string()),
        ("robots", o.robots.to_string()),
        (
            "result",
            format!(
                "{} ({})",
                if o.completed {
                    "completed"
                } else {
                    "not completed"
                },
                o.reason
            ),
        ),
        (
            "explored",
            format!(
                "{:.1}% of {} reachable cells{}",
                100.0 * o.explored_fraction,
                o.reachable_cells,
                match o.unreachable_cells {
                    0 => String::new(),
                    1 => " (1 free cell no robot can reach)".into(),
                    n => format!(" ({n} free cells no robot can reach)"),
                }
            ),
        ),
        ("makespan", makespan),
        (
            "finished",
            if o.reason == crate::metrics::EndReason::MaxTicks {
                format!("{} ticks (cut off at max_ticks)", o.finished_ticks)
            } else {
                format!("{} ticks (last robot stopped)", o.finished_ticks)
            },
        ),
        ("distance", format!("{} cells in total", o.total_distance)),
        ("idle", format!("{} robot-ticks", o.idle_ticks)),
        (
            "decisions",
            format!(
                "{} ({} target changes, {} oscillations)",
                o.decisions, o.target_changes, o.oscillations
            ),
        ),
        (
            "messages",
            if o.messages_relayed > 0 {
                format!(
                    "{} sent, {} relayed, {} delivered, {} dropped, {} bytes",
                    o.messages_sent,
                    o.messages_relayed,
                    o.messages_delivered,
                    o.messages_dropped,
                    o.bytes_sent
                )
            } else {
                format!(
                    "{} sent, {} delivered, {} dropped, {} bytes",
                    o.messages_sent, o.messages_delivered, o.messages_dropped, o.bytes_sent
                )
            },
        ),
        (
            "divergence",
            format!(
                "{:.3} at the end, {:.3} on average while exploring ({} duplicate receptions)",
                o.final_divergence, o.mean_divergence, o.duplicates_received
            ),
        ),
        (
            "overlap",
            format!("{} cells seen by more than one robot", o.overlap_cells),
        ),
        ("trace hash", o.trace_hash.clone()),
    ];
    for (k, v) in rows {
        let _ = writeln!(s, "{k:>10}  {v}");
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>6} {:>9} {:>6} {:>10} {:>8} {:>9}",
        "robot", "distance", "idle", "decisions", "changes", "received"
    );
    for r in &o.per_robot {
        let _ = writeln!(
            s,
            "{:>6} {:>9} {:>6} {:>10} {:>8} {:>9}",
            r.id, r.distance, r.idle_ticks, r.decisions, r.target_changes, r.messages_received
        );
    }
    s
}

/// The swarm's final knowledge (the join of every robot's map) as text:
/// `#` obstacle, `.` free, `?` unknown, `!` conflict, robots as digits
/// (robot 10 and up as letters, `a` = 10).
pub fn ascii_map(f: &Finished) -> String {
    let u = f.union_map();
    let dims = u.dims();
    let mut s = String::with_capacity((dims.width as usize + 1) * dims.height as usize);
    for y in 0..dims.height {
        for x in 0..dims.width {
            let c = Cell::new(x, y);
            if let Some(r) = f.poses.iter().position(|p| p.cell == c) {
                s.push(std::char::from_digit(r as u32 % 36, 36).unwrap_or('R'));
                continue;
            }
            s.push(match u.get(c) {
                CellState::Unknown => '?',
                CellState::Free => '.',
                CellState::Obstacle => '#',
                CellState::Conflict => '!',
            });
        }
        s.push('\n');
    }
    s
}

/// One row of a run's time series.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesRow {
    /// The tick sampled.
    pub tick: u64,
    /// Known reachable free cells over reachable free cells (the union).
    pub explored_fraction: f64,
    /// Broadcasts so far.
    pub messages_sent: u64,
    /// Bytes sent so far.
    pub bytes_sent: u64,
    /// Mean over robots of the fraction of the swarm's known cells a robot
    /// does not know.
    pub divergence: f64,
    /// Cells some robot's map has wrong: false free, false obstacle,
    /// conflict (zero with a perfect sensor).
    pub map_errors: [u64; 3],
    /// Mean and largest pose error over robots (cells).
    pub pose_error: (f64, u32),
    /// Cells travelled so far, per robot.
    pub distances: Vec<u64>,
}

/// A probe that records a run's time series every `every` ticks (and at
/// the last tick), for `run --csv` and the coverage plots.
#[derive(Clone, Debug)]
pub struct TimeSeries {
    every: u64,
    /// The rows sampled, in tick order.
    pub rows: Vec<SeriesRow>,
}

impl TimeSeries {
    /// A series sampled every `every` ticks (at least 1).
    pub fn new(every: u64) -> Self {
        TimeSeries {
            every: every.max(1),
            rows: Vec::new(),
        }
    }

    /// The CSV text. Columns, in this order and under these names:
    /// `tick`, `explored_fraction` (union of knowledge over reachable free
    /// cells), `messages_sent` and `bytes_sent` (cumulative), `divergence`
    /// (mean over robots of the fraction of the swarm's known cells the
    /// robot does not know), then `distance_0`, `distance_1`, ... (cells
    /// travelled so far by each robot), then `map_false_free`,
    /// `map_false_obstacle`, `map_conflicts` (cells some robot's map has
    /// wrong now: 0 with a perfect sensor and odometry), then
    /// `pose_error_mean`, `pose_error_max` (cells between believed and true
    /// cell now, over robots: 0 without odometry drift).
    pub fn to_csv(&self) -> String {
        let n = self.rows.first().map_or(0, |r| r.distances.len());
        let mut s = String::from("tick,explored_fraction,messages_sent,bytes_sent,divergence");
        for r in 0..n {
            let _ = write!(s, ",distance_{r}");
        }
        // Last, so that the columns before keep their places.
        s.push_str(
            ",map_false_free,map_false_obstacle,map_conflicts,pose_error_mean,pose_error_max\n",
        );
        for row in &self.rows {
            let _ = write!(
                s,
                "{},{:.6},{},{},{:.6}",
                row.tick,
                Fixed(row.explored_fraction),
                row.messages_sent,
                row.bytes_sent,
                Fixed(row.divergence)
            );
            for d in &row.distances {
                let _ = write!(s, ",{d}");
            }
            let [ff, fo, cf] = row.map_errors;
            let (pm, px) = row.pose_error;
            let _ = writeln!(s, ",{ff},{fo},{cf},{:.3},{px}", Fixed(pm));
        }
        s
    }

    /// (tick, explored fraction) points, for plots.
    pub fn explored(&self) -> Vec<(u64, f64)> {
        self.rows
            .iter()
            .map(|r| (r.tick, r.explored_fraction))
            .collect()
    }
}

impl crate::engine::Probe for TimeSeries {
    fn every(&self) -> u64 {
        self.every
    }
    fn sample(&mut self, s: &crate::engine::Snapshot<'_>) {
        self.rows.push(SeriesRow {
            tick: s.tick,
            explored_fraction: s.coverage.explored_fraction(),
            messages_sent: s.messages_sent,
            bytes_sent: s.bytes_sent,
            divergence: s.divergence,
            map_errors: s.map_errors,
            pose_error: (
                s.pose_errors.iter().map(|&e| e as f64).sum::<f64>()
                    / s.pose_errors.len().max(1) as f64,
                s.pose_errors.iter().copied().max().unwrap_or(0),
            ),
            distances: s.distances.clone(),
        });
    }
}
