//! A decision's inputs, owned ([`Situation`]): for tests, benches and
//! research code that call a strategy directly, without a run. Owns
//! nothing a run uses; a run's pilot builds its [`DecisionContext`] from
//! its own state.

use super::{Decision, DecisionContext, PeerBelief, Strategy};
use crate::cost::{CostModel, CostOracle};
use crate::geom::Cell;
use crate::ids::RobotId;
use crate::map::LocalMap;
use crate::net::StrategyMessage;
use rand_chacha::ChaCha8Rng;

/// Everything one decision is made from, owned, with defaults for all but
/// the map and the robot's cell: robot 0, tick 0, every frontier cell of
/// the map a candidate, no peers, unit step costs, sensor radius 2, and a
/// random stream seeded with 1 whose stream number is the robot's id.
///
/// ```
/// use essaim::geom::{Cell, Dims};
/// use essaim::map::{CellState, LocalMap};
/// use essaim::strategy::{Nearest, Situation};
///
/// let mut map = LocalMap::new(Dims::new(8, 1));
/// for x in 0..3 {
///     map.observe(Cell::new(x, 0), CellState::Free);
/// }
/// let mut s = Situation::new(map, Cell::new(0, 0)).with_peers([(1, Cell::new(1, 0))]);
/// let d = s.decide(&mut Nearest).unwrap();
/// assert_eq!((d.target, d.cost), (Cell::new(2, 0), 2));
/// ```
pub struct Situation {
    /// The deciding robot.
    pub me: RobotId,
    /// Now.
    pub tick: u64,
    /// Where it stands.
    pub position: Cell,
    /// Its map.
    pub map: LocalMap,
    /// The candidates, in reading order.
    pub frontiers: Vec<Cell>,
    /// Whether `frontiers` is every frontier cell of `map`.
    pub all_frontiers: bool,
    /// What it believes of the others, sorted by id.
    pub peers: Vec<PeerBelief>,
    /// Its cost oracle.
    pub costs: CostOracle,
    /// Its random stream.
    pub rng: ChaCha8Rng,
    /// The target it is heading for.
    pub current_target: Option<Cell>,
    /// Its sensor radius.
    pub sensor_radius: f64,
    /// What the strategy asked to send with the next broadcast.
    pub outbox: Vec<StrategyMessage>,
}

impl Situation {
    /// Robot 0 standing on `position` of `map`, with the defaults above.
    pub fn new(map: LocalMap, position: Cell) -> Situation {
        Situation {
            me: 0,
            tick: 0,
            position,
            frontiers: map.frontier_cells(),
            all_frontiers: true,
            map,
            peers: Vec::new(),
            costs: CostOracle::new(CostModel::default()),
            rng: stream(0),
            current_target: None,
            sensor_radius: 2.0,
            outbox: Vec::new(),
        }
    }

    /// The deciding robot is `me`, with its own stream.
    pub fn with_robot(mut self, me: RobotId) -> Situation {
        self.me = me;
        self.rng = stream(me);
        self
    }

    /// Peers at these cells, heard at the current tick, without announced
    /// targets (sorted by id).
    pub fn with_peers(mut self, peers: impl IntoIterator<Item = (RobotId, Cell)>) -> Situation {
        self.peers = peers
            .into_iter()
            .map(|(id, cell)| PeerBelief {
                id,
                cell,
                heard_at: self.tick,
                intention: None,
            })
            .collect();
        self.peers.sort_by_key(|p| p.id);
        self
    }

    /// Only these candidates (sorted into reading order, duplicates
    /// dropped).
    pub fn with_candidates(mut self, cells: impl IntoIterator<Item = Cell>) -> Situation {
        self.frontiers = cells.into_iter().collect();
        self.frontiers.sort_by_key(|c| (c.y, c.x));
        self.frontiers.dedup();
        self.all_frontiers = self.frontiers == self.map.frontier_cells();
        self
    }

    /// Path costs by `model` instead of unit steps.
    pub fn with_costs(mut self, model: CostModel) -> Situation {
        self.costs = CostOracle::new(model);
        self
    }

    /// The context a strategy decides in, borrowing these inputs.
    pub fn context(&mut self) -> DecisionContext<'_> {
        DecisionContext {
            me: self.me,
            tick: self.tick,
            position: self.position,
            map: &self.map,
            frontiers: &self.frontiers,
            all_frontiers: self.all_frontiers,
            peers: &self.peers,
            costs: &mut self.costs,
            rng: &mut self.rng,
            current_target: self.current_target,
            sensor_radius: self.sensor_radius,
            outbox: &mut self.outbox,
        }
    }

    /// `strategy`'s decision here.
    pub fn decide(&mut self, strategy: &mut dyn Strategy) -> Option<Decision> {
        strategy.decide(&mut self.context())
    }
}

/// The default stream of robot `me`.
fn stream(me: RobotId) -> ChaCha8Rng {
    use rand::SeedableRng;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    rng.set_stream(u64::from(me));
    rng
}
