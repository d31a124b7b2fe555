//! The explorer's timers: one token kind per concern, an epoch in the high
//! bits so that a timer outdated by a later order or wait is recognised, and
//! where each one leads. It may not name the world or the engine.

use super::{Explorer, Outbox, Pending, Phase, Tick};
use crate::body::Order;

pub(super) const TIMER_BROADCAST: u64 = 0;
pub(super) const TIMER_WAIT: u64 = 1;
pub(super) const TIMER_REDECIDE: u64 = 2;
pub(super) const TIMER_STRATEGY: u64 = 3;
pub(super) const TIMER_HEARTBEAT: u64 = 4;
pub(super) const TIMER_ACK: u64 = 5;
pub(super) const TIMER_REQUERY: u64 = 6;
pub(super) const TIMER_ISOLATION: u64 = 7;

/// A timer token: the kind in the low 3 bits, an epoch above them.
pub(super) fn token(kind: u64, epoch: u64) -> u64 {
    kind | (epoch << 3)
}

impl Explorer {
    /// The schedule calls at a point this pilot asked for.
    pub(super) fn on_phase(&mut self, now: Tick, phase: Phase, out: &mut Outbox) {
        match phase {
            Phase::TurnPlan => {
                self.phase.turn_requested = false;
                self.plan_turn(now, out);
            }
            Phase::TurnSpeak => {
                self.phase.turn_speak_requested = false;
                self.phase.turn_open = false;
                self.phase.in_turn_speak = true;
                self.maybe_broadcast(now, out);
                self.phase.in_turn_speak = false;
            }
            Phase::RoundSpeak => {
                self.phase.in_round_speak = true;
                self.maybe_broadcast(now, out);
                self.phase.in_round_speak = false;
            }
            Phase::RoundAct => {
                self.phase.round_requested = false;
                if let Some(cause) = self.phase.round_cause.take() {
                    self.phase.in_round_end = true;
                    self.act(now, cause, out);
                    self.phase.in_round_end = false;
                }
            }
        }
    }

    /// A timer fired: stale ones (an older epoch) are ignored.
    pub(super) fn on_timer(&mut self, now: Tick, tok: u64, out: &mut Outbox) {
        match tok & 0b111 {
            TIMER_BROADCAST => {
                self.broadcast_timer = false;
                self.maybe_broadcast(now, out);
            }
            TIMER_WAIT if tok >> 3 == self.wait_epoch && self.waiting => {
                self.waiting = false;
                self.act(now, "retry", out);
            }
            TIMER_REDECIDE => {
                self.redecide_timer = false;
                if self.pending == Some(Pending::Move) {
                    self.reconsider_while_moving(now, true, out);
                } else {
                    self.act(now, "periodic", out);
                }
                self.ensure_redecide_timer(out);
            }
            TIMER_ACK if tok >> 3 == self.order_epoch => self.on_ack_timeout(now, out),
            TIMER_ISOLATION => self.on_isolation_timer(now, out),
            TIMER_REQUERY if tok >> 3 == self.wait_epoch && self.requery => {
                self.send(Order::Init, out)
            }
            TIMER_HEARTBEAT => {
                self.force_broadcast = true;
                self.maybe_broadcast(now, out);
                if let Some(h) = self.protocol.heartbeat() {
                    out.timers.push((h.max(1), token(TIMER_HEARTBEAT, 0)));
                }
            }
            TIMER_STRATEGY if self.strategy_timer == Some(tok >> 3) => {
                self.strategy_timer = None;
                if self.pending == Some(Pending::Move) {
                    self.reconsider_while_moving(now, true, out);
                } else if self.pending.is_none() && !self.stopping && !self.waiting {
                    self.legs.clear();
                    self.act(now, "strategy timer", out);
                }
                self.schedule_strategy_wakeup(now, out);
            }
            _ => {}
        }
    }
}
