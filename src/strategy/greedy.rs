//! Greedy allocation (study 6.4).

use super::{Decision, DecisionContext, Strategy, assign, pick};

/// Over the robots this one knows of (itself and its peers at their last
/// heard cells), repeatedly take the cheapest remaining (robot, frontier)
/// pair, until this robot is served; when frontiers run out before robots,
/// start again from the full set. O(n·m) costs from n distance fields, then
/// a sort of the n·m pairs.
#[derive(Clone, Copy, Debug, Default)]
pub struct Greedy;

impl Strategy for Greedy {
    fn name(&self) -> &str {
        "greedy"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        let (c, me) = ctx.team_costs();
        let a = assign::greedy_until(&c, Some(me));
        pick(ctx, &c, me, a[me])
    }
}
