//! MinPos (Bautin, Simonin, Charpillet 2012; study 6.7).

use super::{Cut, Decision, DecisionContext, Strategy, assign};
use crate::cost::{Rank, Ranks};

/// Scratch a position search may use (256 robots on a 1024² map).
const RANK_BYTES: usize = 64 << 20;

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
        // Where this robot is first somewhere, its answer is the cheapest
        // such frontier: one wavefront from the whole team finds it.
        let (team, me) = ctx.team();
        let goal = super::candidate_test(ctx.frontiers, ctx.map);
        if let Some((target, cost)) = ctx.costs.first_place(ctx.map, &team, me, &goal) {
            return Some(Decision { target, cost });
        }
        // Behind another robot everywhere: positions by one wavefront
        // carrying, at each cell, the robots that reach it first.
        if Ranks::scratch_bytes(ctx.map.dims().len(), team.len()) <= RANK_BYTES {
            match ctx
                .costs
                .rank(ctx.map, &team, me, team.len(), ctx.frontiers, &goal)
            {
                Rank::Found { target, cost, .. } => return Some(Decision { target, cost }),
                Rank::Unreachable => return None,
                Rank::Beyond => {} // a team too large to count
            }
        }
        // Too large a team and map for that scratch: the cut matrix, usually settled
        // as soon as the frontiers within the cut prove the best position
        // (`assign::minpos_row_within`).
        ctx.decide_on_cut_costs(|c, me, within| {
            if within.is_none() {
                Cut::Settled(assign::minpos_row(c, me))
            } else {
                assign::minpos_row_within(c, me).map_or(Cut::Deeper, Cut::Settled)
            }
        })
    }
}
