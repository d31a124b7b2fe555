//! A random reachable frontier: the sanity floor every strategy should beat.

use super::{Decision, DecisionContext, Strategy};
use crate::cost::UNREACHABLE;
use rand::RngExt;

/// A frontier drawn uniformly among the reachable ones, from the robot's
/// own stream (so a run stays a function of its seed).
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomFrontier;

impl Strategy for RandomFrontier {
    fn name(&self) -> &str {
        "random"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        // Keep the current target while it is still a frontier: a random
        // walk that re-draws at every step would never arrive anywhere.
        let field = ctx.costs.field(ctx.map, ctx.position);
        if let Some(t) = ctx.current_target
            && ctx
                .frontiers
                .binary_search_by_key(&(t.y, t.x), |f| (f.y, f.x))
                .is_ok()
            && field.cost(t) != UNREACHABLE
        {
            return Some(Decision {
                target: t,
                cost: field.cost(t),
            });
        }
        let reachable: Vec<Decision> = ctx
            .frontiers
            .iter()
            .map(|&f| Decision {
                target: f,
                cost: field.cost(f),
            })
            .filter(|d| d.cost != UNREACHABLE)
            .collect();
        if reachable.is_empty() {
            return None;
        }
        let k = ctx.rng.random_range(0..reachable.len());
        Some(reachable[k])
    }
}
