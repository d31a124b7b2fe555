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
        let field = ctx.costs.field(ctx.map, ctx.position);
        // Frontiers come in reading order, so `min_by_key` keeping the first
        // minimum is the documented tie rule.
        ctx.frontiers
            .iter()
            .map(|&f| Decision { target: f, cost: field.cost(f) })
            .filter(|d| d.cost != UNREACHABLE)
            .min_by_key(|d| d.cost)
    }
}
