//! The nearest frontier kept from one search to the next while nothing that
//! changed can matter: what lets `nearest` re-decide every step (`redecide:
//! every_step`, or `every(k)` ticks) without a wavefront each time. Owns the kept search's
//! answer, its path and the cells it reached; reads a [`LocalMap`] and its
//! change log only.
//!
//! Why: with a radio that reaches everyone, `nearest` re-deciding every
//! step spent three quarters of a 64-robot run on 512² in the nearest
//! search, robots crossing known rooms toward a far frontier searching the
//! same rooms again at each step.
//!
//! Why it is exact (4-connected steps of one price `w`, known free cells
//! only, no avoided cells). A search from `p0` over map `M0` found target
//! `f` at cost `c0`: no frontier is cheaper, and `f` is the first in
//! reading order of those at `c0`. The search reached every cell of cost at
//! most `c0` (the "ball"; it lists a few more). Later the robot stands at
//! `p`, `k` steps along a cheapest path from `p0` to `f` (the path the
//! pilot walks), so `d(p0, p) = k·w` and `d(p, f) = c0 − k·w = c`; the map
//! has changed since. If no changed cell is in the ball or next to it:
//! - any path from `p` that enters a changed cell first leaves the ball from
//!   a cell `n` with `d0(p0, n) ≥ c0 + w`, so costs at least
//!   `d0(p0, n) − k·w + w ≥ c + 2w`: every cell within cost `c` of `p` keeps
//!   its cost, and its frontier bit (which reads the cell and its four
//!   neighbours, none changed);
//! - every frontier `g` among them had `d0(p0, g) ≥ c0`, so
//!   `d(p, g) ≥ c0 − k·w = c`, with equality only where `d0(p0, g) = c0`,
//!   that is after `f` in reading order.
//!
//! A changed cell at `c/w + 2` steps or more from `p` (Manhattan) is
//! harmless too, whether in the ball or not: a path from `p` costs at
//! least `w` a Manhattan step, so none of cost `c + w` reaches it or its
//! neighbours. Walking on toward `f` keeps it that far (each step
//! takes one from both sides), so such a change is checked once; a robot
//! that goes back along the path searches again.
//!
//! So a new search from `p` would find `f` at `c`, which is what
//! [`answer`](KeptNearest::answer) returns. `tests/integration/keep_nearest.rs` checks
//! it against a fresh search over random maps, moves and changes.

use super::field::DistanceField;
use super::{Cost, CostModel};
use crate::geom::Cell;
use crate::map::{LocalMap, Mark};

/// A nearest-frontier search kept for the steps that follow it.
#[derive(Clone, Debug)]
pub(super) struct KeptNearest {
    /// Keep searches at all (set by the pilot when it re-decides every
    /// step or every few ticks; elsewhere the upkeep would only cost).
    on: bool,
    /// Whether what follows describes a search still good for its ball.
    valid: bool,
    target: Cell,
    cost: Cost,
    /// A cheapest path from the search's source to `target`, source first
    /// (flat indices).
    path: Vec<u32>,
    /// Where on `path` the robot was last asked about (the changes checked
    /// were checked from there).
    cursor: usize,
    /// One bit per cell the search reached.
    ball: Vec<u64>,
    /// The words of `ball` with a bit set.
    ball_words: Vec<u32>,
    /// The map's changes before this have been checked against the ball.
    checked: Mark,
}

impl Default for KeptNearest {
    fn default() -> Self {
        KeptNearest {
            on: false,
            valid: false,
            target: Cell::new(0, 0),
            cost: 0,
            path: Vec::new(),
            cursor: 0,
            ball: Vec::new(),
            ball_words: Vec::new(),
            checked: Mark::default(),
        }
    }
}

impl KeptNearest {
    pub fn set_on(&mut self, on: bool) {
        self.on = on;
        self.valid &= on;
    }

    pub fn is_on(&self) -> bool {
        self.on
    }

    pub fn forget(&mut self) {
        self.valid = false;
    }

    /// The nearest frontier from `from` over `map`, if the kept search
    /// proves it without a new one (see the module's comment), else `None`.
    /// Steps of price `step`.
    pub fn answer(&mut self, map: &LocalMap, from: Cell, step: Cost) -> Option<(Cell, Cost)> {
        if !self.valid {
            return None;
        }
        let dims = map.dims();
        if !dims.contains(from) || self.ball.len() != dims.len().div_ceil(64) {
            self.valid = false;
            return None;
        }
        // Where on the path: the robot walks it one cell a step, so look
        // there first.
        let at = dims.index(from) as u32;
        let k = (self.cursor..self.path.len().min(self.cursor + 2))
            .find(|&k| self.path[k] == at)
            .or_else(|| self.path.iter().position(|&c| c == at))?;
        if k < self.cursor {
            // Back along the path: a change let pass as too far from a
            // later cell may not be too far from this one.
            self.valid = false;
            return None;
        }
        let Some(changes) = map.changes_since(self.checked) else {
            self.valid = false; // forgotten: cannot tell what changed
            return None;
        };
        let (w, h) = (dims.width as usize, dims.height as usize);
        let (px, py) = (from.x as usize, from.y as usize);
        // Steps left to the target: a change this many steps away, plus
        // two, can touch no cell within the target's cost (nor its bit).
        let far = (self.cost / step.max(1)) as usize - k + 2;
        let ball = &self.ball;
        let hit = |i: usize| ball[i / 64] & (1 << (i % 64)) != 0;
        for u in changes {
            let (x, y) = (u % w, u / w);
            if x.abs_diff(px) + y.abs_diff(py) >= far {
                continue;
            }
            if hit(u)
                || (y > 0 && hit(u - w))
                || (x + 1 < w && hit(u + 1))
                || (y + 1 < h && hit(u + w))
                || (x > 0 && hit(u - 1))
            {
                self.valid = false;
                return None;
            }
        }
        self.checked = map.mark();
        self.cursor = k;
        Some((self.target, self.cost - k as Cost * step))
    }

    /// Keeps the search that `field` holds (from its source over `map`,
    /// stopped at the level of `found`).
    pub fn keep(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        field: &DistanceField,
        found: Option<(Cell, Cost)>,
    ) {
        self.valid = false;
        let Some((target, cost)) = found else {
            return; // nothing to keep heading for
        };
        let Some(path) = field.path_to(map, model, target) else {
            return;
        };
        let dims = map.dims();
        self.path.clear();
        self.path.extend(path.iter().map(|&c| dims.index(c) as u32));
        let words = dims.len().div_ceil(64);
        if self.ball.len() != words {
            self.ball = vec![0; words];
            self.ball_words.clear();
        } else {
            // Only the words the last ball set: most searches are small,
            // and a sweep of the whole bitset after each would cost more
            // than the search (`cargo bench --bench costs --
            // nearest_every_step`).
            for &k in &self.ball_words {
                self.ball[k as usize] = 0;
            }
            self.ball_words.clear();
        }
        for &i in field.touched() {
            let word = &mut self.ball[i as usize / 64];
            if *word == 0 {
                self.ball_words.push(i / 64);
            }
            *word |= 1 << (i % 64);
        }
        self.target = target;
        self.cost = cost;
        self.cursor = 0;
        self.checked = map.mark();
        self.valid = true;
    }
}
