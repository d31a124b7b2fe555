//! Bodies wider than a cell (`body: (size: k)`): the k×k cells a body
//! centred on a cell covers, where such bodies fit and how they are placed
//! at the start, and what a wide body's step enters and leaves. Owns the
//! geometry of wide bodies; collisions stay in the parent's step.

use super::{Grid, World};
use crate::geom::Cell;

impl Grid {
    /// The cells a body of size 2·`half` + 1 centred on `c` covers, row
    /// by row; `None` if it does not fit inside the map.
    pub fn footprint(&self, c: Cell, half: u32) -> Option<impl Iterator<Item = Cell> + use<>> {
        let d = self.dims;
        if c.x < half || c.y < half || c.x + half >= d.width || c.y + half >= d.height {
            return None;
        }
        let (x0, y0) = (c.x - half, c.y - half);
        let side = 2 * half + 1;
        Some((0..side * side).map(move |k| Cell::new(x0 + k % side, y0 + k / side)))
    }

    /// Can a body of half-size `half` stand centred on `c` (inside the map,
    /// on free cells only)?
    pub fn fits(&self, c: Cell, half: u32) -> bool {
        self.footprint(c, half)
            .is_some_and(|mut f| f.all(|x| !self.is_obstacle(x)))
    }

    /// Up to `limit` cells where bodies of half-size `half` fit, reachable
    /// from `start` through such cells, in BFS order (N, E, S, W), each
    /// body clear of the ones placed before it.
    pub fn bfs_order_sized(&self, start: Cell, limit: usize, half: u32) -> Vec<Cell> {
        let mut seen = vec![false; self.dims.len()];
        let mut taken = vec![false; self.dims.len()];
        let mut out = Vec::new();
        if !self.dims.contains(start) || !self.fits(start, half) {
            return out;
        }
        let mut queue = vec![start];
        seen[self.dims.index(start)] = true;
        let mut head = 0;
        while head < queue.len() && out.len() < limit {
            let c = queue[head];
            head += 1;
            let clear = self
                .footprint(c, half)
                .is_some_and(|mut f| f.all(|x| !taken[self.dims.index(x)]));
            if clear {
                for x in self.footprint(c, half).into_iter().flatten() {
                    taken[self.dims.index(x)] = true;
                }
                out.push(c);
            }
            for (_, n) in self.dims.neighbours4(c) {
                let j = self.dims.index(n);
                if !seen[j] && self.fits(n, half) {
                    seen[j] = true;
                    queue.push(n);
                }
            }
        }
        out
    }
}

impl World {
    /// The cells of a wide body centred on `to` that it does not cover
    /// centred on `from` (what a step from `from` to `to` enters, or what
    /// a step from `to` back to `from` leaves).
    pub(super) fn footprint_gain(&self, from: Cell, to: Cell) -> Vec<Cell> {
        let h = self.timing.half();
        let covered = |c: Cell| c.x.abs_diff(from.x) <= h && c.y.abs_diff(from.y) <= h;
        match self.grid.footprint(to, h) {
            Some(cover) => cover.filter(|&c| !covered(c)).collect(),
            None => Vec::new(),
        }
    }

    /// Marks (`r`) or frees (`NOBODY`) what a wide body entering `to` from
    /// `from` covers beyond its old cells.
    pub(super) fn set_gain(&mut self, from: Cell, to: Cell, r: u32) {
        for c in self.footprint_gain(from, to) {
            self.set_occupant(c, r);
        }
    }
}
