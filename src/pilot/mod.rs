//! Per-robot controllers (the study's PIL): the [`Controller`] trait the
//! engine drives, and [`Explorer`], the frontier explorer built on a
//! [`Strategy`], a [`Protocol`] and a [`CostOracle`].
//!
//! A controller is a state machine driven from outside: the engine hands it
//! one [`Input`] at a time (an acknowledgement of its body, an observation,
//! a received message, a timer) and it answers through an [`Outbox`]
//! (orders, broadcasts, timers, notes for the trace). It holds no reference
//! to the world or to other controllers, so it can only know what its body
//! and the radio told it. Nothing under `pilot/` names `world` or `engine`:
//! the body's timing and vocabulary come from [`crate::body`].
//!
//! ## Where the explorer's behaviour lives
//!
//! | file | what the pilot does there |
//! |---|---|
//! | `controller.rs` | the [`Controller`] trait, [`Input`], [`Outbox`], [`Note`], counters |
//! | `config.rs` | [`PilotConfig`], the re-decision policy [`Redecide`] |
//! | `decide.rs` | the decision loop: when to run the strategy, what it sees, the plan it makes; re-deciding while moving |
//! | `orders.rs` | following a plan: one order at a time, acknowledgements, deadlines and re-queries |
//! | `traffic.rs` | blocked by a robot (wait, retry, plan around, give up), making way for one |
//! | `isolation.rs` | [`Isolation`]: heading back to the others after a silence, and rejoining |
//! | `peers.rs` | what a heard message changes: the map, beliefs of peers, yield and rejoin requests |
//! | `broadcast.rs` | when the pilot sends, and what a message carries |
//! | `timers.rs` | timer tokens and where each timer leads |
//!
//! One [`Explorer`] state is kept, with its methods spread over these files
//! by concern (one `impl Explorer` block in each). The concerns share most
//! of the state (an order in progress matters to traffic, to isolation and
//! to re-decision alike), so splitting the fields into smaller structs would
//! only move the coupling into arguments; the fields stay private to this
//! module and the files see them as its children.

mod broadcast;
mod commanded;
mod config;
mod controller;
mod cspace;
mod decide;
mod isolation;
mod orders;
mod peers;
mod schedule;
mod timers;
mod traffic;

#[cfg(test)]
mod tests;

pub use commanded::{Commanded, Commands, Move};
pub use config::{PilotConfig, Redecide};
pub use controller::{
    Controller, Input, Note, Outbox, Phase, PhaseRequest, PhaseRequests, PilotCounters, Tick,
};
pub use isolation::Isolation;

/// Ticks within which a robot going back to the target it just gave up
/// counts as an oscillation (`oscillations` in the outcome).
pub const OSCILLATION_WINDOW: Tick = 50;

use crate::body::{Leg, Order};
use crate::cost::{CostModel, CostOracle, FieldPool};
use crate::geom::{Cell, Pose};
use crate::map::LocalMap;
use crate::net::{Protocol, RobotId, StrategyMessage};
use crate::strategy::{PeerBelief, Strategy};
use orders::Pending;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use timers::{
    TIMER_ACK, TIMER_BROADCAST, TIMER_HEARTBEAT, TIMER_ISOLATION, TIMER_REDECIDE, TIMER_REQUERY,
    TIMER_STRATEGY, TIMER_WAIT, token,
};
use traffic::{Blocked, YieldRequest};

/// The frontier explorer: keeps its map, decides with its strategy, drives
/// its body with turn and move orders, and shares its map through its
/// protocol.
///
/// Robots in each other's way: a robot that finds another robot in the cell
/// ahead says so in its next broadcast (`blocked_by`), waits and tries
/// again; after a few tries it plans around that cell for a while. A robot
/// that hears it is in someone's way steps aside to a free neighbour, off
/// the requester's likely path, unless it is itself blocked by the requester
/// and has the smaller id (the deterministic priority that settles head-on
/// meetings). It keeps its target.
pub struct Explorer {
    // Who it is and what it is built from.
    id: RobotId,
    cfg: PilotConfig,
    map: LocalMap,
    /// A wide body's configuration space, which it plans on (`None`: a
    /// one-cell body plans on its own map).
    cspace: Option<cspace::CSpace>,
    strategy: Box<dyn Strategy>,
    protocol: Box<dyn Protocol>,
    costs: CostOracle,
    rng: ChaCha8Rng,
    counters: PilotCounters,

    // What it believes (decide.rs, peers.rs).
    pose: Option<Pose>,
    peers: Vec<PeerBelief>,
    target: Option<Cell>,
    /// The target before `target`, and when it was given up (oscillations).
    left_target: Option<(Cell, Tick)>,
    /// The candidates strategies see, refreshed before each call (but left
    /// as they were when the strategy does not read them: `frontiers_elided`).
    frontiers: Vec<Cell>,
    /// How many candidates there were at the last refresh.
    candidates: usize,
    /// At the last refresh the candidates were every frontier cell and the
    /// strategy does not read the list: `frontiers` was not brought up to
    /// date (its journal still holds every change since).
    frontiers_elided: bool,
    /// Where the pilot stands in a round's or a turn's schedule.
    phase: schedule::PhaseState,
    /// `schedule: turns`: it stood still this round only because robots
    /// blocked every way to its target, which it keeps.
    stood_behind_robots: bool,
    /// How many cells given up the list already leaves out.
    listed_abandoned: usize,
    /// A buffer for updating `frontiers`.
    scratch_cells: Vec<Cell>,
    /// Frontiers given up on because robots kept blocking the way (sorted).
    abandoned: Vec<Cell>,
    /// No frontier left: nothing to do until news arrives.
    done: bool,
    redecide_timer: bool,
    /// Strategy messages waiting for the next broadcast.
    strategy_out: Vec<StrategyMessage>,
    /// Tick of the strategy wakeup asked for, if any.
    strategy_timer: Option<Tick>,

    // Following the plan (orders.rs).
    legs: VecDeque<Leg>,
    pending: Option<Pending>,
    stopping: bool,
    waiting: bool,
    wait_epoch: u64,
    move_origin: Option<Cell>,
    /// Numbers the orders, so that a late deadline timer is recognised.
    order_epoch: u64,
    /// An answer was lost: waiting for the body to say where it is.
    requery: bool,

    // Traffic (traffic.rs).
    blocked: Option<Blocked>,
    /// The cell a robot blocked us at, planned around until `avoid_until`.
    blocked_avoid: Vec<Cell>,
    /// The cell to name in the next broadcast as "you are in my way".
    blocked_flag: Option<Cell>,
    avoid_until: Tick,
    yield_request: Option<YieldRequest>,
    after_yield: bool,
    stuck_rounds: u32,

    // Broadcasting (broadcast.rs).
    seq: u32,
    broadcast_timer: bool,
    last_broadcast: Option<Tick>,
    sent_pose: Option<Cell>,
    sent_intention: Option<Cell>,
    /// The protocol's heartbeat asks for a broadcast even without news.
    force_broadcast: bool,

    // Isolation (isolation.rs).
    /// The last tick a message arrived (or the start).
    last_heard: Tick,
    /// Silent ticks that trigger the next return (grows by the backoff).
    isolation_after: Tick,
    isolation_timer: bool,
    /// Heading back to this cell, where a peer was last heard of.
    rejoining: Option<Cell>,
}

impl Explorer {
    /// A controller for robot `id` on a map of `map`'s size (all unknown).
    pub fn new(
        id: RobotId,
        map: LocalMap,
        strategy: Box<dyn Strategy>,
        protocol: Box<dyn Protocol>,
        model: CostModel,
        rng: ChaCha8Rng,
        cfg: PilotConfig,
    ) -> Self {
        let half = cfg.body.half();
        Explorer {
            id,
            cfg,
            cspace: (half > 0).then(|| cspace::CSpace::new(&map, half)),
            map,
            strategy,
            protocol,
            costs: every_step_oracle(CostOracle::new(model), &cfg),
            rng,
            pose: None,
            peers: Vec::new(),
            target: None,
            left_target: None,
            legs: VecDeque::new(),
            pending: None,
            stopping: false,
            waiting: false,
            wait_epoch: 0,
            redecide_timer: false,
            done: false,
            blocked: None,
            blocked_avoid: Vec::new(),
            blocked_flag: None,
            avoid_until: 0,
            yield_request: None,
            after_yield: false,
            move_origin: None,
            abandoned: Vec::new(),
            stuck_rounds: 0,
            seq: 0,
            broadcast_timer: false,
            last_broadcast: None,
            sent_pose: None,
            sent_intention: None,
            frontiers: Vec::new(),
            candidates: 0,
            frontiers_elided: false,
            phase: schedule::PhaseState::default(),
            stood_behind_robots: false,
            listed_abandoned: 0,
            scratch_cells: Vec::new(),
            strategy_out: Vec::new(),
            strategy_timer: None,
            force_broadcast: false,
            order_epoch: 0,
            requery: false,
            last_heard: 0,
            isolation_after: cfg.isolation.ticks,
            isolation_timer: false,
            rejoining: None,
            counters: PilotCounters::default(),
        }
    }

    /// Brings a wide body's configuration space up to date after its own
    /// map changed (a no-op for a one-cell body).
    fn sync_cspace(&mut self) {
        if let Some(c) = &mut self.cspace {
            c.sync(&self.map);
        }
    }

    /// Draws the cost oracle's field buffers from `pool`, shared with the
    /// other robots of the run (see [`FieldPool`]); decisions are the same
    /// with or without.
    pub fn with_field_pool(mut self, pool: FieldPool) -> Self {
        self.costs = every_step_oracle(CostOracle::with_pool(self.costs.model(), pool), &self.cfg);
        self
    }

    /// Where the controller believes its robot is.
    pub fn pose(&self) -> Option<Pose> {
        self.pose
    }

    /// The target it is heading for, if any.
    pub fn target(&self) -> Option<Cell> {
        self.target
    }

    /// What it believes of the others, by id.
    pub fn peers(&self) -> &[PeerBelief] {
        &self.peers
    }
}

impl Controller for Explorer {
    fn handle(&mut self, now: Tick, input: Input<'_>, out: &mut Outbox) {
        match input {
            Input::Start => self.send(Order::Init, out),
            Input::Ack(a) => self.on_ack(now, a, out),
            Input::Observation(o) => self.on_observation(now, o, out),
            Input::Message(m) => self.on_message(now, m, out),
            Input::Timer(t) => self.on_timer(now, t, out),
            Input::Phase(p) => self.on_phase(now, p, out),
        }
        // The decision is over: lend the field buffers back to the swarm,
        // and let the map forget the change log its protocol is done with.
        self.costs.release();
        if let Some(m) = self.protocol.needs_log_from(&self.map) {
            self.map.forget_before(m);
        }
    }

    fn is_done(&self) -> bool {
        self.done
            && self.pending.is_none()
            && !self.stopping
            && self.legs.is_empty()
            && !self.waiting
    }

    fn map(&self) -> &LocalMap {
        &self.map
    }

    fn into_map(self: Box<Self>) -> LocalMap {
        self.map
    }

    fn counters(&self) -> PilotCounters {
        self.counters
    }

    /// Its map, strategy, protocol and oracle are its own; the field pool
    /// it shares with the run's other explorers changes only the time an
    /// answer takes. (A strategy or protocol that shared state with
    /// another robot's would break the model, not the determinism: the
    /// order the engine hands receptions over is fixed either way.)
    fn answers_alone(&self) -> bool {
        true
    }
}

impl std::fmt::Debug for Explorer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Explorer")
            .field("id", &self.id)
            .field("pose", &self.pose)
            .field("target", &self.target)
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

/// The map a robot plans on: its configuration space for a wide body, its
/// own map otherwise. A function of the two fields (not of `self`), so that
/// a caller may hold the cost oracle mutably at the same time.
fn planning<'a>(cspace: &'a Option<cspace::CSpace>, map: &'a LocalMap) -> &'a LocalMap {
    match cspace {
        Some(c) => c.map(),
        None => map,
    }
}

/// [`planning`], mutably (the frontier list is kept from its journal).
fn planning_mut<'a>(
    cspace: &'a mut Option<cspace::CSpace>,
    map: &'a mut LocalMap,
) -> &'a mut LocalMap {
    match cspace {
        Some(c) => c.map_mut(),
        None => map,
    }
}

/// A pilot that re-decides at every step, or every few ticks, keeps its
/// nearest searches for the steps that follow (exact; `cost/keep.rs`).
/// Re-deciding only when the target is gone, it would keep for nothing.
fn every_step_oracle(mut costs: CostOracle, cfg: &PilotConfig) -> CostOracle {
    costs.keep_nearest(matches!(
        cfg.redecide,
        Redecide::EveryStep | Redecide::Every(_)
    ));
    costs
}
