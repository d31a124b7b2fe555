//! A body's trail: the cells it stood on, in order, packed a byte a step,
//! and the tick it reached each (the gap since the previous one, a byte
//! for a gap under 128). Owns the encoding only; it knows nothing of maps,
//! robots or runs.
//!
//! A run keeps every robot's trail for pictures and checks. As a list of
//! cells (8 bytes each, doubled by the list's growth) the trails were two
//! thirds of a 64-robot run's memory over 100 000 ticks; a step to a
//! neighbouring cell is one of eight, so a byte holds it.

use crate::geom::Cell;

/// Marks a step that is not to a neighbouring cell: the cell follows in
/// full (column then row, little-endian `u32`s).
const JUMP: u8 = 0xff;

/// The eight neighbours' offsets, by step code.
const STEPS: [(i64, i64); 8] = [
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
];

/// The cells a robot stood on, in order (consecutive cells differ).
///
/// ```
/// use essaim::geom::Cell;
/// use essaim::trail::Trail;
///
/// let mut t = Trail::new(Cell::new(2, 2));
/// t.push(Cell::new(3, 2));
/// t.push(Cell::new(9, 9)); // not a neighbour: stored in full
/// assert_eq!(t.len(), 3);
/// assert_eq!(t.last(), Cell::new(9, 9));
/// assert_eq!(t.to_vec(), vec![Cell::new(2, 2), Cell::new(3, 2), Cell::new(9, 9)]);
/// assert!(t.contains(&Cell::new(3, 2)));
///
/// // With the ticks each cell was reached at (a run's trails have them).
/// let mut t = Trail::new(Cell::new(0, 0));
/// t.push_at(Cell::new(1, 0), 3);
/// t.push_at(Cell::new(2, 0), 400);
/// assert_eq!(t.timed(), vec![(0, Cell::new(0, 0)), (3, Cell::new(1, 0)), (400, Cell::new(2, 0))]);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Trail {
    first: Cell,
    last: Cell,
    len: usize,
    steps: Vec<u8>,
    /// Ticks between consecutive cells, LEB128 (7 bits a byte).
    gaps: Vec<u8>,
    last_tick: u64,
}

impl Trail {
    /// A trail that starts at `first`.
    pub fn new(first: Cell) -> Self {
        Trail {
            first,
            last: first,
            len: 1,
            steps: Vec::new(),
            gaps: Vec::new(),
            last_tick: 0,
        }
    }

    /// Appends `c`, reached at the tick of the cell before.
    pub fn push(&mut self, c: Cell) {
        self.push_at(c, self.last_tick);
    }

    /// Appends `c`, reached at `tick` (at least the last cell's; the first
    /// cell is at tick 0).
    pub fn push_at(&mut self, c: Cell, tick: u64) {
        let mut gap = tick.saturating_sub(self.last_tick);
        self.last_tick = self.last_tick.max(tick);
        loop {
            let more = gap >= 0x80;
            self.gaps
                .push((gap & 0x7f) as u8 | if more { 0x80 } else { 0 });
            gap >>= 7;
            if !more {
                break;
            }
        }
        self.push_cell(c);
    }

    fn push_cell(&mut self, c: Cell) {
        let (dx, dy) = (
            i64::from(c.x) - i64::from(self.last.x),
            i64::from(c.y) - i64::from(self.last.y),
        );
        match STEPS.iter().position(|&s| s == (dx, dy)) {
            Some(k) => self.steps.push(k as u8),
            None => {
                self.steps.push(JUMP);
                self.steps.extend_from_slice(&c.x.to_le_bytes());
                self.steps.extend_from_slice(&c.y.to_le_bytes());
            }
        }
        self.last = c;
        self.len += 1;
    }

    /// How many cells (a trail has at least its first).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Never: a trail has its first cell. (For the lint that pairs `len`
    /// with `is_empty`.)
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Where the trail starts.
    pub fn first(&self) -> Cell {
        self.first
    }

    /// Where the trail ends (the robot's cell when it was last moved).
    pub fn last(&self) -> Cell {
        self.last
    }

    /// The cells in order.
    pub fn iter(&self) -> Iter<'_> {
        Iter {
            next: Some(self.first),
            steps: &self.steps,
        }
    }

    /// Did the robot stand on `c`? (A walk along the trail.)
    pub fn contains(&self, c: &Cell) -> bool {
        self.iter().any(|x| x == *c)
    }

    /// The cells as a list.
    pub fn to_vec(&self) -> Vec<Cell> {
        let mut v = Vec::with_capacity(self.len);
        v.extend(self.iter());
        v
    }

    /// The tick each cell was reached at, in order (0 for the first).
    pub fn ticks(&self) -> Vec<u64> {
        let mut out = Vec::with_capacity(self.len);
        out.push(0);
        let (mut t, mut gap, mut shift) = (0u64, 0u64, 0);
        for &b in &self.gaps {
            gap |= u64::from(b & 0x7f) << shift;
            shift += 7;
            if b & 0x80 == 0 {
                t += gap;
                out.push(t);
                (gap, shift) = (0, 0);
            }
        }
        out
    }

    /// Each cell with the tick it was reached at.
    pub fn timed(&self) -> Vec<(u64, Cell)> {
        self.ticks().into_iter().zip(self.iter()).collect()
    }

    /// Bytes held (the packed steps and tick gaps).
    pub fn packed_bytes(&self) -> usize {
        self.steps.len() + self.gaps.len()
    }
}

/// The cells of a [`Trail`], in order.
#[derive(Clone, Debug)]
pub struct Iter<'a> {
    next: Option<Cell>,
    steps: &'a [u8],
}

impl Iterator for Iter<'_> {
    type Item = Cell;

    fn next(&mut self) -> Option<Cell> {
        let here = self.next?;
        self.next = match self.steps.split_first() {
            None => None,
            Some((&JUMP, rest)) => {
                let (x, rest) = rest.split_at(4);
                let (y, rest) = rest.split_at(4);
                self.steps = rest;
                let word = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                Some(Cell::new(word(x), word(y)))
            }
            Some((&k, rest)) => {
                self.steps = rest;
                let (dx, dy) = STEPS[k as usize];
                Some(Cell::new(
                    (i64::from(here.x) + dx) as u32,
                    (i64::from(here.y) + dy) as u32,
                ))
            }
        };
        Some(here)
    }
}

impl<'a> IntoIterator for &'a Trail {
    type Item = Cell;
    type IntoIter = Iter<'a>;
    fn into_iter(self) -> Iter<'a> {
        self.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn a_trail_gives_back_the_cells_pushed() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..50 {
            let first = Cell::new(rng.random_range(0..3), rng.random_range(0..3));
            let mut t = Trail::new(first);
            let mut want = vec![first];
            let mut c = first;
            for _ in 0..rng.random_range(0..200) {
                c = if rng.random_bool(0.1) {
                    Cell::new(rng.random_range(0..u32::MAX), rng.random_range(0..u32::MAX))
                } else {
                    let (dx, dy) = STEPS[rng.random_range(0..8)];
                    Cell::new(
                        (i64::from(c.x) + dx).max(0) as u32,
                        (i64::from(c.y) + dy).max(0) as u32,
                    )
                };
                t.push(c);
                want.push(c);
            }
            assert_eq!(t.to_vec(), want);
            assert_eq!(t.len(), want.len());
            assert_eq!(t.last(), *want.last().unwrap());
            assert_eq!(t.iter().count(), want.len());
        }
    }
}
