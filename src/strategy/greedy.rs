//! Greedy allocation (study 6.4).

use super::assign::FirstPass;
use super::{Cut, Decision, DecisionContext, Strategy, assign};
use crate::cost::Ranks;

/// Scratch the team wavefront may use (256 robots on a 1024² map).
const TEAM_SCRATCH_BYTES: usize = 64 << 20;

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
        // All the team's wavefronts at once, each stopping when its robot
        // is served: the pairs come out in the matrix's order (64 robots on
        // a 512² map spent four fifths of their time in cut fields).
        let (team, me) = ctx.team();
        if Ranks::scratch_bytes(ctx.map.dims().len(), team.len()) <= TEAM_SCRATCH_BYTES {
            let goal = super::candidate_test(ctx.frontiers, ctx.map);
            let n = ctx.frontiers.len();
            if let Some(answer) = ctx.costs.greedy(ctx.map, &team, me, n, goal) {
                return answer.map(|(target, cost)| Decision { target, cost });
            }
        }
        // Greedy looks at the cheapest pairs first and stops once this
        // robot is served, so the fields need to reach only that far (the
        // answer is then the same as over the whole matrix). Full fields
        // for every robot cost 4.5 ms a decision with 8 robots on
        // Berlin_1_256, 430 s a run (`essaim run
        // tests/data/movingai/Berlin_1_256.map --robots 8 --strategy
        // greedy`).
        ctx.decide_on_cut_costs(|c, me, within| {
            if within.is_none() {
                return Cut::Settled(assign::greedy_until(c, Some(me))[me]);
            }
            match assign::greedy_first_pass(c, me) {
                FirstPass::Assigned(j) => Cut::Settled(Some(j)),
                // More robots than targets: the later rounds need the
                // whole matrix.
                FirstPass::RoundEnded => Cut::Whole,
                FirstPass::NeedMore => Cut::Deeper,
            }
        })
    }
}
