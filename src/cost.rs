//! Path costs over a robot's own map: distance fields (wavefronts), A* for a
//! single path, the naive per-pair reference, and the cost oracle that
//! strategies query.
//!
//! Owns search buffers, reused across calls so that the hot loop allocates
//! nothing per cell. Reads a [`LocalMap`] only; never the true world.
//!
//! Why fields: a decision needs the cost from every robot to every frontier.
//! One wavefront per robot gives a robot's cost to all cells in one pass,
//! where the study's algorithm 5 pays one A* per (robot, frontier) pair.
//! [`naive_cost_matrix`] keeps that method as the reference the tests and the
//! `costs` benchmark compare against.

pub mod octile;

/// The straight legs a path is condensed into are the body's vocabulary;
/// re-exported here, where they used to live.
pub use crate::body::Leg;
use crate::geom::{Cell, Dims, Heading, Movement};
use crate::map::LocalMap;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A cost in integer units; [`UNREACHABLE`] when there is no path.
pub type Cost = u32;
pub const UNREACHABLE: Cost = Cost::MAX;
const AVOIDED: Cost = Cost::MAX - 1;

/// The price of one 4-connected step, by the cell stepped onto.
///
/// The default is unit steps everywhere, so costs are path lengths in cells.
/// The study (7.3) makes steps over frontier cells cheaper so that paths sweep
/// through them: e.g. `step: 2, frontier_step: 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostModel {
    pub step: Cost,
    pub frontier_step: Cost,
    /// 4- or 8-connected steps; set from the scenario's `movement`. With
    /// 8-connected movement costs are in units of 1/70 of a step (see
    /// [`STRAIGHT_UNITS`]).
    #[serde(skip)]
    pub movement: Movement,
}

impl Default for CostModel {
    fn default() -> Self {
        CostModel {
            step: 1,
            frontier_step: 1,
            movement: Movement::Four,
        }
    }
}

/// With 8-connected movement, a straight step costs this many units per
/// unit of `step`, a diagonal one [`DIAGONAL_UNITS`]: 99/70 = 1.41429, within
/// 0.003% of √2, so that costs stay integers and a wavefront stays a bucket
/// queue. (`cost::octile` has the exact costs.)
pub const STRAIGHT_UNITS: Cost = 70;
/// See [`STRAIGHT_UNITS`].
pub const DIAGONAL_UNITS: Cost = 99;

impl CostModel {
    #[inline]
    fn weight(&self, map: &LocalMap, c: Cell) -> Cost {
        if self.frontier_step != self.step && map.is_frontier(c) {
            self.frontier_step
        } else {
            self.step
        }
    }

    fn min_weight(&self) -> Cost {
        self.step.min(self.frontier_step)
    }

    pub(crate) fn max_step(&self) -> Cost {
        let w = self.step.max(self.frontier_step);
        if self.movement == Movement::Eight {
            w * DIAGONAL_UNITS
        } else {
            w
        }
    }

    /// The cost of stepping from `from` onto `to` (4- or 8-neighbours).
    #[inline]
    fn step_cost(&self, map: &LocalMap, from: Cell, to: Cell) -> Cost {
        let w = self.weight(map, to);
        match self.movement {
            Movement::Four => w,
            Movement::Eight if from.x != to.x && from.y != to.y => w * DIAGONAL_UNITS,
            Movement::Eight => w * STRAIGHT_UNITS,
        }
    }

    /// The cells one step from `c` that a robot may enter: known free, and
    /// for a diagonal step both cells beside it known free.
    fn steps<'m>(&self, map: &'m LocalMap, c: Cell) -> impl Iterator<Item = Cell> + 'm {
        let dims = map.dims();
        let headings: &'static [Heading] = if self.movement == Movement::Eight {
            &Heading::ALL8
        } else {
            &Heading::ORTHOGONAL
        };
        headings.iter().filter_map(move |&h| {
            let n = c.step(h, dims)?;
            if !map.is_passable_index(dims.index(n)) {
                return None;
            }
            if h.is_diagonal() {
                let a = Cell::new(n.x, c.y);
                let b = Cell::new(c.x, n.y);
                if !map.is_passable_index(dims.index(a)) || !map.is_passable_index(dims.index(b)) {
                    return None;
                }
            }
            Some(n)
        })
    }

    /// A lower bound of the cost from `a` to `b` (for A*).
    fn heuristic(&self, a: Cell, b: Cell) -> Cost {
        let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
        let w = self.min_weight();
        match self.movement {
            Movement::Four => (dx + dy) * w,
            Movement::Eight => {
                ((dx.max(dy) - dx.min(dy)) * STRAIGHT_UNITS + dx.min(dy) * DIAGONAL_UNITS) * w
            }
        }
    }
}

/// One robot's cost to every cell of its map, by a wavefront from its cell
/// through known free cells (Dial's bucket queue, which is a plain BFS when
/// all steps cost the same).
#[derive(Clone, Debug)]
pub struct DistanceField {
    dims: Dims,
    source: Cell,
    dist: Vec<Cost>,
    buckets: Vec<Vec<u32>>,
    /// Cells the last search wrote to.
    touched: Vec<u32>,
    /// The last search ran out of cells (rather than stopping at a goal or
    /// a cost limit).
    exhausted: bool,
    /// A search cut at its cost limit: the level it stopped at and the
    /// entries still queued.
    paused: Option<(Cost, usize)>,
}

impl DistanceField {
    /// An empty field for maps of `dims`; fill it with [`compute`](Self::compute).
    pub fn new(dims: Dims) -> Self {
        DistanceField {
            dims,
            source: Cell::new(0, 0),
            dist: vec![UNREACHABLE; dims.len()],
            buckets: Vec::new(),
            touched: Vec::new(),
            exhausted: false,
            paused: None,
        }
    }

    /// Recomputes the field from `source`, never entering the cells in
    /// `avoid` (e.g. a cell where another robot was found standing).
    pub fn compute(&mut self, map: &LocalMap, model: CostModel, source: Cell, avoid: &[Cell]) {
        self.search(map, model, source, avoid, UNREACHABLE - 1, |_| false);
    }

    /// A wavefront that stops once every cell of cost `limit` or less has
    /// its final cost; returns true if it ran out of cells first (the field
    /// is then complete). Cells beyond the limit read [`UNREACHABLE`] or an
    /// upper bound of their cost above `limit`: read only costs up to
    /// `limit` from such a field.
    pub fn compute_within(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        source: Cell,
        avoid: &[Cell],
        limit: Cost,
    ) -> bool {
        self.search(map, model, source, avoid, limit, |_| false);
        self.exhausted
    }

    /// A wavefront that stops at the cheapest cells satisfying `goal`:
    /// returns the first of them in reading order, with its cost. Only the
    /// cells cheaper than that (and some at equal cost) get a cost; the rest
    /// read [`UNREACHABLE`]. This is what a nearest-frontier decision needs,
    /// and it visits only the area closer than the nearest goal.
    pub fn compute_nearest(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        source: Cell,
        avoid: &[Cell],
        goal: impl Fn(Cell) -> bool,
    ) -> Option<(Cell, Cost)> {
        self.search(map, model, source, avoid, UNREACHABLE - 1, goal)
    }

    fn search(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        source: Cell,
        avoid: &[Cell],
        limit: Cost,
        goal: impl Fn(Cell) -> bool,
    ) -> Option<(Cell, Cost)> {
        let dims = map.dims();
        if dims != self.dims {
            *self = DistanceField::new(dims);
        }
        self.source = source;
        // Reset only what the previous search wrote: a bounded search on a
        // large map touches a small part of it.
        for &i in &self.touched {
            self.dist[i as usize] = UNREACHABLE;
        }
        self.touched.clear();
        let nb = (model.max_step() as usize + 1).max(2);
        self.buckets.resize_with(nb, Vec::new);
        for b in &mut self.buckets {
            b.clear();
        }
        let s = dims.index(source);
        self.dist[s] = 0;
        self.touched.push(s as u32);
        self.buckets[0].push(s as u32);
        self.expand(map, model, avoid, limit, goal, 0, 1)
    }

    /// Carries a search paused at its cost limit on to a higher `limit`,
    /// over the same map, model and avoided cells: the same field as a
    /// search to `limit` from the start, for the cost of the new cells
    /// only. Returns true if the field is now complete. A field that is not
    /// paused (complete, or never cut) is left as it is.
    pub fn extend_within(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        avoid: &[Cell],
        limit: Cost,
    ) -> bool {
        if let Some((d, pending)) = self.paused.take() {
            self.expand(map, model, avoid, limit, |_| false, d, pending);
        }
        self.exhausted
    }

    /// The wavefront loop from level `d` with `pending` queued entries.
    #[allow(clippy::too_many_arguments)]
    fn expand(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        avoid: &[Cell],
        limit: Cost,
        goal: impl Fn(Cell) -> bool,
        mut d: Cost,
        mut pending: usize,
    ) -> Option<(Cell, Cost)> {
        let dims = map.dims();
        for &a in avoid {
            if dims.contains(a) && a != self.source {
                let i = dims.index(a);
                if self.dist[i] == UNREACHABLE {
                    self.dist[i] = AVOIDED;
                    self.touched.push(i as u32);
                }
            }
        }
        let nb = self.buckets.len();
        let mut found: Option<Cell> = None;
        self.exhausted = false;
        self.paused = None;
        while pending > 0 {
            if d > limit {
                // Cut here: what is queued stays queued, so that
                // `extend_within` can carry on.
                self.paused = Some((d, pending));
                break;
            }
            let slot = d as usize % nb;
            // Entries are taken from the front of the bucket in insertion
            // order, so equal-cost cells expand deterministically. Every cell
            // of cost `d` is in this bucket before it is scanned (steps cost
            // at least 1), so a goal found here is among the cheapest.
            let mut k = 0;
            while k < self.buckets[slot].len() {
                let i = self.buckets[slot][k] as usize;
                k += 1;
                if self.dist[i] != d {
                    continue; // stale entry: reached cheaper later
                }
                let c = dims.cell(i);
                if goal(c) {
                    if found.is_none_or(|f| (c.y, c.x) < (f.y, f.x)) {
                        found = Some(c);
                    }
                    continue;
                }
                if found.is_some() {
                    continue;
                }
                for n in model.steps(map, c) {
                    let j = dims.index(n);
                    let nd = d + model.step_cost(map, c, n);
                    if nd < self.dist[j] && self.dist[j] != AVOIDED {
                        if self.dist[j] == UNREACHABLE {
                            self.touched.push(j as u32);
                        }
                        self.dist[j] = nd;
                        self.buckets[nd as usize % nb].push(j as u32);
                        pending += 1;
                    }
                }
            }
            pending -= k;
            self.buckets[slot].clear();
            if let Some(f) = found {
                self.clear_avoided(avoid);
                return Some((f, d));
            }
            d += 1;
        }
        self.exhausted = pending == 0;
        self.clear_avoided(avoid);
        None
    }

    fn clear_avoided(&mut self, avoid: &[Cell]) {
        for &a in avoid {
            if self.dims.contains(a) && self.dist[self.dims.index(a)] == AVOIDED {
                self.dist[self.dims.index(a)] = UNREACHABLE;
            }
        }
    }

    pub fn source(&self) -> Cell {
        self.source
    }

    /// Cost from the source to `c`, [`UNREACHABLE`] if there is no path.
    #[inline]
    pub fn cost(&self, c: Cell) -> Cost {
        self.dist[self.dims.index(c)]
    }

    /// The cheapest path from the source to `target`, both included, by
    /// walking the field downhill from the target. Among equal choices the
    /// first neighbour in N, E, S, W order wins.
    pub fn path_to(&self, map: &LocalMap, model: CostModel, target: Cell) -> Option<Vec<Cell>> {
        let mut d = self.cost(target);
        if d == UNREACHABLE {
            return None;
        }
        let mut path = vec![target];
        let mut c = target;
        while c != self.source {
            // A step is allowed both ways, so the cells one step from `c`
            // are its possible predecessors.
            let prev = model.steps(map, c).find(|&n| {
                self.cost(n) != UNREACHABLE && self.cost(n) + model.step_cost(map, n, c) == d
            })?;
            d -= model.step_cost(map, prev, c);
            c = prev;
            path.push(c);
        }
        path.reverse();
        Some(path)
    }
}

/// A* over a robot's map, with buffers reused across calls (a generation
/// stamp spares clearing them).
#[derive(Clone, Debug)]
pub struct AStar {
    dims: Dims,
    g: Vec<Cost>,
    parent: Vec<u32>,
    stamp: Vec<u32>,
    generation: u32,
    heap: BinaryHeap<Reverse<(Cost, Cost, u32)>>,
}

impl AStar {
    pub fn new(dims: Dims) -> Self {
        AStar {
            dims,
            g: vec![0; dims.len()],
            parent: vec![0; dims.len()],
            stamp: vec![0; dims.len()],
            generation: 0,
            heap: BinaryHeap::new(),
        }
    }

    /// Cost of the cheapest path from `from` to `to` through known free
    /// cells, or `None`.
    pub fn cost(&mut self, map: &LocalMap, model: CostModel, from: Cell, to: Cell) -> Option<Cost> {
        self.search(map, model, from, to)
    }

    /// The cheapest path, both ends included, with its cost.
    pub fn path(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        from: Cell,
        to: Cell,
    ) -> Option<(Cost, Vec<Cell>)> {
        let cost = self.search(map, model, from, to)?;
        let mut path = vec![to];
        let mut i = self.dims.index(to);
        let s = self.dims.index(from);
        while i != s {
            i = self.parent[i] as usize;
            path.push(self.dims.cell(i));
        }
        path.reverse();
        Some((cost, path))
    }

    fn search(&mut self, map: &LocalMap, model: CostModel, from: Cell, to: Cell) -> Option<Cost> {
        let dims = map.dims();
        if dims != self.dims {
            *self = AStar::new(dims);
        }
        if !dims.contains(from) || !dims.contains(to) {
            return None;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
        let generation = self.generation;
        let h = |c: Cell| model.heuristic(c, to);
        let (s, t) = (dims.index(from), dims.index(to));
        self.heap.clear();
        self.g[s] = 0;
        self.stamp[s] = generation;
        self.heap.push(Reverse((h(from), 0, s as u32)));
        while let Some(Reverse((_, g, i))) = self.heap.pop() {
            let i = i as usize;
            if g > self.g[i] {
                continue;
            }
            if i == t {
                return Some(g);
            }
            let c = dims.cell(i);
            for n in model.steps(map, c) {
                let j = dims.index(n);
                let ng = g + model.step_cost(map, c, n);
                if self.stamp[j] != generation || ng < self.g[j] {
                    self.stamp[j] = generation;
                    self.g[j] = ng;
                    self.parent[j] = i as u32;
                    self.heap.push(Reverse((ng + h(n), ng, j as u32)));
                }
            }
        }
        None
    }
}

/// The study's method (algorithm 5): one A* per (robot, frontier) pair.
/// Kept as the reference that [`field_cost_matrix`] must equal.
pub fn naive_cost_matrix(
    map: &LocalMap,
    model: CostModel,
    robots: &[Cell],
    frontiers: &[Cell],
) -> DMatrix<Cost> {
    let mut astar = AStar::new(map.dims());
    DMatrix::from_fn(robots.len(), frontiers.len(), |i, j| {
        astar
            .cost(map, model, robots[i], frontiers[j])
            .unwrap_or(UNREACHABLE)
    })
}

/// Robot-by-frontier costs from one distance field per robot.
pub fn field_cost_matrix(
    map: &LocalMap,
    model: CostModel,
    robots: &[Cell],
    frontiers: &[Cell],
) -> DMatrix<Cost> {
    let mut field = DistanceField::new(map.dims());
    let mut m = DMatrix::from_element(robots.len(), frontiers.len(), UNREACHABLE);
    for (i, &r) in robots.iter().enumerate() {
        field.compute(map, model, r, &[]);
        for (j, &f) in frontiers.iter().enumerate() {
            m[(i, j)] = field.cost(f);
        }
    }
    m
}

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
        self.field(map, from).path_to(map, model, to)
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

/// Condenses a 4-connected path into straight legs (the study's `move n`).
/// Returns `None` if two consecutive cells are not 4-neighbours.
pub fn condense(path: &[Cell]) -> Option<Vec<Leg>> {
    let mut legs: Vec<Leg> = Vec::new();
    for w in path.windows(2) {
        let h = Heading::between(w[0], w[1])?;
        match legs.last_mut() {
            Some(l) if l.heading == h => l.cells += 1,
            _ => legs.push(Leg {
                heading: h,
                cells: 1,
            }),
        }
    }
    Some(legs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::CellState;

    fn map_from(rows: &[&str]) -> LocalMap {
        let dims = Dims::new(rows[0].len() as u32, rows.len() as u32);
        let mut m = LocalMap::new(dims);
        for (y, r) in rows.iter().enumerate() {
            for (x, ch) in r.chars().enumerate() {
                let s = match ch {
                    '.' => CellState::Free,
                    '#' => CellState::Obstacle,
                    _ => continue,
                };
                m.observe(Cell::new(x as u32, y as u32), s);
            }
        }
        m
    }

    #[test]
    fn field_goes_around_walls() {
        let m = map_from(&[".#...", ".#.#.", "...#."]);
        let mut f = DistanceField::new(m.dims());
        f.compute(&m, CostModel::default(), Cell::new(0, 0), &[]);
        assert_eq!(f.cost(Cell::new(4, 0)), 8);
        assert_eq!(f.cost(Cell::new(1, 0)), UNREACHABLE);
        let p = f
            .path_to(&m, CostModel::default(), Cell::new(4, 2))
            .unwrap();
        assert_eq!(p.len(), 11);
        assert_eq!(
            condense(&p).unwrap(),
            vec![
                Leg {
                    heading: Heading::S,
                    cells: 2
                },
                Leg {
                    heading: Heading::E,
                    cells: 2
                },
                Leg {
                    heading: Heading::N,
                    cells: 2
                },
                Leg {
                    heading: Heading::E,
                    cells: 2
                },
                Leg {
                    heading: Heading::S,
                    cells: 2
                },
            ]
        );
    }

    #[test]
    fn avoided_cells_are_not_entered() {
        let m = map_from(&["....."]);
        let mut f = DistanceField::new(m.dims());
        f.compute(
            &m,
            CostModel::default(),
            Cell::new(0, 0),
            &[Cell::new(2, 0)],
        );
        assert_eq!(f.cost(Cell::new(1, 0)), 1);
        assert_eq!(f.cost(Cell::new(2, 0)), UNREACHABLE);
        assert_eq!(f.cost(Cell::new(4, 0)), UNREACHABLE);
    }

    #[test]
    fn frontier_discount_matches_astar() {
        let m = map_from(&["....?", ".##.?", "....?"]);
        let model = CostModel {
            step: 3,
            frontier_step: 1,
            ..CostModel::default()
        };
        let robots = [Cell::new(0, 0), Cell::new(0, 2)];
        let fr = m.frontier_cells();
        assert_eq!(
            field_cost_matrix(&m, model, &robots, &fr),
            naive_cost_matrix(&m, model, &robots, &fr)
        );
        let mut a = AStar::new(m.dims());
        let (c, p) = a.path(&m, model, Cell::new(0, 0), Cell::new(3, 2)).unwrap();
        assert_eq!(c, 3 + 3 + 1 + 1 + 1);
        assert_eq!(p.len(), 6);
    }
}
