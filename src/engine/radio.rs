//! The engine's side of the radio: a broadcast (or a relayed copy) put on
//! the air from the sender's true cell, the receivers the channel picks,
//! the deliveries queued, the counts and the trace lines. The channel
//! model itself is the radio's (`world::channel`); this may not touch a
//! pilot's state.

use super::{Engine, Event, Schedule};
use crate::ids::RobotId;
use crate::net::protocol::seqset::SeqSet;
use crate::net::{Message, Payload};
use crate::pilot::Input;
use crate::trace::TraceEvent;
use crate::world::{Reception, Transmission};
use std::sync::Arc;

/// The receivers of broadcasts queued as one event each
/// ([`Event::Deliveries`]): with 64 robots in range of each other, a
/// broadcast is 63 deliveries, and queueing, moving and counting each as
/// its own event would dominate the queue's work (`cargo bench --bench
/// scale`). Also the run's count of events
/// this tick, which a batch adds to one delivery at a time.
#[derive(Debug, Default)]
pub(super) struct Batches {
    pub(super) lists: Vec<Vec<u32>>,
    pub(super) free: Vec<u32>,
    pub(super) events_this_tick: u64,
    pub(super) cap: u64,
    /// A batch went past `cap` at one of its deliveries (the run stalls
    /// there, as it would have at that delivery's own event).
    pub(super) over_cap: bool,
}

impl Batches {
    fn store(&mut self, robots: impl Iterator<Item = u32>) -> u32 {
        let id = self.free.pop().unwrap_or_else(|| {
            self.lists.push(Vec::new());
            (self.lists.len() - 1) as u32
        });
        let list = &mut self.lists[id as usize];
        list.clear();
        list.extend(robots);
        id
    }
}

/// Which messages a robot has heard, per origin (sequence numbers grow by
/// one per broadcast, so a bitset stays dense): the relay's memory.
#[derive(Default)]
pub(super) struct Heard {
    by_origin: Vec<SeqSet>,
}

impl Heard {
    /// Records (origin, seq); false if it was already there.
    pub(super) fn insert(&mut self, origin: RobotId, seq: u32) -> bool {
        let o = origin as usize;
        if self.by_origin.len() <= o {
            self.by_origin.resize_with(o + 1, SeqSet::default);
        }
        self.by_origin[o].insert(seq)
    }
}

impl Engine<'_> {
    pub(super) fn broadcast(&mut self, r: usize, msg: Message) {
        if self.relay_hops > 0 {
            self.relay_seen[r].insert(msg.from, msg.seq);
        }
        self.transmit(r, Arc::new(msg), self.relay_hops);
    }

    /// Puts `msg` on the air from robot `r`'s true cell: its own broadcast,
    /// or a relayed copy of someone else's (`msg.from != r`).
    pub(super) fn transmit(&mut self, r: usize, mut msg: Arc<Message>, hops_left: u8) {
        let now = self.now;
        let bytes = msg.wire_size();
        self.scratch_others.clear();
        let all = self.world.robot_cells();
        self.scratch_others.extend_from_slice(&all[..r]);
        self.scratch_others.extend_from_slice(&all[r + 1..]);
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
        // Numbered among the tick's deltas for its receivers' joins, when
        // it reaches most of the team: a map skips words only after
        // hearing every delta numbered before (a delta few hear would
        // cost its summary and its number for little).
        if msg.from as usize == r
            && 2 * self.scratch_rx.len() >= self.scratch_others.len().max(1)
            && let Some(m) = Arc::get_mut(&mut msg)
            && let Payload::Delta(d) = &mut m.payload
        {
            self.delta_groups.tag(now, self.world.grid().dims(), d);
        }
        let rx = std::mem::take(&mut self.scratch_rx);
        if self.schedule == Schedule::Simultaneous && rx.len() > 1 {
            // One event per delay: the receptions of one delay are queued
            // one after the other with nothing between them, so one event
            // that hands them over in that order is the same run.
            let mut k = 0;
            while k < rx.len() {
                let delay = rx[k].delay;
                if rx[..k].iter().any(|r| r.delay == delay) {
                    k += 1;
                    continue;
                }
                let robots = rx[k..].iter().filter(|r| r.delay == delay).map(|r| r.to);
                let batch = self.batches.store(robots);
                self.queue_reception(delay, Event::Deliveries(batch, Arc::clone(&msg), hops_left));
                k += 1;
            }
        } else {
            for rec in &rx {
                let e = Event::Deliver(rec.to as usize, Arc::clone(&msg), hops_left);
                self.queue_reception(rec.delay, e);
            }
        }
        self.scratch_rx = rx;
    }

    /// Queues a reception `delay` ticks on, or at once before anything else
    /// this tick in the centralised baseline.
    fn queue_reception(&mut self, delay: u64, e: Event) {
        if self.central {
            self.queue.push_urgent(self.now, e);
        } else {
            self.schedule(delay, e);
        }
    }

    /// The receptions of a batch, in order, each as its own event would
    /// have been: counted against the tick's cap, skipped by a crashed
    /// robot, ending the turn of whoever held it.
    pub(super) fn deliver_batch(&mut self, batch: u32, msg: &Arc<Message>, hops_left: u8) {
        let list = std::mem::take(&mut self.batches.lists[batch as usize]);
        for (k, &r) in list.iter().enumerate() {
            if k > 0 {
                self.batches.events_this_tick += 1;
                if self.batches.events_this_tick > self.batches.cap {
                    self.batches.over_cap = true;
                    break;
                }
            }
            let r = r as usize;
            if self.turn_credit != Some(r) {
                self.turn_credit = None;
            }
            if !self.crashed[r] {
                self.deliver(r, msg, hops_left);
            }
        }
        self.batches.lists[batch as usize] = list;
        self.batches.free.push(batch);
    }

    /// Robot `r` receives `msg`.
    pub(super) fn deliver(&mut self, r: usize, msg: &Arc<Message>, hops_left: u8) {
        if self.deaf[r] {
            // In a blackout begun between steps: lost on arrival (what was
            // on the air when it began included), neither heard nor
            // relayed.
            self.messages_dropped += 1;
            return;
        }
        if self.relay_hops > 0 {
            // Flooding: the first copy of a message is handed up and sent
            // on; later copies die here.
            if !self.relay_seen[r].insert(msg.from, msg.seq) {
                return;
            }
            if hops_left > 0 {
                self.transmit(r, Arc::clone(msg), hops_left - 1);
            }
        }
        self.note_reception(r, msg);
        self.deliver_to_pilot(r, Input::Message(msg));
    }
}
