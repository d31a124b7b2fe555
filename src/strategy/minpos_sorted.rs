//! The study's own MinPos variant (algorithm 5, section 7.4).

use super::{Decision, DecisionContext, Strategy, pick};
use crate::cost::UNREACHABLE;

/// Frontiers sorted by Manhattan distance to the robot; the first one for
/// which the robot has the minimum path cost among all known robots (ties
/// count as minimum) wins; if there is none, the frontier where it is least
/// far behind the best robot. Kept as the study wrote it, to compare with
/// [`MinPos`](super::MinPos): the study computed each cost with one A*, here
/// they come from the same fields (the tests prove the costs equal).
#[derive(Clone, Copy, Debug, Default)]
pub struct MinPosSorted;

impl Strategy for MinPosSorted {
    fn name(&self) -> &str {
        "minpos-sorted"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        let (c, me) = ctx.team_costs();
        let mut order: Vec<usize> = (0..ctx.frontiers.len())
            .filter(|&j| c[(me, j)] != UNREACHABLE)
            .collect();
        // Stable sort: equal Manhattan distances keep reading order.
        order.sort_by_key(|&j| ctx.frontiers[j].manhattan(ctx.position));
        let best = |j: usize| {
            (0..c.nrows())
                .map(|k| c[(k, j)])
                .min()
                .unwrap_or(UNREACHABLE)
        };
        let first_best = order.iter().copied().find(|&j| c[(me, j)] <= best(j));
        let chosen =
            first_best.or_else(|| order.iter().copied().min_by_key(|&j| c[(me, j)] - best(j)));
        pick(ctx, &c, me, chosen)
    }
}
