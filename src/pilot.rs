//! Per-robot controllers (the study's PIL): the [`Controller`] trait the
//! engine drives, and [`Explorer`], the frontier explorer built on a
//! [`Strategy`], a [`Protocol`] and a [`CostOracle`].
//!
//! A controller is a state machine driven from outside: the engine hands it
//! one [`Input`] at a time (an acknowledgement of its body, an observation,
//! a received message, a timer) and it answers through an [`Outbox`]
//! (orders, broadcasts, timers, notes for the trace). It holds no reference
//! to the world or to other controllers, so it can only know what its body
//! and the radio told it. It may not read the true world.

use crate::body::{Ack, Observation, Order, StopReason};
use crate::cost::{Cost, CostModel, CostOracle, Leg, condense};
use crate::geom::{Cell, Pose};
use crate::map::{CellState, LocalMap};
use crate::net::{Message, Protocol, RobotId, StrategyMessage};
use crate::strategy::{DecisionContext, PeerBelief, Strategy, Targets};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Virtual time, in ticks.
pub type Tick = u64;

/// One thing that happened to a controller.
#[derive(Clone, Copy, Debug)]
pub enum Input<'a> {
    /// The run begins.
    Start,
    /// The body acknowledged an order.
    Ack(&'a Ack),
    /// The body's sensor reported.
    Observation(&'a Observation),
    /// A broadcast from another robot arrived.
    Message(&'a Message),
    /// A timer the controller asked for fired, with the token it gave.
    Timer(u64),
}

/// A note for the trace: why the controller did what it did.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Note {
    /// A strategy call: the target chosen (none if no frontier is reachable),
    /// the robot's own cost to it, how many candidates there were and what
    /// prompted the decision.
    Decision {
        target: Option<Cell>,
        cost: Option<Cost>,
        candidates: usize,
        cause: String,
    },
    /// The robot steps aside for `for_robot`, who is blocked by it.
    Yield { for_robot: RobotId, to: Cell },
    /// The robot failed (a scenario fault): it does nothing from now on.
    Crashed,
    /// An order went unanswered past its deadline: the pilot asks its body
    /// where it is (`init`) and starts again from the answer.
    Requery,
    /// Nobody heard for `silent_ticks`: the robot heads for `toward`, where
    /// it last heard of robot `peer` (the nearest of those it knows).
    Isolated {
        peer: RobotId,
        toward: Cell,
        silent_ticks: Tick,
    },
    /// The isolation is over: the robot heard someone (`heard`), or reached
    /// the place it headed for and found nobody there. It explores again,
    /// and waits `next_after` silent ticks before the next return.
    Rejoined { heard: bool, next_after: Tick },
}

/// What a controller asks for in answer to one input.
#[derive(Debug, Default)]
pub struct Outbox {
    pub orders: Vec<Order>,
    pub broadcasts: Vec<Message>,
    /// (delay in ticks, token): the engine hands the token back as
    /// [`Input::Timer`] after the delay.
    pub timers: Vec<(Tick, u64)>,
    pub notes: Vec<Note>,
}

impl Outbox {
    pub fn clear(&mut self) {
        self.orders.clear();
        self.broadcasts.clear();
        self.timers.clear();
        self.notes.clear();
    }
}

/// Counters a controller keeps about itself, for the outcome.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PilotCounters {
    pub decisions: u64,
    pub target_changes: u64,
    pub messages_received: u64,
    pub yields: u64,
    /// Messages with map cells that taught this robot nothing.
    pub duplicates: u64,
    /// Times an answer did not come in time and the body was asked again.
    pub requeries: u64,
}

/// A robot controller. The engine owns one per robot.
pub trait Controller: Send {
    fn handle(&mut self, now: Tick, input: Input<'_>, out: &mut Outbox);
    /// True when the controller has nothing left to do (it may wake up again
    /// if a message teaches it something).
    fn is_done(&self) -> bool;
    /// The controller's map, read by the engine for measurements only.
    fn map(&self) -> &LocalMap;
    fn counters(&self) -> PilotCounters;
}

/// When a robot runs its strategy again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Redecide {
    /// Only on reaching the target (or failing to).
    OnArrival,
    /// Also as soon as the target stops being a frontier (the default).
    #[default]
    TargetGone,
    /// Also every k ticks.
    Every(u64),
    /// Also after every cell step.
    EveryStep,
}

/// Tunables of an [`Explorer`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PilotConfig {
    pub redecide: Redecide,
    /// What strategies see as candidates: frontier cells or segments.
    pub targets: Targets,
    /// The robot's own sensor radius, which strategies may use (information
    /// gain).
    pub sensor_radius: f64,
    /// Minimum ticks between two broadcasts (the scenario's `comm.period`).
    pub broadcast_period: Tick,
    /// Ticks to wait after being blocked by a robot before trying again; a
    /// random extra of up to as much again is drawn from the robot's stream
    /// so that two robots do not retry in lockstep.
    pub blocked_wait: Tick,
    /// Retries against the same robot before planning around it.
    pub blocked_retries: u32,
    /// How long a cell where a robot blocked us stays out of our plans.
    pub avoid_ticks: Tick,
    /// A peer heard within this many ticks is assumed to still stand where
    /// it said (used when choosing where to step aside).
    pub peer_fresh_ticks: Tick,
    /// The body's nominal timing, to know how long an order should take.
    pub body: crate::world::BodyTiming,
    /// Ticks beyond an order's expected duration before the pilot stops
    /// waiting for its answer.
    pub ack_timeout: Tick,
    /// Heading back to the others when cut off (off by default).
    pub isolation: Isolation,
}

/// What an exploring robot does when it has heard nobody for a while (the
/// study's section 10): after `ticks` silent ticks it heads for the last
/// known position of the nearest robot it has heard of (nearest by path on
/// its own map), and explores again as soon as it hears anyone, or when it
/// gets there and finds nobody.
///
/// Hysteresis: each return multiplies the silence that triggers the next
/// one by `backoff`, so that a robot working at the edge of the radio range
/// (out of range a few steps, back in range a few steps) cannot flip
/// between exploring and returning more than a logarithmic number of times
/// in a run. A robot with no frontier left (done) stays where it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Isolation {
    /// Silent ticks before a robot heads back (0: never).
    pub ticks: Tick,
    /// Factor applied to `ticks` after each return (1: no hysteresis).
    pub backoff: u32,
}

impl Default for Isolation {
    fn default() -> Self {
        Isolation {
            ticks: 0,
            backoff: 2,
        }
    }
}

impl Default for PilotConfig {
    fn default() -> Self {
        PilotConfig {
            redecide: Redecide::TargetGone,
            targets: Targets::Cells,
            sensor_radius: 2.0,
            broadcast_period: 1,
            blocked_wait: 2,
            blocked_retries: 3,
            avoid_ticks: 20,
            peer_fresh_ticks: 5,
            body: crate::world::BodyTiming::default(),
            ack_timeout: 10,
            isolation: Isolation::default(),
        }
    }
}

const TIMER_BROADCAST: u64 = 0;
const TIMER_WAIT: u64 = 1;
const TIMER_REDECIDE: u64 = 2;
const TIMER_STRATEGY: u64 = 3;
const TIMER_HEARTBEAT: u64 = 4;
const TIMER_ACK: u64 = 5;
const TIMER_REQUERY: u64 = 6;
const TIMER_ISOLATION: u64 = 7;

fn token(kind: u64, epoch: u64) -> u64 {
    kind | (epoch << 3)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pending {
    Init,
    Turn,
    Move,
}

#[derive(Clone, Copy, Debug)]
struct Blocked {
    cell: Cell,
    retries: u32,
}

#[derive(Clone, Copy, Debug)]
struct YieldRequest {
    from: RobotId,
    at: Cell,
    target: Option<Cell>,
}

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
    id: RobotId,
    cfg: PilotConfig,
    map: LocalMap,
    strategy: Box<dyn Strategy>,
    protocol: Box<dyn Protocol>,
    costs: CostOracle,
    rng: ChaCha8Rng,
    pose: Option<Pose>,
    peers: Vec<PeerBelief>,
    target: Option<Cell>,
    legs: VecDeque<Leg>,
    pending: Option<Pending>,
    stopping: bool,
    waiting: bool,
    wait_epoch: u64,
    redecide_timer: bool,
    done: bool,
    blocked: Option<Blocked>,
    blocked_flag: Option<Cell>,
    avoid_until: Tick,
    yield_request: Option<YieldRequest>,
    after_yield: bool,
    move_origin: Option<Cell>,
    /// Frontiers given up on because robots kept blocking the way (sorted).
    abandoned: Vec<Cell>,
    stuck_rounds: u32,
    seq: u32,
    broadcast_timer: bool,
    last_broadcast: Option<Tick>,
    sent_pose: Option<Cell>,
    sent_intention: Option<Cell>,
    frontiers: Vec<Cell>,
    /// Strategy messages waiting for the next broadcast.
    strategy_out: Vec<StrategyMessage>,
    /// Tick of the strategy wakeup asked for, if any.
    strategy_timer: Option<Tick>,
    /// The protocol's heartbeat asks for a broadcast even without news.
    force_broadcast: bool,
    /// Numbers the orders, so that a late deadline timer is recognised.
    order_epoch: u64,
    /// An answer was lost: waiting for the body to say where it is.
    requery: bool,
    /// The last tick a message arrived (or the start).
    last_heard: Tick,
    /// Silent ticks that trigger the next return (grows by the backoff).
    isolation_after: Tick,
    isolation_timer: bool,
    /// Heading back to this cell, where a peer was last heard of.
    rejoining: Option<Cell>,
    counters: PilotCounters,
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
        Explorer {
            id,
            cfg,
            map,
            strategy,
            protocol,
            costs: CostOracle::new(model),
            rng,
            pose: None,
            peers: Vec::new(),
            target: None,
            legs: VecDeque::new(),
            pending: None,
            stopping: false,
            waiting: false,
            wait_epoch: 0,
            redecide_timer: false,
            done: false,
            blocked: None,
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

    /// True while the robot is heading back to the others.
    pub fn is_rejoining(&self) -> bool {
        self.rejoining.is_some()
    }

    /// Keeps one isolation timer pending while the robot explores, for the
    /// tick at which its silence would trigger a return.
    fn ensure_isolation_timer(&mut self, now: Tick, out: &mut Outbox) {
        if self.isolation_after == 0 || self.isolation_timer || self.done {
            return;
        }
        let due = self.last_heard.saturating_add(self.isolation_after);
        self.isolation_timer = true;
        out.timers
            .push((due.saturating_sub(now).max(1), token(TIMER_ISOLATION, 0)));
    }

    fn on_isolation_timer(&mut self, now: Tick, out: &mut Outbox) {
        self.isolation_timer = false;
        if self.done || self.rejoining.is_some() {
            return;
        }
        if now < self.last_heard.saturating_add(self.isolation_after) {
            self.ensure_isolation_timer(now, out); // heard someone since
            return;
        }
        if self.pending == Some(Pending::Move) {
            if !self.stopping {
                self.send(Order::Stop, out); // decided again once stopped
            }
        } else if self.pending.is_none() && !self.stopping && !self.waiting {
            self.legs.clear();
            self.act(now, "isolated", out);
        }
    }

    /// Ends a return: the next one needs `backoff` times more silence.
    fn end_isolation(&mut self, now: Tick, heard: bool, out: &mut Outbox) {
        self.rejoining = None;
        self.last_heard = now;
        let iso = self.cfg.isolation;
        self.isolation_after = self
            .isolation_after
            .saturating_mul(iso.backoff.max(1) as Tick);
        out.notes.push(Note::Rejoined {
            heard,
            next_after: self.isolation_after,
        });
        self.ensure_isolation_timer(now, out);
    }

    /// Plans the way back to the others if the robot has been cut off long
    /// enough. Returns true if it is heading back (legs planned).
    fn rejoin_plan(&mut self, now: Tick, here: Cell, out: &mut Outbox) -> bool {
        if self.isolation_after == 0 {
            return false;
        }
        let goal = match self.rejoining {
            Some(g) if g == here => {
                self.end_isolation(now, false, out);
                return false;
            }
            Some(g) => g,
            None => {
                if now < self.last_heard.saturating_add(self.isolation_after)
                    || self.frontiers.is_empty()
                {
                    return false;
                }
                let field = self.costs.field(&self.map, here);
                let Some((peer, cell)) = self
                    .peers
                    .iter()
                    .filter(|p| p.cell != here && field.cost(p.cell) != crate::cost::UNREACHABLE)
                    .min_by_key(|p| (field.cost(p.cell), p.id))
                    .map(|p| (p.id, p.cell))
                else {
                    return false;
                };
                out.notes.push(Note::Isolated {
                    peer,
                    toward: cell,
                    silent_ticks: now - self.last_heard,
                });
                self.rejoining = Some(cell);
                cell
            }
        };
        match self.costs.path(&self.map, here, goal) {
            Some(path) => {
                self.legs.extend(condense(&path).unwrap_or_default());
                !self.legs.is_empty()
            }
            None => {
                self.end_isolation(now, false, out);
                false
            }
        }
    }

    /// Where the controller believes its robot is.
    pub fn pose(&self) -> Option<Pose> {
        self.pose
    }

    pub fn target(&self) -> Option<Cell> {
        self.target
    }

    pub fn peers(&self) -> &[PeerBelief] {
        &self.peers
    }

    fn send(&mut self, order: Order, out: &mut Outbox) {
        // A body that never answers must not block the pilot (the study's
        // deadlock): every order gets a deadline, after which the pilot asks
        // its body where it stands.
        let b = self.cfg.body;
        let expected = match &order {
            Order::Init | Order::Stop => b.move_ticks.max(b.diagonal()),
            Order::Turn { .. } => 2 * b.turn_ticks,
            Order::Move { cells } => *cells as u64 * b.move_ticks.max(b.diagonal()),
            Order::Join { legs, .. } => {
                legs.iter().map(|l| l.cells as u64).sum::<u64>() * b.move_ticks.max(b.diagonal())
                    + 2 * b.turn_ticks * legs.len() as u64
            }
        };
        self.order_epoch += 1;
        out.timers.push((
            expected + self.cfg.ack_timeout,
            token(TIMER_ACK, self.order_epoch),
        ));
        self.pending = match order {
            Order::Init => Some(Pending::Init),
            Order::Turn { .. } => Some(Pending::Turn),
            Order::Move { .. } | Order::Join { .. } => {
                self.move_origin = self.pose.map(|p| p.cell);
                Some(Pending::Move)
            }
            Order::Stop => {
                self.stopping = true;
                self.pending
            }
        };
        out.orders.push(order);
    }

    fn wait(&mut self, ticks: Tick, out: &mut Outbox) {
        self.wait_epoch += 1;
        self.waiting = true;
        out.timers
            .push((ticks.max(1), token(TIMER_WAIT, self.wait_epoch)));
    }

    fn blocked_delay(&mut self) -> Tick {
        let w = self.cfg.blocked_wait;
        w + self.rng.random_range(0..=w)
    }

    /// The controller is idle (no order pending): do the next thing.
    fn act(&mut self, now: Tick, cause: &str, out: &mut Outbox) {
        if self.pending.is_some() || self.stopping || self.pose.is_none() {
            return;
        }
        if let Some(req) = self.yield_request.take()
            && self.try_yield(now, req, out)
        {
            return;
        }
        if self.waiting {
            return;
        }
        if self.legs.is_empty() {
            self.decide(now, cause, out);
        }
        self.issue_next(out);
    }

    fn issue_next(&mut self, out: &mut Outbox) {
        let (Some(pose), Some(leg)) = (self.pose, self.legs.front().copied()) else {
            return;
        };
        if leg.heading != pose.heading {
            self.send(
                Order::Turn {
                    heading: leg.heading,
                },
                out,
            );
        } else {
            self.send(Order::Move { cells: leg.cells }, out);
        }
    }

    /// Runs the strategy and plans a path to its choice.
    fn decide(&mut self, now: Tick, cause: &str, out: &mut Outbox) {
        let Some(pose) = self.pose else { return };
        if now >= self.avoid_until && !self.costs.avoided().is_empty() {
            self.costs.set_avoid(Vec::new());
        }
        self.refresh_candidates(pose.cell);
        self.legs.clear();
        if self.rejoin_plan(now, pose.cell, out) {
            // Heading back: no target, so that the strategies of the others
            // do not count this robot on a frontier.
            self.target = None;
            self.done = false;
            self.maybe_broadcast(now, out);
            return;
        }
        let decision = self.with_strategy(now, pose.cell, |strategy, ctx| strategy.decide(ctx));
        self.schedule_strategy_wakeup(now, out);
        self.counters.decisions += 1;
        let new_target = decision.map(|d| d.target);
        if new_target != self.target {
            self.counters.target_changes += 1;
        }
        out.notes.push(Note::Decision {
            target: new_target,
            cost: decision.map(|d| d.cost),
            candidates: self.frontiers.len(),
            cause: cause.to_string(),
        });
        self.target = new_target;
        self.legs.clear();
        match new_target {
            None => {
                if self.costs.avoided().is_empty() {
                    self.done = true;
                } else if self.stuck_rounds >= self.cfg.blocked_retries.max(1) {
                    // Every frontier left lies behind robots that did not
                    // make way, round after round (e.g. robots parked in a
                    // dead end): give those frontiers up so the run ends.
                    self.stuck_rounds = 0;
                    self.abandoned.extend_from_slice(&self.frontiers);
                    self.abandoned.sort();
                    self.abandoned.dedup();
                    self.done = true;
                } else {
                    // Frontiers may lie behind a robot we are avoiding: look
                    // again once the avoidance has lapsed.
                    self.stuck_rounds += 1;
                    let w = self.avoid_until.saturating_sub(now).max(1);
                    self.wait(w, out);
                }
            }
            Some(t) if t == pose.cell => {
                // Standing on a frontier the sensor did not clear (a bump
                // sensor): probe an unknown neighbour by stepping into it.
                let dims = self.map.dims();
                if let Some((h, _)) = dims
                    .neighbours4(t)
                    .find(|&(_, n)| self.map.get(n) == CellState::Unknown)
                {
                    self.legs.push_back(Leg {
                        heading: h,
                        cells: 1,
                    });
                }
                self.done = false;
            }
            Some(t) => {
                if let Some(path) = self.costs.path(&self.map, pose.cell, t) {
                    self.legs.extend(condense(&path).unwrap_or_default());
                }
                self.done = false;
            }
        }
        self.ensure_redecide_timer(out);
        self.ensure_isolation_timer(now, out);
        self.maybe_broadcast(now, out);
    }

    /// Calls the strategy with this robot's view: the only place a
    /// [`DecisionContext`] is built, so every strategy call sees the same
    /// things.
    fn with_strategy<R>(
        &mut self,
        now: Tick,
        here: Cell,
        f: impl FnOnce(&mut dyn Strategy, &mut DecisionContext<'_>) -> R,
    ) -> R {
        let mut ctx = DecisionContext {
            me: self.id,
            tick: now,
            position: here,
            map: &self.map,
            frontiers: &self.frontiers,
            peers: &self.peers,
            costs: &mut self.costs,
            rng: &mut self.rng,
            current_target: self.target,
            sensor_radius: self.cfg.sensor_radius,
            outbox: &mut self.strategy_out,
        };
        f(self.strategy.as_mut(), &mut ctx)
    }

    /// The candidate targets strategies see: frontier cells (minus those
    /// given up), or one cell per segment, the one nearest this robot.
    fn refresh_candidates(&mut self, here: Cell) {
        self.frontiers.clear();
        match self.cfg.targets {
            Targets::Cells => self.map.frontier_cells_into(&mut self.frontiers),
            Targets::Segments => {
                let segments = self.map.frontier_segments();
                let field = self.costs.field(&self.map, here);
                for seg in segments {
                    let best = seg.cells.iter().min_by_key(|c| (field.cost(**c), c.y, c.x));
                    self.frontiers.extend(best);
                }
                self.frontiers.sort_by_key(|c| (c.y, c.x));
            }
        }
        if !self.abandoned.is_empty() {
            let abandoned = &self.abandoned;
            self.frontiers
                .retain(|f| abandoned.binary_search(f).is_err());
        }
    }

    /// Asks for a timer at the strategy's next wakeup, if it is earlier
    /// than the one already asked for.
    fn schedule_strategy_wakeup(&mut self, now: Tick, out: &mut Outbox) {
        if let Some(t) = self.strategy.next_wakeup()
            && self.strategy_timer.is_none_or(|p| t < p || p <= now)
        {
            let t = t.max(now + 1);
            self.strategy_timer = Some(t);
            out.timers.push((t - now, token(TIMER_STRATEGY, t)));
        }
    }

    /// Hands the strategy messages of a broadcast to the strategy.
    fn strategy_messages(&mut self, now: Tick, msg: &Message, out: &mut Outbox) -> bool {
        let Some(pose) = self.pose else { return false };
        if msg.strategy.is_empty() {
            return false;
        }
        self.refresh_candidates(pose.cell);
        let mut changed = false;
        for sm in &msg.strategy {
            changed |= self.with_strategy(now, pose.cell, |strategy, ctx| {
                strategy.on_message(ctx, msg.from, sm)
            });
        }
        self.schedule_strategy_wakeup(now, out);
        self.maybe_broadcast(now, out);
        changed
    }

    fn ensure_redecide_timer(&mut self, out: &mut Outbox) {
        if let Redecide::Every(k) = self.cfg.redecide
            && !self.redecide_timer
            && !self.done
        {
            self.redecide_timer = true;
            out.timers.push((k.max(1), token(TIMER_REDECIDE, 0)));
        }
    }

    /// During a move: would the strategy now pick another target? If so,
    /// stop the body; the decision is taken again once it has stopped.
    fn reconsider_while_moving(&mut self, now: Tick, every_step: bool, out: &mut Outbox) {
        if self.pending != Some(Pending::Move) || self.stopping || self.rejoining.is_some() {
            return;
        }
        let gone = self.target.is_some_and(|t| !self.map.is_frontier(t));
        let change = if gone {
            true
        } else if every_step {
            let before = self.target;
            let legs = std::mem::take(&mut self.legs);
            self.decide(now, "reconsider", out);
            let changed = self.target != before;
            if !changed {
                self.legs = legs;
            }
            changed
        } else {
            false
        };
        if change {
            self.send(Order::Stop, out);
        }
    }

    fn on_ack(&mut self, now: Tick, ack: &Ack, out: &mut Outbox) {
        if self.requery && !matches!(ack, Ack::Init { .. } | Ack::Refused) {
            return; // a late answer to the order given up on: the Init answer will tell
        }
        // An answer lifts the deadline, unless a Stop is still to be
        // answered (the interrupted order's answer comes first).
        if !self.stopping || matches!(ack, Ack::Stopped) {
            self.order_epoch += 1;
        }
        match *ack {
            Ack::Init { pose } if self.requery => {
                self.requery = false;
                self.pose = Some(pose);
                self.pending = None;
                self.move_origin = None;
                self.legs.clear();
                self.act(now, "requeried", out);
            }
            Ack::Init { pose } => {
                self.pose = Some(pose);
                self.pending = None;
                if let Some(h) = self.protocol.heartbeat() {
                    out.timers.push((h.max(1), token(TIMER_HEARTBEAT, 0)));
                }
                self.act(now, "start", out);
            }
            Ack::Turned { heading } => {
                if let Some(p) = &mut self.pose {
                    p.heading = heading;
                }
                self.pending = None;
                self.act(now, "turned", out);
            }
            Ack::Moved { asked, done, stop } => {
                self.pending = None;
                if let (Some(p), Some(origin)) = (&mut self.pose, self.move_origin.take()) {
                    // Dead reckoning from the acknowledgement: `done` cells
                    // along the heading from where the move began.
                    p.cell = origin;
                    for _ in 0..done {
                        if let Some(n) = p.cell.step(p.heading, self.map.dims()) {
                            p.cell = n;
                        }
                    }
                }
                if done > 0 {
                    self.stuck_rounds = 0;
                }
                if std::mem::take(&mut self.after_yield) && stop == StopReason::Done {
                    // Give the robot we made way for time to pass.
                    self.legs.clear();
                    let d = self.blocked_delay();
                    self.wait(d, out);
                    return;
                }
                match stop {
                    StopReason::Done => {
                        self.blocked = None;
                        if let Some(l) = self.legs.front_mut() {
                            l.cells = l.cells.saturating_sub(asked);
                            if l.cells == 0 {
                                self.legs.pop_front();
                            }
                        }
                        self.act(now, "arrived", out);
                    }
                    StopReason::Obstacle => {
                        self.legs.clear();
                        self.act(now, "bumped", out);
                    }
                    StopReason::Robot => self.on_blocked_by_robot(now, out),
                    StopReason::Interrupted => self.legs.clear(),
                }
            }
            Ack::Joined { at, .. } => {
                if let Some(p) = &mut self.pose {
                    p.cell = at;
                }
                self.pending = None;
                self.legs.clear();
                self.act(now, "joined", out);
            }
            Ack::Stopped => {
                // The body is idle now, whatever became of the answer to the
                // interrupted order (observations told us where we are).
                self.stopping = false;
                self.pending = None;
                self.move_origin = None;
                self.legs.clear();
                self.act(now, "target changed", out);
            }
            Ack::Refused if self.requery => {
                // Still busy with the order whose answer was lost: ask again.
                self.pending = None;
                self.requery_soon(out);
            }
            Ack::Refused => {
                self.pending = None;
                self.legs.clear();
                let d = self.blocked_delay();
                self.wait(d, out);
            }
        }
    }

    fn requery_soon(&mut self, out: &mut Outbox) {
        self.wait_epoch += 1;
        out.timers.push((
            self.cfg.blocked_wait.max(1),
            token(TIMER_REQUERY, self.wait_epoch),
        ));
    }

    /// No answer in time: ask the body where it is, and start again from
    /// its answer.
    fn on_ack_timeout(&mut self, now: Tick, out: &mut Outbox) {
        let _ = now;
        if self.pending.is_none() && !self.stopping {
            return;
        }
        self.counters.requeries += 1;
        out.notes.push(Note::Requery);
        self.requery = true;
        self.stopping = false;
        self.legs.clear();
        self.send(Order::Init, out);
    }

    fn on_blocked_by_robot(&mut self, now: Tick, out: &mut Outbox) {
        let Some(pose) = self.pose else { return };
        self.legs.clear();
        let Some(ahead) = pose.cell.step(pose.heading, self.map.dims()) else {
            return;
        };
        let retries = match self.blocked {
            Some(b) if b.cell == ahead => b.retries + 1,
            _ => 1,
        };
        self.blocked = Some(Blocked {
            cell: ahead,
            retries,
        });
        self.blocked_flag = Some(ahead);
        self.maybe_broadcast(now, out);
        if retries > self.cfg.blocked_retries {
            self.blocked = None;
            self.stuck_rounds += 1;
            if self.stuck_rounds >= self.cfg.blocked_retries.max(1)
                && let Some(t) = self.target
            {
                // Planned around robots round after round without moving a
                // cell: this target is out of reach for now, give it up.
                self.stuck_rounds = 0;
                if let Err(k) = self.abandoned.binary_search(&t) {
                    self.abandoned.insert(k, t);
                }
            }
            self.costs.set_avoid(vec![ahead]);
            self.avoid_until = now + self.cfg.avoid_ticks;
            self.act(now, "blocked: plan around", out);
        } else {
            let d = self.blocked_delay();
            self.wait(d, out);
        }
    }

    /// Steps aside for a robot that found this one in its way. Returns true
    /// if an order was sent.
    fn try_yield(&mut self, now: Tick, req: YieldRequest, out: &mut Outbox) -> bool {
        let Some(pose) = self.pose else { return false };
        if req.at.manhattan(pose.cell) != 1 {
            return false; // it has moved on, or so have we
        }
        if let Some(b) = self.blocked
            && b.cell == req.at
            && self.id < req.from
        {
            return false; // head-on: the smaller id keeps the way
        }
        let on_their_path: Vec<Cell> = match req.target {
            Some(t) => self.costs.path(&self.map, req.at, t).unwrap_or_default(),
            None => Vec::new(),
        };
        let dims = self.map.dims();
        let fresh = |p: &PeerBelief| now.saturating_sub(p.heard_at) <= self.cfg.peer_fresh_ticks;
        let best = dims
            .neighbours4(pose.cell)
            .filter(|&(_, n)| n != req.at && self.map.get(n) == CellState::Free)
            .filter(|&(_, n)| !self.peers.iter().any(|p| p.cell == n && fresh(p)))
            .min_by_key(|&(h, n)| {
                (
                    on_their_path.contains(&n),
                    std::cmp::Reverse(n.dist2(req.at)),
                    h,
                )
            });
        let Some((h, to)) = best else { return false };
        self.counters.yields += 1;
        out.notes.push(Note::Yield {
            for_robot: req.from,
            to,
        });
        self.legs.clear();
        self.legs.push_back(Leg {
            heading: h,
            cells: 1,
        });
        self.waiting = false;
        self.wait_epoch += 1; // forget any wait in progress
        self.after_yield = true;
        self.issue_next(out);
        true
    }

    fn on_observation(&mut self, now: Tick, obs: &Observation, out: &mut Outbox) {
        if let Some(p) = &mut self.pose {
            p.cell = obs.pose.cell;
        }
        let mut learnt = false;
        for &(c, s) in &obs.cells {
            learnt |= self.map.observe(c, s);
        }
        self.maybe_broadcast(now, out);
        if learnt || self.cfg.redecide == Redecide::EveryStep {
            let every = self.cfg.redecide == Redecide::EveryStep;
            if self.cfg.redecide != Redecide::OnArrival {
                self.reconsider_while_moving(now, every, out);
            }
        }
    }

    fn on_message(&mut self, now: Tick, msg: &Message, out: &mut Outbox) {
        self.counters.messages_received += 1;
        let learnt = self.protocol.incoming(msg, &mut self.map, now);
        if learnt == 0 && msg.payload.cells() > 0 {
            self.counters.duplicates += 1;
        }
        let belief = PeerBelief {
            id: msg.from,
            cell: msg.position,
            heard_at: now,
            intention: msg.intention,
        };
        match self.peers.binary_search_by_key(&msg.from, |p| p.id) {
            Ok(k) => self.peers[k] = belief,
            Err(k) => self.peers.insert(k, belief),
        }
        self.last_heard = now;
        if self.rejoining.is_some() {
            self.end_isolation(now, true, out);
            if self.pending == Some(Pending::Move) {
                if !self.stopping {
                    self.send(Order::Stop, out);
                }
            } else {
                self.legs.clear();
                self.act(now, "rejoined", out);
            }
        }
        if let (Some(b), Some(pose)) = (msg.blocked_by, self.pose)
            && b == pose.cell
        {
            self.yield_request = Some(YieldRequest {
                from: msg.from,
                at: msg.position,
                target: msg.intention,
            });
        }
        if self.protocol.wants_reply(now) {
            self.maybe_broadcast(now, out);
        }
        let strategy_changed = self.strategy_messages(now, msg, out);
        if (learnt > 0 || strategy_changed) && self.cfg.redecide != Redecide::OnArrival {
            self.reconsider_while_moving(now, strategy_changed, out);
        }
        if self.done && (learnt > 0 || strategy_changed) && self.map.frontier_count() > 0 {
            self.done = false;
            self.act(now, "news", out);
        } else if self.yield_request.is_some() {
            self.act(now, "asked to yield", out);
        }
    }

    fn on_timer(&mut self, now: Tick, tok: u64, out: &mut Outbox) {
        match tok & 0b111 {
            TIMER_BROADCAST => {
                self.broadcast_timer = false;
                self.maybe_broadcast(now, out);
            }
            TIMER_WAIT if tok >> 3 == self.wait_epoch && self.waiting => {
                self.waiting = false;
                self.act(now, "retry", out);
            }
            TIMER_REDECIDE => {
                self.redecide_timer = false;
                if self.pending == Some(Pending::Move) {
                    self.reconsider_while_moving(now, true, out);
                } else {
                    self.act(now, "periodic", out);
                }
                self.ensure_redecide_timer(out);
            }
            TIMER_ACK if tok >> 3 == self.order_epoch => self.on_ack_timeout(now, out),
            TIMER_ISOLATION => self.on_isolation_timer(now, out),
            TIMER_REQUERY if tok >> 3 == self.wait_epoch && self.requery => {
                self.send(Order::Init, out)
            }
            TIMER_HEARTBEAT => {
                self.force_broadcast = true;
                self.maybe_broadcast(now, out);
                if let Some(h) = self.protocol.heartbeat() {
                    out.timers.push((h.max(1), token(TIMER_HEARTBEAT, 0)));
                }
            }
            TIMER_STRATEGY if self.strategy_timer == Some(tok >> 3) => {
                self.strategy_timer = None;
                if self.pending == Some(Pending::Move) {
                    self.reconsider_while_moving(now, true, out);
                } else if self.pending.is_none() && !self.stopping && !self.waiting {
                    self.legs.clear();
                    self.act(now, "strategy timer", out);
                }
                self.schedule_strategy_wakeup(now, out);
            }
            _ => {}
        }
    }

    fn maybe_broadcast(&mut self, now: Tick, out: &mut Outbox) {
        let Some(pose) = self.pose else { return };
        let news = std::mem::take(&mut self.force_broadcast)
            || self.protocol.has_news(&self.map, now)
            || self.sent_pose != Some(pose.cell)
            || self.sent_intention != self.target
            || self.blocked_flag.is_some()
            || !self.strategy_out.is_empty();
        if !news {
            return;
        }
        if let Some(t) = self.last_broadcast
            && now < t + self.cfg.broadcast_period
        {
            if !self.broadcast_timer {
                self.broadcast_timer = true;
                out.timers.push((
                    t + self.cfg.broadcast_period - now,
                    token(TIMER_BROADCAST, 0),
                ));
            }
            return;
        }
        let msg = Message {
            from: self.id,
            seq: self.seq,
            position: pose.cell,
            intention: self.target,
            blocked_by: self.blocked_flag.take(),
            payload: self.protocol.outgoing(&self.map, now),
            strategy: std::mem::take(&mut self.strategy_out),
        };
        self.seq += 1;
        self.last_broadcast = Some(now);
        self.sent_pose = Some(pose.cell);
        self.sent_intention = self.target;
        out.broadcasts.push(msg);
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

    fn counters(&self) -> PilotCounters {
        self.counters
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Dims, Heading};
    use crate::net::{DeltaBroadcast, Payload};
    use crate::strategy::Nearest;
    use rand::SeedableRng;

    fn explorer(id: RobotId, dims: Dims) -> Explorer {
        Explorer::new(
            id,
            LocalMap::new(dims),
            Box::new(Nearest),
            Box::new(DeltaBroadcast::default()),
            CostModel::default(),
            ChaCha8Rng::seed_from_u64(1),
            PilotConfig::default(),
        )
    }

    fn free(cells: &[(u32, u32)]) -> Vec<(Cell, CellState)> {
        cells
            .iter()
            .map(|&(x, y)| (Cell::new(x, y), CellState::Free))
            .collect()
    }

    /// Starts a pilot at (0, 0) facing east on a 6x1 strip, having seen the
    /// first three cells.
    fn started(out: &mut Outbox) -> Explorer {
        let mut p = explorer(0, Dims::new(6, 1));
        p.handle(0, Input::Start, out);
        assert_eq!(out.orders, vec![Order::Init]);
        out.clear();
        let pose = Pose {
            cell: Cell::new(0, 0),
            heading: Heading::E,
        };
        let obs = Observation {
            pose,
            cells: free(&[(0, 0), (1, 0), (2, 0)]),
        };
        p.handle(0, Input::Observation(&obs), out);
        p.handle(0, Input::Ack(&Ack::Init { pose }), out);
        p
    }

    #[test]
    fn from_its_first_reading_it_heads_for_the_nearest_frontier() {
        let mut out = Outbox::default();
        let p = started(&mut out);
        assert_eq!(p.target(), Some(Cell::new(2, 0)));
        assert_eq!(out.orders, vec![Order::Move { cells: 2 }]);
        assert!(matches!(
            out.notes[0],
            Note::Decision {
                target: Some(_),
                cost: Some(2),
                ..
            }
        ));
        assert_eq!(out.broadcasts.len(), 1, "first news goes out at once");
        let Payload::Delta(d) = &out.broadcasts[0].payload else {
            panic!("delta payload")
        };
        assert_eq!(d.len(), 3);
    }

    #[test]
    fn blocked_by_a_robot_it_says_so_and_waits() {
        let mut out = Outbox::default();
        let mut p = started(&mut out);
        out.clear();
        let ack = Ack::Moved {
            asked: 2,
            done: 0,
            stop: StopReason::Robot,
        };
        p.handle(1, Input::Ack(&ack), &mut out);
        assert!(out.orders.is_empty(), "no order while waiting");
        assert_eq!(out.broadcasts.len(), 1);
        assert_eq!(out.broadcasts[0].blocked_by, Some(Cell::new(1, 0)));
        assert_eq!(out.timers.len(), 1);
        let (delay, tok) = out.timers[0];
        assert!((2..=4).contains(&delay), "{delay}");
        out.clear();
        p.handle(1 + delay, Input::Timer(tok), &mut out);
        assert_eq!(out.orders, vec![Order::Move { cells: 2 }], "tries again");
    }

    #[test]
    fn asked_to_make_way_it_steps_aside_and_keeps_its_target() {
        // Robot 1 stands at (1, 1) of a plus-shaped area; robot 0 at (1, 2)
        // is blocked by it on its way north.
        let dims = Dims::new(3, 3);
        let mut p = explorer(1, dims);
        let mut out = Outbox::default();
        p.handle(0, Input::Start, &mut out);
        let pose = Pose {
            cell: Cell::new(1, 1),
            heading: Heading::N,
        };
        let obs = Observation {
            pose,
            cells: free(&[(1, 0), (0, 1), (1, 1), (2, 1), (1, 2)])
                .into_iter()
                .chain([
                    (Cell::new(0, 0), CellState::Obstacle),
                    (Cell::new(2, 0), CellState::Obstacle),
                ])
                .collect(),
        };
        p.handle(0, Input::Observation(&obs), &mut out);
        p.handle(0, Input::Ack(&Ack::Init { pose }), &mut out);
        // Nearest frontier in reading order: (0, 1), to the west.
        assert_eq!(p.target(), Some(Cell::new(0, 1)));
        assert_eq!(
            out.orders.last(),
            Some(&Order::Turn {
                heading: Heading::W
            })
        );
        p.handle(
            1,
            Input::Ack(&Ack::Turned {
                heading: Heading::W,
            }),
            &mut out,
        );
        assert_eq!(out.orders.last(), Some(&Order::Move { cells: 1 }));
        // Something is in its own way too: it waits, blocked.
        p.handle(
            2,
            Input::Ack(&Ack::Moved {
                asked: 1,
                done: 0,
                stop: StopReason::Robot,
            }),
            &mut out,
        );
        let target = p.target();
        out.clear();
        let asked = Message {
            from: 0,
            seq: 4,
            position: Cell::new(1, 2),
            intention: Some(Cell::new(1, 0)),
            blocked_by: Some(Cell::new(1, 1)),
            payload: Payload::Delta(Default::default()),
            strategy: Vec::new(),
        };
        p.handle(2, Input::Message(&asked), &mut out);
        let yielded = out.notes.iter().find_map(|n| match n {
            Note::Yield { for_robot, to } => Some((*for_robot, *to)),
            _ => None,
        });
        let (who, to) = yielded.expect("it makes way");
        assert_eq!(who, 0);
        // (1, 0) is on the requester's way north; (0, 1) and (2, 1) are off
        // it and as far from the requester: the heading order picks east.
        assert_eq!(to, Cell::new(2, 1));
        assert_eq!(
            out.orders,
            vec![Order::Turn {
                heading: Heading::E
            }]
        );
        assert_eq!(p.target(), target, "yielding keeps the target");
    }
}
