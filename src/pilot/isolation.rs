//! Isolation and rejoining (the study's section 10): after a silence the
//! robot heads for where it last heard of a peer. Owns [`Isolation`] and the
//! explorer's isolation timer; it may not read where peers really are.

use super::{Explorer, Note, Outbox, Pending, TIMER_ISOLATION, Tick, planning, token};
use crate::body::Order;
use crate::cost::condense;
use crate::geom::Cell;
use serde::{Deserialize, Serialize};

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

impl Explorer {
    /// True while the robot is heading back to the others.
    pub fn is_rejoining(&self) -> bool {
        self.rejoining.is_some()
    }

    /// Keeps one isolation timer pending while the robot explores, for the
    /// tick at which its silence would trigger a return.
    pub(super) fn ensure_isolation_timer(&mut self, now: Tick, out: &mut Outbox) {
        if self.isolation_after == 0 || self.isolation_timer || self.done {
            return;
        }
        let due = self.last_heard.saturating_add(self.isolation_after);
        self.isolation_timer = true;
        out.timers
            .push((due.saturating_sub(now).max(1), token(TIMER_ISOLATION, 0)));
    }

    pub(super) fn on_isolation_timer(&mut self, now: Tick, out: &mut Outbox) {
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
    pub(super) fn end_isolation(&mut self, now: Tick, heard: bool, out: &mut Outbox) {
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
    pub(super) fn rejoin_plan(&mut self, now: Tick, here: Cell, out: &mut Outbox) -> bool {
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
                    || self.candidates == 0
                {
                    return false;
                }
                let field = self.costs.field(planning(&self.cspace, &self.map), here);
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
        match self
            .costs
            .path(planning(&self.cspace, &self.map), here, goal)
        {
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
}
