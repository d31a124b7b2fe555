//! Positive acknowledgements: the origin resends until everyone has it.

use super::seqset::SeqSet;
use super::{MAX_ENTRIES_PER_MESSAGE, Protocol};
use crate::map::{Delta, LocalMap, Mark};
use crate::net::{LogEntry, LogPayload, Message, Payload, RobotId};
use std::collections::{BTreeMap, VecDeque};

/// The study's ACK scheme (7.2), sender-driven: every robot numbers the
/// deltas it observes and keeps each one until every robot of the team
/// (ids `0..team`, which is why it needs the team size) has acknowledged
/// it, resending it every `timeout` ticks until then. Acknowledgements are
/// cumulative and ride on every message: the vector says, per origin, how
/// many of its deltas the sender holds without a gap. A robot that
/// receives a delta (new or a duplicate, whose ack was lost) owes an
/// acknowledgement and says so in its next message.
///
/// Only the origin sends its deltas, so a robot that never comes within
/// range of an origin hears of its deltas only through the channel's
/// multi-hop relay (`comm.relay`). A crashed robot never acknowledges, so
/// its teammates resend to it until the run ends: the cost the study
/// points out.
#[derive(Clone, Debug)]
pub struct AckAll {
    me: RobotId,
    team: u32,
    /// Ticks between acknowledgements at the latest.
    pub period: u64,
    /// Ticks before unacknowledged deltas are sent again.
    pub timeout: u64,
    sent_up_to: Mark,
    /// Own deltas not yet acknowledged by everyone: number, delta, when
    /// last sent.
    unacked: VecDeque<(u32, Delta, u64)>,
    next_seq: u32,
    /// Per teammate, how many of this robot's deltas it acknowledged.
    acked: Vec<u32>,
    received: BTreeMap<RobotId, SeqSet>,
    ack_owed: bool,
}

impl AckAll {
    /// Robot `me`'s protocol in a team of robots `0..team`:
    /// acknowledgements at least every `period` ticks, own deltas resent
    /// after `timeout` ticks without everyone's acknowledgement.
    pub fn new(me: RobotId, team: u32, period: u64, timeout: u64) -> Self {
        AckAll {
            me,
            team,
            period: period.max(1),
            timeout: timeout.max(1),
            sent_up_to: Mark::default(),
            unacked: VecDeque::new(),
            next_seq: 0,
            acked: vec![0; team as usize],
            received: BTreeMap::new(),
            ack_owed: false,
        }
    }

    /// Own deltas still waiting for someone's acknowledgement.
    pub fn unacknowledged(&self) -> usize {
        self.unacked.len()
    }

    fn resend_due(&self, now: u64) -> bool {
        self.unacked
            .iter()
            .any(|&(_, _, t)| now >= t + self.timeout)
    }

    fn prune(&mut self) {
        let all = (0..self.team)
            .filter(|&r| r != self.me)
            .map(|r| self.acked[r as usize])
            .min()
            .unwrap_or(self.next_seq);
        while self.unacked.front().is_some_and(|e| e.0 < all) {
            self.unacked.pop_front();
        }
    }
}

impl Protocol for AckAll {
    fn name(&self) -> &'static str {
        "ack"
    }
    fn needs_log_from(&self, _map: &LocalMap) -> Option<Mark> {
        Some(self.sent_up_to)
    }

    fn has_news(&self, map: &LocalMap, now: u64) -> bool {
        map.has_own_changes_since(self.sent_up_to) || self.ack_owed || self.resend_due(now)
    }

    fn wants_reply(&self, _now: u64) -> bool {
        self.ack_owed
    }

    fn outgoing(&mut self, map: &LocalMap, now: u64) -> Payload {
        let d = map.delta_since(self.sent_up_to, true);
        self.sent_up_to = map.mark();
        let mut entries = Vec::new();
        if !d.is_empty() {
            let seq = self.next_seq;
            self.next_seq += 1;
            entries.push(LogEntry {
                origin: self.me,
                seq,
                delta: d.clone(),
            });
            self.unacked.push_back((seq, d, now));
            self.prune(); // a team of one acknowledges at once
        }
        for (seq, delta, sent) in self.unacked.iter_mut() {
            if entries.len() >= MAX_ENTRIES_PER_MESSAGE {
                break;
            }
            if now >= *sent + self.timeout {
                *sent = now;
                entries.push(LogEntry {
                    origin: self.me,
                    seq: *seq,
                    delta: delta.clone(),
                });
            }
        }
        self.ack_owed = false;
        let mut vector = Vec::with_capacity(self.received.len() + 1);
        let mut own = Some((self.me, self.next_seq));
        for (&o, set) in &self.received {
            if let Some(x) = own.filter(|x| x.0 < o) {
                vector.push(x);
                own = None;
            }
            vector.push((o, set.contiguous()));
        }
        vector.extend(own);
        Payload::Log(LogPayload {
            entries,
            vector,
            requests: Vec::new(),
        })
    }

    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        let Payload::Log(l) = &msg.payload else {
            return msg.payload.apply_to(map);
        };
        let mut learnt = 0;
        for e in &l.entries {
            if e.origin == self.me {
                continue;
            }
            // A duplicate means the origin missed the acknowledgement: owe
            // it again.
            self.ack_owed = true;
            if self.received.entry(e.origin).or_default().insert(e.seq) {
                learnt += map.apply(&e.delta);
            }
        }
        if (msg.from as usize) < self.acked.len()
            && let Some(&(_, n)) = l.vector.iter().find(|v| v.0 == self.me)
        {
            let a = &mut self.acked[msg.from as usize];
            *a = (*a).max(n.min(self.next_seq));
            self.prune();
        }
        learnt
    }

    fn heartbeat(&self) -> Option<u64> {
        Some(self.period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Cell, Dims};
    use crate::map::CellState;

    fn msg(from: RobotId, payload: Payload) -> Message {
        Message::new(from, 0, Cell::new(0, 0), payload)
    }

    #[test]
    fn deltas_are_kept_and_resent_until_every_teammate_acknowledges() {
        let dims = Dims::new(4, 1);
        let maps = || LocalMap::new(dims);
        let (mut m0, mut m1, mut m2) = (maps(), maps(), maps());
        let mut p0 = AckAll::new(0, 3, 10, 5);
        let mut p1 = AckAll::new(1, 3, 10, 5);
        let mut p2 = AckAll::new(2, 3, 10, 5);
        m0.observe(Cell::new(0, 0), CellState::Free);
        let first = p0.outgoing(&m0, 0);
        // Robot 1 hears it and acknowledges; robot 2 does not hear it.
        assert_eq!(p1.incoming(&msg(0, first), &mut m1, 1), 1);
        assert!(p1.wants_reply(1));
        let ack1 = p1.outgoing(&m1, 1);
        p0.incoming(&msg(1, ack1), &mut m0, 2);
        assert_eq!(p0.unacknowledged(), 1, "robot 2 has not acknowledged");
        assert!(!p0.has_news(&m0, 4));
        assert!(p0.has_news(&m0, 5), "timeout: resend");
        let again = p0.outgoing(&m0, 5);
        assert_eq!(p2.incoming(&msg(0, again.clone()), &mut m2, 6), 1);
        // Robot 1 hears the resend as a duplicate and acknowledges again.
        assert_eq!(p1.incoming(&msg(0, again), &mut m1, 6), 0);
        assert!(p1.wants_reply(6));
        let ack2 = p2.outgoing(&m2, 6);
        p0.incoming(&msg(2, ack2), &mut m0, 7);
        assert_eq!(p0.unacknowledged(), 0);
        assert!(!p0.has_news(&m0, 100));
        assert_eq!(m2, m0);
    }

    #[test]
    fn a_team_of_one_keeps_nothing() {
        let dims = Dims::new(2, 1);
        let mut m = LocalMap::new(dims);
        let mut p = AckAll::new(0, 1, 10, 5);
        m.observe(Cell::new(1, 0), CellState::Free);
        let _ = p.outgoing(&m, 0);
        assert_eq!(p.unacknowledged(), 0);
    }
}
