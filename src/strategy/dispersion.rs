//! Controlled dispersion (study section 10): MinPos that keeps away from the
//! other robots.

use super::{Decision, DecisionContext, Strategy};
use crate::cost::{Cost, UNREACHABLE};

/// MinPos where the deciding robot's own cost to a frontier is raised by
/// `weight` per cell of closeness to every other robot's last heard
/// position and announced target, within `radius` cells (Manhattan): a
/// frontier at distance d < radius of such a point costs `weight · (radius −
/// d)` more. The raised cost enters the position count (robots strictly
/// cheaper than this one) and the tie rule. Defaults: weight 2, radius 6.
#[derive(Clone, Copy, Debug)]
pub struct Dispersion {
    /// Cost added per cell of closeness.
    pub weight: Cost,
    /// Closeness counts within this many cells (Manhattan).
    pub radius: u32,
}

impl Default for Dispersion {
    fn default() -> Self {
        Dispersion {
            weight: 2,
            radius: 6,
        }
    }
}

impl Strategy for Dispersion {
    fn name(&self) -> &str {
        "dispersion"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        let (c, me) = ctx.team_costs();
        let others: Vec<_> = ctx
            .peers
            .iter()
            .flat_map(|p| std::iter::once(p.cell).chain(p.intention))
            .collect();
        let best = (0..c.ncols())
            .filter(|&j| c[(me, j)] != UNREACHABLE)
            .map(|j| {
                let f = ctx.frontiers[j];
                let crowd: Cost = others
                    .iter()
                    .map(|o| self.radius.saturating_sub(o.manhattan(f)))
                    .sum();
                let own = c[(me, j)].saturating_add(self.weight.saturating_mul(crowd));
                let pos = (0..c.nrows())
                    .filter(|&k| k != me && c[(k, j)] < own)
                    .count();
                (pos, own, j)
            })
            .min()?;
        Some(Decision {
            target: ctx.frontiers[best.2],
            cost: c[(me, best.2)],
        })
    }
}
