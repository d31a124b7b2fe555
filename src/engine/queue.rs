//! The event queue: events in (tick, insertion) order, first in first out
//! within a tick. Owns pending events only; it may not look inside them.
//!
//! A binary heap of events was 7% of a 64-robot run (every push and pop
//! moves 64-byte entries along a dozen levels). Events are only ever
//! inserted in increasing insertion order, so a FIFO bucket per tick keeps
//! the same order: a bucket's events are in insertion order, and buckets are
//! taken by tick. The pending ticks are few (delays are short), so a small
//! ordered map of buckets costs a lookup in a handful of keys.

use super::Tick;
use std::collections::{BTreeMap, VecDeque};

const MAX_SPARE_BUCKETS: usize = 64;
const SPARE_CAPACITY: usize = 1024;

/// Events by tick, each tick's in the order they were pushed.
#[derive(Debug)]
pub(super) struct EventQueue<E> {
    buckets: BTreeMap<Tick, VecDeque<E>>,
    /// Emptied buckets kept for reuse (their allocations).
    spare: Vec<VecDeque<E>>,
    /// Events of the tick being run that go before all its other events
    /// (the centralised baseline's instant sharing), first in first out.
    urgent: VecDeque<E>,
    urgent_tick: Tick,
    len: usize,
}

impl<E> Default for EventQueue<E> {
    fn default() -> Self {
        EventQueue {
            buckets: BTreeMap::new(),
            spare: Vec::new(),
            urgent: VecDeque::new(),
            urgent_tick: 0,
            len: 0,
        }
    }
}

impl<E> EventQueue<E> {
    /// Adds `event` at `tick`, after every event already there.
    pub(super) fn push(&mut self, tick: Tick, event: E) {
        let spare = &mut self.spare;
        self.buckets
            .entry(tick)
            .or_insert_with(|| spare.pop().unwrap_or_default())
            .push_back(event);
        self.len += 1;
    }

    /// Adds `event` at `now`, the tick being run, before every event not
    /// pushed this way.
    pub(super) fn push_urgent(&mut self, now: Tick, event: E) {
        debug_assert!(self.urgent.is_empty() || self.urgent_tick == now);
        self.urgent_tick = now;
        self.urgent.push_back(event);
        self.len += 1;
    }

    fn pop_urgent(&mut self) -> Option<(Tick, E)> {
        let e = self.urgent.pop_front()?;
        self.len -= 1;
        Some((self.urgent_tick, e))
    }

    /// The earliest tick's first event.
    pub(super) fn pop(&mut self) -> Option<(Tick, E)> {
        if !self.urgent.is_empty() {
            return self.pop_urgent();
        }
        self.pop_at(|_| 0)
    }

    /// The earliest tick's first event among those with the lowest `key`
    /// (the sequential schedule: robot by robot within a tick, each
    /// robot's events in insertion order). A scan of the tick's events:
    /// fine for the teams grid peers run, quadratic in the team per tick.
    pub(super) fn pop_lowest(&mut self, key: impl Fn(&E) -> usize) -> Option<(Tick, E)> {
        if !self.urgent.is_empty() {
            return self.pop_urgent();
        }
        let first = self.buckets.first_key_value()?.1;
        let mut best = 0;
        let mut best_key = usize::MAX;
        for (k, e) in first.iter().enumerate() {
            let v = key(e);
            if v < best_key {
                (best, best_key) = (k, v);
                if v == 0 {
                    break;
                }
            }
        }
        self.pop_at(|_| best)
    }

    /// Removes the event at position `at(bucket)` of the earliest tick.
    fn pop_at(&mut self, at: impl Fn(&VecDeque<E>) -> usize) -> Option<(Tick, E)> {
        let mut first = self.buckets.first_entry()?;
        let tick = *first.key();
        let k = at(first.get());
        let event = if k == 0 {
            first.get_mut().pop_front()
        } else {
            first.get_mut().remove(k)
        }
        .expect("no empty bucket is kept");
        if first.get().is_empty() {
            let mut bucket = first.remove();
            // Keep a few emptied buckets, none oversized: a burst (every
            // robot hearing every other at once) must not pin its memory.
            if self.spare.len() < MAX_SPARE_BUCKETS {
                bucket.shrink_to(SPARE_CAPACITY);
                self.spare.push(bucket);
            }
        }
        self.len -= 1;
        Some((tick, event))
    }

    /// Events waiting.
    pub(super) fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    /// The reference: a heap ordered by (tick, insertion number).
    #[test]
    fn pops_in_tick_then_insertion_order_like_a_heap() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut q = EventQueue::default();
        let mut heap = BinaryHeap::new();
        let (mut now, mut seq) = (0u64, 0u64);
        for _ in 0..20_000 {
            if rng.random_range(0..3) > 0 {
                let t = now + rng.random_range(0..12);
                q.push(t, seq);
                heap.push(std::cmp::Reverse((t, seq)));
                seq += 1;
            } else {
                let a = q.pop();
                let b = heap.pop().map(|std::cmp::Reverse(x)| x);
                assert_eq!(a, b);
                if let Some((t, _)) = a {
                    now = t;
                }
            }
            assert_eq!(q.len(), heap.len());
        }
        while let Some(b) = heap.pop() {
            assert_eq!(q.pop(), Some(b.0));
        }
        assert_eq!(q.pop(), None);
    }

    /// The sequential schedule's reference: a heap ordered by (tick, key,
    /// insertion number).
    #[test]
    fn pop_lowest_pops_in_tick_then_key_then_insertion_order() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut q = EventQueue::default();
        let mut heap = BinaryHeap::new();
        let (mut now, mut seq) = (0u64, 0u64);
        let key = |&(r, _): &(usize, u64)| r;
        for _ in 0..20_000 {
            if rng.random_range(0..3) > 0 {
                let t = now + rng.random_range(0..4);
                let r = rng.random_range(0..6usize);
                q.push(t, (r, seq));
                heap.push(std::cmp::Reverse((t, r, seq)));
                seq += 1;
            } else {
                let a = q.pop_lowest(key);
                let b = heap.pop().map(|std::cmp::Reverse((t, r, s))| (t, (r, s)));
                assert_eq!(a, b);
                if let Some((t, _)) = a {
                    now = t;
                }
            }
        }
        while let Some(std::cmp::Reverse((t, r, s))) = heap.pop() {
            assert_eq!(q.pop_lowest(key), Some((t, (r, s))));
        }
        assert_eq!(q.pop_lowest(key), None);
    }
}
