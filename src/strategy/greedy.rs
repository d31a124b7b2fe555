//! Greedy allocation (study 6.4).

use super::assign::FirstPass;
use super::{Decision, DecisionContext, Strategy, assign, pick};
use crate::cost::UNREACHABLE;

/// Over the robots this one knows of (itself and its peers at their last
/// heard cells), repeatedly take the cheapest remaining (robot, frontier)
/// pair, until this robot is served; when frontiers run out before robots,
/// start again from the full set. O(n·m) costs from n distance fields cut
/// at the cost where this robot is served, then a sort of the pairs.
#[derive(Clone, Copy, Debug, Default)]
pub struct Greedy;

impl Strategy for Greedy {
    fn name(&self) -> &str {
        "greedy"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        if ctx.frontiers.is_empty() {
            return None;
        }
        // Greedy looks at the cheapest pairs first and stops once this
        // robot is served, so the fields need to reach only that far:
        // wavefronts cut at a cost limit, doubled until the first pass
        // serves this robot within it (then the answer is the same as over
        // the full matrix). Full fields for every robot cost 4.5 ms a
        // decision with 8 robots on Berlin_1_256, 430 s a run (`essaim run
        // tests/data/movingai/Berlin_1_256.map --robots 8 --strategy
        // greedy`).
        let (team, me) = ctx.team();
        let mut limit = 16 * ctx.costs.model().max_step();
        loop {
            let (c, complete) = ctx
                .costs
                .matrix_within(ctx.map, &team, ctx.frontiers, limit);
            if complete {
                let a = assign::greedy_until(&c, Some(me));
                return pick(ctx, &c, me, a[me]);
            }
            match assign::greedy_first_pass(&c, me) {
                FirstPass::Assigned(j) => return pick(ctx, &c, me, Some(j)),
                FirstPass::RoundEnded => {
                    // More robots than targets: the later rounds need the
                    // whole matrix.
                    let (c, me) = ctx.team_costs();
                    let a = assign::greedy_until(&c, Some(me));
                    return pick(ctx, &c, me, a[me]);
                }
                FirstPass::NeedMore => limit = limit.saturating_mul(2).min(UNREACHABLE - 1),
            }
        }
    }
}
