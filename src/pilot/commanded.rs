//! A robot driven from outside one move at a time (a learning agent, a
//! teleoperator, a script): [`Commanded`] keeps its own map from its
//! readings and the radio and shares it by its protocol, as an
//! [`Explorer`](super::Explorer) does, but chooses nothing; it carries out
//! the [`Move`] its driver gives it through [`Commands`] (stay, or one cell
//! toward a heading, turning first if it faces elsewhere). Owns that
//! controller and the shared slots; it may not name the world or the
//! engine: what the driver decides from is its own business (a
//! decentralised policy reads only that robot's map).

use super::controller::{Controller, Input, Outbox, PilotCounters};
use crate::body::{Ack, Order};
use crate::geom::{Heading, Pose};
use crate::ids::{RobotId, Tick};
use crate::map::LocalMap;
use crate::net::{Message, Protocol};
use std::sync::{Arc, Mutex, MutexGuard};

/// What a commanded robot is told to do next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Move {
    /// Stand still.
    Stay,
    /// One cell toward the heading (a turn first if the body faces
    /// elsewhere; blocked by a wall or a robot, it stays where it is).
    Go(Heading),
}

#[derive(Clone, Copy, Debug, Default)]
struct Slot {
    /// Given, not yet begun.
    next: Option<Move>,
    /// Begun, not yet over.
    busy: bool,
    /// Cells the last move travelled (0 or 1).
    moved: u32,
}

/// The moves given to commanded robots and how far they are, shared by
/// the driver and the robots' controllers ([`Simulation::with_commands`](crate::Simulation::with_commands)).
#[derive(Clone, Debug, Default)]
pub struct Commands(Arc<Mutex<Vec<Slot>>>);

impl Commands {
    /// Slots for `robots` robots, none given a move.
    pub fn new(robots: usize) -> Commands {
        Commands(Arc::new(Mutex::new(vec![Slot::default(); robots])))
    }

    fn slots(&self) -> MutexGuard<'_, Vec<Slot>> {
        // Slots are plain values: a panic elsewhere leaves them whole.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Gives robot `r` its next move: it begins at its next tick (after
    /// the move it is carrying out, if any). A move given before the
    /// previous one began replaces it. No such robot: nothing.
    pub fn give(&self, r: usize, m: Move) {
        if let Some(s) = self.slots().get_mut(r) {
            s.next = Some(m);
        }
    }

    /// Whether robot `r` has a move given and not yet over.
    pub fn pending(&self, r: usize) -> bool {
        self.slots()
            .get(r)
            .is_some_and(|s| s.next.is_some() || s.busy)
    }

    /// Whether every robot's moves are over.
    pub fn all_over(&self) -> bool {
        self.slots().iter().all(|s| s.next.is_none() && !s.busy)
    }

    /// Cells robot `r`'s last move travelled (0: it stayed, turned only,
    /// or was blocked).
    pub fn moved(&self, r: usize) -> u32 {
        self.slots().get(r).map_or(0, |s| s.moved)
    }
}

/// The controller's timer token: one a tick, to take the next move.
const TICK: u64 = 1;

/// A controller that carries out the moves given through [`Commands`].
pub struct Commanded {
    id: RobotId,
    map: LocalMap,
    protocol: Box<dyn Protocol>,
    commands: Commands,
    broadcast_period: Tick,
    pose: Option<Pose>,
    /// An order given to the body and not answered yet.
    ordered: bool,
    /// The heading of a move whose turn is under way (the step follows).
    then_step: Option<Heading>,
    seq: u32,
    last_broadcast: Option<Tick>,
    sent_pose: Option<Pose>,
    counters: PilotCounters,
}

impl Commanded {
    /// Robot `id`, starting with `map`, sharing it by `protocol` at most
    /// every `broadcast_period` ticks, taking its moves from `commands`.
    pub fn new(
        id: RobotId,
        map: LocalMap,
        protocol: Box<dyn Protocol>,
        broadcast_period: Tick,
        commands: Commands,
    ) -> Commanded {
        Commanded {
            id,
            map,
            protocol,
            commands,
            broadcast_period: broadcast_period.max(1),
            pose: None,
            ordered: false,
            then_step: None,
            seq: 0,
            last_broadcast: None,
            sent_pose: None,
            counters: PilotCounters::default(),
        }
    }

    fn order(&mut self, o: Order, out: &mut Outbox) {
        self.ordered = true;
        out.orders.push(o);
    }

    /// At each tick: the next move, if the body is free and one was given.
    fn take_move(&mut self, out: &mut Outbox) {
        let (Some(pose), false) = (self.pose, self.ordered) else {
            return;
        };
        let m = {
            let mut slots = self.commands.slots();
            let Some(s) = slots.get_mut(self.id as usize) else {
                return;
            };
            let Some(m) = s.next.take() else { return };
            s.busy = m != Move::Stay;
            s.moved = 0;
            m
        };
        match m {
            Move::Stay => {}
            Move::Go(h) if h != pose.heading => {
                self.then_step = Some(h);
                self.order(Order::Turn { heading: h }, out);
            }
            Move::Go(_) => self.order(Order::Move { cells: 1 }, out),
        }
    }

    fn over(&mut self, moved: u32) {
        let mut slots = self.commands.slots();
        if let Some(s) = slots.get_mut(self.id as usize) {
            s.busy = false;
            s.moved = moved;
        }
    }

    fn maybe_broadcast(&mut self, now: Tick, out: &mut Outbox) {
        let Some(pose) = self.pose else { return };
        let heartbeat = self
            .protocol
            .heartbeat()
            .is_some_and(|h| self.last_broadcast.is_none_or(|t| now >= t + h));
        let news = heartbeat
            || self.protocol.has_news(&self.map, now)
            || self.sent_pose.map(|p| p.cell) != Some(pose.cell);
        if !news
            || self
                .last_broadcast
                .is_some_and(|t| now < t + self.broadcast_period)
        {
            return;
        }
        out.broadcasts.push(Message {
            from: self.id,
            seq: self.seq,
            position: pose.cell,
            intention: None,
            blocked_by: None,
            payload: self.protocol.outgoing(&self.map, now),
            strategy: Vec::new(),
        });
        self.seq += 1;
        self.last_broadcast = Some(now);
        self.sent_pose = Some(pose);
    }
}

impl Controller for Commanded {
    fn handle(&mut self, now: Tick, input: Input<'_>, out: &mut Outbox) {
        match input {
            Input::Start => {
                self.order(Order::Init, out);
                out.timers.push((1, TICK));
            }
            Input::Timer(_) => {
                self.take_move(out);
                self.maybe_broadcast(now, out);
                out.timers.push((1, TICK));
            }
            Input::Observation(obs) => {
                if let Some(p) = &mut self.pose {
                    p.cell = obs.pose.cell;
                }
                for &(c, s) in &obs.cells {
                    self.map.observe(c, s);
                }
                self.maybe_broadcast(now, out);
            }
            Input::Message(m) => {
                self.counters.messages_received += 1;
                if self.protocol.incoming(m, &mut self.map, now) == 0 && m.payload.cells() > 0 {
                    self.counters.duplicates += 1;
                }
                if self.protocol.wants_reply(now) {
                    self.maybe_broadcast(now, out);
                }
            }
            Input::Ack(a) => {
                self.ordered = false;
                match *a {
                    Ack::Init { pose } => self.pose = Some(pose),
                    Ack::Turned { heading } => {
                        if let Some(p) = &mut self.pose {
                            p.heading = heading;
                        }
                        match self.then_step.take() {
                            Some(h) if h == heading => self.order(Order::Move { cells: 1 }, out),
                            _ => self.over(0),
                        }
                    }
                    // Where the body stands came with its observation, on
                    // arrival (or on the bump that stopped it).
                    Ack::Moved { done, .. } => self.over(done),
                    Ack::Joined { at, done, .. } => {
                        if let Some(p) = &mut self.pose {
                            p.cell = at;
                        }
                        self.over(done);
                    }
                    Ack::Stopped | Ack::Refused => self.over(0),
                }
            }
            Input::Phase(_) => {}
        }
        if let Some(m) = self.protocol.needs_log_from(&self.map) {
            self.map.forget_before(m);
        }
    }

    fn is_done(&self) -> bool {
        // Its driver decides when the run is over: an idle robot may be
        // given a move at the next step, so a run of commanded robots
        // never ends by itself (nor by `settle_ticks`), only at
        // `max_ticks`.
        false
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
}
