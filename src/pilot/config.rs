//! An explorer's tunables: [`PilotConfig`] and the re-decision policy
//! [`Redecide`]. Owns no behaviour; it may not name the world or the engine.

use super::{Isolation, Tick};
use crate::body::BodyTiming;
use crate::strategy::Targets;
use serde::{Deserialize, Serialize};

/// When a robot runs its strategy again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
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

/// Tunables of an [`Explorer`](super::Explorer).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PilotConfig {
    /// When it runs its strategy again.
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
    pub body: BodyTiming,
    /// Ticks beyond an order's expected duration before the pilot stops
    /// waiting for its answer.
    pub ack_timeout: Tick,
    /// Heading back to the others when cut off (off by default).
    pub isolation: Isolation,
    /// Plan around the cells where peers heard within `peer_fresh_ticks`
    /// said they stand (`planner: (robots_as_obstacles: true)`), as grid
    /// planners that treat other agents as obstacles do. Off by default:
    /// robots plan through each other and sort it out when blocked.
    pub robots_as_obstacles: bool,
    /// The most cells one move order covers (`planner: (max_move: Some(k))`);
    /// `None`: a whole straight leg.
    pub max_move: Option<u32>,
    /// Decide only at the end of the tick, once every robot has moved and
    /// sensed (`schedule: rounds`).
    pub round_decisions: bool,
    /// Plan each step at the robot's own turn, step, sense and speak
    /// within it (`schedule: turns`; implies `round_decisions`).
    pub turns: bool,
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
            body: BodyTiming::default(),
            ack_timeout: 10,
            isolation: Isolation::default(),
            robots_as_obstacles: false,
            max_move: None,
            round_decisions: false,
            turns: false,
        }
    }
}
