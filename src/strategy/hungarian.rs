//! Optimal assignment (Kuhn-Munkres). Not in the study: the optimum the
//! heuristics are measured against.

use super::{Decision, DecisionContext, Strategy, assign, pick};

/// The min-sum assignment of the known team to frontiers, by the Hungarian
/// method (`pathfinding::kuhn_munkres`), with integer path costs; frontiers
/// are reused when robots outnumber them. O((n + m)³) per decision.
#[derive(Clone, Copy, Debug, Default)]
pub struct Hungarian;

impl Strategy for Hungarian {
    fn name(&self) -> &str {
        "hungarian"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        let (c, me) = ctx.team_costs();
        let a = assign::hungarian(&c);
        pick(ctx, &c, me, a[me])
    }
}
