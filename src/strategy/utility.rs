//! Utility-based allocation (Burgard, Moors, Stachniss, Schneider 2005;
//! study 6.5).

use super::{Cut, Decision, DecisionContext, Strategy};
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
        let dims = ctx.map.dims();
        let offsets = footprint(ctx.sensor_radius.max(1.0));
        let cells_of = |f: Cell| {
            offsets.iter().filter_map(move |&(dx, dy)| {
                let (x, y) = (f.x as i64 + dx, f.y as i64 + dy);
                (x >= 0 && y >= 0 && x < dims.width as i64 && y < dims.height as i64)
                    .then(|| dims.index(Cell::new(x as u32, y as u32)) as u32)
            })
        };
        let map = ctx.map;
        let gain = |f: Cell, claimed: &[u32]| {
            cells_of(f)
                .filter(|&i| {
                    map.get_index(i as usize) == CellState::Unknown
                        && claimed.binary_search(&i).is_err()
                })
                .count() as i64
        };
        let frontiers = ctx.frontiers;
        let first_gains: Vec<i64> = frontiers.iter().map(|&f| gain(f, &[])).collect();
        let (w, radius) = (self.gain_weight, ctx.sensor_radius);
        // Costs cut at a limit, deepened until no pair beyond it could
        // have the highest utility at any step before this robot's turn:
        // a pair beyond the cut costs more than the limit, so its utility
        // is below `w · gain − limit` for the gain of its frontier.
        // The steps proved at one cut stay proved at a higher one: the
        // state carries over and each cut goes on from the step it could
        // not prove.
        let mut gains = first_gains;
        let mut claimed: Vec<u32> = Vec::new();
        let mut free_robots: Vec<usize> = Vec::new();
        let mut started = false;
        ctx.decide_on_cut_costs(|c, me, within| {
            if !started {
                free_robots = (0..c.nrows()).collect();
                started = true;
            }
            while !free_robots.is_empty() {
                let mut best: Option<(i64, usize, usize)> = None;
                for &i in &free_robots {
                    for j in 0..c.ncols() {
                        if c[(i, j)] == UNREACHABLE {
                            continue;
                        }
                        let u = w * gains[j] - c[(i, j)] as i64;
                        // Highest utility; ties to the lower robot, then column.
                        if best.is_none_or(|(bu, _, _)| u > bu) {
                            best = Some((u, i, j));
                        }
                    }
                }
                if let Some(limit) = within {
                    // Ties go to the lower robot: a pair beyond the cut
                    // must fall strictly below the best to be ruled out.
                    let beyond =
                        gains.iter().map(|&g| w * g).max().unwrap_or(i64::MIN) - (limit as i64 + 1);
                    if best.is_none_or(|(bu, _, _)| beyond >= bu) {
                        return Cut::Deeper;
                    }
                }
                let Some((_, i, j)) = best else {
                    return Cut::Settled(None);
                };
                if i == me {
                    return Cut::Settled(Some(j));
                }
                free_robots.retain(|&k| k != i);
                claimed.extend(cells_of(frontiers[j]));
                claimed.sort_unstable();
                claimed.dedup();
                let chosen = frontiers[j];
                let reach = 4.0 * radius * radius;
                for (k, &f) in frontiers.iter().enumerate() {
                    if (f.dist2(chosen) as f64) <= reach {
                        gains[k] = gain(f, &claimed);
                    }
                }
            }
            Cut::Settled(None)
        })
    }
}
