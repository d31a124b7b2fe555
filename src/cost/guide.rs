//! Frontier guides: each cell's cost to the nearest frontier of a map,
//! kept so that a nearest-frontier search on that map, or on any map that
//! has learnt more since, runs as an A* toward the frontiers instead of a
//! wavefront over everything closer than the answer. Owns the guides; it
//! reads maps and never the world, and it decides how a search runs,
//! never what it finds.
//!
//! # Why an old guide stays exact
//!
//! A guide made on map `M0` holds, for each cell free in `M0`, its cost to
//! the nearest frontier of `M0` (or [`UNREACHABLE`]), and 0 for every other
//! cell. Let `M` hold everything `M0` holds (ternary maps only learn).
//!
//! * A frontier of `M` is a free cell next to an unknown one. If `M0` knew
//!   it, that neighbour was unknown in `M0` too: it was a frontier of `M0`,
//!   guide 0. If `M0` did not know it, its guide is 0. Every goal reads 0.
//! * A cheapest way in `M` from a cell `c` known free to `M0` either stays
//!   on cells `M0` knew free (a way of `M0` too) up to a frontier of `M`,
//!   which was one of `M0`; or it leaves them, and the last cell `M0` knew
//!   before that is next to a cell `M0` did not know: again a frontier of
//!   `M0`. Either way it is no cheaper than `c`'s guide, which is a lower
//!   bound; avoided cells only remove ways.
//! * Two neighbours both known free to `M0` differ by at most a step in
//!   the guide, and a cell `M0` did not know reads 0, as does its neighbour
//!   that `M0` knew (a frontier of `M0`). The bound is consistent.
//!
//! An A* with a consistent lower bound gives every cell it settles its
//! true cost; run to the end of the answer's cost level, it settles every
//! cell of every cheapest way to every goal at that cost, so it finds the
//! same goal (first in reading order), and its settled cells are a part of
//! the breadth-first field where a walk back from a settled cell sees the
//! same predecessors (see `field/guided.rs`).

use super::{Cost, UNREACHABLE};
use crate::map::{CellState, LocalMap};
use std::sync::atomic::{AtomicU64, Ordering};

/// Each cell's cost to the nearest frontier of the map it was made on,
/// by uniform 4-connected steps of `step`.
#[derive(Debug)]
pub(crate) struct FrontierGuide {
    id: u64,
    step: Cost,
    /// The packed cells of the map it was made on.
    words: Box<[u64]>,
    known: usize,
    dist: Box<[Cost]>,
}

impl FrontierGuide {
    /// The guide of `map` at steps of `step`: one wavefront from all its
    /// frontiers at once.
    pub(crate) fn new(map: &LocalMap, step: Cost) -> FrontierGuide {
        static IDS: AtomicU64 = AtomicU64::new(1);
        let dims = map.dims();
        let (width, height) = (dims.width as usize, dims.height as usize);
        let mut dist: Vec<Cost> = (0..dims.len())
            .map(|i| {
                if map.get_index(i) == CellState::Free {
                    UNREACHABLE
                } else {
                    0
                }
            })
            .collect();
        let mut level: Vec<u32> = map
            .frontier_cells()
            .into_iter()
            .map(|c| dims.index(c) as u32)
            .collect();
        for &i in &level {
            dist[i as usize] = 0;
        }
        let mut next = Vec::new();
        let mut d: Cost = 0;
        let div = crate::geom::FastDiv::new(width as u64);
        while !level.is_empty() {
            d += step;
            for &i in &level {
                let i = i as usize;
                let y = div.div(i as u64) as usize;
                let x = i - y * width;
                super::field::each_neighbour4(i, x, y, width, height, |j| {
                    if dist[j] == UNREACHABLE {
                        dist[j] = d;
                        next.push(j as u32);
                    }
                });
            }
            std::mem::swap(&mut level, &mut next);
            next.clear();
        }
        FrontierGuide {
            id: IDS.fetch_add(1, Ordering::Relaxed),
            step,
            words: map.knowledge_words().into(),
            known: map.known_count(),
            dist: dist.into_boxed_slice(),
        }
    }

    /// Its number, unique in the process.
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// The lower bound at cell `i` ([`UNREACHABLE`]: no frontier can be
    /// reached from there).
    #[inline(always)]
    pub(crate) fn at(&self, i: usize) -> Cost {
        self.dist[i]
    }

    /// Is it a guide for searches on `map` at steps of `step`: does `map`
    /// hold everything the guide's map held? Compared from word `from`
    /// (the words before held already: a map only learns); `Err` gives
    /// the first word `map` lacks, where to compare again later.
    pub(crate) fn guides_from(&self, map: &LocalMap, step: Cost, from: usize) -> Result<(), usize> {
        let words = map.knowledge_words();
        if self.step != step
            || self.words.len() != words.len()
            || self.dist.len() != map.dims().len()
        {
            return Err(usize::MAX);
        }
        let lacking = self.words[from.min(words.len())..]
            .iter()
            .zip(&words[from.min(words.len())..])
            .position(|(g, m)| g & !m != 0);
        match lacking {
            Some(k) => Err(from + k),
            None => Ok(()),
        }
    }

    /// Was it made on a map that knew as many cells as `map` does (so on
    /// `map`'s knowledge, when it guides `map`)?
    pub(crate) fn is_as_recent_as(&self, map: &LocalMap) -> bool {
        self.known == map.known_count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::{CostModel, CostOracle, DistanceField, FieldPool};
    use crate::geom::{Cell, Dims};

    fn corridor(dims: Dims, to_x: u32) -> LocalMap {
        let mut m = LocalMap::new(dims);
        for y in 0..dims.height {
            for x in 0..=to_x {
                m.observe(Cell::new(x, y), CellState::Free);
            }
        }
        m
    }

    /// A guide of knowledge a robot lacks would mislead its search (here
    /// it would price the robot's nearest frontier 20 steps too dear): the
    /// oracle searches without it until the robot has learnt what the
    /// guide's map knew, then with it.
    #[test]
    fn an_oracle_uses_only_guides_of_knowledge_its_map_holds() {
        let dims = Dims::new(100, 3);
        let model = CostModel::default();
        let lead = corridor(dims, 80);
        let mut lag = corridor(dims, 60);
        let pool = FieldPool::new();
        pool.add_guide(0, || FrontierGuide::new(&lead, model.step));
        let mut oracle = CostOracle::with_pool(model, pool);
        let from = Cell::new(0, 1);
        assert_eq!(
            oracle.nearest_frontier(&lag, from),
            Some((Cell::new(60, 1), 60))
        );
        lag.merge(&lead);
        let mut plain = DistanceField::new(dims);
        let want = plain.compute_nearest_frontier(&lag, model, from, &[]);
        assert_eq!(want, Some((Cell::new(80, 1), 80)));
        assert_eq!(oracle.nearest_frontier(&lag, from), want);
        assert_eq!(
            oracle.path(&lag, from, Cell::new(80, 1)),
            plain.path_to(&lag, model, Cell::new(80, 1))
        );
    }
}
