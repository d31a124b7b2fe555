//! Changes to the true world while a run goes on (a door closed or opened
//! between two steps of a stepped run): the grid's cell flipped, and which
//! body stands in the way of a change. Owns nothing else; the engine
//! decides when a change happens and what it does to the bookkeeping.

use super::{Grid, World};
use crate::geom::Cell;

impl Grid {
    /// Makes `c` an obstacle (`true`) or free; `c` must lie inside.
    pub fn set_obstacle(&mut self, c: Cell, obstacle: bool) {
        let i = self.dims.index(c);
        if obstacle {
            self.obstacle[i / 64] |= 1 << (i % 64);
        } else {
            self.obstacle[i / 64] &= !(1 << (i % 64));
        }
    }
}

impl World {
    /// The first robot whose body covers `c`, or whose step in progress
    /// enters it.
    pub fn body_on(&self, c: Cell) -> Option<usize> {
        let h = self.timing.half();
        let covers = |centre: Cell| c.x.abs_diff(centre.x) <= h && c.y.abs_diff(centre.y) <= h;
        self.bodies
            .iter()
            .position(|b| covers(b.pose.cell) || b.entering.is_some_and(covers))
    }

    /// Makes `c` an obstacle or free in the true world. The caller checks
    /// that no body covers a cell it closes ([`body_on`](Self::body_on)).
    pub fn set_obstacle(&mut self, c: Cell, obstacle: bool) {
        debug_assert!(!obstacle || self.body_on(c).is_none());
        self.grid.set_obstacle(c, obstacle);
    }
}
