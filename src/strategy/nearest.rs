//! Nearest frontier (Yamauchi 1998; study 6.3).

use super::{Decision, DecisionContext, Strategy};
use crate::cost::UNREACHABLE;

/// Each robot goes to its cheapest reachable frontier cell, ignoring the
/// others. Ties go to the first cell in reading order (smallest row, then
/// smallest column), so the choice is deterministic.
#[derive(Clone, Copy, Debug, Default)]
pub struct Nearest;

impl Strategy for Nearest {
    fn name(&self) -> &str {
        "nearest"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        // A wavefront that stops at the first frontier level: it visits only
        // the cells nearer than the nearest frontier, where a full field
        // would cover the whole known map at every decision.
        let frontiers = ctx.frontiers;
        let map = ctx.map;
        // Candidates are distinct frontier cells of the map (the context's
        // contract), so as many as the map has means all of them: the map's
        // frontier bitset then answers the goal test in one load instead of
        // a binary search per visited cell (a third of a 64-robot run; the
        // full check of the contract cost a sixth, so it is a debug check).
        let all = frontiers.len() == map.frontier_count();
        debug_assert!(
            frontiers.iter().all(|&f| map.is_frontier(f))
                && frontiers
                    .windows(2)
                    .all(|w| (w[0].y, w[0].x) < (w[1].y, w[1].x)),
            "candidates must be distinct frontier cells in reading order"
        );
        let (target, cost) = ctx.costs.nearest(map, ctx.position, |c| {
            if all {
                map.is_frontier(c)
            } else {
                frontiers
                    .binary_search_by_key(&(c.y, c.x), |f| (f.y, f.x))
                    .is_ok()
            }
        })?;
        debug_assert_ne!(cost, UNREACHABLE);
        Some(Decision { target, cost })
    }
}
