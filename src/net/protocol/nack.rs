//! Negative acknowledgements: receivers ask for what they miss.

use super::seqset::SeqSet;
use super::{MAX_ENTRIES_PER_MESSAGE, Protocol};
use crate::map::{Delta, LocalMap, Mark};
use crate::net::{LogEntry, LogPayload, Message, Payload, RobotId, SeqRange};
use std::collections::{BTreeMap, BTreeSet, VecDeque};

/// At most this many missing numbers are asked for in one message, and a
/// received request is read up to this many numbers per range, so that a
/// robot far behind (or a corrupt count) cannot make one message huge.
const MAX_REQUESTED_PER_MESSAGE: u32 = 256;

/// The study's NACK scheme (7.2), receiver-driven: every robot numbers the
/// deltas it observes, per origin; every message carries the sender's
/// vector of "one past the highest number I know exists" per origin. A
/// robot that sees a number it lacks (a gap in what it received, or a
/// vector that runs ahead of it) asks for it; whoever holds it (the origin
/// or any robot that received it and still has it among the last `history`
/// deltas of that origin) sends it in its next message. A robot that hears
/// a request it cannot answer because its history dropped the delta
/// forwards the request, so that a holder farther away hears it. Requests
/// not answered within `timeout` ticks are asked again.
///
/// Two suppressions keep the traffic down, as in SRM: a robot that hears
/// another robot answer a request drops its own pending answer, and a robot
/// that hears another robot ask for a number it lacks too counts it as
/// asked.
///
/// Heartbeats every `period` ticks keep vectors flowing, so that the last
/// delta of an origin, when lost, is noticed too. A delta that every holder
/// has pushed out of its history before anyone asked is lost for good; with
/// the default `history` of 256 that takes a long partition.
#[derive(Clone, Debug)]
pub struct Nack {
    me: RobotId,
    /// Ticks between version vectors.
    pub period: u64,
    /// Deltas of each origin kept to answer requests.
    pub history: usize,
    /// Ticks before an unanswered request is asked again.
    pub timeout: u64,
    sent_up_to: Mark,
    origins: BTreeMap<RobotId, Origin>,
    /// Answers to send: deltas this robot holds and someone asked for.
    owed: BTreeSet<(RobotId, u32)>,
    /// Requests to forward, and when each was last forwarded.
    forward: BTreeSet<(RobotId, u32)>,
    forwarded_at: BTreeMap<(RobotId, u32), u64>,
    /// (tick, origin, seq): when an asked, still missing number may be
    /// asked again, so that checking for due requests does not scan every
    /// gap (a robot far behind lacks thousands). Every retry is scheduled
    /// `timeout` after the current tick, so pushing at the back keeps the
    /// queue in time order; entries made stale by a later schedule or by
    /// the delta's arrival are skipped when they reach the front. (A
    /// B-tree here cost 60% of a Berlin run with 8 robots: `essaim run
    /// tests/data/movingai/Berlin_1_256.map --robots 8 --protocol nack
    /// --loss 0.3`.)
    retries: VecDeque<(u64, RobotId, u32)>,
}

#[derive(Clone, Debug, Default)]
struct Origin {
    held: SeqSet,
    /// One past the highest number known to exist.
    seen: u32,
    /// The last `history` deltas held, by number.
    history: BTreeMap<u32, Delta>,
    /// Every missing number below this has been asked for (by this robot,
    /// or by another robot this one heard); at and above, up to `seen`,
    /// the first is missing and never asked: a request is due now.
    asked_below: u32,
    /// When each asked, still missing number may be asked again, by
    /// number (`NEVER`: not asked).
    retry_at: Vec<u64>,
}

const NEVER: u64 = u64::MAX;

impl Origin {
    fn retry_at(&self, seq: u32) -> u64 {
        self.retry_at.get(seq as usize).copied().unwrap_or(NEVER)
    }

    fn set_retry(&mut self, seq: u32, at: u64) {
        let i = seq as usize;
        if self.retry_at.len() <= i {
            self.retry_at.resize(i + 1, NEVER);
        }
        self.retry_at[i] = at;
    }

    /// Moves `asked_below` past numbers held or already asked for.
    fn normalize(&mut self) {
        while self.asked_below < self.seen
            && (self.held.contains(self.asked_below) || self.retry_at(self.asked_below) != NEVER)
        {
            self.asked_below += 1;
        }
    }
}

impl Nack {
    /// Robot `me`'s protocol: vectors at least every `period` ticks, the
    /// last `history` deltas of each origin kept for answers, requests
    /// asked again after `timeout` ticks (each at least 1).
    pub fn new(me: RobotId, period: u64, history: usize, timeout: u64) -> Self {
        Nack {
            me,
            period: period.max(1),
            history: history.max(1),
            timeout: timeout.max(1),
            sent_up_to: Mark::default(),
            origins: BTreeMap::new(),
            owed: BTreeSet::new(),
            forward: BTreeSet::new(),
            forwarded_at: BTreeMap::new(),
            retries: VecDeque::new(),
        }
    }

    /// Number `seq` of `origin` may be asked (again) at `at`.
    fn schedule_retry(&mut self, origin: RobotId, seq: u32, at: u64) {
        let st = self.origins.entry(origin).or_default();
        st.set_retry(seq, at);
        self.retries.push_back((at, origin, seq));
        st.normalize();
    }

    /// Is this queued retry still the one in force, for a delta still
    /// missing?
    fn live(&self, &(t, o, seq): &(u64, RobotId, u32)) -> bool {
        self.origins
            .get(&o)
            .is_some_and(|st| st.retry_at(seq) == t && !st.held.contains(seq))
    }

    /// Drops stale retries from the front, so that the front is the next
    /// retry really due.
    fn clean_front(&mut self) {
        while let Some(r) = self.retries.front() {
            if self.live(r) {
                break;
            }
            self.retries.pop_front();
        }
    }

    fn keep(history: usize, o: &mut Origin, seq: u32, delta: Delta) {
        o.history.insert(seq, delta);
        while o.history.len() > history {
            o.history.pop_first();
        }
    }

    fn request_due(&self, now: u64) -> bool {
        self.retries.front().is_some_and(|r| r.0 <= now)
            || self
                .origins
                .iter()
                .any(|(&o, st)| o != self.me && st.asked_below < st.seen)
    }

    /// Builds the requests of the next message: numbers whose retry is due,
    /// then numbers never asked for; stamps them with their next retry.
    fn requests(&mut self, now: u64) -> Vec<SeqRange> {
        let mut asks: Vec<(RobotId, u32)> = Vec::new();
        let budget = MAX_REQUESTED_PER_MESSAGE as usize;
        while asks.len() < budget {
            self.clean_front();
            let Some(&(t, o, seq)) = self.retries.front() else {
                break;
            };
            if t > now {
                break;
            }
            self.retries.pop_front();
            asks.push((o, seq));
            self.schedule_retry(o, seq, now + self.timeout);
        }
        let me = self.me;
        let origins: Vec<RobotId> = self.origins.keys().copied().filter(|&o| o != me).collect();
        for o in origins {
            loop {
                let st = &self.origins[&o];
                if asks.len() >= budget || st.asked_below >= st.seen {
                    break;
                }
                let seq = st.asked_below;
                asks.push((o, seq));
                self.schedule_retry(o, seq, now + self.timeout);
            }
        }
        for (o, seq) in std::mem::take(&mut self.forward) {
            self.forwarded_at.insert((o, seq), now);
            asks.push((o, seq));
        }
        asks.sort_unstable();
        asks.dedup();
        let mut ranges: Vec<SeqRange> = Vec::new();
        for (origin, seq) in asks {
            match ranges.last_mut() {
                Some(r) if r.origin == origin && r.first + r.count == seq => r.count += 1,
                _ => ranges.push(SeqRange {
                    origin,
                    first: seq,
                    count: 1,
                }),
            }
        }
        ranges
    }
}

impl Protocol for Nack {
    fn name(&self) -> &'static str {
        "nack"
    }
    fn needs_log_from(&self, _map: &LocalMap) -> Option<Mark> {
        Some(self.sent_up_to)
    }

    fn has_news(&self, map: &LocalMap, now: u64) -> bool {
        map.has_own_changes_since(self.sent_up_to) || self.wants_reply(now)
    }

    fn wants_reply(&self, now: u64) -> bool {
        !self.owed.is_empty() || !self.forward.is_empty() || self.request_due(now)
    }

    fn outgoing(&mut self, map: &LocalMap, now: u64) -> Payload {
        let d = map.delta_since(self.sent_up_to, true);
        self.sent_up_to = map.mark();
        let (me, history) = (self.me, self.history);
        let mut entries = Vec::new();
        if !d.is_empty() {
            let own = self.origins.entry(me).or_default();
            let seq = own.seen;
            own.seen += 1;
            own.held.insert(seq);
            Self::keep(history, own, seq, d.clone());
            entries.push(LogEntry {
                origin: me,
                seq,
                delta: d,
            });
        }
        while entries.len() < MAX_ENTRIES_PER_MESSAGE {
            let Some((o, s)) = self.owed.pop_first() else {
                break;
            };
            if let Some(delta) = self.origins.get(&o).and_then(|st| st.history.get(&s)) {
                entries.push(LogEntry {
                    origin: o,
                    seq: s,
                    delta: delta.clone(),
                });
            }
        }
        let requests = self.requests(now);
        self.clean_front();
        Payload::Log(LogPayload {
            entries,
            vector: self
                .origins
                .iter()
                .filter(|(_, st)| st.seen > 0)
                .map(|(&o, st)| (o, st.seen))
                .collect(),
            requests,
        })
    }

    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, now: u64) -> usize {
        let Payload::Log(l) = &msg.payload else {
            return msg.payload.apply_to(map);
        };
        let (me, history) = (self.me, self.history);
        let mut learnt = 0;
        for e in &l.entries {
            // Someone answered: no need to answer or forward it too.
            self.owed.remove(&(e.origin, e.seq));
            self.forward.remove(&(e.origin, e.seq));
            let st = self.origins.entry(e.origin).or_default();
            if e.origin != me {
                st.seen = st.seen.max(e.seq.saturating_add(1));
            }
            if st.held.insert(e.seq) {
                learnt += map.apply(&e.delta);
                st.set_retry(e.seq, NEVER);
                Self::keep(history, st, e.seq, e.delta.clone());
            }
            st.normalize();
        }
        for &(o, n) in &l.vector {
            if o != me {
                let st = self.origins.entry(o).or_default();
                st.seen = st.seen.max(n);
                st.normalize();
            }
        }
        for r in &l.requests {
            let end = r
                .first
                .saturating_add(r.count.min(MAX_REQUESTED_PER_MESSAGE));
            let st = self.origins.entry(r.origin).or_default();
            if r.origin != me {
                st.seen = st.seen.max(end);
                st.normalize();
            }
            for s in r.first..end {
                let st = &self.origins[&r.origin];
                if st.history.contains_key(&s) {
                    self.owed.insert((r.origin, s));
                } else if st.held.contains(s) {
                    let recent = self
                        .forwarded_at
                        .get(&(r.origin, s))
                        .is_some_and(|&t| now < t + self.timeout);
                    if !recent {
                        self.forward.insert((r.origin, s));
                    }
                } else if r.origin != me && st.retry_at(s) == NEVER {
                    // Missing here too and not asked yet: the request just
                    // heard asks for both of us. (One already asked keeps
                    // its retry time: postponing every number of every
                    // request heard costs more than the rare extra ask.)
                    self.schedule_retry(r.origin, s, now + self.timeout);
                }
            }
        }
        self.clean_front();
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

    fn log(p: &Payload) -> &LogPayload {
        match p {
            Payload::Log(l) => l,
            _ => panic!("log payload"),
        }
    }

    #[test]
    fn a_gap_is_asked_for_and_answered_by_a_third_robot() {
        let dims = Dims::new(8, 1);
        let (mut m0, mut m1, mut m2) = (
            LocalMap::new(dims),
            LocalMap::new(dims),
            LocalMap::new(dims),
        );
        let mut p0 = Nack::new(0, 10, 16, 5);
        let mut p1 = Nack::new(1, 10, 16, 5);
        let mut p2 = Nack::new(2, 10, 16, 5);
        // Robot 0 sends deltas 0, 1, 2; robot 1 hears them all, robot 2
        // loses delta 1.
        let mut sent = Vec::new();
        for x in 0..3 {
            m0.observe(Cell::new(x, 0), CellState::Free);
            sent.push(p0.outgoing(&m0, x as u64));
        }
        for (k, p) in sent.iter().enumerate() {
            p1.incoming(&msg(0, p.clone()), &mut m1, k as u64);
            if k != 1 {
                p2.incoming(&msg(0, p.clone()), &mut m2, k as u64);
            }
        }
        assert!(p2.wants_reply(3), "robot 2 saw the gap");
        let ask = p2.outgoing(&m2, 3);
        assert_eq!(
            log(&ask).requests,
            vec![SeqRange {
                origin: 0,
                first: 1,
                count: 1
            }]
        );
        assert!(!p2.wants_reply(4), "asked: wait for the timeout");
        assert!(p2.wants_reply(8), "timed out: ask again");
        // Robot 1 holds delta 1 and answers; robot 0, hearing the answer,
        // drops its own.
        p1.incoming(&msg(2, ask.clone()), &mut m1, 4);
        p0.incoming(&msg(2, ask), &mut m0, 4);
        assert!(p1.wants_reply(4) && p0.wants_reply(4));
        let answer = p1.outgoing(&m1, 4);
        assert_eq!(log(&answer).entries.len(), 1);
        p0.incoming(&msg(1, answer.clone()), &mut m0, 5);
        assert!(!p0.wants_reply(5), "answer suppressed");
        assert_eq!(p2.incoming(&msg(1, answer), &mut m2, 5), 1);
        assert!(!p2.wants_reply(20));
        assert_eq!(m2, m0);
    }

    #[test]
    fn a_lost_last_delta_is_noticed_from_a_vector() {
        let dims = Dims::new(4, 1);
        let (mut m0, mut m1) = (LocalMap::new(dims), LocalMap::new(dims));
        let mut p0 = Nack::new(0, 10, 16, 5);
        let mut p1 = Nack::new(1, 10, 16, 5);
        m0.observe(Cell::new(0, 0), CellState::Free);
        let _lost = p0.outgoing(&m0, 0);
        assert!(!p1.wants_reply(1));
        // A heartbeat without entries says delta 0 exists.
        let beat = p0.outgoing(&m0, 10);
        assert!(log(&beat).entries.is_empty());
        p1.incoming(&msg(0, beat), &mut m1, 10);
        assert!(p1.wants_reply(10));
        let ask = p1.outgoing(&m1, 10);
        p0.incoming(&msg(1, ask), &mut m0, 11);
        let answer = p0.outgoing(&m0, 11);
        assert_eq!(p1.incoming(&msg(0, answer), &mut m1, 12), 1);
        assert_eq!(m1, m0);
    }

    #[test]
    fn a_request_for_a_delta_out_of_history_is_forwarded_once_per_timeout() {
        let dims = Dims::new(8, 1);
        let (mut m0, mut m1) = (LocalMap::new(dims), LocalMap::new(dims));
        let mut p0 = Nack::new(0, 10, 2, 5);
        let mut p1 = Nack::new(1, 10, 2, 5);
        for x in 0..4 {
            m0.observe(Cell::new(x, 0), CellState::Free);
            let p = p0.outgoing(&m0, x as u64);
            p1.incoming(&msg(0, p), &mut m1, x as u64);
        }
        // Robot 1 kept deltas 2 and 3 only; robot 2 asks for delta 0.
        let ask = Payload::Log(LogPayload {
            entries: vec![],
            vector: vec![],
            requests: vec![SeqRange {
                origin: 0,
                first: 0,
                count: 1,
            }],
        });
        p1.incoming(&msg(2, ask.clone()), &mut m1, 10);
        let fwd = p1.outgoing(&m1, 10);
        assert_eq!(log(&fwd).requests, log(&ask).requests);
        p1.incoming(&msg(2, ask.clone()), &mut m1, 11);
        assert!(!p1.wants_reply(11), "forwarded moments ago");
        p1.incoming(&msg(2, ask), &mut m1, 16);
        assert!(p1.wants_reply(16));
    }
}
