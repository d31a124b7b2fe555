//! MinPos (Bautin, Simonin, Charpillet 2012; study 6.7).

use super::{Decision, DecisionContext, Strategy, assign, pick};
use crate::cost::UNREACHABLE;

/// Robot i's *position* for frontier j is the number of known robots
/// strictly cheaper than it for j; it takes the frontier with the smallest
/// position, ties to its smallest own cost, then to the first frontier in
/// reading order. Robots spread over directions because a robot far behind
/// for one frontier is often first for another.
#[derive(Clone, Copy, Debug, Default)]
pub struct MinPos;

impl Strategy for MinPos {
    fn name(&self) -> &str {
        "minpos"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        if ctx.frontiers.is_empty() {
            return None;
        }
        // Fields cut at a cost limit, doubled until the cut settles the
        // answer (`assign::minpos_row_within`): usually as soon as a
        // frontier where this robot is first lies within it. The decision
        // is the one full fields give.
        let (team, me) = ctx.team();
        let mut limit = 16 * ctx.costs.model().max_step();
        loop {
            let (c, complete) = ctx
                .costs
                .matrix_within(ctx.map, &team, ctx.frontiers, limit);
            if complete {
                return pick(ctx, &c, me, assign::minpos_row(&c, me));
            }
            if let Some(j) = assign::minpos_row_within(&c, me) {
                return pick(ctx, &c, me, j);
            }
            limit = limit.saturating_mul(2).min(UNREACHABLE - 1);
        }
    }
}
