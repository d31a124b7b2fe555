//! MinPos (Bautin, Simonin, Charpillet 2012; study 6.7).

use super::{Cut, Decision, DecisionContext, Strategy, assign};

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
        // Usually settled as soon as a frontier where this robot is first
        // lies within the cut (`assign::minpos_row_within`).
        ctx.decide_on_cut_costs(|c, me, complete| {
            if complete {
                Cut::Settled(assign::minpos_row(c, me))
            } else {
                assign::minpos_row_within(c, me).map_or(Cut::Deeper, Cut::Settled)
            }
        })
    }
}
