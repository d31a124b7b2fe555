//! The actions a driver may take on a stepped run between two ticks, as
//! data: what the trace records of them. The engine carries them out
//! ([`Simulation::act`](crate::Simulation::act), in `engine/actions.rs`); this module owns
//! only the type, so that the trace can name it without naming the engine.

use crate::geom::Cell;
use crate::ids::RobotId;
use serde::{Deserialize, Serialize};

/// An action on a run between two steps
/// ([`Simulation::act`](crate::Simulation::act)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// The robot fails where it stands and does nothing until revived, as
    /// a scenario's `Crash` fault.
    Crash(RobotId),
    /// A crashed robot starts again where its body stands, as after a
    /// reboot: a new controller with the map it had (its counters carry
    /// on; its plans, timers and beliefs about the others start afresh).
    Revive(RobotId),
    /// The robot hears nothing from now on, what was already on the air
    /// included (it still sends), as in a scenario's `Blackout`; the
    /// receptions it misses count as dropped.
    BlackoutStart(RobotId),
    /// The robot hears again.
    BlackoutEnd(RobotId),
    /// The cell becomes an obstacle in the true world (a door closes).
    /// Robots learn it when they sense it; with the default ternary maps a
    /// cell seen both free and obstacle is a conflict, which no robot plans
    /// through.
    Close(Cell),
    /// The cell becomes free in the true world (a door opens).
    Open(Cell),
}
