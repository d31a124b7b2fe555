//! A tick's run of receptions and timers handed to the pilots robot by
//! robot: every input one robot gets in the run, one after the other, then
//! the next robot's, while the answers, the trace lines and the counts are
//! applied in the order the events were queued. Owns the run's buffers;
//! it may not change what any pilot is handed, nor in which order.
//!
//! Why: with 256 robots in range of each other a tick is 256 broadcasts
//! heard by 255 robots each, and taking them message by message walks
//! through every robot's map, frontier bits and beliefs 256 times a tick,
//! from cache lines the other robots evicted: taken robot by robot, 256
//! robots on a generated 1024² map run in 234.6 s instead of 325.6 s
//! (`cargo run --release --example results -- scale --rows g5`); 64
//! robots on 512² fit the cache and gain nothing.
//!
//! Why it is the same run. A run here is the events at the head of the
//! tick's queue that are receptions ([`Event::Deliveries`]), timers
//! ([`Event::Timer`]) or bodies' wakes ([`Event::Wake`], which no pilot
//! sees), taken before anything they cause is queued. A pilot's answer to
//! an input depends on its own state and the input only (the pilots say
//! so: [`Controller::answers_alone`](crate::pilot::Controller::answers_alone)),
//! and nothing the engine does with another robot's answer reaches a
//! pilot before its next input: orders and broadcasts only queue events,
//! given no relay and no central baseline (which hand a copy on at once).
//! So each pilot gets the same inputs in the same order and gives the
//! same answers; those are then applied, with the wakes between them,
//! exactly where their events stood in the queue. The trace, the radio's
//! random draws and the queue come out the same
//! (`tests/integration/determinism.rs` compares both orders event by
//! event).

use super::{Engine, Event, Schedule};
use crate::ids::RobotId;
use crate::net::Message;
use crate::pilot::{Input, Outbox};
use crate::trace::TraceEvent;
use std::sync::Arc;

/// The buffers of one run of receptions, kept between ticks.
#[derive(Debug, Default)]
pub(super) struct Runs {
    events: Vec<Event>,
    /// Per robot, where its inputs start in `heard` (counted first).
    first: Vec<u32>,
    /// (event in `events`, place among its receivers; 0 for a timer) of
    /// every input handed over, grouped by robot, in queue order within
    /// each.
    heard: Vec<(u32, u32)>,
    /// Where each robot's next input goes in `heard` while it is filled.
    at: Vec<u32>,
    /// The answers that were not empty, by (event, place).
    answers: Vec<((u32, u32), Outbox)>,
    spare: Vec<Outbox>,
}

impl Engine<'_> {
    /// Whether receptions may be taken receiver by receiver in this run
    /// (its pilots as they are now).
    pub(super) fn by_receiver_allowed(&self) -> bool {
        self.by_receiver.0
            && self.schedule == Schedule::Simultaneous
            && self.relay_hops == 0
            && !self.central
            && self.pilots.iter().all(|p| p.answers_alone())
    }

    /// Runs `first` (a [`Event::Deliveries`] or [`Event::Timer`], counted
    /// in the tick's events) and the receptions, timers and wakes queued
    /// right after it.
    pub(super) fn deliver_run(&mut self, first: Event) {
        let now = self.now;
        let mut run = std::mem::take(&mut self.runs);
        run.events.push(first);
        while let Some(e) = self.queue.pop_next_of(now, |e| {
            matches!(e, Event::Deliveries(..) | Event::Timer(..) | Event::Wake(_))
        }) {
            run.events.push(e);
        }
        let lists = &self.batches.lists;
        let len = |e: &Event| match e {
            Event::Deliveries(b, ..) => lists[*b as usize].len() as u64,
            _ => 1,
        };
        let count: u64 = run.events.iter().map(len).sum();
        if run.events.len() == 1 || self.batches.events_this_tick - 1 + count > self.batches.cap {
            // Nothing to regroup, or the tick stalls inside the run: one
            // event after the other, as the run loop takes them.
            for (j, e) in run.events.drain(..).enumerate() {
                if j > 0 {
                    self.batches.events_this_tick += 1;
                    if self.batches.events_this_tick > self.batches.cap {
                        self.batches.over_cap = true;
                        break;
                    }
                }
                self.dispatch_one(e);
                if self.batches.over_cap {
                    break;
                }
            }
            run.events.clear();
            self.runs = run;
            return;
        }
        self.hand_over(&mut run);
        self.apply_run(&mut run);
        self.runs = run;
    }

    /// The (robot, place among the event's receivers) of each input of
    /// `e`: a reception for a robot that listens, a timer for a robot
    /// still running.
    fn inputs_of<'e>(&'e self, e: &'e Event) -> impl Iterator<Item = (usize, u32)> + 'e {
        let (list, timer): (&[u32], Option<usize>) = match e {
            Event::Deliveries(b, ..) => (&self.batches.lists[*b as usize], None),
            Event::Timer(r, _) => (&[], Some(*r)),
            _ => (&[], None),
        };
        let heard = list
            .iter()
            .enumerate()
            .map(|(k, &r)| (r as usize, k as u32))
            .filter(|&(r, _)| !self.crashed[r] && !self.deaf[r]);
        let timed = timer.filter(|&r| !self.crashed[r]).map(|r| (r, 0));
        heard.chain(timed)
    }

    /// Hands every input of the run to its pilot, robot by robot, each
    /// robot's in queue order, keeping the answers that are not empty.
    fn hand_over(&mut self, run: &mut Runs) {
        let n = self.pilots.len();
        run.first.clear();
        run.first.resize(n + 1, 0);
        for e in &run.events {
            for (r, _) in self.inputs_of(e) {
                run.first[r + 1] += 1;
            }
        }
        for r in 0..n {
            run.first[r + 1] += run.first[r];
        }
        run.heard.clear();
        run.heard.resize(run.first[n] as usize, (0, 0));
        run.at.clear();
        run.at.extend_from_slice(&run.first);
        for (j, e) in run.events.iter().enumerate() {
            for (r, k) in self.inputs_of(e) {
                run.heard[run.at[r] as usize] = (j as u32, k);
                run.at[r] += 1;
            }
        }
        let now = self.now;
        for r in 0..n {
            for &(j, k) in &run.heard[run.first[r] as usize..run.first[r + 1] as usize] {
                let input = match &run.events[j as usize] {
                    Event::Deliveries(_, msg, _) => Input::Message(msg),
                    Event::Timer(_, token) => Input::Timer(*token),
                    _ => unreachable!("only receptions and timers are inputs"),
                };
                let mut out = run.spare.pop().unwrap_or_default();
                out.clear();
                self.pilots[r].handle(now, input, &mut out);
                if out.is_empty() {
                    run.spare.push(out);
                } else {
                    run.answers.push(((j, k), out));
                }
            }
        }
        run.answers.sort_unstable_by_key(|a| a.0);
    }

    /// Applies the run in queue order: the wakes, for each reception its
    /// count, its trace line and its pilot's answer, and each timer's
    /// answer.
    fn apply_run(&mut self, run: &mut Runs) {
        let mut next = 0;
        for (j, e) in run.events.drain(..).enumerate() {
            if j > 0 {
                self.batches.events_this_tick += 1;
            }
            let at = |k: usize| (j as u32, k as u32);
            match e {
                Event::Deliveries(batch, msg, _) => {
                    let list = std::mem::take(&mut self.batches.lists[batch as usize]);
                    for (k, &r) in list.iter().enumerate() {
                        if k > 0 {
                            self.batches.events_this_tick += 1;
                        }
                        let r = r as usize;
                        if self.crashed[r] {
                            continue;
                        }
                        if self.deaf[r] {
                            self.messages_dropped += 1;
                            continue;
                        }
                        self.note_reception(r, &msg);
                        if let Some((when, out)) = run.answers.get_mut(next)
                            && *when == at(k)
                        {
                            self.apply(r, out);
                            next += 1;
                        }
                    }
                    self.batches.lists[batch as usize] = list;
                    self.batches.free.push(batch);
                }
                Event::Timer(r, _) => {
                    if let Some((when, out)) = run.answers.get_mut(next)
                        && *when == at(0)
                    {
                        self.apply(r, out);
                        next += 1;
                    }
                }
                e => self.dispatch_one(e),
            }
        }
        debug_assert_eq!(next, run.answers.len(), "every answer applied");
        run.spare.extend(run.answers.drain(..).map(|(_, out)| out));
    }

    /// A reception counted and traced (what happens before its pilot is
    /// handed it).
    pub(super) fn note_reception(&mut self, r: usize, msg: &Arc<Message>) {
        self.messages_delivered += 1;
        self.trace(TraceEvent::Receive {
            tick: self.now,
            robot: r as RobotId,
            from: msg.from,
            seq: msg.seq,
            bytes: msg.wire_size() as u32,
        });
    }
}
