//! A robot's local map: the cell lattice, the bit-packed map that is a
//! state-based CRDT, deltas, and frontiers.
//!
//! Owns the knowledge one robot has of the grid. It knows nothing of robots,
//! bodies or the radio: the pilot feeds it observations and received deltas,
//! and reads frontiers back.
//!
//! # The lattice
//!
//! ```text
//!            Conflict (11)
//!            /         \
//!     Free (01)     Obstacle (10)
//!            \         /
//!            Unknown (00)
//! ```
//!
//! The two bits of a cell are chosen so that the join is a bitwise OR. Merging
//! two whole maps is then a word-wise OR of their packed words, which is
//! commutative, associative and idempotent by construction, and a delta is
//! applied by the same OR, one cell at a time.

use crate::geom::{Cell, Dims};
use serde::{Deserialize, Serialize};

/// What a robot knows of one cell. Ordered as the lattice: the join of two
/// states is their bitwise OR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum CellState {
    /// Not seen yet: the lattice's bottom.
    Unknown = 0b00,
    /// Seen free.
    Free = 0b01,
    /// Seen as an obstacle.
    Obstacle = 0b10,
    /// Seen free by one observation and obstacle by another. Treated as
    /// impassable by the planners.
    Conflict = 0b11,
}

impl CellState {
    /// The state coded on the low two bits of `b`.
    #[inline]
    pub fn from_bits(b: u64) -> CellState {
        match b & 0b11 {
            0 => CellState::Unknown,
            1 => CellState::Free,
            2 => CellState::Obstacle,
            _ => CellState::Conflict,
        }
    }

    /// The lattice join (least upper bound).
    #[inline]
    pub fn join(self, other: CellState) -> CellState {
        CellState::from_bits(self as u64 | other as u64)
    }

    /// Free, obstacle or conflict: anything but unknown.
    pub fn is_known(self) -> bool {
        self != CellState::Unknown
    }
}

const CELLS_PER_WORD: usize = 32;

mod delta;
mod join;
mod occupancy;

pub use delta::Delta;
pub(crate) use join::DeltaGroups;
pub use occupancy::{Mapping, Occupancy};

/// Frontier changes kept for [`LocalMap::update_frontier_list`] before it
/// lists afresh instead (16 KiB a map).
const FRONTIER_JOURNAL_MAX: usize = 4096;

/// Flag in a change-log entry: the change came from a merge, not from the
/// robot's own sensing.
const FROM_PEER: u32 = 1 << 31;

/// A position in a map's change log. Deltas are taken "since a mark".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Mark(usize);

/// The bit-packed local map (2 bits a cell), with its change log and an
/// incrementally maintained frontier set.
///
/// ```
/// use essaim::geom::{Cell, Dims};
/// use essaim::map::{CellState, LocalMap};
///
/// let mut a = LocalMap::new(Dims::new(4, 1));
/// let mut b = LocalMap::new(Dims::new(4, 1));
/// a.observe(Cell::new(0, 0), CellState::Free);
/// b.observe(Cell::new(0, 0), CellState::Obstacle);
/// b.observe(Cell::new(1, 0), CellState::Free);
/// a.merge(&b);
/// assert_eq!(a.get(Cell::new(0, 0)), CellState::Conflict);
/// assert_eq!(a.get(Cell::new(1, 0)), CellState::Free);
/// // (1, 0) is free next to the unknown (2, 0): a frontier.
/// assert_eq!(a.frontier_cells(), vec![Cell::new(1, 0)]);
/// ```
#[derive(Clone, Debug)]
pub struct LocalMap {
    dims: Dims,
    /// Division by the width, for a learnt cell's row (a hardware division
    /// per cell joined showed in a 64-robot run).
    by_width: crate::geom::FastDiv,
    words: Vec<u64>,
    /// One entry per state change: the cell index, with `FROM_PEER` set when
    /// a merge caused it. Entries before `log_base` have been forgotten
    /// ([`forget_before`](Self::forget_before)); positions (marks, versions)
    /// count them still.
    log: Vec<u32>,
    log_base: usize,
    /// The cell of the robot's latest own change (kept apart from the log,
    /// which may forget it).
    last_own: Option<u32>,
    frontier: Vec<u64>,
    /// One bit per word of `frontier`: set when that word has a frontier
    /// cell, so that listing skips the empty stretches 64 words at a time.
    frontier_words: Vec<u64>,
    /// Cells whose frontier bit toggled since the last
    /// [`update_frontier_list`](Self::update_frontier_list); `None` once
    /// more piled up than are worth merging (the next update lists afresh).
    frontier_journal: Option<Vec<u32>>,
    frontier_count: usize,
    known_count: usize,
    /// Evidence counts under occupancy mapping (`None`: ternary).
    evidence: Option<Box<occupancy::Evidence>>,
    /// The simulator's record of the tick's deltas this map holds (see
    /// `join`); no robot reads it.
    uid: join::MapUid,
    chain: join::Chain,
}

impl PartialEq for LocalMap {
    /// Two maps are equal when they hold the same knowledge (and, under
    /// occupancy mapping, the same evidence), whatever the order it
    /// arrived in.
    fn eq(&self, other: &Self) -> bool {
        self.dims == other.dims && self.words == other.words && self.evidence == other.evidence
    }
}
impl Eq for LocalMap {}

impl LocalMap {
    /// An all-unknown map.
    pub fn new(dims: Dims) -> Self {
        assert!(
            dims.len() < FROM_PEER as usize,
            "map too large for 31-bit cell indices"
        );
        let n = dims.len();
        LocalMap {
            dims,
            by_width: crate::geom::FastDiv::new(u64::from(dims.width.max(1))),
            words: vec![0; n.div_ceil(CELLS_PER_WORD)],
            log: Vec::new(),
            log_base: 0,
            last_own: None,
            frontier: vec![0; n.div_ceil(64)],
            frontier_words: vec![0; n.div_ceil(64).div_ceil(64)],
            frontier_journal: Some(Vec::new()),
            frontier_count: 0,
            known_count: 0,
            evidence: None,
            uid: join::MapUid::fresh(),
            chain: join::Chain::default(),
        }
    }

    /// The simulator's name for this map (fresh for each copy) and whether
    /// its cells only ever learn (ternary mapping: what it knew, it knows
    /// on), for caches that stay valid while a map learns.
    pub(crate) fn identity(&self) -> (u64, bool) {
        (self.uid.get(), self.evidence.is_none())
    }

    /// The packed cells (2 bits each, 32 to a word): everything a planner
    /// reads of the map, for comparing two maps' knowledge quickly.
    pub(crate) fn knowledge_words(&self) -> &[u64] {
        &self.words
    }

    /// The map's width and height.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// A map that starts out knowing `cells` (prior knowledge, such as a
    /// floor plan). They are not in the change log: a robot does not
    /// announce what every robot already knew.
    pub fn with_prior(dims: Dims, cells: impl IntoIterator<Item = (Cell, CellState)>) -> Self {
        let mut m = LocalMap::new(dims);
        for (c, s) in cells {
            m.observe(c, s);
        }
        m.log.clear();
        m.last_own = None;
        m
    }

    /// Bytes held by the packed cells (the CRDT state itself).
    pub fn packed_bytes(&self) -> usize {
        self.words.len() * 8
    }

    /// The packed cells, 32 to a word (cell `i` in bits `2 (i % 32)` and up
    /// of word `i / 32`, states as [`CellState`]'s bits), for counts over
    /// whole maps a word at a time.
    pub(crate) fn packed_words(&self) -> &[u64] {
        &self.words
    }

    /// The state of the cell at flat index `i` (`y * width + x`).
    #[inline]
    pub fn get_index(&self, i: usize) -> CellState {
        CellState::from_bits(self.words[i / CELLS_PER_WORD] >> (2 * (i % CELLS_PER_WORD)))
    }

    /// The state of cell `c`.
    #[inline]
    pub fn get(&self, c: Cell) -> CellState {
        self.get_index(self.dims.index(c))
    }

    /// True for cells a planner may drive through: known free, no conflict.
    #[inline]
    pub fn is_passable_index(&self, i: usize) -> bool {
        self.get_index(i) == CellState::Free
    }

    /// The cells whose state differs from `shadow` (a copy of this map's
    /// packed cells, empty at first: all unknown), pushed to `out` in index
    /// order with their state now; `shadow` is brought up to date. For an
    /// observer that follows a map without keeping its own copy of the
    /// whole structure (the HTML replay): a word compare per 32 cells.
    pub fn catch_up(&self, shadow: &mut Vec<u64>, out: &mut Vec<(u32, CellState)>) {
        shadow.resize(self.words.len(), 0);
        for (w, (now, was)) in self.words.iter().zip(shadow.iter_mut()).enumerate() {
            let mut diff = *now ^ *was;
            while diff != 0 {
                let k = diff.trailing_zeros() as usize / 2;
                diff &= !(0b11 << (2 * k));
                out.push((
                    (w * CELLS_PER_WORD + k) as u32,
                    CellState::from_bits(*now >> (2 * k)),
                ));
            }
            *was = *now;
        }
    }

    /// Number of known cells (any state but Unknown).
    pub fn known_count(&self) -> usize {
        self.known_count
    }

    /// Joins `s` into cell `i`; returns true if the cell changed.
    ///
    /// Inlined so that the common case of a merge, a cell already known
    /// (each new cell reaches a robot once from every teammate that forwards
    /// it), is one load and a compare in the caller's loop; the change
    /// itself is out of line. Measured: 64 robots on a 512² map spent 39% of
    /// a run in this function when it was one out-of-line call per cell.
    #[inline(always)]
    fn join_index(&mut self, i: usize, s: CellState, from_peer: bool) -> bool {
        let w = i / CELLS_PER_WORD;
        let shift = 2 * (i % CELLS_PER_WORD);
        let old = (self.words[w] >> shift) & 0b11;
        if old | s as u64 == old {
            return false;
        }
        self.change_index(i, old, s, from_peer);
        true
    }

    /// The slow half of [`join_index`](Self::join_index): the cell changes.
    #[inline(never)]
    fn change_index(&mut self, i: usize, old: u64, s: CellState, from_peer: bool) {
        let w = i / CELLS_PER_WORD;
        let shift = 2 * (i % CELLS_PER_WORD);
        let new = old | s as u64;
        self.words[w] |= new << shift;
        if old == 0 {
            self.known_count += 1;
        }
        self.log
            .push(i as u32 | if from_peer { FROM_PEER } else { 0 });
        if !from_peer {
            self.last_own = Some(i as u32);
        }
        self.refresh_frontier_around(i);
    }

    /// Sets cell `i` to `view` whatever it was (occupancy mapping, whose
    /// view can go back), logging the change: its evidence changed, so
    /// deltas must carry it even when the view stands. True if the view
    /// changed.
    fn overwrite_index(&mut self, i: usize, view: CellState, from_peer: bool) -> bool {
        let w = i / CELLS_PER_WORD;
        let shift = 2 * (i % CELLS_PER_WORD);
        let old = (self.words[w] >> shift) & 0b11;
        self.log
            .push(i as u32 | if from_peer { FROM_PEER } else { 0 });
        if !from_peer {
            self.last_own = Some(i as u32);
        }
        if old == view as u64 {
            return false;
        }
        self.words[w] = (self.words[w] & !(0b11 << shift)) | ((view as u64) << shift);
        match (old == 0, view == CellState::Unknown) {
            (true, false) => self.known_count += 1,
            (false, true) => self.known_count -= 1,
            _ => {}
        }
        self.refresh_frontier_around(i);
        true
    }

    /// Records the robot's own observation of `c`. Returns true if it taught
    /// the map something (under occupancy mapping: if its view changed).
    pub fn observe(&mut self, c: Cell, s: CellState) -> bool {
        let i = self.dims.index(c);
        if self.evidence.is_some() {
            return self.observe_evidence(i, s);
        }
        self.join_index(i, s, false)
    }

    /// A delta of these cells, with their evidence under occupancy mapping
    /// (for protocols that choose their cells themselves).
    pub fn delta_of(&self, cells: Vec<(u32, CellState)>) -> Delta {
        match self.evidence_for(&cells) {
            Some(e) => Delta::with_evidence(cells, e),
            None => Delta::new(cells),
        }
    }

    /// A number that grows whenever the map learns something (the length of
    /// its change log): caches keyed on it are valid while it stands still.
    pub fn version(&self) -> usize {
        self.log_base + self.log.len()
    }

    /// The current end of the change log.
    pub fn mark(&self) -> Mark {
        Mark(self.version())
    }

    /// Cells that changed since `mark`, with their current state; with
    /// `own_only`, only the changes the robot's own sensing made (so that a
    /// robot does not echo back what it has just been told).
    pub fn delta_since(&self, mark: Mark, own_only: bool) -> Delta {
        let entries = self.log_since(mark);
        let mut cells: Vec<(u32, CellState)> = Vec::with_capacity(entries.len());
        for &e in entries {
            if own_only && e & FROM_PEER != 0 {
                continue;
            }
            let i = e & !FROM_PEER;
            cells.push((i, self.get_index(i as usize)));
        }
        // A cell can change twice (Free, then Conflict): keep only its last
        // log entry, so the delta lists cells in the order of their latest
        // change. Small deltas dominate, so a sort is cheaper than a per-map
        // scratch bitset. A ternary join only adds bits (unknown, then free
        // or obstacle, then conflict), so a cell is listed twice only if it
        // ends in conflict: without one there is nothing to sort (most
        // deltas; the sort's allocations were a twentieth of a 64-robot run).
        let twice_possible =
            self.evidence.is_some() || cells.iter().any(|&(_, s)| s == CellState::Conflict);
        if cells.len() > 1 && twice_possible {
            let mut order: Vec<usize> = (0..cells.len()).collect();
            order.sort_by_key(|&k| (cells[k].0, std::cmp::Reverse(k)));
            let mut keep = vec![false; cells.len()];
            let mut last = u32::MAX;
            for &k in &order {
                if cells[k].0 != last {
                    keep[k] = true;
                    last = cells[k].0;
                }
            }
            let mut k = 0;
            cells.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        }
        self.own_delta(cells)
    }

    /// A delta of cells in their state here, marked as taken from this map.
    fn own_delta(&self, cells: Vec<(u32, CellState)>) -> Delta {
        let mut d = self.delta_of(cells);
        d.origin = self.uid.get();
        d
    }

    /// The cell (flat index) of the robot's latest own observation.
    pub fn last_own_change(&self) -> Option<usize> {
        self.last_own.map(|i| i as usize)
    }

    /// The log entries after `mark`.
    ///
    /// # Panics
    /// If `mark` lies before what the map has forgotten: whoever let it
    /// forget (see [`forget_before`](Self::forget_before)) promised never
    /// to ask for it.
    fn log_since(&self, mark: Mark) -> &[u32] {
        assert!(
            mark.0 >= self.log_base,
            "change log asked from {} but forgotten before {}",
            mark.0,
            self.log_base
        );
        &self.log[(mark.0 - self.log_base).min(self.log.len())..]
    }

    /// The cells (flat indices) that changed since `mark`, oldest first,
    /// once per change; `None` when the map has forgotten its log from there
    /// (see [`forget_before`](Self::forget_before)).
    pub fn changes_since(&self, mark: Mark) -> Option<impl Iterator<Item = usize> + '_> {
        (mark.0 >= self.log_base).then(|| {
            self.log[(mark.0 - self.log_base).min(self.log.len())..]
                .iter()
                .map(|&e| (e & !FROM_PEER) as usize)
        })
    }

    /// Lets the map forget its change log before `mark`: nobody will ask
    /// for a delta from an earlier mark. The log is what deltas are made of
    /// and grows by one entry per change (1 MiB per robot on a 512² map);
    /// a protocol that only ever sends what is new since its last broadcast
    /// needs none of it. Forgets in batches, so that the cost is amortised.
    pub fn forget_before(&mut self, mark: Mark) {
        let k = mark.0.saturating_sub(self.log_base).min(self.log.len());
        if k >= 4096 && 2 * k >= self.log.len() {
            self.log.drain(..k);
            self.log_base += k;
        }
    }

    /// Has the robot's own sensing changed anything since `mark`?
    pub fn has_own_changes_since(&self, mark: Mark) -> bool {
        self.log_since(mark).iter().any(|&e| e & FROM_PEER == 0)
    }

    /// The whole known map as one delta (what a full-state broadcast sends).
    pub fn full_delta(&self) -> Delta {
        let mut cells = Vec::with_capacity(self.known_count);
        for i in 0..self.dims.len() {
            let s = self.get_index(i);
            if s.is_known() {
                cells.push((i as u32, s));
            }
        }
        self.own_delta(cells)
    }

    /// Is cell `i` (at `x`, `y`) a frontier now: free, with an unknown
    /// 4-neighbour? By index arithmetic: every cell a robot learns, from
    /// itself or from each teammate's copy, refreshes five of these (a
    /// twentieth of a 64-robot run on a 512² map through `Cell` and the
    /// neighbour iterator).
    #[inline]
    fn is_frontier_at(&self, i: usize, x: usize, y: usize) -> bool {
        if self.get_index(i) != CellState::Free {
            return false;
        }
        let (width, height) = (self.dims.width as usize, self.dims.height as usize);
        let unknown = |j: usize| self.get_index(j) == CellState::Unknown;
        (y > 0 && unknown(i - width))
            || (x + 1 < width && unknown(i + 1))
            || (y + 1 < height && unknown(i + width))
            || (x > 0 && unknown(i - 1))
    }

    /// Refreshes the frontier bit of cell `i` and of its 4-neighbours, in
    /// the neighbour order (N, E, S, W) the frontier journal records.
    fn refresh_frontier_around(&mut self, i: usize) {
        let (width, height) = (self.dims.width as usize, self.dims.height as usize);
        let y = self.by_width.div(i as u64) as usize;
        let x = i - y * width;
        self.refresh_frontier(i, x, y);
        if y > 0 {
            self.refresh_frontier(i - width, x, y - 1);
        }
        if x + 1 < width {
            self.refresh_frontier(i + 1, x + 1, y);
        }
        if y + 1 < height {
            self.refresh_frontier(i + width, x, y + 1);
        }
        if x > 0 {
            self.refresh_frontier(i - 1, x - 1, y);
        }
    }

    fn refresh_frontier(&mut self, i: usize, x: usize, y: usize) {
        let now = self.is_frontier_at(i, x, y);
        let (w, b) = (i / 64, 1u64 << (i % 64));
        let was = self.frontier[w] & b != 0;
        if now != was {
            self.frontier[w] ^= b;
            if let Some(j) = &mut self.frontier_journal {
                if j.len() >= FRONTIER_JOURNAL_MAX {
                    self.frontier_journal = None;
                } else {
                    j.push(i as u32);
                }
            }
            let (sw, sb) = (w / 64, 1u64 << (w % 64));
            if self.frontier[w] != 0 {
                self.frontier_words[sw] |= sb;
            } else {
                self.frontier_words[sw] &= !sb;
            }
            if now {
                self.frontier_count += 1;
            } else {
                self.frontier_count -= 1;
            }
        }
    }

    /// Is `c` a frontier cell: known free, 4-adjacent to an unknown cell?
    pub fn is_frontier(&self, c: Cell) -> bool {
        self.is_frontier_index(self.dims.index(c))
    }

    /// [`is_frontier`](Self::is_frontier) by cell index.
    #[inline]
    pub fn is_frontier_index(&self, i: usize) -> bool {
        self.frontier[i / 64] & (1 << (i % 64)) != 0
    }

    /// How many frontier cells (known free, 4-adjacent to an unknown
    /// cell) the map has.
    pub fn frontier_count(&self) -> usize {
        self.frontier_count
    }

    /// Frontier cells in reading order (row by row). The frontier set is kept
    /// up to date on every change, so this is a scan of one bit per cell.
    pub fn frontier_cells(&self) -> Vec<Cell> {
        let mut out = Vec::with_capacity(self.frontier_count);
        self.frontier_cells_into(&mut out);
        out
    }

    /// As [`frontier_cells`](Self::frontier_cells), into a reused buffer.
    pub fn frontier_cells_into(&self, out: &mut Vec<Cell>) {
        out.clear();
        out.reserve(self.frontier_count);
        // Rows and columns are carried along instead of divided out of each
        // index: a division per cell made this scan most of a run where
        // robots re-decide often among thousands of frontier cells.
        let width = self.dims.width as usize;
        let (mut row, mut row_start) = (0usize, 0usize);
        let words = self.frontier_words.iter().enumerate().flat_map(|(s, &sw)| {
            let mut b = sw;
            std::iter::from_fn(move || {
                (b != 0).then(|| {
                    let k = b.trailing_zeros() as usize;
                    b &= b - 1;
                    s * 64 + k
                })
            })
        });
        for w in words {
            let mut bits = self.frontier[w];
            while bits != 0 {
                let i = w * 64 + bits.trailing_zeros() as usize;
                while i >= row_start + width {
                    row_start += width;
                    row += 1;
                }
                out.push(Cell::new((i - row_start) as u32, row as u32));
                bits &= bits - 1;
            }
        }
    }

    /// Brings `list` up to date with the frontier cells that satisfy `keep`,
    /// in reading order, by merging in the cells whose frontier state
    /// changed since the previous call: `list` must be what that call left
    /// (empty before the first call, which then covers every change since
    /// the map was made). `keep` may only exclude more over time; a caller
    /// that excludes more `retain`s the list first. Lists afresh when too
    /// many changes piled up. `scratch` is a reused buffer.
    ///
    /// Why: a robot re-deciding at every other tick among thousands of
    /// frontier cells spent most of a run listing them again, where a few
    /// changed. The result is the same as [`frontier_cells_into`] filtered
    /// by `keep` (a property test checks it).
    ///
    /// [`frontier_cells_into`]: Self::frontier_cells_into
    pub fn update_frontier_list(
        &mut self,
        list: &mut Vec<Cell>,
        scratch: &mut Vec<Cell>,
        keep: impl Fn(Cell) -> bool,
    ) {
        let Some(mut changes) = self.frontier_journal.replace(Vec::new()) else {
            self.frontier_cells_into(list);
            list.retain(|&c| keep(c));
            return;
        };
        if changes.is_empty() {
            self.frontier_journal = Some(changes);
            return;
        }
        changes.sort_unstable();
        changes.dedup();
        if 2 * changes.len() > list.len() {
            // So many changes that listing afresh is cheaper than merging.
            changes.clear();
            self.frontier_journal = Some(changes);
            self.frontier_cells_into(list);
            list.retain(|&c| keep(c));
            return;
        }
        let dims = self.dims;
        let index = |c: &Cell| dims.index(*c) as u32;
        scratch.clear();
        scratch.reserve(list.len() + changes.len());
        let mut k = 0;
        for &i in &changes {
            // Galloping from where the last change left off: changes are
            // sorted and usually spread along the list, so the next one is
            // a short gap away. (A binary search over the rest of the list
            // per change was nine tenths of this function in a 64-robot
            // run: each of its probes a cache miss.)
            let rest = &list[k..];
            let mut hi = 1;
            while hi < rest.len() && index(&rest[hi - 1]) < i {
                hi *= 2;
            }
            let lo = hi / 2;
            let hi = hi.min(rest.len());
            let j = k + lo + rest[lo..hi].partition_point(|c| index(c) < i);
            scratch.extend_from_slice(&list[k..j]);
            k = j;
            if k < list.len() && index(&list[k]) == i {
                k += 1;
            }
            let c = dims.cell(i as usize);
            if self.is_frontier(c) && keep(c) {
                scratch.push(c);
            }
        }
        scratch.extend_from_slice(&list[k..]);
        std::mem::swap(list, scratch);
        changes.clear();
        self.frontier_journal = Some(changes);
    }

    /// Frontier segments: 8-connected components of frontier cells, each
    /// listed in reading order; segments ordered by their first cell.
    pub fn frontier_segments(&self) -> Vec<Segment> {
        let cells = self.frontier_cells();
        let mut seen = vec![false; cells.len()];
        let pos = |c: Cell| cells.binary_search_by_key(&(c.y, c.x), |f| (f.y, f.x)).ok();
        let mut segments = Vec::new();
        let mut stack = Vec::new();
        for start in 0..cells.len() {
            if seen[start] {
                continue;
            }
            seen[start] = true;
            stack.push(start);
            let mut members = Vec::new();
            while let Some(k) = stack.pop() {
                let c = cells[k];
                members.push(c);
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (x, y) = (c.x as i64 + dx, c.y as i64 + dy);
                        if (dx, dy) == (0, 0) || x < 0 || y < 0 {
                            continue;
                        }
                        if let Some(j) = pos(Cell::new(x as u32, y as u32))
                            && !seen[j]
                        {
                            seen[j] = true;
                            stack.push(j);
                        }
                    }
                }
            }
            members.sort_by_key(|c| (c.y, c.x));
            segments.push(Segment { cells: members });
        }
        segments
    }

    /// The map as text: `#` obstacle, `.` free, `?` unknown, `!` conflict.
    pub fn to_ascii(&self) -> Vec<String> {
        (0..self.dims.height)
            .map(|y| {
                (0..self.dims.width)
                    .map(|x| match self.get(Cell::new(x, y)) {
                        CellState::Unknown => '?',
                        CellState::Free => '.',
                        CellState::Obstacle => '#',
                        CellState::Conflict => '!',
                    })
                    .collect()
            })
            .collect()
    }
}

/// An 8-connected run of frontier cells.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Segment {
    /// Its cells, in reading order.
    pub cells: Vec<Cell>,
}

impl Segment {
    /// How many cells it has.
    pub fn size(&self) -> usize {
        self.cells.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_1024_map_fits_in_256_kib() {
        let m = LocalMap::new(Dims::new(1024, 1024));
        assert!(m.packed_bytes() <= 256 * 1024, "{}", m.packed_bytes());
    }

    #[test]
    fn catch_up_lists_exactly_the_cells_that_changed() {
        use rand::{RngExt, SeedableRng};
        let dims = Dims::new(37, 11);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut m = LocalMap::new(dims);
        let mut shadow = Vec::new();
        let mut seen = vec![CellState::Unknown; dims.len()];
        for _ in 0..60 {
            for _ in 0..rng.random_range(0..12) {
                let i = rng.random_range(0..dims.len());
                let st = if rng.random_bool(0.7) {
                    CellState::Free
                } else {
                    CellState::Obstacle
                };
                m.observe(dims.cell(i), st);
            }
            let mut out = Vec::new();
            m.catch_up(&mut shadow, &mut out);
            let want: Vec<(u32, CellState)> = (0..dims.len())
                .filter(|&i| m.get_index(i) != seen[i])
                .map(|i| (i as u32, m.get_index(i)))
                .collect();
            assert_eq!(out, want);
            for (i, st) in out {
                seen[i as usize] = st;
            }
        }
    }

    #[test]
    fn frontier_follows_changes() {
        let mut m = LocalMap::new(Dims::new(3, 1));
        m.observe(Cell::new(0, 0), CellState::Free);
        assert_eq!(m.frontier_cells(), vec![Cell::new(0, 0)]);
        m.observe(Cell::new(1, 0), CellState::Obstacle);
        assert_eq!(m.frontier_count(), 0);
        m.observe(Cell::new(1, 0), CellState::Free);
        assert_eq!(m.get(Cell::new(1, 0)), CellState::Conflict);
        assert_eq!(m.frontier_count(), 0, "a conflict is not a frontier");
    }

    #[test]
    fn delta_keeps_last_state_and_own_only_filters() {
        let mut a = LocalMap::new(Dims::new(4, 1));
        let m0 = a.mark();
        a.observe(Cell::new(2, 0), CellState::Free);
        a.observe(Cell::new(0, 0), CellState::Free);
        a.observe(Cell::new(2, 0), CellState::Obstacle);
        let d = a.delta_since(m0, true);
        assert_eq!(d.cells(), &[(0, CellState::Free), (2, CellState::Conflict)]);
        let mut b = LocalMap::new(Dims::new(4, 1));
        b.apply(&d);
        let own = b.delta_since(Mark::default(), true);
        assert!(own.is_empty(), "merged cells are not the robot's own news");
        assert_eq!(b.delta_since(Mark::default(), false).len(), 2);
    }

    #[test]
    fn segments_are_8_connected() {
        // Free cells along a diagonal next to unknown: one segment.
        let mut m = LocalMap::new(Dims::new(5, 5));
        for k in 0..3 {
            m.observe(Cell::new(k, k), CellState::Free);
        }
        m.observe(Cell::new(4, 0), CellState::Free);
        let segs = m.frontier_segments();
        assert_eq!(segs.len(), 2);
        assert_eq!(segs[0].size(), 3);
        assert_eq!(segs[1].cells, vec![Cell::new(4, 0)]);
    }

    #[test]
    fn a_map_that_forgets_its_log_gives_the_same_deltas_and_versions() {
        let dims = Dims::new(200, 100);
        let mut a = LocalMap::new(dims);
        let learn = |m: &mut LocalMap, from: usize, to: usize| {
            for i in from..to {
                let s = if i % 7 == 0 {
                    CellState::Obstacle
                } else {
                    CellState::Free
                };
                if i % 3 == 0 {
                    m.observe(dims.cell(i), s);
                } else {
                    m.apply(&Delta::new(vec![(i as u32, s)]));
                }
            }
        };
        learn(&mut a, 0, 9000);
        let mut b = a.clone();
        let m = a.mark();
        a.forget_before(m);
        assert!(a.log.len() < b.log.len(), "it forgot something");
        assert_eq!(a.version(), b.version());
        assert_eq!(a.mark(), b.mark());
        learn(&mut a, 9000, 12000);
        learn(&mut b, 9000, 12000);
        assert_eq!(a.version(), b.version());
        for own in [false, true] {
            assert_eq!(a.delta_since(m, own), b.delta_since(m, own));
        }
        assert_eq!(a.has_own_changes_since(m), b.has_own_changes_since(m));
        assert_eq!(a.last_own_change(), b.last_own_change());
        // Forgetting a little is put off (amortised), and harmless.
        let m2 = a.mark();
        a.forget_before(m2);
        assert_eq!(a.delta_since(m2, false), b.delta_since(m2, false));
    }

    #[test]
    #[should_panic(expected = "forgotten")]
    fn asking_for_a_forgotten_delta_is_a_programming_error() {
        let dims = Dims::new(100, 100);
        let mut a = LocalMap::new(dims);
        for i in 0..9000 {
            a.observe(dims.cell(i), CellState::Free);
        }
        a.forget_before(a.mark());
        let _ = a.delta_since(Mark::default(), false);
    }
}
