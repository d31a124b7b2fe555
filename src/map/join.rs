//! Joining other robots' knowledge into a map (a received delta, a whole
//! map), and the simulator's record of which deltas of a tick a map holds
//! already, so that a join reads only the words that can still teach it.
//!
//! The record is bookkeeping no robot reads: it decides which words of a
//! delta are compared with the map, never what the join gives. It may not
//! touch a map's cells, log or frontiers; only the joins below do.
//!
//! # Why skipping is exact
//!
//! The engine numbers the deltas broadcast in one tick (a *group*) in the
//! order they go on the air, and marks in each delta the words that carry
//! a bit no earlier delta of its group carries (`fresh`). A ternary join
//! only adds bits, so a map that has joined every earlier delta of the
//! group, or was itself the source of some of them (a delta's states are
//! its map's, and the map only learns), holds all their bits: a word of
//! the delta outside `fresh` has nothing it lacks. Each map keeps how far
//! into the newest group it is known to hold (`Chain`); a delta heard out
//! of order, lost, or from another tick is joined in full, as any other.

use super::delta::Word;
use super::{CELLS_PER_WORD, CellState, Delta, LocalMap};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// A map's identity for the record: fresh for every map and every clone
/// (a clone does not hold what its original learns later), so that a
/// delta taken from a map is recognised as held by that map only.
#[derive(Debug)]
pub(super) struct MapUid(u64);

impl MapUid {
    pub(super) fn fresh() -> MapUid {
        static NEXT: AtomicU64 = AtomicU64::new(1);
        MapUid(NEXT.fetch_add(1, Ordering::Relaxed))
    }
    pub(super) fn get(&self) -> u64 {
        self.0
    }
}

impl Clone for MapUid {
    fn clone(&self) -> MapUid {
        MapUid::fresh()
    }
}

/// How far into a group a map is known to hold: every delta of `group`
/// numbered below `next`. `stuck` when the delta numbered `next` was
/// neither joined nor taken from this map (so the later ones are joined
/// in full until it comes).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Chain {
    group: u64,
    next: u32,
    stuck: bool,
}

/// Where a delta stands in its group, set by [`DeltaGroups::tag`].
#[derive(Clone, Debug)]
pub(super) struct GroupTag {
    group: u64,
    index: u32,
    /// Positions in the delta's summary of the words with a bit that no
    /// earlier delta of the group carries.
    fresh: Box<[u32]>,
    /// The map each delta of the group was taken from (0: none known), by
    /// number; grows as the group does.
    origins: Arc<Mutex<Vec<u64>>>,
}

/// The engine's numbering of the deltas broadcast in each tick (see the
/// module's doc). One per run; a robot never sees it.
#[derive(Debug, Default)]
pub(crate) struct DeltaGroups {
    tick: Option<u64>,
    group: u64,
    /// The OR of the group's deltas so far, word by word, and the words set.
    union: Vec<u64>,
    touched: Vec<u32>,
    origins: Arc<Mutex<Vec<u64>>>,
}

impl DeltaGroups {
    /// Numbers `d`, broadcast at `tick`, after the deltas broadcast before
    /// it that tick, and marks its fresh words. `dims`: the run's maps' (a
    /// cell beyond them is ignored by every join anyway).
    pub(crate) fn tag(&mut self, tick: u64, dims: crate::geom::Dims, d: &mut Delta) {
        static GROUPS: AtomicU64 = AtomicU64::new(1);
        if self.tick != Some(tick) {
            for &i in &self.touched {
                self.union[i as usize] = 0;
            }
            self.touched.clear();
            self.union.resize(dims.len().div_ceil(CELLS_PER_WORD), 0);
            self.tick = Some(tick);
            self.group = GROUPS.fetch_add(1, Ordering::Relaxed);
            self.origins = Arc::default();
        }
        let mut fresh = Vec::new();
        for (p, w) in d.summary().words.iter().enumerate() {
            let i = w.word as usize;
            if i < self.union.len() && w.bits & !self.union[i] != 0 {
                fresh.push(p as u32);
                if self.union[i] == 0 {
                    self.touched.push(i as u32);
                }
                self.union[i] |= w.bits;
            }
        }
        let mut origins = self.origins.lock().unwrap_or_else(PoisonError::into_inner);
        let index = origins.len() as u32;
        origins.push(d.origin);
        drop(origins);
        d.tag = Some(Box::new(GroupTag {
            group: self.group,
            index,
            fresh: fresh.into_boxed_slice(),
            origins: Arc::clone(&self.origins),
        }));
    }
}

impl LocalMap {
    /// Applies a delta by the lattice join. Returns the number of cells that
    /// changed. Indices outside the map are ignored (a malformed message must
    /// not crash a robot).
    pub fn apply(&mut self, d: &Delta) -> usize {
        if self.evidence.is_some() {
            // Occupancy: the componentwise maximum, cell by cell (no word
            // summary: evidence can teach where the view does not).
            let n = self.dims.len();
            let mut learnt = 0;
            for (k, &(i, s)) in d.cells.iter().enumerate() {
                if i as usize >= n {
                    continue;
                }
                let e = match &d.evidence {
                    Some(e) => e[k],
                    None => self.evidence_from_state(s),
                };
                learnt += self.join_evidence(i as usize, e) as usize;
            }
            return learnt;
        }
        let summary = d.summary();
        // The words whose cells may teach something: a word whose states
        // are all in this map's word already teaches nothing (the join only
        // adds bits). Usually none is left. When the map holds every delta
        // sent before this one in its tick, only the words those did not
        // carry can teach anything, and only they are read.
        let mut todo: Vec<u32> = Vec::new();
        let fresh = self.holds_group_before(d);
        let words = &self.words;
        let mut consider = |w: &Word| {
            let i = w.word as usize;
            if i >= words.len() || w.bits & !words[i] != 0 {
                let at = w.first as usize;
                todo.extend_from_slice(&summary.order[at..at + w.count as usize]);
            }
        };
        match fresh {
            Some(fresh) => fresh
                .iter()
                .for_each(|&p| consider(&summary.words[p as usize])),
            None => summary.words.iter().for_each(consider),
        }
        self.note_joined(d);
        if todo.is_empty() {
            return 0;
        }
        // Join those cells in the delta's order, as if cell by cell: a join
        // changes only its own cell's word, so the cells skipped would have
        // changed nothing, and the change log comes out in the same order.
        todo.sort_unstable();
        let n = self.dims.len();
        let mut learnt = 0;
        for k in todo {
            let (i, s) = d.cells[k as usize];
            if (i as usize) < n && self.join_index(i as usize, s, true) {
                learnt += 1;
            }
        }
        learnt
    }

    /// Joins a whole map into this one (state-based CRDT merge).
    ///
    /// # Panics
    /// If the two maps have different sizes: every robot of a run shares the
    /// grid's dimensions, so that is a programming error.
    pub fn merge(&mut self, other: &LocalMap) {
        assert_eq!(self.dims, other.dims, "merging maps of different sizes");
        if self.evidence.is_some() {
            for i in 0..self.dims.len() {
                let e = match &other.evidence {
                    Some(ev) => ev.counts[i],
                    None => self.evidence_from_state(other.get_index(i)),
                };
                if e != 0 {
                    self.join_evidence(i, e);
                }
            }
            return;
        }
        for w in 0..self.words.len() {
            let add = other.words[w] & !self.words[w];
            if add == 0 {
                continue;
            }
            for k in 0..CELLS_PER_WORD {
                let bits = (add >> (2 * k)) & 0b11;
                if bits != 0 {
                    let i = w * CELLS_PER_WORD + k;
                    self.join_index(i, CellState::from_bits(bits), true);
                }
            }
        }
    }

    /// The fresh words of `d` when this map holds every delta numbered
    /// before it in its group; `None` when that is not known.
    fn holds_group_before<'d>(&mut self, d: &'d Delta) -> Option<&'d [u32]> {
        let tag = d.tag.as_deref()?;
        let chain = &mut self.chain;
        if tag.group != chain.group {
            if tag.group < chain.group {
                return None;
            }
            *chain = Chain {
                group: tag.group,
                next: 0,
                stuck: false,
            };
        }
        if chain.next < tag.index && !chain.stuck {
            // The deltas between were not joined here: held all the same
            // if they were taken from this map.
            let origins = tag.origins.lock().unwrap_or_else(PoisonError::into_inner);
            while chain.next < tag.index && origins[chain.next as usize] == self.uid.get() {
                chain.next += 1;
            }
            chain.stuck = chain.next < tag.index;
        }
        (chain.next == tag.index).then_some(&tag.fresh)
    }

    /// Records that `d` is now held (called once it is joined).
    fn note_joined(&mut self, d: &Delta) {
        if let Some(tag) = d.tag.as_deref()
            && tag.group == self.chain.group
            && tag.index == self.chain.next
        {
            self.chain.next += 1;
            self.chain.stuck = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Dims;
    use crate::map::Mark;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The same delta without the record: joined in full.
    fn untagged(d: &Delta) -> Delta {
        Delta::new(d.cells().to_vec())
    }

    fn log(m: &LocalMap) -> Vec<usize> {
        m.changes_since(Mark::default()).unwrap().collect()
    }

    /// A team whose maps join tagged deltas, beside a team joining the
    /// same deltas in full, through random ticks: robots sense, broadcast
    /// in any order (some deltas grown by hand, some made from scratch),
    /// hear any subset in any order (twice, or a tick late), and take
    /// over a copy of a teammate's map. Every join must learn the same
    /// cells in the same order.
    fn run(seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Few words, so that deltas share words often.
        let dims = Dims::new(rng.random_range(4..40), rng.random_range(1..6));
        let n = rng.random_range(2..6);
        let mut fast: Vec<LocalMap> = (0..n).map(|_| LocalMap::new(dims)).collect();
        let mut full = fast.clone();
        let mut sent = vec![Mark::default(); n];
        let mut groups = DeltaGroups::default();
        let mut late: Vec<Delta> = Vec::new();
        for tick in 0..rng.random_range(1..12u64) {
            for r in 0..n {
                for _ in 0..rng.random_range(0..6) {
                    let c = dims.cell(rng.random_range(0..dims.len()));
                    let s = if rng.random_bool(0.8) {
                        CellState::Free
                    } else {
                        CellState::Obstacle
                    };
                    assert_eq!(fast[r].observe(c, s), full[r].observe(c, s));
                }
            }
            let mut order: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.8)).collect();
            for k in (1..order.len()).rev() {
                order.swap(k, rng.random_range(0..=k));
            }
            let mut deltas = Vec::new();
            for &r in &order {
                let mut d = fast[r].delta_since(sent[r], false);
                assert_eq!(d, full[r].delta_since(sent[r], false));
                sent[r] = fast[r].mark();
                match rng.random_range(0..6) {
                    0 => d.push_from(&fast[r], rng.random_range(0..dims.len()) as u32),
                    1 => d.push(rng.random_range(0..dims.len()) as u32, CellState::Obstacle),
                    2 => d = Delta::new(d.cells().to_vec()),
                    _ => {}
                }
                groups.tag(tick, dims, &mut d);
                deltas.push((r, d));
            }
            for (to, (fm, fl)) in fast.iter_mut().zip(full.iter_mut()).enumerate() {
                let mut heard: Vec<&Delta> = Vec::new();
                for (r, d) in &deltas {
                    if *r != to && rng.random_bool(0.85) {
                        heard.push(d);
                    }
                }
                let len = heard.len();
                if rng.random_bool(0.3) && len > 0 {
                    heard.swap(0, rng.random_range(0..len));
                }
                if rng.random_bool(0.2) && len > 0 {
                    heard.push(heard[rng.random_range(0..len)]);
                }
                if rng.random_bool(0.2)
                    && let Some(d) = late.get(rng.random_range(0..late.len().max(1)))
                {
                    heard.insert(rng.random_range(0..=heard.len()), d);
                }
                for d in heard {
                    assert_eq!(fm.apply(d), fl.apply(&untagged(d)), "seed {seed}");
                }
                assert!(*fm == *fl && log(fm) == log(fl), "seed {seed}");
            }
            if rng.random_bool(0.3) {
                let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                fast[a] = fast[b].clone();
                full[a] = full[b].clone();
                sent[a] = sent[b];
            }
            late = deltas.into_iter().map(|(_, d)| d).collect();
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
        /// The record changes what a join reads, never what it learns.
        #[test]
        fn joins_skipping_held_words_learn_what_full_joins_learn(seed: u64) {
            run(seed);
        }
    }

    #[test]
    fn a_team_that_hears_every_delta_reads_only_fresh_words() {
        let dims = Dims::new(64, 4);
        let mut maps: Vec<LocalMap> = (0..3).map(|_| LocalMap::new(dims)).collect();
        let mut groups = DeltaGroups::default();
        // Each robot sees the same row and one cell of its own.
        let mut deltas = Vec::new();
        for (r, m) in maps.iter_mut().enumerate() {
            for x in 0..64 {
                m.observe(crate::geom::Cell::new(x, 0), CellState::Free);
            }
            m.observe(
                crate::geom::Cell::new(0, 2 + r as u32 % 2),
                CellState::Obstacle,
            );
            let mut d = m.delta_since(Mark::default(), false);
            groups.tag(5, dims, &mut d);
            deltas.push(d);
        }
        let fresh: Vec<usize> = deltas
            .iter()
            .map(|d| d.tag.as_ref().unwrap().fresh.len())
            .collect();
        // The row's two words, then its own word; the third robot's cell
        // shares the first one's word.
        assert_eq!(fresh, vec![3, 1, 0]);
        for (to, m) in maps.iter_mut().enumerate() {
            for (r, d) in deltas.iter().enumerate() {
                if r != to {
                    assert!(m.holds_group_before(d).is_some(), "robot {to} hearing {r}");
                    m.apply(d);
                }
            }
        }
        // A copy holds what its original held, but not the original's
        // next delta.
        let copy = maps[0].clone();
        let mark = maps[0].mark();
        maps[0].observe(crate::geom::Cell::new(5, 3), CellState::Free);
        let mut d = maps[0].delta_since(mark, false);
        d.push_from(&maps[0], 3 * 64 + 5);
        let mut other = maps[1].delta_since(maps[1].mark(), false);
        groups.tag(6, dims, &mut d);
        groups.tag(6, dims, &mut other);
        assert!(maps[0].holds_group_before(&other).is_some());
        let mut copy = copy;
        assert!(copy.holds_group_before(&other).is_none());
    }
}
