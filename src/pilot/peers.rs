//! What the pilot hears from its peers: their map news merged through the
//! protocol, its beliefs of where they stand and head, and what a message
//! sets off (making way, rejoining, re-deciding). It may not read a peer's
//! state other than through its messages.

use super::{Explorer, Outbox, Pending, Redecide, Tick, YieldRequest, planning};
use crate::body::Order;
use crate::net::Message;
use crate::strategy::PeerBelief;

impl Explorer {
    /// A peer is believed to stand where its last message said, heading for
    /// the target it named; older beliefs are replaced (kept sorted by id).
    fn believe(&mut self, msg: &Message, now: Tick) {
        let belief = PeerBelief {
            id: msg.from,
            cell: msg.position,
            heard_at: now,
            intention: msg.intention,
        };
        // Once every teammate has been heard, the sender's place in the
        // list sorted by id is its id (less one past this robot's own): one
        // load instead of a search, for each of a 64-robot swarm's tens of
        // millions of receptions.
        let guess = msg.from as usize - usize::from(msg.from > self.id);
        if let Some(p) = self.peers.get_mut(guess)
            && p.id == msg.from
        {
            *p = belief;
            return;
        }
        match self.peers.binary_search_by_key(&msg.from, |p| p.id) {
            Ok(k) => self.peers[k] = belief,
            Err(k) => self.peers.insert(k, belief),
        }
    }

    /// A message heard: merge its map news, update the sender's belief, and
    /// react to what it asks (make way) or ends (an isolation).
    pub(super) fn on_message(&mut self, now: Tick, msg: &Message, out: &mut Outbox) {
        self.counters.messages_received += 1;
        let learnt = self.protocol.incoming(msg, &mut self.map, now);
        self.sync_cspace();
        if learnt == 0 && msg.payload.cells() > 0 {
            self.counters.duplicates += 1;
        }
        self.believe(msg, now);
        self.last_heard = now;
        if self.rejoining.is_some() {
            self.end_isolation(now, true, out);
            if self.pending == Some(Pending::Move) {
                if !self.stopping {
                    self.send(Order::Stop, out);
                }
            } else {
                self.legs.clear();
                self.act(now, "rejoined", out);
            }
        }
        // Blocked where this body stands (a wide body: where it covers the
        // cell the other's centre could not take, or the other's body
        // would overlap it there).
        let h = self.cfg.body.half();
        if let (Some(b), Some(pose)) = (msg.blocked_by, self.pose)
            && (b == pose.cell || (h > 0 && chebyshev(b, pose.cell) <= 2 * h))
        {
            self.yield_request = Some(YieldRequest {
                from: msg.from,
                at: msg.position,
                target: msg.intention,
            });
        }
        if self.protocol.wants_reply(now) {
            self.maybe_broadcast(now, out);
        }
        let strategy_changed = self.strategy_messages(now, msg, out);
        if (learnt > 0 || strategy_changed) && self.cfg.redecide != Redecide::OnArrival {
            self.reconsider_while_moving(now, strategy_changed, out);
        }
        if self.done
            && (learnt > 0 || strategy_changed)
            && planning(&self.cspace, &self.map).frontier_count() > 0
        {
            self.done = false;
            self.act(now, "news", out);
        } else if self.yield_request.is_some() {
            self.act(now, "asked to yield", out);
        }
    }
}

/// Cells between `a` and `b` along the larger axis.
pub(super) fn chebyshev(a: crate::geom::Cell, b: crate::geom::Cell) -> u32 {
    a.x.abs_diff(b.x).max(a.y.abs_diff(b.y))
}
