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
    /// Asks to be called twice more this tick once every robot has had its
    /// turn (under `schedule: rounds`): [`Input::Timer`]`(`[`ROUND_SPEAK`]`)`
    /// when every robot that asked is called to broadcast, then
    /// `Input::Timer(`[`ROUND_ACT`]`)` when each is called to decide.
    /// Under the other schedules both come after the events already queued
    /// for the tick.
    pub round_end: bool,
    /// Asks to be called at its own turn of the next tick to plan its step
    /// (under `schedule: turns`): [`Input::Timer`]`(`[`TURN_PLAN`]`)`.
    pub next_turn: bool,
    /// Asks to be called once its own events of this turn are over, to
    /// broadcast (under `schedule: turns`):
    /// [`Input::Timer`]`(`[`TURN_SPEAK`]`)`.
    pub turn_speak: bool,
}

/// The token of the first call [`Outbox::round_end`] asks for: speak.
pub const ROUND_SPEAK: u64 = u64::MAX - 1;
/// The token of the second call [`Outbox::round_end`] asks for: act.
pub const ROUND_ACT: u64 = u64::MAX;
/// The token of the call [`Outbox::next_turn`] asks for: plan the step.
pub const TURN_PLAN: u64 = u64::MAX - 2;
/// The token of the call [`Outbox::turn_speak`] asks for: broadcast.
pub const TURN_SPEAK: u64 = u64::MAX - 3;

impl Outbox {
    pub fn clear(&mut self) {
        self.orders.clear();
        self.broadcasts.clear();
        self.timers.clear();
        self.notes.clear();
        self.round_end = false;
        self.next_turn = false;
        self.turn_speak = false;
    }
}

/// Counters a controller keeps about itself, for the outcome.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PilotCounters {
    pub decisions: u64,
    pub target_changes: u64,
    /// Target changes back to the target left at the change before, within
    /// [`super::OSCILLATION_WINDOW`] ticks: A → B → A.
    #[serde(default)]
    pub oscillations: u64,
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
    /// Gives the map up at the end of a run, for the engine's result. The
    /// default copies it; a controller that owns its map should hand it
    /// over (a copy of every robot's map at the end was half of the peak
    /// memory of 256 robots on a 1024² map).
    fn into_map(self: Box<Self>) -> LocalMap {
        self.map().clone()
    }
}
