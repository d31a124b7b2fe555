//! What the driver of a stepped run may do to it between two ticks, as
//! ARGoS's loop functions do: crash or revive a robot, start or end its
//! blackout, close or open a cell of the true world. Owns the actions'
//! checks and effects; an action taken after tick t is queued first of
//! tick t + 1 and traced there ([`TraceEvent::Act`]), so the same script
//! of actions gives the same run. It may not reach into a controller:
//! a revived robot gets a new one, with the map it had.

use super::{Engine, Event};
pub use crate::action::Action;
use crate::geom::Cell;
use crate::ids::{RobotId, Tick};
use crate::trace::TraceEvent;

/// Why an action was refused; the run is unchanged.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ActionError {
    /// The run has not started (no step yet) or is over.
    #[error("{0}")]
    NotRunning(&'static str),
    /// The action does not fit the run as it stands (after the actions
    /// already taken since the last step).
    #[error("{action:?}: {message}")]
    Refused {
        /// The action.
        action: Action,
        /// What is wrong.
        message: String,
    },
}

impl Engine<'_> {
    /// Checks `a` against the run as it will stand once the actions
    /// already taken are done, and queues it for the next tick.
    pub(crate) fn take_action(&mut self, a: Action, next: Tick) -> Result<(), ActionError> {
        let refuse = |message: String| ActionError::Refused { action: a, message };
        let n = self.pilots.len();
        let robot_ok = |r: RobotId| {
            if (r as usize) < n {
                Ok(r as usize)
            } else {
                Err(refuse(format!("no robot {r}; the run has {n}")))
            }
        };
        // The state the queued actions will leave.
        let mut crashed = self.crashed.clone();
        let mut deaf = self.deaf.clone();
        let mut closed: Vec<(Cell, bool)> = Vec::new();
        for p in &self.actions {
            match *p {
                Action::Crash(r) => crashed[r as usize] = true,
                Action::Revive(r) => crashed[r as usize] = false,
                Action::BlackoutStart(r) => deaf[r as usize] = true,
                Action::BlackoutEnd(r) => deaf[r as usize] = false,
                Action::Close(c) => closed.push((c, true)),
                Action::Open(c) => closed.push((c, false)),
            }
        }
        match a {
            Action::Crash(r) if crashed[robot_ok(r)?] => {
                return Err(refuse(format!("robot {r} has crashed already")));
            }
            Action::Revive(r) if !crashed[robot_ok(r)?] => {
                return Err(refuse(format!("robot {r} has not crashed")));
            }
            Action::Revive(_) if self.revive.is_none() => {
                return Err(refuse(
                    "this run's controllers cannot be made again (external pilots)".into(),
                ));
            }
            Action::BlackoutStart(r) if deaf[robot_ok(r)?] => {
                return Err(refuse(format!("robot {r} is in a blackout already")));
            }
            Action::BlackoutEnd(r) if !deaf[robot_ok(r)?] => {
                return Err(refuse(format!("robot {r} is not in a blackout")));
            }
            Action::Close(c) | Action::Open(c) => {
                let dims = self.world.grid().dims();
                if !dims.contains(c) {
                    return Err(refuse(format!(
                        "({}, {}) is outside the {}×{} map",
                        c.x, c.y, dims.width, dims.height
                    )));
                }
                let obstacle = closed
                    .iter()
                    .rev()
                    .find(|(d, _)| *d == c)
                    .map_or(self.world.grid().is_obstacle(c), |&(_, o)| o);
                let close = matches!(a, Action::Close(_));
                if obstacle == close {
                    let is = if close { "an obstacle" } else { "free" };
                    return Err(refuse(format!("({}, {}) is {is} already", c.x, c.y)));
                }
                if close && let Some(r) = self.world.body_on(c) {
                    return Err(refuse(format!(
                        "robot {r} stands on or is stepping onto ({}, {})",
                        c.x, c.y
                    )));
                }
            }
            Action::Crash(_)
            | Action::Revive(_)
            | Action::BlackoutStart(_)
            | Action::BlackoutEnd(_) => {}
        }
        self.actions.push(a);
        self.actions_at = next;
        Ok(())
    }

    /// Queues the actions taken since the last step first of their tick
    /// (before an event held back by the last step).
    pub(super) fn queue_actions(&mut self) {
        for a in std::mem::take(&mut self.actions) {
            self.queue.push_urgent(self.actions_at, Event::Act(a));
        }
    }

    /// Carries out an action at its tick.
    pub(super) fn act(&mut self, a: Action) {
        let now = self.now;
        self.trace(TraceEvent::Act {
            tick: now,
            action: a,
        });
        match a {
            Action::Crash(r) => {
                let r = r as usize;
                self.crashed[r] = true;
                self.world.crash(r);
            }
            Action::Revive(r) => {
                let r = r as usize;
                let make = self.revive.as_mut().expect("checked when taken");
                let old = self.pilots.remove(r);
                self.carried[r] = self.carried[r].plus(old.counters());
                self.pilots.insert(r, make(r, old.into_map()));
                self.by_receiver.1 = self.by_receiver_allowed();
                self.crashed[r] = false;
                self.last_activity[r] = now;
                self.schedule(0, Event::Start(r));
            }
            Action::BlackoutStart(r) => self.deaf[r as usize] = true,
            Action::BlackoutEnd(r) => self.deaf[r as usize] = false,
            Action::Close(c) | Action::Open(c) => {
                self.world.set_obstacle(c, matches!(a, Action::Close(_)));
                let cells: Vec<Cell> = (0..self.world.robot_count())
                    .map(|r| self.world.pose(r).cell)
                    .collect();
                let (reachable, total) = self.world.grid().reachable_from(&cells);
                self.coverage.set_reachable(reachable, total, now);
            }
        }
    }
}
