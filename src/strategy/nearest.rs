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
        let (target, cost) = if super::all_frontiers(ctx) {
            ctx.costs.nearest_frontier(ctx.map, ctx.position)?
        } else {
            let goal = super::candidate_test(ctx.frontiers, ctx.map);
            ctx.costs.nearest(ctx.map, ctx.position, goal)?
        };
        debug_assert_ne!(cost, UNREACHABLE);
        Some(Decision { target, cost })
    }
    fn reads_frontier_list(&self) -> bool {
        false
    }
}
