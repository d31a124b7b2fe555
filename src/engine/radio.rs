//! The engine's side of the radio: a broadcast (or a relayed copy) put on
//! the air from the sender's true cell, the receivers the channel picks,
//! the deliveries queued, the counts and the trace lines. The channel
//! model itself is the radio's (`net::channel`); this may not touch a
//! pilot's state.

use super::{Engine, Event};
use crate::net::{Message, Reception, RobotId, Transmission};
use crate::trace::TraceEvent;
use std::sync::Arc;

impl Engine<'_> {
    pub(super) fn broadcast(&mut self, r: usize, msg: Message) {
        if self.relay_hops > 0 {
            self.relay_seen[r].insert(msg.from, msg.seq);
        }
        self.transmit(r, Arc::new(msg), self.relay_hops);
    }

    /// Puts `msg` on the air from robot `r`'s true cell: its own broadcast,
    /// or a relayed copy of someone else's (`msg.from != r`).
    pub(super) fn transmit(&mut self, r: usize, msg: Arc<Message>, hops_left: u8) {
        let now = self.now;
        let bytes = msg.wire_size();
        self.scratch_others.clear();
        for k in 0..self.world.robot_count() {
            if k != r {
                self.scratch_others
                    .push((k as RobotId, self.world.pose(k).cell));
            }
        }
        self.scratch_rx.clear();
        let tx = Transmission {
            tick: now,
            from: r as RobotId,
            at: self.world.pose(r).cell,
            bytes,
        };
        let lost = if self.central {
            // The baseline: every robot hears everything, now, before
            // anything else happens this tick.
            self.scratch_rx.extend(
                self.scratch_others
                    .iter()
                    .map(|&(to, _)| Reception { to, delay: 0 }),
            );
            0
        } else {
            self.channel.transmit(
                &tx,
                &self.scratch_others,
                self.world.grid(),
                &mut self.channel_rng,
                &mut self.scratch_rx,
            )
        };
        self.bytes_sent += bytes as u64;
        self.messages_dropped += lost as u64;
        if lost > 0
            && let Some(sink) = &mut self.sink
        {
            sink.lost(now, r as RobotId, self.channel.last_lost());
        }
        if msg.from as usize == r {
            self.messages_sent += 1;
            self.trace(TraceEvent::Send {
                tick: now,
                robot: r as RobotId,
                seq: msg.seq,
                bytes: bytes as u32,
                cells: msg.payload.cells() as u32,
                strategy_messages: msg.strategy.len() as u32,
                receivers: self.scratch_rx.len() as u32,
                lost: lost as u32,
            });
        } else {
            self.messages_relayed += 1;
            self.trace(TraceEvent::Relay {
                tick: now,
                robot: r as RobotId,
                origin: msg.from,
                seq: msg.seq,
                hops_left,
                receivers: self.scratch_rx.len() as u32,
                lost: lost as u32,
            });
        }
        let rx = std::mem::take(&mut self.scratch_rx);
        for rec in &rx {
            let e = Event::Deliver(rec.to as usize, Arc::clone(&msg), hops_left);
            if self.central {
                self.queue.push_urgent(now, e);
            } else {
                self.schedule(rec.delay, e);
            }
        }
        self.scratch_rx = rx;
    }
}
