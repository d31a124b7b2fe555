//! The event trace of a run: every order, acknowledgement, observation,
//! broadcast, reception and decision, in order, and the hash that pins it.
//!
//! Owns the event type, the stable hasher and the sinks. Records what
//! happened; never changes it.

use crate::body::{Ack, Order};
use crate::ids::RobotId;
use crate::pilot::Note;
use serde::Serialize;
use std::hash::{Hash, Hasher};
use std::io::Write;

/// One event of a run, as written to a `--trace` file (one JSON object per
/// line, tagged by `event`).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum TraceEvent {
    /// A pilot sent an order to its body.
    Order {
        /// The tick it happened at.
        tick: u64,
        /// The robot it happened to.
        robot: RobotId,
        /// The order.
        order: Order,
    },
    /// A body acknowledged an order.
    Ack {
        /// The tick it happened at.
        tick: u64,
        /// The robot it happened to.
        robot: RobotId,
        /// What the body answered.
        ack: Ack,
    },
    /// A sensor reading: cells observed, and how many of them no robot had
    /// observed before.
    Observe {
        /// The tick it happened at.
        tick: u64,
        /// The robot it happened to.
        robot: RobotId,
        /// Cells read.
        cells: u32,
        /// Of them, cells no robot had observed before.
        new_to_swarm: u32,
    },
    /// A broadcast: its size, the map cells and strategy messages it
    /// carries, how many robots will hear it and how many the channel lost.
    Send {
        /// The tick it happened at.
        tick: u64,
        /// The robot it happened to.
        robot: RobotId,
        /// The sender's message number.
        seq: u32,
        /// Its size by the wire layout.
        bytes: u32,
        /// Map cells it carries.
        cells: u32,
        /// Strategy messages it carries (auctions' announcements, bids).
        strategy_messages: u32,
        /// Robots that will hear it.
        receivers: u32,
        /// Receptions the channel lost.
        lost: u32,
    },
    /// A robot received a broadcast.
    Receive {
        /// The tick it happened at.
        tick: u64,
        /// The receiver.
        robot: RobotId,
        /// The sender.
        from: RobotId,
        /// The sender's message number.
        seq: u32,
        /// Its size by the wire layout.
        bytes: u32,
    },
    /// A pilot's note on its own reasoning (decisions, yields).
    Note {
        /// The tick it happened at.
        tick: u64,
        /// The robot it happened to.
        robot: RobotId,
        /// What the pilot noted.
        note: Note,
    },
    /// The run ended.
    End {
        /// The tick it happened at.
        tick: u64,
        /// Why the run ended.
        reason: crate::metrics::EndReason,
    },
    /// A body's acknowledgement was lost (fault injection).
    AckLost {
        /// The tick it happened at.
        tick: u64,
        /// The robot it happened to.
        robot: RobotId,
    },
    // New variants go last: the derived hash includes each variant's
    // index, and trace hashes must not change for runs that never use them.
    /// A robot broadcast again a message it heard for the first time
    /// (multi-hop relay): whose message, how many hops it may still make,
    /// how many robots will hear this copy and how many the channel lost.
    Relay {
        /// The tick it happened at.
        tick: u64,
        /// The robot that relays.
        robot: RobotId,
        /// Whose message it is.
        origin: RobotId,
        /// The origin's message number.
        seq: u32,
        /// Hops this copy may still make.
        hops_left: u8,
        /// Robots that will hear this copy.
        receivers: u32,
        /// Receptions the channel lost.
        lost: u32,
    },
    /// The driver of a stepped run acted on it between two ticks
    /// ([`Simulation::act`](crate::Simulation::act)); traced at the tick
    /// it takes effect, before that tick's other events.
    Act {
        /// The tick it took effect at.
        tick: u64,
        /// What was done.
        action: crate::action::Action,
    },
}

/// Receives every event of a run, in order.
pub trait TraceSink {
    /// Takes the next event.
    fn record(&mut self, event: &TraceEvent);

    /// The robots that were in reach of a transmission at `tick` from
    /// `from` but lost it (when the channel says who: the scenario radio
    /// does). Side information for replays: not a trace event, not in the
    /// trace hash, so a run's trace is the same whether a sink takes it or
    /// not. Default: ignored.
    fn lost(&mut self, _tick: u64, _from: RobotId, _to: &[RobotId]) {}
}

impl<T: TraceSink + ?Sized> TraceSink for &mut T {
    fn record(&mut self, event: &TraceEvent) {
        (**self).record(event)
    }
    fn lost(&mut self, tick: u64, from: RobotId, to: &[RobotId]) {
        (**self).lost(tick, from, to)
    }
}

impl TraceSink for Vec<TraceEvent> {
    fn record(&mut self, event: &TraceEvent) {
        self.push(event.clone());
    }
}

/// Writes events as JSON lines. Write errors are kept and reported by
/// [`finish`](JsonLines::finish), so a full disk does not go unnoticed.
pub struct JsonLines<W: Write> {
    out: W,
    error: Option<std::io::Error>,
}

impl<W: Write> JsonLines<W> {
    /// A sink writing one JSON object per line to `out`.
    pub fn new(out: W) -> Self {
        JsonLines { out, error: None }
    }
    /// Flushes, and returns the first write error if there was one.
    pub fn finish(mut self) -> std::io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: Write> TraceSink for JsonLines<W> {
    fn record(&mut self, event: &TraceEvent) {
        if self.error.is_some() {
            return;
        }
        let r = serde_json::to_writer(&mut self.out, event)
            .map_err(std::io::Error::other)
            .and_then(|_| self.out.write_all(b"\n"));
        if let Err(e) = r {
            self.error = Some(e);
        }
    }
}

/// FNV-1a, 64 bits, fed with fixed-width little-endian integers whatever
/// the platform (so `usize` lengths hash the same on 32- and 64-bit
/// machines). The trace hash is this over every event's derived `Hash`.
#[derive(Clone, Copy, Debug)]
pub struct StableHasher(u64);

const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// `FNV_PRIME` to the powers 0 to 8.
const FNV_PRIME_POWERS: [u64; 9] = {
    let mut p = [1u64; 9];
    let mut i = 1;
    while i < 9 {
        p[i] = p[i - 1].wrapping_mul(FNV_PRIME);
        i += 1;
    }
    p
};

impl StableHasher {
    /// The low `width` bytes of `v`, little-endian, exactly as
    /// [`Hasher::write`] would take them. FNV-1a on a zero byte is a
    /// multiply only (the xor does nothing), so the zero bytes above `v`'s
    /// highest set byte are one multiply by a power of the prime. Trace
    /// integers are small (ticks, ids, counts in 8- and 4-byte fields), so
    /// most of a byte-per-byte multiply chain would be spent on zeros
    /// (`cargo bench --bench runs` measures whole runs, hash included).
    #[inline]
    fn write_le(&mut self, mut v: u64, width: usize) {
        let significant = (64 - v.leading_zeros() as usize).div_ceil(8);
        debug_assert!(significant <= width);
        let mut h = self.0;
        for _ in 0..significant {
            h ^= v & 0xff;
            h = h.wrapping_mul(FNV_PRIME);
            v >>= 8;
        }
        self.0 = h.wrapping_mul(FNV_PRIME_POWERS[width - significant]);
    }
}

impl Default for StableHasher {
    fn default() -> Self {
        StableHasher(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for StableHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(FNV_PRIME);
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.write_le(i as u64, 1)
    }
    fn write_u16(&mut self, i: u16) {
        self.write_le(i as u64, 2)
    }
    fn write_u32(&mut self, i: u32) {
        self.write_le(i as u64, 4)
    }
    fn write_u64(&mut self, i: u64) {
        self.write_le(i, 8)
    }
    fn write_usize(&mut self, i: usize) {
        self.write_le(i as u64, 8)
    }
    fn write_i8(&mut self, i: i8) {
        self.write_le(i as u8 as u64, 1)
    }
    fn write_i16(&mut self, i: i16) {
        self.write_le(i as u16 as u64, 2)
    }
    fn write_i32(&mut self, i: i32) {
        self.write_le(i as u32 as u64, 4)
    }
    fn write_i64(&mut self, i: i64) {
        self.write_le(i as u64, 8)
    }
    fn write_isize(&mut self, i: isize) {
        self.write_le(i as i64 as u64, 8)
    }
}

/// Hashes one event into `h`.
pub fn hash_event(h: &mut StableHasher, e: &TraceEvent) {
    e.hash(h);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_known_answer() {
        // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c.
        let mut h = StableHasher::default();
        h.write(b"a");
        assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
    }

    /// FNV-1a one byte at a time, as the hasher was written first.
    fn bytewise(h: u64, bytes: &[u8]) -> u64 {
        bytes
            .iter()
            .fold(h, |h, &b| (h ^ b as u64).wrapping_mul(FNV_PRIME))
    }

    proptest::proptest! {
        /// Integers hash as their little-endian bytes one at a time,
        /// whatever the number of zero bytes above (and within) them.
        #[test]
        fn integers_hash_as_their_bytes(start: u64, v: u64, shift in 0u32..64) {
            let v = v >> shift;
            type Write<'a> = &'a dyn Fn(&mut StableHasher);
            let cases: [(Write, Vec<u8>); 10] = [
                (&|h| h.write_u8(v as u8), (v as u8).to_le_bytes().to_vec()),
                (&|h| h.write_u16(v as u16), (v as u16).to_le_bytes().to_vec()),
                (&|h| h.write_u32(v as u32), (v as u32).to_le_bytes().to_vec()),
                (&|h| h.write_u64(v), v.to_le_bytes().to_vec()),
                (&|h| h.write_usize(v as usize), (v as usize as u64).to_le_bytes().to_vec()),
                (&|h| h.write_i8(v as i8), (v as i8).to_le_bytes().to_vec()),
                (&|h| h.write_i16(v as i16), (v as i16).to_le_bytes().to_vec()),
                (&|h| h.write_i32(v as i32), (v as i32).to_le_bytes().to_vec()),
                (&|h| h.write_i64(v as i64), (v as i64).to_le_bytes().to_vec()),
                (&|h| h.write_isize(v as isize), (v as isize as i64).to_le_bytes().to_vec()),
            ];
            for (write, bytes) in cases {
                let mut h = StableHasher(start);
                write(&mut h);
                proptest::prop_assert_eq!(h.finish(), bytewise(start, &bytes));
            }
        }
    }
}
