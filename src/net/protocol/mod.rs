//! Dissemination protocols: what map knowledge a pilot puts in its
//! broadcasts, and how it applies what it receives.
//!
//! A protocol lives inside one pilot and sees only that pilot's map and the
//! messages it received.

use super::{LogEntry, LogPayload, Message, Payload, RobotId};
use crate::geom::Cell;
use crate::map::Delta;
use crate::map::{CellState, LocalMap, Mark};
use serde::{Deserialize, Serialize};

mod ack;
mod nack;
pub mod registry;
pub(crate) mod seqset;

pub use ack::AckAll;
pub use nack::Nack;
pub use registry::{ProtocolFactory, RegisteredProtocol, register_protocol};

/// A dissemination protocol. Implement it to change what robots say about
/// their maps; the pilot calls it, the engine never does.
pub trait Protocol: Send {
    /// Its name, as a scenario's `comm.protocol` gives it.
    fn name(&self) -> &'static str;
    /// Does the robot have map news worth a broadcast?
    fn has_news(&self, map: &LocalMap, now: u64) -> bool;
    /// The map part of the next broadcast (called once per broadcast).
    fn outgoing(&mut self, map: &LocalMap, now: u64) -> Payload;
    /// Applies a received message's payload; returns the number of cells
    /// learnt. The whole message is given so that a protocol can react to
    /// the sender's state (its position, its intention).
    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, now: u64) -> usize;
    /// Broadcast at least every this many ticks, news or not (periodic full
    /// maps, version-vector heartbeats). `None`: only on news.
    fn heartbeat(&self) -> Option<u64> {
        None
    }
    /// Did a received message leave something to answer soon (a request,
    /// an acknowledgement owed)? The pilot then broadcasts without waiting
    /// for its next own event (still no faster than its broadcast period).
    fn wants_reply(&self, _now: u64) -> bool {
        false
    }
    /// The earliest change-log position of `map` this protocol may still
    /// read ([`LocalMap::delta_since`], [`LocalMap::has_own_changes_since`]);
    /// the pilot lets the map forget what lies before (its log is one entry
    /// per change, a MiB per robot on a 512² map). `None`, the default,
    /// keeps the whole log, which is always safe.
    fn needs_log_from(&self, _map: &LocalMap) -> Option<Mark> {
        None
    }
}

/// Each broadcast carries the cells the robot learnt since its previous
/// broadcast; receivers join them into their maps.
///
/// With `relay` (the default), "learnt" includes cells heard from others, so
/// every robot forwards each cell once, the first time it learns it: news
/// crosses a chain of robots that are each in range of the next, and the
/// echo dies out because a cell already known is not news. Without it, only
/// the robot's own observations are sent, and a robot out of range when they
/// were made never hears of them. Nothing is ever repeated, so a lost
/// message stays lost (protocols that repair losses implement this same
/// trait).
///
/// Intention repair (with `relay`): a sender announces its target. When a
/// receiver already knows that the target is no frontier (its neighbours are
/// known), in two messages running, the sender is chasing stale news, so the receiver's next
/// broadcast adds the known cells around that target, once per (sender,
/// target). This stops a robot from driving to a corner that its neighbours
/// explored before it came into their range.
#[derive(Clone, Debug)]
pub struct DeltaBroadcast {
    sent_up_to: Mark,
    relay: bool,
    /// Targets of peers to correct in the next broadcast.
    corrections: Vec<Cell>,
    /// The last target corrected for each peer, by id (grown as peers are
    /// heard: a search per stale intention heard was a twentieth of a
    /// 64-robot run).
    corrected: Vec<Option<Cell>>,
    /// The last stale target heard from each peer, by id.
    suspects: Vec<Option<Cell>>,
}

/// Cells around a stale target sent back to its robot (Chebyshev radius).
const REPAIR_RADIUS: i64 = 2;

impl Default for DeltaBroadcast {
    fn default() -> Self {
        DeltaBroadcast {
            sent_up_to: Mark::default(),
            relay: true,
            corrections: Vec::new(),
            corrected: Vec::new(),
            suspects: Vec::new(),
        }
    }
}

impl DeltaBroadcast {
    /// Own observations only: no forwarding, no intention repair.
    pub fn own_only() -> Self {
        DeltaBroadcast {
            relay: false,
            ..DeltaBroadcast::default()
        }
    }

    fn note_intention(&mut self, from: RobotId, target: Cell, map: &LocalMap) {
        if !self.relay || !map.dims().contains(target) {
            return;
        }
        let stale = match map.get(target) {
            CellState::Unknown => false,
            CellState::Free => !map.is_frontier(target),
            CellState::Obstacle | CellState::Conflict => true,
        };
        if !stale {
            return;
        }
        // The first message with a stale target is usually crossing our own
        // broadcast of the same cells: answer only if the next message from
        // that sender still aims there.
        let k = from as usize;
        if self.suspects.len() <= k {
            self.suspects.resize(k + 1, None);
            self.corrected.resize(k + 1, None);
        }
        let seen_before = self.suspects[k].replace(target) == Some(target);
        if !seen_before || self.corrected[k] == Some(target) {
            return;
        }
        self.corrected[k] = Some(target);
        if !self.corrections.contains(&target) {
            self.corrections.push(target);
        }
    }
}

impl Protocol for DeltaBroadcast {
    fn name(&self) -> &'static str {
        "delta"
    }
    fn needs_log_from(&self, _map: &LocalMap) -> Option<Mark> {
        Some(self.sent_up_to)
    }

    fn has_news(&self, map: &LocalMap, _now: u64) -> bool {
        if self.relay {
            map.mark() != self.sent_up_to || !self.corrections.is_empty()
        } else {
            map.has_own_changes_since(self.sent_up_to)
        }
    }

    fn outgoing(&mut self, map: &LocalMap, _now: u64) -> Payload {
        let mut d = map.delta_since(self.sent_up_to, !self.relay);
        self.sent_up_to = map.mark();
        let dims = map.dims();
        for t in self.corrections.drain(..) {
            for dy in -REPAIR_RADIUS..=REPAIR_RADIUS {
                for dx in -REPAIR_RADIUS..=REPAIR_RADIUS {
                    let (x, y) = (t.x as i64 + dx, t.y as i64 + dy);
                    if x < 0 || y < 0 || x >= dims.width as i64 || y >= dims.height as i64 {
                        continue;
                    }
                    let c = Cell::new(x as u32, y as u32);
                    if map.get(c).is_known() {
                        d.push_from(map, dims.index(c) as u32);
                    }
                }
            }
        }
        Payload::Delta(d)
    }

    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        let learnt = msg.payload.apply_to(map);
        if let Some(t) = msg.intention {
            self.note_intention(msg.from, t, map);
        }
        learnt
    }
}

/// Which protocol a scenario uses (`comm.protocol`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ProtocolSpec {
    /// [`DeltaBroadcast`]: what was learnt since the last broadcast,
    /// forwarded once, with intention repair (the default).
    #[default]
    Delta,
    /// [`FullMap`]: the whole map every `period` ticks.
    Full {
        /// Ticks between whole maps.
        period: u64,
    },
    /// [`ActionBuffer`]: the robot's last `k` numbered deltas, every
    /// broadcast (the study's action buffer, 7.2).
    Buffer {
        /// Deltas kept and sent.
        k: usize,
    },
    /// [`RadiusMap`]: the known cells within `radius` of the sender.
    Radius {
        /// Half the side of the square sent, in cells.
        radius: u32,
    },
    /// [`AntiEntropy`]: numbered deltas, version vectors every `period`
    /// ticks, and exactly the missing deltas sent to whoever lacks them.
    AntiEntropy {
        /// Ticks between version vectors.
        period: u64,
    },
    /// [`Nack`]: numbered deltas; a robot that sees a gap asks for the
    /// missing numbers, and whoever holds them among the last `history`
    /// deltas of that origin answers; unanswered requests are asked again
    /// after `timeout` ticks; vectors every `period` ticks.
    Nack {
        /// Ticks between version vectors.
        #[serde(default = "default_period")]
        period: u64,
        /// Deltas of each origin kept to answer requests.
        #[serde(default = "default_history")]
        history: usize,
        /// Ticks before an unanswered request is asked again.
        #[serde(default = "default_timeout")]
        timeout: u64,
    },
    /// [`AckAll`]: numbered deltas kept by their origin until every
    /// teammate acknowledged them, resent every `timeout` ticks;
    /// acknowledgements at least every `period` ticks.
    Ack {
        /// Ticks between acknowledgements at the latest.
        #[serde(default = "default_period")]
        period: u64,
        /// Ticks before unacknowledged deltas are sent again.
        #[serde(default = "default_timeout")]
        timeout: u64,
    },
    /// A protocol the program registered
    /// ([`register_protocol`]), by name:
    /// `registered("name")`.
    Registered(registry::RegisteredProtocol),
}

fn default_period() -> u64 {
    10
}
fn default_history() -> usize {
    256
}
fn default_timeout() -> u64 {
    20
}

impl ProtocolSpec {
    /// The names the CLI accepts.
    pub const NAMES: [&'static str; 7] = [
        "delta",
        "full",
        "buffer",
        "radius",
        "nack",
        "ack",
        "anti-entropy",
    ];

    /// A protocol by CLI name, with default parameters.
    pub fn by_name(name: &str) -> Result<ProtocolSpec, String> {
        match name {
            "delta" => Ok(ProtocolSpec::Delta),
            "full" => Ok(ProtocolSpec::Full { period: 10 }),
            "buffer" => Ok(ProtocolSpec::Buffer { k: 5 }),
            "radius" => Ok(ProtocolSpec::Radius { radius: 4 }),
            "anti-entropy" => Ok(ProtocolSpec::AntiEntropy { period: 10 }),
            "nack" => Ok(ProtocolSpec::Nack {
                period: default_period(),
                history: default_history(),
                timeout: default_timeout(),
            }),
            "ack" => Ok(ProtocolSpec::Ack {
                period: default_period(),
                timeout: default_timeout(),
            }),
            _ => registry::RegisteredProtocol::find(name)
                .map(ProtocolSpec::Registered)
                .ok_or_else(|| {
                    format!(
                        "unknown protocol `{name}`; valid protocols: {}",
                        Self::names().join(", ")
                    )
                }),
        }
    }

    /// Every name [`by_name`](Self::by_name) accepts: the built-in ones,
    /// then the registered ones in registration order.
    pub fn names() -> Vec<&'static str> {
        let mut all = Self::NAMES.to_vec();
        all.extend(registry::registered_names());
        all
    }

    /// The CLI name of the protocol.
    pub fn name(&self) -> &'static str {
        match self {
            ProtocolSpec::Delta => "delta",
            ProtocolSpec::Full { .. } => "full",
            ProtocolSpec::Buffer { .. } => "buffer",
            ProtocolSpec::Radius { .. } => "radius",
            ProtocolSpec::AntiEntropy { .. } => "anti-entropy",
            ProtocolSpec::Nack { .. } => "nack",
            ProtocolSpec::Ack { .. } => "ack",
            ProtocolSpec::Registered(p) => p.name(),
        }
    }

    /// Ticks a run keeps the radio going after every robot stopped, for a
    /// periodic protocol whose settings give none: it never falls silent.
    pub const DEFAULT_SETTLE_TICKS: u64 = 200;

    /// Does it broadcast periodically (so that runs end by `settle_ticks`)?
    pub fn periodic(&self) -> bool {
        match self {
            ProtocolSpec::Registered(p) => p.periodic(),
            _ => matches!(
                self,
                ProtocolSpec::Full { .. }
                    | ProtocolSpec::AntiEntropy { .. }
                    | ProtocolSpec::Nack { .. }
                    | ProtocolSpec::Ack { .. }
            ),
        }
    }

    /// A fresh protocol for robot `me` of a team of `team` robots (ids
    /// `0..team`).
    pub fn build(&self, me: RobotId, team: u32) -> Box<dyn Protocol> {
        match *self {
            ProtocolSpec::Delta => Box::new(DeltaBroadcast::default()),
            ProtocolSpec::Full { period } => Box::new(FullMap {
                period: period.max(1),
                sent_version: None,
            }),
            ProtocolSpec::Buffer { k } => Box::new(ActionBuffer::new(me, k.max(1))),
            ProtocolSpec::Radius { radius } => Box::new(RadiusMap {
                radius,
                sent_version: None,
            }),
            ProtocolSpec::AntiEntropy { period } => Box::new(AntiEntropy::new(me, period.max(1))),
            ProtocolSpec::Nack {
                period,
                history,
                timeout,
            } => Box::new(Nack::new(me, period, history, timeout)),
            ProtocolSpec::Ack { period, timeout } => {
                Box::new(AckAll::new(me, team, period, timeout))
            }
            ProtocolSpec::Registered(p) => p.build(me, team),
        }
    }
}

/// The whole known map, every `period` ticks (and on news): heavy, but any
/// robot that hears any later message catches up completely.
#[derive(Clone, Debug)]
pub struct FullMap {
    /// Ticks between whole maps.
    pub period: u64,
    sent_version: Option<usize>,
}

impl Protocol for FullMap {
    fn name(&self) -> &'static str {
        "full"
    }
    fn needs_log_from(&self, map: &LocalMap) -> Option<Mark> {
        Some(map.mark()) // whole maps or the latest own change: no log
    }
    fn has_news(&self, map: &LocalMap, _now: u64) -> bool {
        self.sent_version != Some(map.version())
    }
    fn outgoing(&mut self, map: &LocalMap, _now: u64) -> Payload {
        self.sent_version = Some(map.version());
        Payload::Delta(map.full_delta())
    }
    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        msg.payload.apply_to(map)
    }
    fn heartbeat(&self) -> Option<u64> {
        Some(self.period)
    }
}

/// The known cells within `radius` cells (Chebyshev) of the robot, on news:
/// a short disconnection is healed by the next message; what lies farther
/// is never repeated.
#[derive(Clone, Debug)]
pub struct RadiusMap {
    /// Half the side of the square sent, in cells.
    pub radius: u32,
    sent_version: Option<usize>,
}

impl Protocol for RadiusMap {
    fn name(&self) -> &'static str {
        "radius"
    }
    fn needs_log_from(&self, map: &LocalMap) -> Option<Mark> {
        Some(map.mark()) // whole maps or the latest own change: no log
    }
    fn has_news(&self, map: &LocalMap, _now: u64) -> bool {
        self.sent_version != Some(map.version())
    }
    fn outgoing(&mut self, map: &LocalMap, _now: u64) -> Payload {
        self.sent_version = Some(map.version());
        // The robot's own cell is the last it observed itself; the pilot
        // sends its position with every message, but the protocol only has
        // the map, so it centres on the last own change.
        let dims = map.dims();
        let centre = map
            .last_own_change()
            .map(|i| dims.cell(i))
            .unwrap_or(Cell::new(0, 0));
        // The square clamped to the map (the same cells in the same order
        // as the whole square with the outside skipped, for the cost of
        // the inside only).
        let r = self.radius as i64;
        let (cx, cy) = (centre.x as i64, centre.y as i64);
        let mut cells = Vec::new();
        for y in (cy - r).max(0)..=(cy + r).min(dims.height as i64 - 1) {
            for x in (cx - r).max(0)..=(cx + r).min(dims.width as i64 - 1) {
                let c = Cell::new(x as u32, y as u32);
                let st = map.get(c);
                if st.is_known() {
                    cells.push((dims.index(c) as u32, st));
                }
            }
        }
        Payload::Delta(map.delta_of(cells))
    }
    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        msg.payload.apply_to(map)
    }
}

/// The study's action buffer (7.2): each broadcast carries the robot's last
/// `k` deltas of its own observations, numbered; a receiver applies the
/// numbers it has not applied yet. Redundancy heals isolated losses; a
/// delta lost `k` times in a row, or sent while nobody listened, is lost.
#[derive(Clone, Debug)]
pub struct ActionBuffer {
    me: RobotId,
    k: usize,
    next_seq: u32,
    sent_up_to: Mark,
    buffer: std::collections::VecDeque<LogEntry>,
    /// Numbers applied, per origin (sorted by origin).
    applied: Vec<(RobotId, std::collections::BTreeSet<u32>)>,
}

impl ActionBuffer {
    /// Robot `me`'s buffer of its last `k` deltas.
    pub fn new(me: RobotId, k: usize) -> Self {
        ActionBuffer {
            me,
            k,
            next_seq: 0,
            sent_up_to: Mark::default(),
            buffer: Default::default(),
            applied: Vec::new(),
        }
    }
}

impl Protocol for ActionBuffer {
    fn name(&self) -> &'static str {
        "buffer"
    }
    fn needs_log_from(&self, _map: &LocalMap) -> Option<Mark> {
        Some(self.sent_up_to)
    }
    fn has_news(&self, map: &LocalMap, _now: u64) -> bool {
        map.has_own_changes_since(self.sent_up_to)
    }
    fn outgoing(&mut self, map: &LocalMap, _now: u64) -> Payload {
        let d = map.delta_since(self.sent_up_to, true);
        self.sent_up_to = map.mark();
        if !d.is_empty() {
            self.buffer.push_back(LogEntry {
                origin: self.me,
                seq: self.next_seq,
                delta: d,
            });
            self.next_seq += 1;
            while self.buffer.len() > self.k {
                self.buffer.pop_front();
            }
        }
        Payload::Log(LogPayload {
            entries: self.buffer.iter().cloned().collect(),
            vector: Vec::new(),
            requests: Vec::new(),
        })
    }
    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        let Payload::Log(l) = &msg.payload else {
            return msg.payload.apply_to(map);
        };
        let mut learnt = 0;
        for e in &l.entries {
            let k = match self.applied.binary_search_by_key(&e.origin, |a| a.0) {
                Ok(k) => k,
                Err(k) => {
                    self.applied.insert(k, (e.origin, Default::default()));
                    k
                }
            };
            // Stamps already applied are skipped without looking at cells.
            if self.applied[k].1.insert(e.seq) {
                learnt += map.apply(&e.delta);
            }
        }
        learnt
    }
}

/// Anti-entropy over delta-state CRDTs (Almeida et al. 2018): every delta a
/// robot observes is numbered and kept, by every robot that learns it;
/// every broadcast carries the sender's version vector (how many deltas of
/// each origin it holds, without a gap), and a robot that hears a
/// neighbour lacking deltas it holds sends exactly those. Heartbeats every
/// `period` ticks keep vectors flowing, so that a robot heard again after a
/// partition catches up, and every map converges to the union once robots
/// can hear each other.
#[derive(Clone, Debug)]
pub struct AntiEntropy {
    me: RobotId,
    /// Ticks between version vectors.
    pub period: u64,
    sent_up_to: Mark,
    /// Deltas held, per origin (sorted by origin).
    log: Vec<(RobotId, OriginLog)>,
    /// Per origin (sorted), the numbers `from..to` owed to neighbours that
    /// lack them: the union of what every neighbour heard lacks, which is
    /// one interval since every gap ends at what this robot holds.
    owed: Vec<(RobotId, u32, u32)>,
}

/// One origin's deltas held by a robot, by sequence number.
#[derive(Clone, Debug, Default)]
struct OriginLog {
    deltas: Vec<Option<Delta>>,
    /// How many from 0 are held without a gap (kept up to date rather than
    /// counted, since every message carries it).
    contiguous: u32,
}

impl OriginLog {
    fn insert(&mut self, seq: u32, d: &Delta) -> bool {
        let i = seq as usize;
        if self.deltas.len() <= i {
            self.deltas.resize(i + 1, None);
        }
        if self.deltas[i].is_some() {
            return false;
        }
        self.deltas[i] = Some(d.clone());
        while self
            .deltas
            .get(self.contiguous as usize)
            .is_some_and(|d| d.is_some())
        {
            self.contiguous += 1;
        }
        true
    }
}

impl AntiEntropy {
    /// Robot `me`'s protocol, with version vectors every `period` ticks.
    pub fn new(me: RobotId, period: u64) -> Self {
        AntiEntropy {
            me,
            period,
            sent_up_to: Mark::default(),
            log: Vec::new(),
            owed: Vec::new(),
        }
    }

    fn slot(&mut self, origin: RobotId) -> &mut OriginLog {
        let k = match self.log.binary_search_by_key(&origin, |e| e.0) {
            Ok(k) => k,
            Err(k) => {
                self.log.insert(k, (origin, OriginLog::default()));
                k
            }
        };
        &mut self.log[k].1
    }

    fn vector(&self) -> Vec<(RobotId, u32)> {
        self.log.iter().map(|(o, l)| (*o, l.contiguous)).collect()
    }
}

/// At most this many repaired entries go out in one message (anti-entropy,
/// nack, ack), so that a long catch-up is spread over several broadcasts.
const MAX_ENTRIES_PER_MESSAGE: usize = 64;

impl Protocol for AntiEntropy {
    fn name(&self) -> &'static str {
        "anti-entropy"
    }
    fn needs_log_from(&self, _map: &LocalMap) -> Option<Mark> {
        Some(self.sent_up_to)
    }
    fn has_news(&self, map: &LocalMap, _now: u64) -> bool {
        map.has_own_changes_since(self.sent_up_to) || !self.owed.is_empty()
    }
    fn outgoing(&mut self, map: &LocalMap, _now: u64) -> Payload {
        let d = map.delta_since(self.sent_up_to, true);
        self.sent_up_to = map.mark();
        let me = self.me;
        let mut entries = Vec::new();
        let mut own_seq = None;
        if !d.is_empty() {
            let own = self.slot(me);
            let seq = own.deltas.len() as u32;
            own.insert(seq, &d);
            own_seq = Some(seq);
            entries.push(LogEntry {
                origin: me,
                seq,
                delta: d,
            });
        }
        // Owed entries in (origin, seq) order, up to the cap; what is left
        // waits for the next message.
        let mut budget = MAX_ENTRIES_PER_MESSAGE;
        for (origin, from, to) in self.owed.iter_mut() {
            let Ok(k) = self.log.binary_search_by_key(origin, |e| e.0) else {
                *from = *to;
                continue;
            };
            while *from < *to && budget > 0 {
                let seq = *from;
                *from += 1;
                if *origin == me && own_seq == Some(seq) {
                    continue; // already in this message
                }
                if let Some(Some(delta)) = self.log[k].1.deltas.get(seq as usize) {
                    entries.push(LogEntry {
                        origin: *origin,
                        seq,
                        delta: delta.clone(),
                    });
                    budget -= 1;
                }
            }
        }
        self.owed.retain(|&(_, from, to)| from < to);
        Payload::Log(LogPayload {
            entries,
            vector: self.vector(),
            requests: Vec::new(),
        })
    }
    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        let Payload::Log(l) = &msg.payload else {
            return msg.payload.apply_to(map);
        };
        let mut learnt = 0;
        for e in &l.entries {
            if self.slot(e.origin).insert(e.seq, &e.delta) {
                learnt += map.apply(&e.delta);
            }
        }
        // What does the sender lack that this robot holds? Owe it.
        let theirs = &l.vector;
        for (origin, log) in &self.log {
            let have = log.contiguous;
            let they = theirs.iter().find(|t| t.0 == *origin).map_or(0, |t| t.1);
            if they >= have {
                continue;
            }
            match self.owed.binary_search_by_key(origin, |o| o.0) {
                Ok(k) => {
                    let o = &mut self.owed[k];
                    o.1 = o.1.min(they);
                    o.2 = o.2.max(have);
                }
                Err(k) => self.owed.insert(k, (*origin, they, have)),
            }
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
    use crate::map::Delta;

    fn msg(from: RobotId, intention: Option<Cell>, d: Delta) -> Message {
        Message {
            intention,
            ..Message::new(from, 0, Cell::new(0, 0), Payload::Delta(d))
        }
    }

    #[test]
    fn a_stale_intention_is_answered_once_with_the_cells_around_it() {
        let dims = crate::geom::Dims::new(6, 1);
        let mut mine = LocalMap::new(dims);
        for x in 0..6 {
            mine.observe(Cell::new(x, 0), CellState::Free);
        }
        let mut p = DeltaBroadcast::default();
        let _ = p.outgoing(&mine, 0);
        assert!(!p.has_news(&mine, 0));
        // Robot 3 heads for (4, 0), which this robot knows is no frontier:
        // once may be a crossing message, twice is stale news.
        p.incoming(
            &msg(3, Some(Cell::new(4, 0)), Delta::default()),
            &mut mine,
            0,
        );
        assert!(!p.has_news(&mine, 0));
        p.incoming(
            &msg(3, Some(Cell::new(4, 0)), Delta::default()),
            &mut mine,
            0,
        );
        assert!(p.has_news(&mine, 0));
        let Payload::Delta(d) = p.outgoing(&mine, 0) else {
            panic!("delta payload")
        };
        let cells: Vec<u32> = d.cells().iter().map(|c| c.0).collect();
        assert_eq!(cells, vec![2, 3, 4, 5]);
        // The same stale target again: no second answer.
        p.incoming(
            &msg(3, Some(Cell::new(4, 0)), Delta::default()),
            &mut mine,
            0,
        );
        assert!(!p.has_news(&mine, 0));
    }
}
