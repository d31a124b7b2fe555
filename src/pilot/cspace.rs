//! A wide body's configuration space (`body: (size: k)`, k > 1): the cells
//! its centre may stand on, derived from the robot's own map. A centre is
//! free when every cell of the k×k body around it is known free, an
//! obstacle when one of them is a wall (or a conflict, or off the map),
//! unknown otherwise. Planners, frontiers and strategies read this map
//! instead of the robot's own; the own map is still what the robot
//! senses, shares and merges. Owns the derived map and keeping it up to
//! date; it may not change the robot's own map.

use crate::geom::Cell;
use crate::map::{CellState, LocalMap};

pub(super) struct CSpace {
    map: LocalMap,
    half: u32,
    /// The own map's packed cells as last seen (see [`LocalMap::catch_up`]).
    shadow: Vec<u64>,
    changed: Vec<(u32, CellState)>,
    centres: Vec<u32>,
}

impl CSpace {
    pub(super) fn new(own: &LocalMap, half: u32) -> CSpace {
        let mut c = CSpace {
            map: LocalMap::new(own.dims()),
            half,
            shadow: Vec::new(),
            changed: Vec::new(),
            centres: Vec::new(),
        };
        c.sync(own);
        c
    }

    pub(super) fn map(&self) -> &LocalMap {
        &self.map
    }

    pub(super) fn map_mut(&mut self) -> &mut LocalMap {
        &mut self.map
    }

    /// What the centre of the body may do at `c`, from `own`.
    fn derive(&self, own: &LocalMap, c: Cell) -> CellState {
        let d = own.dims();
        let h = self.half;
        if c.x < h || c.y < h || c.x + h >= d.width || c.y + h >= d.height {
            return CellState::Obstacle;
        }
        let mut all_free = true;
        for y in c.y - h..=c.y + h {
            for x in c.x - h..=c.x + h {
                match own.get(Cell::new(x, y)) {
                    CellState::Free => {}
                    CellState::Unknown => all_free = false,
                    CellState::Obstacle | CellState::Conflict => return CellState::Obstacle,
                }
            }
        }
        if all_free {
            CellState::Free
        } else {
            CellState::Unknown
        }
    }

    /// Brings the configuration space up to date with the own map: every
    /// centre within reach of a changed cell is derived again and joined in
    /// (so a centre once free and then found next to a wall is a conflict,
    /// impassable, as in the own map).
    pub(super) fn sync(&mut self, own: &LocalMap) {
        self.changed.clear();
        own.catch_up(&mut self.shadow, &mut self.changed);
        if self.changed.is_empty() {
            return;
        }
        let d = own.dims();
        let h = self.half;
        self.centres.clear();
        for &(i, _) in &self.changed {
            let c = d.cell(i as usize);
            for y in c.y.saturating_sub(h)..=(c.y + h).min(d.height - 1) {
                for x in c.x.saturating_sub(h)..=(c.x + h).min(d.width - 1) {
                    self.centres.push(d.index(Cell::new(x, y)) as u32);
                }
            }
        }
        self.centres.sort_unstable();
        self.centres.dedup();
        for k in 0..self.centres.len() {
            let c = d.cell(self.centres[k] as usize);
            let s = self.derive(own, c);
            if s.is_known() {
                self.map.observe(c, s);
            }
        }
    }

    /// The centre `c` cannot go (the body bumped there, whatever the map
    /// says: it is not where it believes).
    pub(super) fn block(&mut self, c: Cell) {
        self.map.observe(c, CellState::Obstacle);
    }
}
