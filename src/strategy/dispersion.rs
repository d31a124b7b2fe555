//! Controlled dispersion (study section 10): MinPos that keeps away from the
//! other robots.

use super::{Cut, Decision, DecisionContext, Strategy};
use crate::cost::{Cost, UNREACHABLE};
use nalgebra::DMatrix;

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
        let others: Vec<_> = ctx
            .peers
            .iter()
            .flat_map(|p| std::iter::once(p.cell).chain(p.intention))
            .collect();
        let raise: Vec<Cost> = ctx
            .frontiers
            .iter()
            .map(|&f| {
                let crowd: Cost = others
                    .iter()
                    .map(|o| self.radius.saturating_sub(o.manhattan(f)))
                    .sum();
                self.weight.saturating_mul(crowd)
            })
            .collect();
        // Costs cut at a limit, deepened until the frontiers within it
        // prove the answer (`best_within`).
        ctx.decide_on_cut_costs(|c, me, within| match best_within(c, me, &raise, within) {
            Some(j) => Cut::Settled(j),
            None => Cut::Deeper,
        })
    }
}

/// The deciding robot's frontier from costs cut at `within` (every entry
/// above it reads [`UNREACHABLE`], the same cut for every robot; the whole
/// matrix when `None`): the smallest (position, raised own cost, column),
/// `Some(None)` when it has no frontier, and `None` when a frontier beyond
/// the cut could still win.
///
/// A frontier whose raised cost is at most the limit + 1 has its exact
/// position: a robot strictly cheaper there is within the cut. Any other
/// frontier has a raised cost above the limit, so every robot within the
/// cut for it is strictly cheaper: that count bounds its position from
/// below, and its raised cost is at least the limit + 1 (exactly known
/// when its own cost is within the cut). If none of those bounds comes
/// before the best exact one, the best stands.
pub(crate) fn best_within(
    c: &DMatrix<Cost>,
    me: usize,
    raise: &[Cost],
    within: Option<Cost>,
) -> Option<Option<usize>> {
    let position = |j: usize, own: Cost| {
        (0..c.nrows())
            .filter(|&k| k != me && c[(k, j)] < own)
            .count()
    };
    let own = |j: usize| (c[(me, j)] != UNREACHABLE).then(|| c[(me, j)].saturating_add(raise[j]));
    let Some(limit) = within else {
        return Some(
            (0..c.ncols())
                .filter_map(|j| own(j).map(|o| (position(j, o), o, j)))
                .min()
                .map(|b| b.2),
        );
    };
    let edge = limit.saturating_add(1);
    let best = (0..c.ncols())
        .filter_map(|j| {
            own(j)
                .filter(|&o| o <= edge)
                .map(|o| (position(j, o), o, j))
        })
        .min()?;
    let beaten = (0..c.ncols()).any(|j| {
        let o = own(j).unwrap_or(edge);
        if o <= edge && c[(me, j)] != UNREACHABLE {
            return false; // exact, and not before the best
        }
        let below = (0..c.nrows())
            .filter(|&k| k != me && c[(k, j)] != UNREACHABLE)
            .count();
        (below, o.max(edge), j) < best
    });
    (!beaten).then_some(Some(best.2))
}
