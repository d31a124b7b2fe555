//! The [`Controller`] trait the engine drives, and what passes through it:
//! [`Input`]s in, an [`Outbox`] of orders, broadcasts, timers and [`Note`]s
//! out. Owns these types only; it may not name the world or the engine.

use crate::body::{Ack, Observation, Order};
use crate::cost::Cost;
use crate::geom::Cell;
use crate::ids::RobotId;
use crate::map::LocalMap;
use crate::net::Message;
use serde::{Deserialize, Serialize};

pub use crate::ids::Tick;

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
    /// A point of the schedule the controller asked to be called at (see
    /// [`PhaseRequest`]).
    Phase(Phase),
}

/// The points of a tick's schedule a controller can be called at, under
/// `schedule: rounds` and `schedule: turns`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Every robot has had its turn this tick: broadcast now (every robot
    /// that asked, in id order).
    RoundSpeak,
    /// After every robot spoke: decide now (every robot that asked, in id
    /// order).
    RoundAct,
    /// The robot's own turn of the next tick begins: plan and order the
    /// step.
    TurnPlan,
    /// The robot's step of this turn is over and sensed: broadcast.
    TurnSpeak,
}

/// What a controller asks of the schedule in answer to an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseRequest {
    /// Call me at [`Phase::RoundSpeak`] and then [`Phase::RoundAct`] once
    /// every robot has had its turn this tick (under the other schedules,
    /// after the events already queued for the tick).
    RoundEnd,
    /// Call me at [`Phase::TurnPlan`], at my own turn of the next tick.
    NextTurn,
    /// Call me at [`Phase::TurnSpeak`], once my own events of this turn
    /// are over.
    TurnSpeak,
}

/// The set of [`PhaseRequest`]s in one outbox: asking twice is asking once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PhaseRequests(u8);

impl PhaseRequests {
    fn bit(r: PhaseRequest) -> u8 {
        match r {
            PhaseRequest::RoundEnd => 1,
            PhaseRequest::NextTurn => 2,
            PhaseRequest::TurnSpeak => 4,
        }
    }

    /// Adds `r`.
    pub fn ask(&mut self, r: PhaseRequest) {
        self.0 |= Self::bit(r);
    }

    /// Whether `r` was asked for, removing it.
    pub fn take(&mut self, r: PhaseRequest) -> bool {
        let asked = self.0 & Self::bit(r) != 0;
        self.0 &= !Self::bit(r);
        asked
    }

    /// Whether nothing was asked for.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }
}

/// A note for the trace: why the controller did what it did.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Note {
    /// A strategy call: the target chosen (none if no frontier is reachable),
    /// the robot's own cost to it, how many candidates there were and what
    /// prompted the decision.
    Decision {
        /// The target chosen.
        target: Option<Cell>,
        /// The robot's own cost to it.
        cost: Option<Cost>,
        /// Candidates the strategy chose among.
        candidates: usize,
        /// What prompted the decision.
        cause: String,
    },
    /// The robot steps aside for `for_robot`, who is blocked by it.
    Yield {
        /// The robot it makes way for.
        for_robot: RobotId,
        /// The cell it steps to.
        to: Cell,
    },
    /// The robot failed (a scenario fault): it does nothing from now on.
    Crashed,
    /// An order went unanswered past its deadline: the pilot asks its body
    /// where it is (`init`) and starts again from the answer.
    Requery,
    /// Nobody heard for `silent_ticks`: the robot heads for `toward`, where
    /// it last heard of robot `peer` (the nearest of those it knows).
    Isolated {
        /// The robot it heads back to.
        peer: RobotId,
        /// Where it last heard of that robot.
        toward: Cell,
        /// How long it had heard nobody.
        silent_ticks: Tick,
    },
    /// The isolation is over: the robot heard someone (`heard`), or reached
    /// the place it headed for and found nobody there. It explores again,
    /// and waits `next_after` silent ticks before the next return.
    Rejoined {
        /// Whether it heard someone (else it arrived and found nobody).
        heard: bool,
        /// Silent ticks before the next return.
        next_after: Tick,
    },
}

/// What a controller asks for in answer to one input.
#[derive(Debug, Default)]
pub struct Outbox {
    /// Orders for the body, in order.
    pub orders: Vec<Order>,
    /// Messages to broadcast.
    pub broadcasts: Vec<Message>,
    /// (delay in ticks, token): the engine hands the token back as
    /// [`Input::Timer`] after the delay.
    pub timers: Vec<(Tick, u64)>,
    /// Notes for the trace.
    pub notes: Vec<Note>,
    /// The points of the schedule the controller asks to be called at.
    pub phases: PhaseRequests,
}

impl Outbox {
    /// Whether it holds nothing for the engine.
    pub fn is_empty(&self) -> bool {
        self.orders.is_empty()
            && self.broadcasts.is_empty()
            && self.timers.is_empty()
            && self.notes.is_empty()
            && self.phases == PhaseRequests::default()
    }

    /// Empties it, keeping its buffers.
    pub fn clear(&mut self) {
        self.orders.clear();
        self.broadcasts.clear();
        self.timers.clear();
        self.notes.clear();
        self.phases = PhaseRequests::default();
    }
}

/// Counters a controller keeps about itself, for the outcome.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PilotCounters {
    /// Strategy calls.
    pub decisions: u64,
    /// Changes of chosen target.
    pub target_changes: u64,
    /// Target changes back to the target left at the change before, within
    /// [`super::OSCILLATION_WINDOW`] ticks: A → B → A.
    #[serde(default)]
    pub oscillations: u64,
    /// Receptions handled.
    pub messages_received: u64,
    /// Times it stepped aside for another robot.
    pub yields: u64,
    /// Messages with map cells that taught this robot nothing.
    pub duplicates: u64,
    /// Times an answer did not come in time and the body was asked again.
    pub requeries: u64,
}

impl PilotCounters {
    /// Both counts added, field by field (a revived robot's two lives).
    pub fn plus(self, o: PilotCounters) -> PilotCounters {
        PilotCounters {
            decisions: self.decisions + o.decisions,
            target_changes: self.target_changes + o.target_changes,
            oscillations: self.oscillations + o.oscillations,
            messages_received: self.messages_received + o.messages_received,
            yields: self.yields + o.yields,
            duplicates: self.duplicates + o.duplicates,
            requeries: self.requeries + o.requeries,
        }
    }
}

/// A robot controller. The engine owns one per robot.
pub trait Controller: Send {
    /// Handles one input at tick `now`, answering through `out`.
    fn handle(&mut self, now: Tick, input: Input<'_>, out: &mut Outbox);
    /// True when the controller has nothing left to do (it may wake up again
    /// if a message teaches it something).
    fn is_done(&self) -> bool;
    /// The controller's map, read by the engine for measurements only.
    fn map(&self) -> &LocalMap;
    /// Its counters, for the outcome.
    fn counters(&self) -> PilotCounters;
    /// Gives the map up at the end of a run, for the engine's result. The
    /// default copies it; a controller that owns its map should hand it
    /// over (a copy of every robot's map at the end was half of the peak
    /// memory of 256 robots on a 1024² map).
    fn into_map(self: Box<Self>) -> LocalMap {
        self.map().clone()
    }
    /// Whether its answers depend on nothing but the inputs it is handed
    /// (no state shared with another controller that could change them,
    /// no process outside the run): the engine may then hand it a run of
    /// receptions before handing the other robots theirs, applying every
    /// answer in the order the receptions were queued, which is the same
    /// run (`engine/by_receiver.rs`). False unless a controller says so.
    fn answers_alone(&self) -> bool {
        false
    }
}
