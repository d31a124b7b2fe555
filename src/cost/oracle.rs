//! The cost oracle strategies query during a decision: fields cached by
//! source for one map version, cut fields deepened on demand, bounded
//! nearest searches, paths. Owns the caches; it may not read the true world
//! or another robot's map.

use super::{AStar, Cost, CostModel, DistanceField, UNREACHABLE};
use crate::geom::Cell;
use crate::map::LocalMap;
use nalgebra::DMatrix;

/// Cost queries a strategy makes during one decision, over the deciding
/// robot's own map.
///
/// Fields are cached by source cell and dropped when the map changes, so a
/// coordinated strategy asking for every known robot's costs pays one
/// wavefront per robot position per map version, and a robot re-deciding
/// without having learnt anything pays nothing. Cleverer upkeep (bounded
/// wavefronts from frontier segments, incremental repair) belongs behind this
/// same interface.
#[derive(Debug)]
pub struct CostOracle {
    model: CostModel,
    version: Option<usize>,
    avoid: Vec<Cell>,
    fields: Vec<DistanceField>,
    spare: Vec<DistanceField>,
    astar: Option<AStar>,
    /// The last bounded search, valid for (map version, source).
    bounded: Option<(usize, DistanceField)>,
    /// Scratch for paths nothing cached covers (e.g. a peer's way to its
    /// target, when deciding where to step aside): a search stopped at the
    /// target's level, kept apart from `bounded` so that it never evicts the
    /// deciding robot's own search.
    probe: Option<DistanceField>,
    /// Fields exact up to a cost limit (limit, complete, field), for this
    /// map version, by source.
    within: Vec<(Cost, bool, DistanceField)>,
    /// Wavefronts computed so far (for the trace and benchmarks).
    pub wavefronts: u64,
}

const MAX_CACHED_FIELDS: usize = 64;

impl CostOracle {
    pub fn new(model: CostModel) -> Self {
        CostOracle {
            model,
            version: None,
            avoid: Vec::new(),
            fields: Vec::new(),
            spare: Vec::new(),
            astar: None,
            bounded: None,
            probe: None,
            within: Vec::new(),
            wavefronts: 0,
        }
    }

    pub fn model(&self) -> CostModel {
        self.model
    }

    /// Cells no path may enter until the next call (robots found in the
    /// way). Changing the set drops the cached fields.
    pub fn set_avoid(&mut self, mut avoid: Vec<Cell>) {
        avoid.sort();
        avoid.dedup();
        if avoid != self.avoid {
            self.avoid = avoid;
            self.invalidate();
        }
    }

    pub fn avoided(&self) -> &[Cell] {
        &self.avoid
    }

    fn invalidate(&mut self) {
        self.spare.append(&mut self.fields);
        self.spare.extend(self.within.drain(..).map(|w| w.2));
        if let Some((v, _)) = &mut self.bounded {
            *v = usize::MAX;
        }
    }

    /// The cheapest cell satisfying `goal` from `from`, with its cost, by a
    /// wavefront that stops there (ties: first in reading order). The path
    /// to it is then available from [`path`](Self::path) at no extra search.
    pub fn nearest(
        &mut self,
        map: &LocalMap,
        from: Cell,
        goal: impl Fn(Cell) -> bool,
    ) -> Option<(Cell, Cost)> {
        self.sync(map);
        if let Some(f) = self.fields.iter().find(|f| f.source() == from) {
            // A full field is already there: scan it instead of searching.
            let dims = map.dims();
            return (0..dims.len())
                .map(|i| dims.cell(i))
                .filter(|&c| goal(c) && f.cost(c) != UNREACHABLE)
                .min_by_key(|&c| (f.cost(c), c.y, c.x))
                .map(|c| (c, f.cost(c)));
        }
        let (_, mut field) = self
            .bounded
            .take()
            .unwrap_or_else(|| (0, DistanceField::new(map.dims())));
        let r = field.compute_nearest(map, self.model, from, &self.avoid, goal);
        self.wavefronts += 1;
        self.bounded = Some((map.version(), field));
        r
    }

    fn sync(&mut self, map: &LocalMap) {
        let v = map.version();
        if self.version != Some(v) {
            self.version = Some(v);
            self.invalidate();
        }
    }

    /// The distance field from `from` over `map`.
    pub fn field(&mut self, map: &LocalMap, from: Cell) -> &DistanceField {
        self.sync(map);
        if let Some(k) = self.fields.iter().position(|f| f.source() == from) {
            return &self.fields[k];
        }
        if self.fields.len() >= MAX_CACHED_FIELDS {
            let old = self.fields.remove(0);
            self.spare.push(old);
        }
        let mut f = self
            .spare
            .pop()
            .unwrap_or_else(|| DistanceField::new(map.dims()));
        f.compute(map, self.model, from, &self.avoid);
        self.wavefronts += 1;
        self.fields.push(f);
        self.fields.last().expect("just pushed")
    }

    /// Cost from `from` to `to`, [`UNREACHABLE`] if none.
    pub fn cost(&mut self, map: &LocalMap, from: Cell, to: Cell) -> Cost {
        self.field(map, from).cost(to)
    }

    /// The robots-by-targets cost matrix, one field per robot.
    pub fn matrix(&mut self, map: &LocalMap, robots: &[Cell], targets: &[Cell]) -> DMatrix<Cost> {
        let mut m = DMatrix::from_element(robots.len(), targets.len(), UNREACHABLE);
        for (i, &r) in robots.iter().enumerate() {
            let f = self.field(map, r);
            for (j, &t) in targets.iter().enumerate() {
                m[(i, j)] = f.cost(t);
            }
        }
        m
    }

    /// The robots-by-targets costs up to `limit`: an entry above the limit
    /// reads [`UNREACHABLE`] unless every field ran out of cells before the
    /// limit, in which case the matrix is complete (the `bool`). One
    /// wavefront per robot that stops at the limit: what a strategy that
    /// looks only at the cheapest pairs (greedy) needs.
    pub fn matrix_within(
        &mut self,
        map: &LocalMap,
        robots: &[Cell],
        targets: &[Cell],
        limit: Cost,
    ) -> (DMatrix<Cost>, bool) {
        self.sync(map);
        let model = self.model;
        let mut m = DMatrix::from_element(robots.len(), targets.len(), UNREACHABLE);
        let mut complete = true;
        for (i, &r) in robots.iter().enumerate() {
            // A full field, or one already searched at least this far.
            let (f, lim, done) = if let Some(f) = self.fields.iter().find(|f| f.source() == r) {
                (f, UNREACHABLE, true)
            } else {
                let k = match self
                    .within
                    .iter()
                    .position(|w| w.2.source() == r && (w.0 >= limit || w.1))
                {
                    Some(k) => k,
                    None => match self.within.iter().position(|w| w.2.source() == r) {
                        Some(k) => {
                            // Cut lower before: carry the same search on.
                            let w = &mut self.within[k];
                            w.1 = w.2.extend_within(map, model, &self.avoid, limit);
                            w.0 = limit;
                            k
                        }
                        None => {
                            if self.within.len() >= MAX_CACHED_FIELDS {
                                let old = self.within.remove(0);
                                self.spare.push(old.2);
                            }
                            let mut f = self
                                .spare
                                .pop()
                                .unwrap_or_else(|| DistanceField::new(map.dims()));
                            let done = f.compute_within(map, model, r, &self.avoid, limit);
                            self.wavefronts += 1;
                            self.within.push((limit, done, f));
                            self.within.len() - 1
                        }
                    },
                };
                let w = &self.within[k];
                (&w.2, w.0, w.1)
            };
            complete &= done;
            for (j, &t) in targets.iter().enumerate() {
                let c = f.cost(t);
                m[(i, j)] = if done || c <= lim { c } else { UNREACHABLE };
            }
        }
        if !complete {
            // The same cut for every robot, so that the pairs present are
            // exactly the cheapest ones of the whole matrix.
            for c in m.iter_mut() {
                if *c > limit {
                    *c = UNREACHABLE;
                }
            }
        }
        (m, complete)
    }

    /// The cheapest path from `from` to `to`, both included.
    pub fn path(&mut self, map: &LocalMap, from: Cell, to: Cell) -> Option<Vec<Cell>> {
        let model = self.model;
        self.sync(map);
        if let Some((lim, done, f)) = self.within.iter().find(|w| w.2.source() == from)
            && (*done || f.cost(to) <= *lim)
            && f.cost(to) != UNREACHABLE
        {
            // Exact up to its limit, and a downhill walk from a cell within
            // it only visits cheaper cells.
            return f.path_to(map, model, to);
        }
        if let Some((v, f)) = &self.bounded
            && *v == map.version()
            && f.source() == from
            && f.cost(to) != UNREACHABLE
        {
            return f.path_to(map, model, to);
        }
        if let Some(f) = self.fields.iter().find(|f| f.source() == from) {
            return f.path_to(map, model, to);
        }
        // A search stopped at `to`'s level gives every cell cheaper than
        // `to` its final cost, and the downhill walk from `to` reads only
        // those: the same path as over a full field, for the area within
        // the path's cost (measured: 64 robots on a 512² map spent a third
        // of the run on full fields for this).
        let mut f = self
            .probe
            .take()
            .unwrap_or_else(|| DistanceField::new(map.dims()));
        f.compute_nearest(map, model, from, &self.avoid, |c| c == to);
        self.wavefronts += 1;
        let path = f.path_to(map, model, to);
        self.probe = Some(f);
        path
    }

    /// A single path by A*, for a target no field has been computed for.
    pub fn astar_path(
        &mut self,
        map: &LocalMap,
        from: Cell,
        to: Cell,
    ) -> Option<(Cost, Vec<Cell>)> {
        let model = self.model;
        let a = self.astar.get_or_insert_with(|| AStar::new(map.dims()));
        a.path(map, model, from, to)
    }
}
