//! Output for people: the outcome as a table, the final map as ASCII.
//!
//! Formats results; the library core never calls it.

use crate::engine::Finished;
use crate::geom::Cell;
use crate::map::CellState;
use crate::metrics::Outcome;
use std::fmt::Write;

/// The outcome as a short aligned table.
pub fn outcome_table(o: &Outcome) -> String {
    let mut s = String::new();
    let makespan = o
        .makespan_ticks
        .map(|t| t.to_string())
        .unwrap_or_else(|| "never".into());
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
                "{:.1}% of {} reachable cells",
                100.0 * o.explored_fraction,
                o.reachable_cells
            ),
        ),
        ("makespan", format!("{makespan} ticks (whole area known)")),
        (
            "finished",
            format!("{} ticks (last robot stopped)", o.finished_ticks),
        ),
        ("distance", format!("{} cells in total", o.total_distance)),
        ("idle", format!("{} robot-ticks", o.idle_ticks)),
        (
            "decisions",
            format!("{} ({} target changes)", o.decisions, o.target_changes),
        ),
        (
            "messages",
            format!(
                "{} sent, {} delivered, {} bytes",
                o.messages_sent, o.messages_delivered, o.bytes_sent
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
