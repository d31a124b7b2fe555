//! The strategies by name: the built-in ones and those a program
//! registers, which every entry point (scenario files, `Simulation`,
//! experiments, sweeps, the CLI linked into a user's binary) resolves the
//! same way. Owns the process-wide list; it may not build or run anything
//! but a strategy's factory.
//!
//! Registration is process-wide and additive (a name, once registered,
//! stays): a run resolves its strategy by name when it is built, and
//! nothing about a run depends on when or in what order names were
//! registered.

use super::{
    Auction, Dispersion, Greedy, Hungarian, MinPos, MinPosSorted, Nearest, RandomFrontier,
    Strategy, Utility,
};
use std::sync::Arc;

/// Builds a fresh strategy for each robot.
pub type StrategyFactory = Arc<dyn Fn() -> Box<dyn Strategy> + Send + Sync>;

/// A built-in strategy's constructor.
pub type BuiltIn = fn() -> Box<dyn Strategy>;

/// The built-in strategies: (name, one-line description, factory).
pub const BUILT_IN: &[(&str, &str, BuiltIn)] = &[
    (
        "nearest",
        "each robot goes to its cheapest reachable frontier (Yamauchi 1998; study 6.3)",
        || Box::new(Nearest),
    ),
    (
        "greedy",
        "repeatedly the cheapest remaining (robot, frontier) pair over the known team (study 6.4)",
        || Box::new(Greedy),
    ),
    (
        "utility",
        "information gain minus path cost, gains discounted near assigned targets (Burgard et al. 2005; study 6.5)",
        || Box::new(Utility::default()),
    ),
    (
        "minpos",
        "the frontier where the fewest robots are closer (Bautin et al. 2012; study 6.7)",
        || Box::new(MinPos),
    ),
    (
        "minpos-sorted",
        "the study's algorithm 5: frontiers by Manhattan distance, first one where this robot is cheapest (study 7.4)",
        || Box::new(MinPosSorted),
    ),
    (
        "hungarian",
        "optimal min-sum assignment of the known team to frontiers (Kuhn-Munkres; the optimum to compare with)",
        || Box::new(Hungarian),
    ),
    (
        "auction",
        "the discoverer of a frontier segment auctions it over the radio; the cheapest bid wins (study 6.6)",
        || Box::new(Auction::default()),
    ),
    (
        "dispersion",
        "MinPos with a penalty for frontiers near other robots' positions and targets (study section 10)",
        || Box::new(Dispersion::default()),
    ),
    (
        "random",
        "a uniformly random reachable frontier (the sanity floor)",
        || Box::new(RandomFrontier),
    ),
];

/// Strategies registered by the program, in registration order.
static REGISTERED: crate::names::Registry<StrategyFactory> =
    crate::names::Registry::new("strategy");

pub use crate::names::RegisterError;

/// Registers a strategy under `name`, with a one-line description, for the
/// whole process: from then on a scenario file, [`Simulation::new`](crate::Simulation::new),
/// an experiment or a sweep naming it builds one with `make` for each robot.
///
/// ```
/// use essaim::strategy::{self, Nearest};
/// strategy::register("nearest-again", "nearest under another name", || Box::new(Nearest))?;
/// assert!(strategy::names().iter().any(|n| n == "nearest-again"));
/// # Ok::<(), essaim::strategy::RegisterError>(())
/// ```
pub fn register(
    name: &str,
    about: &str,
    make: impl Fn() -> Box<dyn Strategy> + Send + Sync + 'static,
) -> Result<(), RegisterError> {
    let built_in: Vec<&str> = BUILT_IN.iter().map(|b| b.0).collect();
    REGISTERED.add(name, about, Arc::new(make), &built_in)?;
    Ok(())
}

/// The names [`by_name`] accepts: the built-in ones, then the registered
/// ones in registration order.
pub fn names() -> Vec<String> {
    described().into_iter().map(|(n, _)| n).collect()
}

/// Every strategy's name and one-line description, as [`names`] orders them.
pub fn described() -> Vec<(String, String)> {
    BUILT_IN
        .iter()
        .map(|b| (b.0.to_string(), b.1.to_string()))
        .chain(
            REGISTERED
                .described()
                .into_iter()
                .map(|(n, a)| (n.to_string(), a)),
        )
        .collect()
}

/// Error for a strategy name that is not registered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown strategy `{name}`; valid strategies: {}", names().join(", "))]
pub struct UnknownStrategy {
    /// The name asked for.
    pub name: String,
}

/// Looks a strategy factory up by name.
pub fn by_name(name: &str) -> Result<StrategyFactory, UnknownStrategy> {
    if let Some(b) = BUILT_IN.iter().find(|b| b.0 == name) {
        let make = b.2;
        return Ok(Arc::new(make));
    }
    REGISTERED
        .find(name)
        .map(|k| REGISTERED.get(k).1)
        .ok_or_else(|| UnknownStrategy {
            name: name.to_string(),
        })
}
