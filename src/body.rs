//! The vocabulary between a pilot and its robot body (the study's PIL ↔ ROB
//! link): orders, acknowledgements and observations.
//!
//! Owns message types only. The body's behaviour lives in [`crate::world`];
//! the pilot's in [`crate::pilot`]. Because a pilot hears of its body only
//! through these types, the same pilot could drive a real robot that speaks
//! the study's protocol.

use crate::cost::Leg;
use crate::geom::{Cell, Heading, Pose};
use crate::map::CellState;
use serde::{Deserialize, Serialize};

/// An order from a pilot to its body. The body answers every order with
/// exactly one [`Ack`]; a pilot sends its next order once the previous one
/// is acknowledged, except [`Order::Stop`], which may interrupt a move.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Order {
    /// Ask the body where it stands (the study's `init`).
    Init,
    /// Go `cells` forward along the current heading; stops before an
    /// obstacle, the edge of the map or another robot.
    Move { cells: u32 },
    /// Turn in place to face `heading`.
    Turn { heading: Heading },
    /// Go to `target` along the given straight legs (the study's `join`).
    Join { target: Cell, legs: Vec<Leg> },
    /// Stop after the cell step in progress.
    Stop,
}

/// Why a move ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every asked cell was travelled.
    Done,
    /// The next cell is an obstacle or outside the map.
    Obstacle,
    /// The next cell holds another robot.
    Robot,
    /// A [`Order::Stop`] arrived.
    Interrupted,
}

/// A body's acknowledgement of one order: what really happened.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Ack {
    Init {
        pose: Pose,
    },
    /// `done` cells of the `asked` were travelled (the study's `moved k`).
    Moved {
        asked: u32,
        done: u32,
        stop: StopReason,
    },
    Turned {
        heading: Heading,
    },
    /// A join ended at `at` after `done` cells; `stop` says why.
    Joined {
        at: Cell,
        done: u32,
        stop: StopReason,
    },
    /// The Stop order: nothing is in progress any more.
    Stopped,
    /// The order was refused (e.g. the body was busy, or a join leg left
    /// the straight line it named); nothing happened.
    Refused,
}

/// What a body's sensor reports after a step: true states of some cells,
/// stamped with the odometry pose they were taken from (so a pilot knows
/// where it is during a long move, before the move's acknowledgement).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Observation {
    pub pose: Pose,
    pub cells: Vec<(Cell, CellState)>,
}
