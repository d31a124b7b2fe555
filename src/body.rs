//! The vocabulary between a pilot and its robot body (the study's PIL ↔ ROB
//! link): orders, acknowledgements, observations, the straight [`Leg`]s a
//! plan is condensed into, and the body's nominal [`BodyTiming`].
//!
//! Owns vocabulary only, and depends on no planner and no world: the body's
//! behaviour lives in [`crate::world`], the pilot's in [`crate::pilot`], the
//! planner that makes legs in [`crate::cost`]. Because a pilot hears of its body only
//! through these types, the same pilot could drive a real robot that speaks
//! the study's protocol.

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
    Move {
        /// Cells to travel.
        cells: u32,
    },
    /// Turn in place to face `heading`.
    Turn {
        /// The heading to face.
        heading: Heading,
    },
    /// Go to `target` along the given straight legs (the study's `join`).
    Join {
        /// Where the legs end.
        target: Cell,
        /// The path, condensed into straight legs.
        legs: Vec<Leg>,
    },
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
    /// Where the body stands (the study's `init` answer).
    Init {
        /// The body's pose, as its odometry has it.
        pose: Pose,
    },
    /// `done` cells of the `asked` were travelled (the study's `moved k`).
    Moved {
        /// Cells the order asked for.
        asked: u32,
        /// Cells travelled.
        done: u32,
        /// Why the move ended.
        stop: StopReason,
    },
    /// The turn is over (the study's `turned`).
    Turned {
        /// The heading the body now faces.
        heading: Heading,
    },
    /// A join ended at `at` after `done` cells; `stop` says why.
    Joined {
        /// Where the body stopped.
        at: Cell,
        /// Cells travelled.
        done: u32,
        /// Why the join ended.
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
    /// The pose the readings were taken from, as the odometry has it.
    pub pose: Pose,
    /// Each cell seen and the state it was read as.
    pub cells: Vec<(Cell, CellState)>,
}

/// One straight leg of a condensed path: face `heading`, go `cells` forward.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Leg {
    /// The heading to face.
    pub heading: Heading,
    /// Cells to travel facing it.
    pub cells: u32,
}

/// Timing of a body, in ticks, and how far its odometry can be trusted.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BodyTiming {
    /// Ticks per cell step (default 1).
    pub move_ticks: u64,
    /// Ticks per quarter turn (default 1; a U-turn takes two, a 45° turn of
    /// 8-connected movement rounds up to one).
    pub turn_ticks: u64,
    /// Ticks per diagonal step with 8-connected movement (default: the
    /// least whole number not below √2 · move_ticks, so 2 for the default
    /// move_ticks of 1).
    pub diagonal_ticks: Option<u64>,
    /// Probability that a cell step fails (the wheels slip, the body stays)
    /// while the odometry counts it done (default 0). The world's: a pilot
    /// learns of it only through what it sees and bumps into.
    pub slip: f64,
    /// Probability that a turn ends a quarter turn (an eighth with
    /// 8-connected movement) off, over or under, while the odometry
    /// believes the heading asked for (default 0).
    pub heading_error: f64,
    /// The body's side in cells, odd (default 1): a robot of size k covers
    /// the k×k cells centred on its cell, collides with walls and robots
    /// over all of them, senses from its centre and plans on the map with
    /// walls grown by (k − 1) / 2 (the configuration space).
    pub size: u32,
}

impl BodyTiming {
    /// How far the body reaches from its centre cell: (size − 1) / 2.
    pub fn half(&self) -> u32 {
        self.size.saturating_sub(1) / 2
    }
}

impl Default for BodyTiming {
    fn default() -> Self {
        BodyTiming {
            move_ticks: 1,
            turn_ticks: 1,
            diagonal_ticks: None,
            slip: 0.0,
            heading_error: 0.0,
            size: 1,
        }
    }
}

impl BodyTiming {
    /// Ticks for a diagonal step.
    pub fn diagonal(&self) -> u64 {
        self.diagonal_ticks.unwrap_or_else(|| {
            // Smallest t with t² >= 2·m², in integers.
            let m = self.move_ticks;
            let mut t = (m as f64 * std::f64::consts::SQRT_2) as u64;
            while t * t < 2 * m * m {
                t += 1;
            }
            t
        })
    }

    /// Ticks to turn `eighths` eighths of a turn.
    pub fn turn(&self, eighths: u32) -> u64 {
        (eighths as u64 * self.turn_ticks).div_ceil(2)
    }
}
