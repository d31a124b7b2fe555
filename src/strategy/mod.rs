//! Frontier-allocation strategies: the [`Strategy`] trait, one file per
//! strategy, the assignment cores they share ([`assign`]), and the registry
//! of names every entry point resolves ([`register`], [`by_name`]).
//!
//! A strategy runs inside one robot and decides from that robot's view only:
//! its map, its beliefs of the others (as last heard), its own cost oracle
//! and its own RNG stream. A "global" strategy (greedy, Hungarian, MinPos)
//! is computed by each robot over the robots it knows of, and the robot takes
//! its own row. Where robots disagree because their maps or beliefs differ,
//! that is the phenomenon under study. A strategy may not change the map.

pub mod assign;
mod auction;
mod dispersion;
mod greedy;
mod hungarian;
mod minpos;
mod minpos_sorted;
mod nearest;
mod random;
mod registry;
mod situation;
mod utility;

pub use auction::Auction;
pub use dispersion::Dispersion;
pub use greedy::Greedy;
pub use hungarian::Hungarian;
pub use minpos::MinPos;
pub use minpos_sorted::MinPosSorted;
pub use nearest::Nearest;
pub use random::RandomFrontier;
pub use registry::{
    BUILT_IN, BuiltIn, RegisterError, StrategyFactory, UnknownStrategy, by_name, described, names,
    register,
};
pub use situation::Situation;
pub use utility::Utility;

use crate::cost::{Cost, CostOracle};
use crate::geom::Cell;
use crate::map::{CellState, LocalMap};
use crate::net::{RobotId, StrategyMessage};
use nalgebra::DMatrix;
use rand_chacha::ChaCha8Rng;

/// What a robot believes about another robot, from the messages it heard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeerBelief {
    /// The peer.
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
    /// The deciding robot.
    pub me: RobotId,
    /// Now.
    pub tick: u64,
    /// Where the robot stands (by dead reckoning from its acknowledgements).
    pub position: Cell,
    /// The deciding robot's own map (its configuration space for a wide
    /// body).
    pub map: &'a LocalMap,
    /// Candidate targets, in reading order: every frontier cell of `map`, or
    /// one cell per frontier segment, or the unknown cells next to the
    /// frontier (see [`Targets`]), less those the robot gave up on. Always
    /// distinct cells in reading order, all frontier cells or all unknown
    /// cells: strategies may rely on it (`nearest` does).
    pub frontiers: &'a [Cell],
    /// The other robots this one has heard of, sorted by id.
    pub peers: &'a [PeerBelief],
    /// Path costs over `map`, with cached distance fields.
    pub costs: &'a mut CostOracle,
    /// This robot's own random stream.
    pub rng: &'a mut ChaCha8Rng,
    /// The candidates are every frontier cell of `map` (`targets: cells`,
    /// none given up): `map.is_frontier(c)` tells whether `c` is one, and
    /// `map.frontier_count()` how many there are. When it is true and the
    /// strategy said it does not read the list
    /// ([`Strategy::reads_frontier_list`]), `frontiers` is empty.
    pub all_frontiers: bool,
    /// The target the robot is heading for, if any.
    pub current_target: Option<Cell>,
    /// The robot's own sensor radius (what it can expect to see from a cell).
    pub sensor_radius: f64,
    /// Messages for the same strategy on the other robots, sent with the
    /// robot's next broadcast.
    pub outbox: &'a mut Vec<StrategyMessage>,
}

impl DecisionContext<'_> {
    /// The team as this robot knows it: its own cell and the last heard
    /// cells of its peers, in id order, and the row of the robot itself.
    pub fn team(&self) -> (Vec<Cell>, usize) {
        let mut cells = Vec::with_capacity(self.peers.len() + 1);
        let mut mine = self.peers.len();
        for (k, p) in self.peers.iter().enumerate() {
            if mine == self.peers.len() && p.id > self.me {
                mine = k;
                cells.push(self.position);
            }
            cells.push(p.cell);
        }
        if mine == self.peers.len() {
            cells.push(self.position);
        }
        (cells, mine)
    }

    /// The team-by-frontiers cost matrix over this robot's map (one
    /// distance field per known robot), and this robot's row.
    pub fn team_costs(&mut self) -> (DMatrix<Cost>, usize) {
        let (team, mine) = self.team();
        (self.costs.matrix(self.map, &team, self.frontiers), mine)
    }

    /// Decides from team costs cut at a limit, for a strategy that can
    /// often settle on the cheap pairs alone: `settle(costs, my_row,
    /// within)` sees the matrix with every entry above the limit `within`
    /// read as [`UNREACHABLE`](crate::cost::UNREACHABLE) (the whole matrix
    /// when `within` is `None`, and then it must settle). The limit doubles, the
    /// searches carrying on, until it settles; [`Cut::Whole`] asks for the
    /// whole matrix at once. The decision is then the one the whole matrix
    /// gives, if `settle` is right about what the cut proves.
    pub fn decide_on_cut_costs(
        &mut self,
        mut settle: impl FnMut(&DMatrix<Cost>, usize, Option<Cost>) -> Cut,
    ) -> Option<Decision> {
        use crate::cost::UNREACHABLE;
        if self.frontiers.is_empty() {
            return None;
        }
        let (team, me) = self.team();
        let mut limit = 16 * self.costs.model().max_step();
        loop {
            let (c, complete) = self
                .costs
                .matrix_within(self.map, &team, self.frontiers, limit);
            limit = match settle(&c, me, (!complete).then_some(limit)) {
                Cut::Settled(j) => return pick(self, &c, me, j),
                Cut::Deeper => limit.saturating_mul(2).min(UNREACHABLE - 1),
                Cut::Whole => UNREACHABLE - 1,
            };
        }
    }
}

/// What a strategy makes of costs cut at a limit
/// ([`DecisionContext::decide_on_cut_costs`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cut {
    /// The answer: this robot's target column (`None`: no target).
    Settled(Option<usize>),
    /// A dearer pair could still change it: cut higher.
    Deeper,
    /// Only the whole matrix will do.
    Whole,
}

/// A strategy's choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Decision {
    /// The cell to go to.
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
    /// A name for messages of one's own (default: the type's name). Runs
    /// are named by the name a strategy is registered or given under
    /// ([`register`], [`Simulation::with_strategy`](crate::Simulation::with_strategy)),
    /// not by this.
    fn name(&self) -> &str {
        let full = std::any::type_name::<Self>();
        full.rsplit("::").next().unwrap_or(full)
    }

    /// Chooses a target, or `None` when no frontier is worth going to.
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision>;

    /// A message from the same strategy on robot `from`. Returns true if it
    /// may change this robot's decision (the pilot then decides again).
    fn on_message(
        &mut self,
        _ctx: &mut DecisionContext<'_>,
        _from: RobotId,
        _msg: &StrategyMessage,
    ) -> bool {
        false
    }

    /// A tick at which the strategy wants to decide again even if nothing
    /// happens (an auction deadline, a timeout).
    fn next_wakeup(&self) -> Option<u64> {
        None
    }

    /// Does this strategy read `ctx.frontiers` as a list? One that only
    /// asks whether a cell is a candidate (through [`all_frontiers`] and the
    /// map's frontier bits, or [`candidate_test`])
    /// may say no: when every frontier cell is a candidate
    /// (`ctx.all_frontiers`) the pilot then skips bringing the list up to
    /// date and hands over an empty one. Keeping a list of thousands of
    /// frontier cells in order for each of millions of decisions was a
    /// fifth of a 64-robot run at radio range 10 (`nearest` never reads it).
    fn reads_frontier_list(&self) -> bool {
        true
    }
}

/// What strategies see as candidate targets.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Targets {
    /// Every frontier cell (the default: the finest choice, and what the
    /// study's figures reason about).
    #[default]
    Cells,
    /// One target per frontier segment: the segment's cell nearest the
    /// deciding robot.
    Segments,
    /// The unknown cells next to a known free cell (4-adjacent): the cell
    /// to be seen rather than the cell to see it from, as grid simulators
    /// that send agents to the nearest unexplored cell do. Needs optimistic
    /// planning (`planner: (unknown_cost: Some(k))`), 4-connected movement;
    /// a target is gone once it is known.
    Unknown,
}

/// A test of "is `c` one of the candidate targets" (a context's
/// `frontiers` over its `map`), for a search's goal.
///
/// Candidates are distinct frontier cells of the map (the context's
/// contract), so as many as the map has means all of them: the map's
/// frontier bitset then answers in one load instead of a binary search
/// per visited cell (a third of a 64-robot run; the full check of the
/// contract cost a sixth, so it is a debug check).
pub fn candidate_test<'m>(frontiers: &'m [Cell], map: &'m LocalMap) -> impl Fn(Cell) -> bool + 'm {
    // Every frontier cell: the map's own bitset answers.
    let all = is_every_frontier(frontiers, map);
    debug_assert!(
        (frontiers.iter().all(|&f| map.is_frontier(f))
            || frontiers.iter().all(|&f| map.get(f) == CellState::Unknown))
            && frontiers
                .windows(2)
                .all(|w| (w[0].y, w[0].x) < (w[1].y, w[1].x)),
        "candidates must be distinct frontier (or unknown) cells in reading order"
    );
    // Frontier candidates less some (cells given up): the frontier bit
    // rejects nearly every cell a search visits before the list is looked
    // up, which spares a binary search per visited cell once robots have
    // given cells up.
    let frontier_cells = frontiers.first().is_none_or(|&f| map.is_frontier(f));
    let listed = move |c: Cell| {
        frontiers
            .binary_search_by_key(&(c.y, c.x), |f| (f.y, f.x))
            .is_ok()
    };
    move |c| {
        if all {
            map.is_frontier(c)
        } else if frontier_cells {
            map.is_frontier(c) && listed(c)
        } else {
            listed(c)
        }
    }
}

/// Are the context's candidates every frontier cell of its map? Then
/// `map.is_frontier` answers for them (and searches may test the map's
/// frontier bits directly).
pub fn all_frontiers(ctx: &DecisionContext<'_>) -> bool {
    ctx.all_frontiers || is_every_frontier(ctx.frontiers, ctx.map)
}

/// A list of distinct frontier (or unknown) cells as long as the map's
/// frontier is the whole frontier. (Unknown-cell candidates are never
/// frontier cells, so a list of them that happens to be as long is not
/// mistaken for it.)
fn is_every_frontier(frontiers: &[Cell], map: &LocalMap) -> bool {
    frontiers.len() == map.frontier_count() && frontiers.first().is_none_or(|&f| map.is_frontier(f))
}

/// A decision for target column `j` of `row` in `costs`.
fn pick(
    ctx: &DecisionContext<'_>,
    costs: &DMatrix<Cost>,
    row: usize,
    j: Option<usize>,
) -> Option<Decision> {
    let j = j?;
    let cost = costs[(row, j)];
    (cost != crate::cost::UNREACHABLE).then(|| Decision {
        target: ctx.frontiers[j],
        cost,
    })
}
