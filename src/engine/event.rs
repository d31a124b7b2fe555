//! What the engine's queue holds: the events of a run, and the order in
//! which one tick's events are taken ([`Schedule`]). Owns no state; it may
//! not look at the world or the pilots.

use crate::body::{Ack, Observation};
use crate::net::Message;
use crate::pilot::Phase;
use std::sync::Arc;

#[derive(Debug)]
pub(super) enum Event {
    Start(usize),
    /// A body's step or turn in progress is over.
    Wake(usize),
    /// What the body saw, where it truly was; with odometry drift, where
    /// it believed it was (the pilot gets it in that frame).
    Observe(usize, Observation, Option<crate::geom::Pose>),
    Ack(usize, Ack),
    /// A reception; the relay may broadcast it again this many more hops.
    Deliver(usize, Arc<Message>, u8),
    /// Receptions of one message by several robots, in this order, as if
    /// each were its own `Deliver` event queued one after the other (the
    /// batch number in the engine's batches). Only under
    /// [`Schedule::Simultaneous`], where nothing can come between them.
    Deliveries(u32, Arc<Message>, u8),
    Timer(usize, u64),
    /// The robot fails: it stops where it stands and never acts again.
    Crash(usize),
    /// The robot asked to be called at a point of the schedule
    /// ([`PhaseRequest`](crate::pilot::PhaseRequest)): once every robot has
    /// had its turn this tick ([`Schedule::Rounds`]), first to speak
    /// ([`Phase::RoundSpeak`], every robot in turn), then to act
    /// ([`Phase::RoundAct`]); under [`Schedule::Turns`] also at its own
    /// turn, to plan its step ([`Phase::TurnPlan`]) and, once its body has
    /// stepped and sensed, to speak ([`Phase::TurnSpeak`]).
    RoundEnd(usize, Phase),
    /// An action taken between two steps (actions.rs), first of its tick.
    Act(super::Action),
}

impl Event {
    /// Its place in a tick of the sequential schedule: robot by robot, and
    /// for each robot what it hears before anything else, so that it acts
    /// on what the robots before it sent this tick.
    pub(super) fn turn(&self) -> usize {
        match *self {
            Event::Deliver(r, ..) => 3 * r,
            Event::Deliveries(..) => unreachable!("batches only under the simultaneous schedule"),
            Event::Act(_) => 0, // queued first of its tick anyway

            Event::Start(r)
            | Event::Wake(r)
            | Event::Observe(r, ..)
            | Event::Ack(r, _)
            | Event::Timer(r, _)
            | Event::Crash(r)
            | Event::RoundEnd(r, Phase::TurnPlan) => 3 * r + 1,
            // Once the robot's own events of its turn are over.
            Event::RoundEnd(r, Phase::TurnSpeak) => 3 * r + 2,
            // After every robot's turn, robot by robot: every robot speaks,
            // then every robot acts.
            Event::RoundEnd(r, Phase::RoundSpeak) => usize::MAX / 4 + r,
            Event::RoundEnd(r, Phase::RoundAct) => usize::MAX / 2 + r,
        }
    }
}

/// The order of the events of one tick.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Schedule {
    /// In the order they were scheduled (first in, first out): robots act
    /// at once, and news sent this tick reaches the others after they
    /// have acted on what they knew.
    #[default]
    Simultaneous,
    /// Robot by robot in id order, each robot's receptions first, then
    /// its other events, first in first out: robot k acts on what robots
    /// 0..k sent this tick (with
    /// `comm.latency: 0`), as grid simulators that move agents one after
    /// another in a round do. News that comes back to a robot that has
    /// already acted is taken before the next robot's turn.
    Sequential,
    /// Sequential, and the pilots decide only once every robot has had its
    /// turn: robots move and sense one after another, then each chooses its
    /// next step knowing all that was learnt this tick, as grid simulators
    /// that update every agent's goal at the end of a round do (the peer
    /// multiagent-exploration). An order given at the end of tick t is
    /// carried out during tick t + 1, so a round is still one tick.
    Rounds,
    /// Turn by turn, as the peer multiagent-exploration runs a round: in
    /// id order each robot plans its step toward its target on what it
    /// knows at that moment (what the robots before it saw this round
    /// included), steps, senses and broadcasts, all within its turn (a
    /// body action of d ticks ends d − 1 ticks after the turn it began
    /// in, so a one-tick step is over before the next robot's turn); a
    /// robot with no path to its target stands still for the round. Once
    /// every robot has had its turn, each chooses its target as under
    /// [`Rounds`](Self::Rounds). A tick is one round.
    Turns,
}
