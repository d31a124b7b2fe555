//! Broadcasting: when the pilot has news (map cells, pose, intention, a
//! robot in its way, strategy messages) and how often it may send. It may
//! not name the world or the engine; who hears a broadcast is the radio's.

use super::{Explorer, Outbox, TIMER_BROADCAST, Tick, token};
use crate::net::Message;

impl Explorer {
    pub(super) fn maybe_broadcast(&mut self, now: Tick, out: &mut Outbox) {
        let Some(pose) = self.pose else { return };
        if self.cfg.turns && !self.phase.in_turn_speak {
            // Speak in this robot's turn once its step is over and sensed
            // (or at once, for news heard after its turn).
            if !self.phase.turn_speak_requested {
                self.phase.turn_speak_requested = true;
                out.phases.ask(super::PhaseRequest::TurnSpeak);
            }
            return;
        }
        if self.cfg.round_decisions && !self.cfg.turns && !self.phase.in_round_speak {
            // Speak once every body has moved and sensed this tick, before
            // anyone decides: one broadcast a tick then carries this
            // robot's own news (the radio allows one a period).
            self.ask_round_end(out);
            return;
        }
        let news = std::mem::take(&mut self.force_broadcast)
            || self.protocol.has_news(&self.map, now)
            || self.sent_pose != Some(pose.cell)
            || self.sent_intention != self.target
            || self.blocked_flag.is_some()
            || !self.strategy_out.is_empty();
        if !news {
            return;
        }
        if let Some(t) = self.last_broadcast
            && now < t + self.cfg.broadcast_period
        {
            if !self.broadcast_timer {
                self.broadcast_timer = true;
                out.timers.push((
                    t + self.cfg.broadcast_period - now,
                    token(TIMER_BROADCAST, 0),
                ));
            }
            return;
        }
        let msg = Message {
            from: self.id,
            seq: self.seq,
            position: pose.cell,
            intention: self.target,
            blocked_by: self.blocked_flag.take(),
            payload: self.protocol.outgoing(&self.map, now),
            strategy: std::mem::take(&mut self.strategy_out),
        };
        self.seq += 1;
        self.last_broadcast = Some(now);
        self.sent_pose = Some(pose.cell);
        self.sent_intention = self.target;
        out.broadcasts.push(msg);
    }
}
