//! Utility-based allocation (Burgard, Moors, Stachniss, Schneider 2005;
//! study 6.5).

use super::{Decision, DecisionContext, Strategy};
use crate::cost::UNREACHABLE;
use crate::geom::Cell;
use crate::map::CellState;

/// The expected information gain of a frontier is the number of unknown
/// cells its sensor footprint (the robot's own sensor radius, line of sight
/// ignored) would reveal. Over the known team, repeatedly assign the
/// (robot, frontier) pair of highest utility `gain_weight · gain − cost`;
/// after each assignment the cells of the chosen target's footprint are
/// claimed, which discounts the gain of every frontier within sensor range
/// of it, until this robot is served.
///
/// `gain_weight` (default 1) is how many cost units (steps) one expected new
/// cell is worth.
#[derive(Clone, Copy, Debug)]
pub struct Utility {
    /// Steps one expected new cell is worth.
    pub gain_weight: i64,
}

impl Default for Utility {
    fn default() -> Self {
        Utility { gain_weight: 1 }
    }
}

fn footprint(radius: f64) -> Vec<(i64, i64)> {
    let r = radius.max(0.0).floor() as i64;
    let mut v = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            if ((dx * dx + dy * dy) as f64) <= radius * radius {
                v.push((dx, dy));
            }
        }
    }
    v
}

impl Strategy for Utility {
    fn name(&self) -> &str {
        "utility"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        let (c, me) = ctx.team_costs();
        let dims = ctx.map.dims();
        let offsets = footprint(ctx.sensor_radius.max(1.0));
        let cells_of = |f: Cell| {
            offsets.iter().filter_map(move |&(dx, dy)| {
                let (x, y) = (f.x as i64 + dx, f.y as i64 + dy);
                (x >= 0 && y >= 0 && x < dims.width as i64 && y < dims.height as i64)
                    .then(|| dims.index(Cell::new(x as u32, y as u32)) as u32)
            })
        };
        let mut claimed: Vec<u32> = Vec::new();
        let gain = |f: Cell, claimed: &[u32]| {
            cells_of(f)
                .filter(|&i| {
                    ctx.map.get_index(i as usize) == CellState::Unknown
                        && claimed.binary_search(&i).is_err()
                })
                .count() as i64
        };
        let mut gains: Vec<i64> = ctx.frontiers.iter().map(|&f| gain(f, &claimed)).collect();
        let mut free_robots: Vec<usize> = (0..c.nrows()).collect();
        while !free_robots.is_empty() {
            let mut best: Option<(i64, usize, usize)> = None;
            for &i in &free_robots {
                for j in 0..c.ncols() {
                    if c[(i, j)] == UNREACHABLE {
                        continue;
                    }
                    let u = self.gain_weight * gains[j] - c[(i, j)] as i64;
                    // Highest utility; ties to the lower robot, then column.
                    if best.is_none_or(|(bu, _, _)| u > bu) {
                        best = Some((u, i, j));
                    }
                }
            }
            let (_, i, j) = best?;
            if i == me {
                return Some(Decision {
                    target: ctx.frontiers[j],
                    cost: c[(i, j)],
                });
            }
            free_robots.retain(|&k| k != i);
            claimed.extend(cells_of(ctx.frontiers[j]));
            claimed.sort_unstable();
            claimed.dedup();
            let chosen = ctx.frontiers[j];
            let reach = 4.0 * ctx.sensor_radius * ctx.sensor_radius;
            for (k, &f) in ctx.frontiers.iter().enumerate() {
                if (f.dist2(chosen) as f64) <= reach {
                    gains[k] = gain(f, &claimed);
                }
            }
        }
        None
    }
}
