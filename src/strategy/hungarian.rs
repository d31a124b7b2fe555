//! Optimal assignment (Kuhn-Munkres). Not in the study: the optimum the
//! heuristics are measured against.

use super::{Decision, DecisionContext, Strategy, assign, pick};
use crate::cost::UNREACHABLE;
use nalgebra::DMatrix;

/// The min-sum assignment of the known team to frontiers, by the Hungarian
/// method (`pathfinding::kuhn_munkres`), with integer path costs; frontiers
/// are reused when robots outnumber them. Each robot's costs are searched
/// only as far as its n-th cheapest frontier (n robots), which no optimum
/// goes beyond ([`assign::hungarian_restricted`]); Kuhn-Munkres then runs
/// on the frontiers those searches listed.
#[derive(Clone, Copy, Debug, Default)]
pub struct Hungarian;

impl Strategy for Hungarian {
    fn name(&self) -> &str {
        "hungarian"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        // No robot gains from a frontier dearer than its n-th cheapest
        // (`assign::hungarian_restricted`): each search stops there.
        let (team, me) = ctx.team();
        let n = team.len();
        if ctx.frontiers.len() >= n {
            let mut c = DMatrix::from_element(n, ctx.frontiers.len(), UNREACHABLE);
            for (i, &r) in team.iter().enumerate() {
                for (j, cost) in ctx.costs.cheapest(ctx.map, r, ctx.frontiers, n) {
                    c[(i, j)] = cost;
                }
            }
            if let Some(a) = assign::hungarian_restricted(&c) {
                return pick(ctx, &c, me, a[me]);
            }
        }
        let (c, me) = ctx.team_costs();
        let a = assign::hungarian(&c);
        pick(ctx, &c, me, a[me])
    }
}
