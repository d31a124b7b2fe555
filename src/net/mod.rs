//! The radio (the study's NET): what robots say to each other, who hears it,
//! and what a robot puts in its messages.
//!
//! * [`Message`] and [`Payload`]: the wire vocabulary, each with a defined
//!   [`wire_size`](Message::wire_size).
//! * [`protocol`]: dissemination protocols, which decide what map knowledge a
//!   message carries and how a receiver applies it: [`DeltaBroadcast`],
//!   [`FullMap`], [`ActionBuffer`], [`RadiusMap`], [`Nack`], [`AckAll`],
//!   [`AntiEntropy`], behind the [`Protocol`] trait.
//!
//! Who hears a broadcast, when and with what loss is physics, not
//! knowledge: the channel models live with the true world, in
//! [`world::channel`](crate::world::channel). A protocol runs inside a
//! pilot and sees only that pilot's map; this module imports neither the
//! world nor the pilots.

pub mod protocol;

pub use protocol::{
    AckAll, ActionBuffer, AntiEntropy, DeltaBroadcast, FullMap, Nack, Protocol, ProtocolSpec,
    RadiusMap, register_protocol,
};

use crate::geom::Cell;
use crate::map::Delta;
use serde::{Deserialize, Serialize};

pub use crate::ids::RobotId;

/// One broadcast.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Message {
    /// The sender.
    pub from: RobotId,
    /// Per-sender sequence number, from 0.
    pub seq: u32,
    /// Where the sender believes it stands.
    pub position: Cell,
    /// The sender's current target, if any.
    pub intention: Option<Cell>,
    /// A cell the sender tried to enter and found another robot on: a
    /// request to whoever stands there to make way.
    pub blocked_by: Option<Cell>,
    /// The map knowledge it carries.
    pub payload: Payload,
    /// Messages of the sender's strategy (auction announcements, bids...),
    /// opaque to the radio and to the other strategies.
    pub strategy: Vec<StrategyMessage>,
}

/// A message a strategy sends to the same strategy on other robots: a kind
/// and up to 255 integers, so that a new strategy can talk without a change
/// to the message type. Cells travel as flat indices (`y * width + x`).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct StrategyMessage {
    /// What the message is, as the strategy numbers its kinds.
    pub kind: u8,
    /// Its integers.
    pub values: Vec<u32>,
}

impl StrategyMessage {
    /// Kind byte, value count byte, 4 bytes a value.
    pub fn wire_size(&self) -> usize {
        2 + 4 * self.values.len().min(255)
    }
}

/// What a message carries besides the sender's state.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Payload {
    /// Map cells, applied by the lattice join.
    Delta(Delta),
    /// Numbered deltas and bookkeeping, for the protocols that repair
    /// losses (action buffer, anti-entropy).
    Log(LogPayload),
}

/// One numbered delta: the `seq`-th batch of cells `origin` observed.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct LogEntry {
    /// The robot that observed the cells.
    pub origin: RobotId,
    /// The origin's delta number, from 0.
    pub seq: u32,
    /// The cells.
    pub delta: Delta,
}

/// Numbered deltas, the sender's version vector, and the numbers it asks
/// for. What the vector counts depends on the protocol: deltas held
/// without a gap (anti-entropy, ack: a cumulative acknowledgement), or
/// deltas known to exist (nack: one past the highest number seen).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct LogPayload {
    /// Numbered deltas.
    pub entries: Vec<LogEntry>,
    /// (origin, count) pairs, by origin: the sender's version vector.
    pub vector: Vec<(RobotId, u32)>,
    /// Deltas the sender lacks and asks whoever holds them to send (nack).
    pub requests: Vec<SeqRange>,
}

/// Deltas `first .. first + count` of `origin`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SeqRange {
    /// Whose deltas.
    pub origin: RobotId,
    /// The first number.
    pub first: u32,
    /// How many.
    pub count: u32,
}

impl Payload {
    /// Joins every map cell the payload carries into `map`; returns the
    /// number of cells that changed. Any protocol can apply any payload
    /// this way, so mixed teams still share maps.
    pub fn apply_to(&self, map: &mut crate::map::LocalMap) -> usize {
        match self {
            Payload::Delta(d) => map.apply(d),
            Payload::Log(l) => l.entries.iter().map(|e| map.apply(&e.delta)).sum(),
        }
    }

    /// Every map cell the payload carries.
    pub fn cells(&self) -> usize {
        match self {
            Payload::Delta(d) => d.len(),
            Payload::Log(l) => l.entries.iter().map(|e| e.delta.len()).sum(),
        }
    }
}

impl Message {
    /// A message carrying only a payload: no intention, no request to make
    /// way, no strategy messages. What a protocol test needs.
    pub fn new(from: RobotId, seq: u32, position: Cell, payload: Payload) -> Message {
        Message {
            from,
            seq,
            position,
            intention: None,
            blocked_by: None,
            payload,
            strategy: Vec::new(),
        }
    }

    /// Size in bytes of the message on the wire, with this layout
    /// (little-endian, no padding):
    ///
    /// | field | bytes |
    /// |---|---|
    /// | sender id | 2 |
    /// | sequence number | 4 |
    /// | position (x, y as u16) | 4 |
    /// | intention: flag, then x, y if present | 1 (+4) |
    /// | blocked_by: flag, then x, y if present | 1 (+4) |
    /// | strategy messages: count, then each as kind (1), value count (1), values (4 each) | 1 + Σ(2 + 4·k) |
    /// | payload tag | 1 |
    /// | delta: cell count (u32), then per cell a u32 holding the flat index (30 bits) and the state (2 bits) | 4 + 4·n |
    pub fn wire_size(&self) -> usize {
        let opt = |o: &Option<Cell>| if o.is_some() { 5 } else { 1 };
        2 + 4
            + 4
            + opt(&self.intention)
            + opt(&self.blocked_by)
            + 1
            + self
                .strategy
                .iter()
                .map(StrategyMessage::wire_size)
                .sum::<usize>()
            + 1
            + self.payload.wire_size()
    }
}

impl Payload {
    /// Delta: count (4) and 4 bytes a cell. Log: entry count (2), each
    /// entry origin (2), seq (4), cell count (4), cells (4 each); then the
    /// vector: count (2), 6 bytes an origin; then the requests: count (2),
    /// 10 bytes a range.
    pub fn wire_size(&self) -> usize {
        match self {
            Payload::Delta(d) => d.wire_size(),
            Payload::Log(l) => {
                2 + l
                    .entries
                    .iter()
                    .map(|e| 2 + 4 + e.delta.wire_size())
                    .sum::<usize>()
                    + 2
                    + 6 * l.vector.len()
                    + 2
                    + 10 * l.requests.len()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::CellState;

    #[test]
    fn wire_size_follows_the_layout() {
        let mut m = Message {
            from: 1,
            seq: 0,
            position: Cell::new(3, 4),
            intention: None,
            blocked_by: None,
            payload: Payload::Delta(Delta::default()),
            strategy: Vec::new(),
        };
        assert_eq!(m.wire_size(), 2 + 4 + 4 + 1 + 1 + 1 + 1 + 4);
        m.intention = Some(Cell::new(0, 0));
        m.payload = Payload::Delta(Delta::new(vec![
            (5, CellState::Free),
            (6, CellState::Obstacle),
        ]));
        assert_eq!(m.wire_size(), 18 + 4 + 8);
        m.strategy.push(StrategyMessage {
            kind: 1,
            values: vec![7, 9],
        });
        assert_eq!(m.wire_size(), 30 + 2 + 8);
    }
}
