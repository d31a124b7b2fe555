//! Deltas: the cells a map learnt since a mark, as they travel between
//! robots, with a word summary for the receivers' fast path and, under
//! occupancy mapping, each cell's evidence. Owns the delta's layout; the
//! map (the parent module) makes and applies them.

use super::{CELLS_PER_WORD, CellState};
use serde::{Deserialize, Serialize};

/// Cells learnt since a mark, each with its state at the time the delta was
/// taken. Applied to any map by the lattice join.
///
/// A delta is read-only once made (build it with [`Delta::new`] or
/// [`Delta::push`]): a broadcast's delta is shared by every receiver, and
/// each of them first checks it word by word against its own map (see
/// [`LocalMap::apply`](super::LocalMap::apply)), from a summary made once, on first use.
///
/// ```
/// use essaim::map::{CellState, Delta};
///
/// let mut d = Delta::new(vec![(3, CellState::Free)]);
/// d.push(4, CellState::Obstacle);
/// assert_eq!(d.cells(), &[(3, CellState::Free), (4, CellState::Obstacle)]);
/// ```
#[derive(Clone, Default, Serialize, Deserialize)]
pub struct Delta {
    /// (flat cell index, state), in the order the cells were learnt.
    pub(super) cells: Vec<(u32, CellState)>,
    /// Under occupancy mapping, each cell's evidence (hits in the high
    /// nibble, misses in the low one), in the order of `cells`; `None`
    /// under ternary mapping, and then absent from the wire.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) evidence: Option<Vec<u8>>,
    #[serde(skip)]
    summary: std::sync::OnceLock<Summary>,
    /// The map it was taken from ([`MapUid`](super::join::MapUid); 0: made
    /// by hand) and its place among the tick's broadcasts: the simulator's
    /// bookkeeping for the join's fast path, never on the wire.
    #[serde(skip)]
    pub(super) origin: u64,
    #[serde(skip)]
    pub(super) tag: Option<Box<super::join::GroupTag>>,
}

/// The cells of a delta that fall in one word of a packed map: the word,
/// the OR of their states at their places in it, and where their positions
/// in the delta are listed in [`Summary::order`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Word {
    pub(super) word: u32,
    pub(super) bits: u64,
    pub(super) first: u32,
    pub(super) count: u32,
}

/// A delta seen word by word: its words in increasing order, and the
/// positions of its cells grouped by word (increasing within a word).
#[derive(Clone, Debug)]
pub(super) struct Summary {
    pub(super) words: Box<[Word]>,
    pub(super) order: Box<[u32]>,
}

impl Delta {
    /// A delta of these (flat cell index, state) pairs, in this order.
    pub fn new(cells: Vec<(u32, CellState)>) -> Delta {
        Delta {
            cells,
            evidence: None,
            ..Delta::default()
        }
    }

    /// A delta whose cells carry evidence (occupancy mapping): `evidence[k]`
    /// is cell `k`'s, hits in the high nibble and misses in the low one.
    ///
    /// # Panics
    /// If the two lists differ in length.
    pub fn with_evidence(cells: Vec<(u32, CellState)>, evidence: Vec<u8>) -> Delta {
        assert_eq!(cells.len(), evidence.len(), "one evidence byte a cell");
        Delta {
            cells,
            evidence: Some(evidence),
            ..Delta::default()
        }
    }

    /// Each cell's evidence (hits, misses), under occupancy mapping.
    pub fn evidence(&self) -> Option<impl Iterator<Item = (u8, u8)> + '_> {
        Some(self.evidence.as_ref()?.iter().map(|&e| (e >> 4, e & 15)))
    }

    /// Bytes on the wire: a count (4), 4 bytes a cell (index and state),
    /// and one more a cell for its evidence when it carries some.
    pub fn wire_size(&self) -> usize {
        4 + 4 * self.cells.len() + self.evidence.as_ref().map_or(0, Vec::len)
    }

    /// Adds a cell at the end (without evidence: a delta that carries some
    /// stops carrying it, and its cells then count as one observation each).
    pub fn push(&mut self, index: u32, state: CellState) {
        self.summary.take();
        self.evidence = None;
        // Its own map may not hold the cell, and its group knows it unchanged.
        self.origin = 0;
        self.tag = None;
        self.cells.push((index, state));
    }

    /// Adds cell `index` at the end in its state on `map` (as
    /// [`push`](Self::push) does). A delta taken from `map` stays marked as
    /// such, so that `map`'s joins still know they hold it.
    pub fn push_from(&mut self, map: &super::LocalMap, index: u32) {
        let origin = self.origin;
        self.push(index, map.get_index(index as usize));
        if origin == map.uid.get() {
            self.origin = origin;
        }
    }

    /// The (flat cell index, state) pairs, in the order they were learnt.
    pub fn cells(&self) -> &[(u32, CellState)] {
        &self.cells
    }

    /// The pairs, by value.
    pub fn into_cells(self) -> Vec<(u32, CellState)> {
        self.cells
    }

    /// Cells it carries.
    pub fn len(&self) -> usize {
        self.cells.len()
    }
    /// Whether it carries no cell.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The word summary, made on first use. A broadcast's delta is
    /// checked by every receiver, and most receivers know it all already:
    /// one test per word replaces a join per cell they knew (`cargo bench
    /// --bench costs -- known_delta`).
    pub(super) fn summary(&self) -> &Summary {
        self.summary.get_or_init(|| {
            Summary::by_counting(&self.cells).unwrap_or_else(|| Summary::by_sorting(&self.cells))
        })
    }
}

impl Summary {
    /// The summary by a sort of (word, position) keys: any delta.
    pub(super) fn by_sorting(cells: &[(u32, CellState)]) -> Summary {
        // (word, position) in one integer: a plain sort of u64s.
        let mut keys: Vec<u64> = cells
            .iter()
            .enumerate()
            .map(|(k, &(i, _))| (i as u64 / CELLS_PER_WORD as u64) << 32 | k as u64)
            .collect();
        keys.sort_unstable();
        let mut words: Vec<Word> = Vec::new();
        let mut order: Vec<u32> = Vec::with_capacity(keys.len());
        for (p, &key) in keys.iter().enumerate() {
            let (word, k) = ((key >> 32) as u32, key as u32);
            order.push(k);
            let (i, s) = cells[k as usize];
            let bits = (s as u64) << (2 * (i as usize % CELLS_PER_WORD));
            match words.last_mut() {
                Some(w) if w.word == word => {
                    w.bits |= bits;
                    w.count += 1;
                }
                _ => words.push(Word {
                    word,
                    bits,
                    first: p as u32,
                    count: 1,
                }),
            }
        }
        Summary {
            words: words.into_boxed_slice(),
            order: order.into_boxed_slice(),
        }
    }

    /// The same summary by counting the cells of each word on a dense
    /// scratch array (a stable counting sort: positions come out
    /// increasing within a word): about a third of the sort's time on the
    /// deltas of a 64-robot swarm (~150 cells over a 512² map), where the
    /// sort was a twelfth of the run (`perf record` on
    /// `scenarios/scale/64room-r1000.ron`). `None` where the words span
    /// too much for the cells (the scratch would cost more than the sort).
    pub(super) fn by_counting(cells: &[(u32, CellState)]) -> Option<Summary> {
        let n = cells.len();
        if n < 32 {
            return None;
        }
        let span = cells.iter().map(|&(i, _)| i).max()? as usize / CELLS_PER_WORD + 1;
        // The scan of the words' bitset is span / 64 loads.
        if span > 64 * 8 * n {
            return None;
        }
        thread_local! {
            /// Per word: cells counted, then the word's place in the summary
            /// (all 0 between calls); and a bit per word met.
            static SCRATCH: std::cell::RefCell<(Vec<u32>, Vec<u64>)> = Default::default();
        }
        SCRATCH.with_borrow_mut(|(slot, met)| {
            if slot.len() < span {
                slot.resize(span, 0);
            }
            if met.len() < span.div_ceil(64) {
                met.resize(span.div_ceil(64), 0);
            }
            for &(i, _) in cells {
                let w = i as usize / CELLS_PER_WORD;
                slot[w] += 1;
                met[w / 64] |= 1 << (w % 64);
            }
            let mut words: Vec<Word> = Vec::new();
            let mut first = 0u32;
            for (m, bits) in met[..span.div_ceil(64)].iter_mut().enumerate() {
                while *bits != 0 {
                    let w = m * 64 + bits.trailing_zeros() as usize;
                    *bits &= *bits - 1;
                    let count = slot[w];
                    slot[w] = words.len() as u32;
                    words.push(Word {
                        word: w as u32,
                        bits: 0,
                        first,
                        count: 0,
                    });
                    first += count;
                }
            }
            let mut order = vec![0u32; n];
            for (k, &(i, s)) in cells.iter().enumerate() {
                let word = &mut words[slot[i as usize / CELLS_PER_WORD] as usize];
                order[(word.first + word.count) as usize] = k as u32;
                word.count += 1;
                word.bits |= (s as u64) << (2 * (i as usize % CELLS_PER_WORD));
            }
            for w in &words {
                slot[w.word as usize] = 0;
            }
            Some(Summary {
                words: words.into_boxed_slice(),
                order: order.into_boxed_slice(),
            })
        })
    }
}

impl From<Vec<(u32, CellState)>> for Delta {
    fn from(cells: Vec<(u32, CellState)>) -> Delta {
        Delta::new(cells)
    }
}

impl PartialEq for Delta {
    fn eq(&self, other: &Self) -> bool {
        self.cells == other.cells && self.evidence == other.evidence
    }
}

impl Eq for Delta {}

impl std::hash::Hash for Delta {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.cells.hash(h);
        // Only when present: a ternary delta hashes as it always has.
        if let Some(e) = &self.evidence {
            e.hash(h);
        }
    }
}

impl std::fmt::Debug for Delta {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Delta");
        d.field("cells", &self.cells);
        if let Some(e) = &self.evidence {
            d.field("evidence", e);
        }
        d.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn same(a: &Summary, b: &Summary) -> bool {
        let key = |w: &Word| (w.word, w.bits, w.first, w.count);
        a.order == b.order
            && a.words.len() == b.words.len()
            && a.words
                .iter()
                .zip(b.words.iter())
                .all(|(x, y)| key(x) == key(y))
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// Counting the cells of each word gives the summary the sort of
        /// (word, position) keys gives: words in order, positions in order
        /// within each, the same bits. Cells repeat, share words, come in
        /// any order, over small maps and large.
        #[test]
        fn a_summary_by_counting_is_the_summary_by_sorting(seed: u64) {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let span: u32 = [64, 1 << 12, 1 << 18, 1 << 22][rng.random_range(0..4)];
            let n = rng.random_range(0..600);
            let clustered = rng.random_bool(0.5);
            let centre = rng.random_range(0..span);
            let cells: Vec<(u32, CellState)> = (0..n)
                .map(|_| {
                    let i = if clustered {
                        (centre + rng.random_range(0..300)).min(span - 1)
                    } else {
                        rng.random_range(0..span)
                    };
                    let s = [CellState::Free, CellState::Obstacle, CellState::Conflict][rng.random_range(0..3)];
                    (i, s)
                })
                .collect();
            let sorted = Summary::by_sorting(&cells);
            if let Some(counted) = Summary::by_counting(&cells) {
                proptest::prop_assert!(same(&counted, &sorted));
            } else {
                // Left to the sort only when small or spread thin.
                let words = cells.iter().map(|c| c.0).max().unwrap_or(0) as usize / 32 + 1;
                proptest::prop_assert!(n < 32 || words > 512 * n);
            }
            // Twice on one thread: the scratch is left clean.
            if let Some(again) = Summary::by_counting(&cells) {
                proptest::prop_assert!(same(&again, &sorted));
            }
        }
    }
}
