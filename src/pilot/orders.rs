//! Following a plan: orders to the body one at a time, what each
//! acknowledgement means, and the deadline after which an unanswered order
//! is given up (the body is asked where it stands). It may not name the
//! world or the engine: the body is known only by its answers.

use super::{
    Explorer, Note, Outbox, TIMER_ACK, TIMER_HEARTBEAT, TIMER_REQUERY, TIMER_WAIT, Tick, token,
};
use crate::body::{Ack, Order, StopReason};
use crate::geom::Heading;
use crate::map::CellState;

/// The order the body is carrying out, as far as the pilot knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Pending {
    Init,
    Turn,
    Move,
}

impl Explorer {
    pub(super) fn send(&mut self, order: Order, out: &mut Outbox) {
        // A body that never answers must not block the pilot (the study's
        // deadlock): every order gets a deadline, after which the pilot asks
        // its body where it stands.
        let b = self.cfg.body;
        let expected = match &order {
            Order::Init | Order::Stop => b.move_ticks.max(b.diagonal()),
            Order::Turn { .. } => 2 * b.turn_ticks,
            Order::Move { cells } => *cells as u64 * b.move_ticks.max(b.diagonal()),
            Order::Join { legs, .. } => {
                legs.iter().map(|l| l.cells as u64).sum::<u64>() * b.move_ticks.max(b.diagonal())
                    + 2 * b.turn_ticks * legs.len() as u64
            }
        };
        self.order_epoch += 1;
        out.timers.push((
            expected + self.cfg.ack_timeout,
            token(TIMER_ACK, self.order_epoch),
        ));
        self.pending = match order {
            Order::Init => Some(Pending::Init),
            Order::Turn { .. } => Some(Pending::Turn),
            Order::Move { .. } | Order::Join { .. } => {
                self.move_origin = self.pose.map(|p| p.cell);
                Some(Pending::Move)
            }
            Order::Stop => {
                self.stopping = true;
                self.pending
            }
        };
        out.orders.push(order);
    }

    pub(super) fn wait(&mut self, ticks: Tick, out: &mut Outbox) {
        self.wait_epoch += 1;
        self.waiting = true;
        out.timers
            .push((ticks.max(1), token(TIMER_WAIT, self.wait_epoch)));
    }

    pub(super) fn issue_next(&mut self, out: &mut Outbox) {
        let (Some(pose), Some(leg)) = (self.pose, self.legs.front().copied()) else {
            return;
        };
        if leg.heading != pose.heading {
            self.send(
                Order::Turn {
                    heading: leg.heading,
                },
                out,
            );
        } else {
            let cells = self.cfg.max_move.map_or(leg.cells, |k| leg.cells.min(k));
            self.phase.turn_open = false;
            self.send(Order::Move { cells }, out);
        }
    }

    pub(super) fn on_ack(&mut self, now: Tick, ack: &Ack, out: &mut Outbox) {
        if self.requery && !matches!(ack, Ack::Init { .. } | Ack::Refused) {
            return; // a late answer to the order given up on: the Init answer will tell
        }
        // An answer lifts the deadline, unless a Stop is still to be
        // answered (the interrupted order's answer comes first).
        if !self.stopping || matches!(ack, Ack::Stopped) {
            self.order_epoch += 1;
        }
        match *ack {
            Ack::Init { pose } if self.requery => {
                self.requery = false;
                self.pose = Some(pose);
                self.pending = None;
                self.move_origin = None;
                self.legs.clear();
                self.act(now, "requeried", out);
            }
            Ack::Init { pose } => {
                self.pose = Some(pose);
                self.pending = None;
                if let Some(h) = self.protocol.heartbeat() {
                    out.timers.push((h.max(1), token(TIMER_HEARTBEAT, 0)));
                }
                self.act(now, "start", out);
            }
            Ack::Turned { heading } => {
                if let Some(p) = &mut self.pose {
                    p.heading = heading;
                }
                self.pending = None;
                self.act(now, "turned", out);
            }
            Ack::Moved { asked, done, stop } => {
                self.pending = None;
                if let (Some(p), Some(origin)) = (&mut self.pose, self.move_origin.take()) {
                    // Dead reckoning from the acknowledgement: `done` cells
                    // along the heading from where the move began.
                    p.cell = origin;
                    for _ in 0..done {
                        if let Some(n) = p.cell.step(p.heading, self.map.dims()) {
                            p.cell = n;
                        }
                    }
                }
                if done > 0 {
                    self.stuck_rounds = 0;
                }
                if std::mem::take(&mut self.after_yield) && stop == StopReason::Done {
                    // Give the robot we made way for time to pass.
                    self.legs.clear();
                    let d = self.blocked_delay();
                    self.wait(d, out);
                    return;
                }
                match stop {
                    StopReason::Done => {
                        self.blocked = None;
                        if let Some(l) = self.legs.front_mut() {
                            l.cells = l.cells.saturating_sub(asked);
                            if l.cells == 0 {
                                self.legs.pop_front();
                            }
                        }
                        self.act(now, "arrived", out);
                    }
                    StopReason::Obstacle => {
                        self.legs.clear();
                        self.learn_bumped_cell();
                        self.act(now, "bumped", out);
                    }
                    StopReason::Robot => self.on_blocked_by_robot(now, out),
                    StopReason::Interrupted => self.legs.clear(),
                }
            }
            Ack::Joined { at, .. } => {
                if let Some(p) = &mut self.pose {
                    p.cell = at;
                }
                self.pending = None;
                self.legs.clear();
                self.act(now, "joined", out);
            }
            Ack::Stopped => {
                // The body is idle now, whatever became of the answer to the
                // interrupted order (observations told us where we are).
                self.stopping = false;
                self.pending = None;
                self.move_origin = None;
                self.legs.clear();
                self.act(now, "target changed", out);
            }
            Ack::Refused if self.requery => {
                // Still busy with the order whose answer was lost: ask again.
                self.pending = None;
                self.requery_soon(out);
            }
            Ack::Refused => {
                self.pending = None;
                self.legs.clear();
                let d = self.blocked_delay();
                self.wait(d, out);
            }
        }
    }

    /// A straight step stopped by a wall: the cell ahead is one, whatever
    /// the range sensor said of it (with a perfect sensor the bumper has
    /// already reported it, and this changes nothing). A body that is not
    /// where it believes bumps into cells its map reads as free, or, at the
    /// true map's edge, into no cell the world can name: without this it
    /// would try the same step again and again within the tick.
    ///
    /// A diagonal step may be stopped by a cell beside it; it is learnt
    /// only when the map reads the cell ahead and both beside it as free,
    /// so that the bump contradicts the map whichever stopped it (a body
    /// turned off its believed heading, with 8-connected movement), and
    /// the diagonal cell is the one the next plan must avoid.
    fn learn_bumped_cell(&mut self) {
        let Some(p) = self.pose else { return };
        let dims = self.map.dims();
        if p.heading.is_diagonal() {
            let free = |h: Heading| {
                p.cell
                    .step(h, dims)
                    .is_some_and(|c| self.map.get(c) == CellState::Free)
            };
            if !(free(p.heading) && free(p.heading.rotated(1)) && free(p.heading.rotated(-1))) {
                return;
            }
        }
        if let Some(ahead) = p.cell.step(p.heading, dims) {
            match &mut self.cspace {
                // A wide body: its centre cannot go ahead (which cell of
                // its front stopped it, the bumper reported; the cell
                // ahead of its centre may well be free).
                Some(c) => c.block(ahead),
                None => {
                    self.map.observe(ahead, CellState::Obstacle);
                }
            }
        }
    }

    pub(super) fn requery_soon(&mut self, out: &mut Outbox) {
        self.wait_epoch += 1;
        out.timers.push((
            self.cfg.blocked_wait.max(1),
            token(TIMER_REQUERY, self.wait_epoch),
        ));
    }

    /// No answer in time: ask the body where it is, and start again from
    /// its answer.
    pub(super) fn on_ack_timeout(&mut self, now: Tick, out: &mut Outbox) {
        let _ = now;
        if self.pending.is_none() && !self.stopping {
            return;
        }
        self.counters.requeries += 1;
        out.notes.push(Note::Requery);
        self.requery = true;
        self.stopping = false;
        self.legs.clear();
        // Under `schedule: turns`, the turn whose order went unanswered is
        // over: once the body answers, the robot plans in its next turn
        // (left open, the answer would only look for the next step of
        // legs given up on, and the robot would wait for ever).
        self.phase.turn_open = false;
        self.send(Order::Init, out);
    }
}
