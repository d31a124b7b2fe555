//! Frontier-allocation strategies: the [`Strategy`] trait, one file per
//! strategy, and the registry of names the CLI and scenarios use.
//!
//! A strategy runs inside one robot and decides from that robot's view only:
//! its map, its beliefs of the others (as last heard), its own cost oracle
//! and its own RNG stream. It may not change the map.

mod nearest;

pub use nearest::Nearest;

use crate::cost::{Cost, CostOracle};
use crate::geom::Cell;
use crate::map::LocalMap;
use crate::net::RobotId;
use rand_chacha::ChaCha8Rng;

/// What a robot believes about another robot, from the messages it heard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeerBelief {
    pub id: RobotId,
    /// The position the peer announced.
    pub cell: Cell,
    /// Tick at which that was heard.
    pub heard_at: u64,
    /// The target the peer announced, if any.
    pub intention: Option<Cell>,
}

/// Everything a strategy may use to choose a target.
pub struct DecisionContext<'a> {
    pub me: RobotId,
    pub tick: u64,
    /// Where the robot stands (by dead reckoning from its acknowledgements).
    pub position: Cell,
    pub map: &'a LocalMap,
    /// Candidate targets: the frontier cells of `map`, in reading order.
    pub frontiers: &'a [Cell],
    /// The other robots this one has heard of, by id.
    pub peers: &'a [PeerBelief],
    /// Path costs over `map`, with cached distance fields.
    pub costs: &'a mut CostOracle,
    /// This robot's own random stream.
    pub rng: &'a mut ChaCha8Rng,
    /// The target the robot is heading for, if any.
    pub current_target: Option<Cell>,
}

/// A strategy's choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Decision {
    pub target: Cell,
    /// The deciding robot's own path cost to the target.
    pub cost: Cost,
}

/// A frontier-allocation strategy. Implement it to add one without touching
/// the engine; see `examples/custom_strategy.rs`.
///
/// ```
/// use essaim::strategy::{Decision, DecisionContext, Strategy};
/// use essaim::cost::UNREACHABLE;
///
/// /// Goes to the reachable frontier farthest from the robot.
/// struct Farthest;
/// impl Strategy for Farthest {
///     fn name(&self) -> &str { "farthest" }
///     fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
///         let field = ctx.costs.field(ctx.map, ctx.position);
///         ctx.frontiers
///             .iter()
///             .map(|&f| Decision { target: f, cost: field.cost(f) })
///             .filter(|d| d.cost != UNREACHABLE)
///             .max_by_key(|d| (d.cost, std::cmp::Reverse((d.target.y, d.target.x))))
///     }
/// }
/// ```
pub trait Strategy: Send {
    fn name(&self) -> &str;
    /// Chooses a target, or `None` when no frontier is reachable.
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision>;
}

/// Builds a fresh strategy for each robot.
pub type StrategyFactory = fn() -> Box<dyn Strategy>;

/// The registered strategies: (name, one-line description, factory).
pub const REGISTRY: &[(&str, &str, StrategyFactory)] = &[(
    "nearest",
    "each robot goes to its cheapest reachable frontier (Yamauchi 1998; study 6.3)",
    || Box::new(Nearest),
)];

/// The names [`by_name`] accepts.
pub fn names() -> Vec<&'static str> {
    REGISTRY.iter().map(|r| r.0).collect()
}

/// Error for a strategy name that is not registered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown strategy `{name}`; valid strategies: {}", names().join(", "))]
pub struct UnknownStrategy {
    pub name: String,
}

/// Looks a strategy factory up by name.
pub fn by_name(name: &str) -> Result<StrategyFactory, UnknownStrategy> {
    REGISTRY
        .iter()
        .find(|r| r.0 == name)
        .map(|r| r.2)
        .ok_or_else(|| UnknownStrategy {
            name: name.to_string(),
        })
}
