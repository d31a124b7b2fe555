//! The event queue: events in (tick, insertion) order, first in first out
//! within a tick. Owns pending events only; it may not look inside them.
//!
//! A binary heap of events was 7% of a 64-robot run (every push and pop
//! moves 64-byte entries along a dozen levels). Events are only ever
//! inserted in increasing insertion order, so a FIFO bucket per tick keeps
//! the same order: a bucket's events are in insertion order, and buckets are
//! taken by tick. Most delays are a few ticks, so the buckets of the next
//! [`RING`] ticks sit in a ring indexed by tick (no ordered-map lookup per
//! event and no re-growing of emptied buckets: `cargo bench --bench
//! scale`); later ticks wait in an ordered map and
//! move into the ring as it reaches them.

use super::Tick;
use std::collections::{BTreeMap, VecDeque};

/// Ticks covered by the ring, from the current one.
const RING: usize = 64;
const MAX_SPARE_BUCKETS: usize = 8;
const SPARE_CAPACITY: usize = 1024;
/// A ring bucket that grew beyond this (a burst of deliveries) is given
/// back its memory once empty; smaller ones keep theirs for the next ticks.
const RING_KEEP: usize = 1 << 13;

#[derive(Debug)]
pub(super) struct EventQueue<E> {
    /// Bucket `t % RING` holds tick `t`'s events, for `base <= t < base + RING`.
    ring: Vec<VecDeque<E>>,
    /// No event is pending before this tick (the tick last popped).
    base: Tick,
    /// Events in the ring.
    in_ring: usize,
    /// Ticks that were `base + RING` or later when their first event came.
    far: BTreeMap<Tick, VecDeque<E>>,
    spare: Vec<VecDeque<E>>,
    urgent: VecDeque<E>,
    urgent_tick: Tick,
    len: usize,
}

impl<E> Default for EventQueue<E> {
    fn default() -> Self {
        EventQueue {
            ring: (0..RING).map(|_| VecDeque::new()).collect(),
            base: 0,
            in_ring: 0,
            far: BTreeMap::new(),
            spare: Vec::new(),
            urgent: VecDeque::new(),
            urgent_tick: 0,
            len: 0,
        }
    }
}

impl<E> EventQueue<E> {
    /// Queues `event` at `tick`, which is not before the last tick popped.
    pub(super) fn push(&mut self, tick: Tick, event: E) {
        debug_assert!(tick >= self.base, "an event in the past");
        // (Every pop leaves no far tick within the ring's reach.)
        debug_assert!(
            self.far
                .first_key_value()
                .is_none_or(|(&t, _)| t >= self.reach())
        );
        if tick < self.reach() {
            let slot = &mut self.ring[tick as usize % RING];
            if slot.capacity() == 0 {
                // The buffer emptied last, still in cache (a buffer per
                // slot cycled through 64 of them and missed the cache).
                *slot = self.spare.pop().unwrap_or_default();
            }
            slot.push_back(event);
            self.in_ring += 1;
        } else {
            let spare = &mut self.spare;
            self.far
                .entry(tick)
                .or_insert_with(|| spare.pop().unwrap_or_default())
                .push_back(event);
        }
        self.len += 1;
    }

    pub(super) fn push_urgent(&mut self, now: Tick, event: E) {
        debug_assert!(self.urgent.is_empty() || self.urgent_tick == now);
        self.urgent_tick = now;
        self.urgent.push_back(event);
        self.len += 1;
    }

    /// Whether an urgent event is waiting.
    pub(super) fn has_urgent(&self) -> bool {
        !self.urgent.is_empty()
    }

    fn pop_urgent(&mut self) -> Option<(Tick, E)> {
        let e = self.urgent.pop_front()?;
        self.len -= 1;
        Some((self.urgent_tick, e))
    }

    pub(super) fn pop(&mut self) -> Option<(Tick, E)> {
        if !self.urgent.is_empty() {
            return self.pop_urgent();
        }
        self.pop_at(|_| 0)
    }

    pub(super) fn pop_lowest(&mut self, key: impl Fn(&E) -> usize) -> Option<(Tick, E)> {
        if !self.urgent.is_empty() {
            return self.pop_urgent();
        }
        self.pop_at(|first| {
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
            best
        })
    }

    /// The first tick beyond the ring (the last tick there is, near the
    /// end of time: a crash "never" is queued at `u64::MAX`).
    fn reach(&self) -> Tick {
        self.base.saturating_add(RING as Tick)
    }

    /// Moves `base` to the first tick with events, bringing the ticks of
    /// the far map that the ring now covers into it. False if none is left.
    fn advance(&mut self) -> bool {
        if self.len == self.urgent.len() {
            return false;
        }
        loop {
            // A far tick inside the ring's reach has had no event pushed to
            // the ring yet (they went to the far map while it had any), so
            // its bucket there is empty and takes the far events first.
            let (reach, base) = (self.reach(), self.base);
            while let Some(mut e) = self.far.first_entry()
                && (*e.key() < reach || *e.key() == base)
            {
                let tick = *e.key();
                let slot = &mut self.ring[tick as usize % RING];
                debug_assert!(slot.is_empty());
                std::mem::swap(slot, e.get_mut());
                self.in_ring += slot.len();
                let bucket = e.remove();
                if self.spare.len() < MAX_SPARE_BUCKETS && bucket.capacity() > 0 {
                    self.spare.push(bucket);
                }
            }
            if !self.ring[self.base as usize % RING].is_empty() {
                return true;
            }
            if self.in_ring == 0 {
                // Nothing near: jump to the first far tick.
                match self.far.first_key_value() {
                    Some((&t, _)) => self.base = t,
                    None => return false,
                }
            } else {
                self.base += 1;
            }
        }
    }

    fn pop_at(&mut self, at: impl Fn(&VecDeque<E>) -> usize) -> Option<(Tick, E)> {
        if !self.advance() {
            return None;
        }
        let tick = self.base;
        let bucket = &mut self.ring[tick as usize % RING];
        let k = at(bucket);
        let event = if k == 0 {
            bucket.pop_front()
        } else {
            bucket.remove(k)
        }
        .expect("advance stops at a bucket with events");
        self.taken_from(tick);
        Some((tick, event))
    }

    /// An event was taken from tick `tick`'s bucket: counts it, and gives
    /// the bucket back once empty.
    fn taken_from(&mut self, tick: Tick) {
        let bucket = &mut self.ring[tick as usize % RING];
        if bucket.is_empty() {
            let mut b = std::mem::take(bucket);
            if self.spare.len() < MAX_SPARE_BUCKETS {
                if b.capacity() > RING_KEEP {
                    // A burst (every robot hearing every other at once)
                    // must not pin its memory.
                    b.shrink_to(SPARE_CAPACITY);
                }
                self.spare.push(b);
            }
        }
        self.in_ring -= 1;
        self.len -= 1;
    }

    /// Takes the next event if it is of tick `tick`, the tick last popped,
    /// and `take` accepts it (no urgent event may be waiting).
    pub(super) fn pop_next_of(&mut self, tick: Tick, take: impl Fn(&E) -> bool) -> Option<E> {
        if !self.urgent.is_empty() || self.base != tick {
            return None;
        }
        let bucket = &mut self.ring[tick as usize % RING];
        if !bucket.front().is_some_and(take) {
            return None;
        }
        let event = bucket.pop_front();
        self.taken_from(tick);
        event
    }

    pub(super) fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    /// Random pushes (at `delay` ticks from the last tick popped) and pops,
    /// against the reference: a heap ordered by (tick, insertion number).
    fn agrees_with_a_heap(
        seed: u64,
        steps: usize,
        delay: impl Fn(&mut rand_chacha::ChaCha8Rng) -> u64,
    ) {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut q = EventQueue::default();
        let mut heap = BinaryHeap::new();
        let (mut now, mut seq) = (0u64, 0u64);
        for _ in 0..steps {
            if rng.random_range(0..3) > 0 {
                let t = now + delay(&mut rng);
                q.push(t, seq);
                heap.push(std::cmp::Reverse((t, seq)));
                seq += 1;
            } else if rng.random_bool(0.3) {
                // The next event of the tick last popped, if it is even.
                let next = heap.peek().map(|r| r.0);
                let want = next.filter(|&(t, e)| t == now && e % 2 == 0);
                assert_eq!(q.pop_next_of(now, |&e| e % 2 == 0), want.map(|w| w.1));
                if want.is_some() {
                    heap.pop();
                }
                // Never an event of a later tick.
                assert_eq!(q.pop_next_of(now + 1, |_| true), None);
            } else {
                let a = q.pop();
                assert_eq!(a, heap.pop().map(|std::cmp::Reverse(x)| x));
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

    #[test]
    fn pops_in_tick_then_insertion_order_like_a_heap() {
        use rand::RngExt;
        agrees_with_a_heap(7, 20_000, |rng| rng.random_range(0..12));
    }

    /// Delays beyond the ring's reach: ticks wait in the far map and join
    /// the ring in order, before what is pushed to them once it covers them.
    #[test]
    fn far_ticks_keep_tick_then_insertion_order() {
        use rand::RngExt;
        agrees_with_a_heap(9, 40_000, |rng| match rng.random_range(0..4) {
            0 => rng.random_range(0..3),
            1 => rng.random_range(60..70),
            2 => rng.random_range(0..300),
            _ => rng.random_range(1000..5000),
        });
    }

    #[test]
    fn ticks_at_the_end_of_time_are_popped() {
        let mut q = EventQueue::default();
        q.push(u64::MAX, 1);
        q.push(5, 0);
        q.push(u64::MAX - 3, 2);
        assert_eq!(q.pop(), Some((5, 0)));
        q.push(u64::MAX - 3, 3);
        assert_eq!(q.pop(), Some((u64::MAX - 3, 2)));
        assert_eq!(q.pop(), Some((u64::MAX - 3, 3)));
        q.push(u64::MAX, 4);
        assert_eq!(q.pop(), Some((u64::MAX, 1)));
        assert_eq!(q.pop(), Some((u64::MAX, 4)));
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
