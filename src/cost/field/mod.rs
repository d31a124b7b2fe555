//! Distance fields: one robot's cost to every cell of its map by a
//! wavefront (Dial's bucket queue), whole, cut at a cost limit and resumed,
//! or stopped at the first frontier level. Owns the field buffers; it may
//! not read the true world.

use super::{AVOIDED, Cost, CostModel, PathTies, UNREACHABLE};
use crate::geom::{Cell, Dims, FastDiv};
use crate::map::LocalMap;

mod counted;
mod guided;
mod toward;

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
    /// A breadth-first search cut at its cost limit: the level it stopped
    /// at and where that level's cells lie in `touched`.
    level: Option<(Cost, usize, usize)>,
    /// One bit per cell for [`first_place`](Self::first_place): reached
    /// first (or tied first) by the robot it asks for. Empty until then,
    /// and all clear between calls.
    marks: Vec<u64>,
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
            level: None,
            marks: Vec::new(),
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

    /// [`compute_nearest`](Self::compute_nearest) with the map's frontier
    /// cells as goals, tested by index (no cell built per visited cell:
    /// nearest searches are a third of a 64-robot run).
    pub fn compute_nearest_frontier(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        source: Cell,
        avoid: &[Cell],
    ) -> Option<(Cell, Cost)> {
        if !model.uniform4() {
            return self.compute_nearest(map, model, source, avoid, |c| map.is_frontier(c));
        }
        self.nearest_frontier_within(map, model.step, source, avoid, UNREACHABLE - 1)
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
        self.start(map, source, (model.max_step() as usize + 1).max(2), 0);
        self.expand(map, model, avoid, limit, goal, 0, 1)
    }

    /// The cells the last search reached (the source listed twice), for
    /// [`KeptNearest`](super::keep::KeptNearest).
    pub(super) fn touched(&self) -> &[u32] {
        &self.touched
    }

    /// Resets only what the previous search wrote: a bounded search on a
    /// large map touches a small part of it. (Past an eighth of the map,
    /// one sweep over the whole array is cheaper than scattered writes.)
    fn reset_touched(&mut self) {
        if self.touched.len() > self.dist.len() / 8 {
            self.dist.fill(UNREACHABLE);
        } else {
            for &i in &self.touched {
                self.dist[i as usize] = UNREACHABLE;
            }
        }
        self.touched.clear();
    }

    /// Clears what the previous search wrote and queues `source` at cost 0
    /// in bucket `slot` of a ring of `nb`.
    fn start(&mut self, map: &LocalMap, source: Cell, nb: usize, slot: usize) {
        let dims = map.dims();
        if dims != self.dims {
            *self = DistanceField::new(dims);
        }
        self.source = source;
        self.reset_touched();
        self.buckets.resize_with(nb, Vec::new);
        for b in &mut self.buckets {
            b.clear();
        }
        let s = dims.index(source);
        self.dist[s] = 0;
        self.touched.push(s as u32);
        self.buckets[slot].push(s as u32);
        self.exhausted = false;
        self.paused = None;
        self.level = None;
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
        } else if let Some((d, lo, hi)) = self.level.take() {
            self.mark_avoided(avoid);
            self.bfs4_levels(map, model.step, |_, _, _| false, limit, d, lo, hi);
            self.clear_avoided(avoid);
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
        d: Cost,
        pending: usize,
    ) -> Option<(Cell, Cost)> {
        let dims = map.dims();
        self.mark_avoided(avoid);
        if model.uniform4() {
            if d == 0 && pending == 1 {
                // A fresh search: the plain BFS, paused at the limit.
                let r = self.bfs4(map, model.step, limit, |_, x, y| goal(Cell::new(x, y)));
                self.clear_avoided(avoid);
                return r;
            }
            let steps = Uniform4 {
                w: model.step,
                width: dims.width as usize,
                height: dims.height as usize,
            };
            self.levels(map, &steps, avoid, limit, goal, d, pending)
        } else {
            self.levels(map, &General(model), avoid, limit, goal, d, pending)
        }
    }

    /// The level loop of [`expand`](Self::expand), for one way of stepping.
    /// Generic so that each stepper is compiled into the loop: the default
    /// model's (4-connected, every step the same price) by index
    /// arithmetic, specialised because a benchmark showed it (nearest
    /// searches were a third of a 64-robot run on a 512² map, most of it in
    /// the general step iterator's overheads).
    #[allow(clippy::too_many_arguments)]
    fn levels(
        &mut self,
        map: &LocalMap,
        steps: &impl Steps,
        avoid: &[Cell],
        limit: Cost,
        goal: impl Fn(Cell) -> bool,
        mut d: Cost,
        mut pending: usize,
    ) -> Option<(Cell, Cost)> {
        let width = map.dims().width as usize;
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
            let mut bucket = std::mem::take(&mut self.buckets[slot]);
            let mut k = 0;
            while k < bucket.len() {
                let i = bucket[k] as usize;
                k += 1;
                if self.dist[i] != d {
                    continue; // stale entry: reached cheaper later
                }
                let y = i / width;
                let c = Cell::new((i - y * width) as u32, y as u32);
                if goal(c) {
                    if found.is_none_or(|f| (c.y, c.x) < (f.y, f.x)) {
                        found = Some(c);
                    }
                    continue;
                }
                if found.is_some() {
                    continue;
                }
                let mut relax = Relax {
                    dist: &mut self.dist,
                    touched: &mut self.touched,
                    buckets: &mut self.buckets,
                    current: &mut bucket,
                    slot,
                    key: d,
                    bound: |_| 0,
                    pending: &mut pending,
                };
                steps.each(map, i, c, d, &mut relax);
            }
            pending -= k;
            bucket.clear();
            self.buckets[slot] = bucket;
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

    /// [`levels`](Self::levels) for 4-connected steps that all cost `w`,
    /// from a fresh start (the source queued alone in bucket 0), with no
    /// cost limit: a breadth-first search, where a cell's first cost is
    /// final, so there are no stale entries, one queue per level and no
    /// ring. The same cells get the same costs in the same order as the
    /// bucket loop (cells of a level are scanned in the order they were
    /// reached, goals first in reading order), for a third of its time per
    /// cell, measured on 64 robots on a 512² map where nearest searches are
    /// a third of the run.
    fn bfs4(
        &mut self,
        map: &LocalMap,
        w: Cost,
        limit: Cost,
        goal: impl Fn(usize, u32, u32) -> bool,
    ) -> Option<(Cell, Cost)> {
        // The list of touched cells is the queue: each level is appended to
        // it as it is reached (one push a cell instead of two, and no level
        // buffers). The source is listed twice (once by `start`), which
        // only resets it twice.
        let first = std::mem::take(&mut self.buckets[0]);
        let lo = self.touched.len();
        self.touched.extend_from_slice(&first);
        let hi = self.touched.len();
        self.buckets[0] = first;
        self.buckets[0].clear();
        self.bfs4_levels(map, w, goal, limit, 0, lo, hi)
    }

    /// The level loop of [`bfs4`](Self::bfs4) from level `d`, whose cells
    /// are `touched[lo..hi]`; cells listed after `hi` before the call (the
    /// avoided cells, marked again when a paused search goes on) are no
    /// level. Stops before a level dearer than `limit`, every cell up to
    /// the limit then having its final cost, and keeps the level for
    /// [`extend_within`](Self::extend_within).
    #[allow(clippy::too_many_arguments)]
    fn bfs4_levels(
        &mut self,
        map: &LocalMap,
        w: Cost,
        goal: impl Fn(usize, u32, u32) -> bool,
        limit: Cost,
        mut d: Cost,
        mut lo: usize,
        mut hi: usize,
    ) -> Option<(Cell, Cost)> {
        let (width, height) = (map.dims().width as usize, map.dims().height as usize);
        let div = FastDiv::new(width as u64);
        self.exhausted = false;
        let mut next = self.touched.len();
        loop {
            if lo == hi {
                self.exhausted = true;
                return None;
            }
            if d > limit {
                self.level = Some((d, lo, hi));
                return None;
            }
            let nd = d + w;
            let mut found: Option<usize> = None;
            for k in lo..hi {
                let i = self.touched[k] as usize;
                let y = div.div(i as u64) as usize;
                let x = i - y * width;
                if goal(i, x as u32, y as u32) {
                    // Reading order is index order.
                    found = Some(found.map_or(i, |f| f.min(i)));
                    continue;
                }
                if found.is_some() {
                    continue;
                }
                each_neighbour4(i, x, y, width, height, |j| {
                    if self.dist[j] == UNREACHABLE && map.is_passable_index(j) {
                        self.dist[j] = nd;
                        self.touched.push(j as u32);
                    }
                });
            }
            if let Some(f) = found {
                return Some((map.dims().cell(f), d));
            }
            (lo, hi) = (next, self.touched.len());
            next = hi;
            d = nd;
        }
    }

    /// MinPos's question, by one wavefront from the whole team at once:
    /// the cheapest cell satisfying `goal` among those where robot `me` of
    /// `team` has *position 0* (no robot strictly cheaper), first in reading
    /// order among equals, with `me`'s own cost to it; `None` when there is
    /// no such cell. The same answer as one field per robot (each avoiding
    /// `avoid` except at its own cell), for the cost of one wavefront over
    /// the area nearer some robot than the answer, where the per-robot
    /// fields cost one such area each (MinPos re-deciding every step with 64
    /// robots on a 512² map spent nine tenths of its time in those fields).
    ///
    /// Why it is exact: every cell gets the team's cheapest cost, and a mark
    /// when `me` attains it. A cell on one of `me`'s cheapest paths to a
    /// position-0 cell is itself at position 0 (a robot cheaper there would
    /// be cheaper at the end of the path too), so the marks spread exactly
    /// along steps that are tight for the team cost from marked cells. Once
    /// no cell is marked for a whole step's worth of levels, none will be.
    /// The buffer then holds no field from one source: give it back
    /// untagged.
    pub fn first_place(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        team: &[Cell],
        me: usize,
        avoid: &[Cell],
        goal: impl Fn(Cell) -> bool,
    ) -> Option<(Cell, Cost)> {
        let dims = map.dims();
        if dims != self.dims {
            *self = DistanceField::new(dims);
        }
        self.reset_touched();
        self.marks.resize(dims.len().div_ceil(64), 0);
        let nb = (model.max_step() as usize + 1).max(2);
        self.buckets.resize_with(nb, Vec::new);
        for b in &mut self.buckets {
            b.clear();
        }
        self.source = team.get(me).copied().unwrap_or(Cell::new(0, 0));
        self.exhausted = false;
        self.paused = None;
        let mut pending = 0;
        for (k, &c) in team.iter().enumerate() {
            if !dims.contains(c) {
                continue;
            }
            let i = dims.index(c);
            if self.dist[i] == UNREACHABLE {
                self.dist[i] = 0;
                self.touched.push(i as u32);
                self.buckets[0].push(i as u32);
                pending += 1;
            }
            if k == me {
                self.marks[i / 64] |= 1 << (i % 64);
            }
        }
        // Sources are already at 0: an avoided cell where a robot stands
        // still radiates, as that robot's own field would.
        self.mark_avoided(avoid);
        let r = if model.uniform4() {
            let steps = Uniform4 {
                w: model.step,
                width: dims.width as usize,
                height: dims.height as usize,
            };
            self.first_place_levels(map, &steps, model.max_step(), goal, pending)
        } else {
            self.first_place_levels(map, &General(model), model.max_step(), goal, pending)
        };
        // Leave the marks clear for the next call, and avoided cells plain.
        for &i in &self.touched {
            self.marks[i as usize / 64] = 0;
        }
        self.clear_avoided(avoid);
        r
    }

    /// The level loop of [`first_place`](Self::first_place).
    fn first_place_levels(
        &mut self,
        map: &LocalMap,
        steps: &impl Steps,
        max_step: Cost,
        goal: impl Fn(Cell) -> bool,
        mut pending: usize,
    ) -> Option<(Cell, Cost)> {
        let width = map.dims().width as usize;
        let nb = self.buckets.len();
        let mut found: Option<Cell> = None;
        let mut d: Cost = 0;
        let mut last_marked: Cost = 0;
        while pending > 0 {
            let slot = d as usize % nb;
            let mut bucket = std::mem::take(&mut self.buckets[slot]);
            let mut k = 0;
            while k < bucket.len() {
                let i = bucket[k] as usize;
                k += 1;
                if self.dist[i] != d {
                    continue; // stale entry: reached cheaper later
                }
                // Final now: every step onto `i` at cost `d` came from a
                // cell scanned at a lower level.
                let marked = self.marks[i / 64] >> (i % 64) & 1 == 1;
                let y = i / width;
                let c = Cell::new((i - y * width) as u32, y as u32);
                if marked {
                    last_marked = d;
                    if goal(c) {
                        if found.is_none_or(|f| (c.y, c.x) < (f.y, f.x)) {
                            found = Some(c);
                        }
                        continue;
                    }
                }
                if found.is_some() {
                    continue;
                }
                let mut relax = MarkRelax {
                    dist: &mut self.dist,
                    marks: &mut self.marks,
                    marked,
                    touched: &mut self.touched,
                    buckets: &mut self.buckets,
                    current: &mut bucket,
                    slot,
                    d,
                    pending: &mut pending,
                };
                steps.each(map, i, c, d, &mut relax);
            }
            pending -= k;
            bucket.clear();
            self.buckets[slot] = bucket;
            if let Some(f) = found {
                return Some((f, d));
            }
            if d - last_marked >= max_step {
                return None; // no marked cell can appear any more
            }
            d += 1;
        }
        None
    }

    /// Makes the cells of `avoid` that no search has reached yet
    /// impassable (a source, already at cost 0, stays a source).
    fn mark_avoided(&mut self, avoid: &[Cell]) {
        for &a in avoid {
            if self.dims.contains(a) {
                let i = self.dims.index(a);
                if self.dist[i] == UNREACHABLE {
                    self.dist[i] = AVOIDED;
                    self.touched.push(i as u32);
                }
            }
        }
    }

    fn clear_avoided(&mut self, avoid: &[Cell]) {
        for &a in avoid {
            if self.dims.contains(a) && self.dist[self.dims.index(a)] == AVOIDED {
                self.dist[self.dims.index(a)] = UNREACHABLE;
            }
        }
    }

    /// The size of the maps this field is for.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The cell the last wavefront started from.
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
    /// model's [`PathTies`] decide: by default the first neighbour in
    /// N, E, S, W order.
    pub fn path_to(&self, map: &LocalMap, model: CostModel, target: Cell) -> Option<Vec<Cell>> {
        let mut d = self.cost(target);
        if d == UNREACHABLE {
            return None;
        }
        let mut path = Vec::with_capacity(d as usize / model.step.max(1) as usize + 1);
        path.push(target);
        let mut c = target;
        while c != self.source {
            // A step is allowed both ways, so the cells one step from `c`
            // are its possible predecessors.
            let ok = |n: &Cell| {
                self.cost(*n) != UNREACHABLE && self.cost(*n) + model.step_cost(map, *n, c) == d
            };
            let mut preds = model.steps_or(map, c, Some(self.source)).filter(ok);
            let prev = match model.ties {
                PathTies::Headings => preds.next(),
                PathTies::RowMajor => preds.min_by_key(|n| (n.y, n.x)),
            }?;
            d -= model.step_cost(map, prev, c);
            c = prev;
            path.push(c);
        }
        path.reverse();
        Some(path)
    }
}

/// How a wavefront steps from cell `i` (`c`) at cost `d`: every cell a
/// robot may enter in one step, with the cost of reaching it.
pub(super) trait Steps {
    fn each(&self, map: &LocalMap, i: usize, c: Cell, d: Cost, relax: &mut impl Relaxer);
}

/// Calls `f` with the index of each 4-neighbour of cell `i` (at column
/// `x`, row `y` of a `width` × `height` grid) that lies on the grid, in the
/// order up, right, down, left. Index arithmetic, no division: the inner
/// loop of the breadth-first waves.
#[inline(always)]
pub(super) fn each_neighbour4(
    i: usize,
    x: usize,
    y: usize,
    width: usize,
    height: usize,
    mut f: impl FnMut(usize),
) {
    if y > 0 {
        f(i - width);
    }
    if x + 1 < width {
        f(i + 1);
    }
    if y + 1 < height {
        f(i + width);
    }
    if x > 0 {
        f(i - 1);
    }
}

/// The bucket of cost `nd` in a ring of `nb` buckets whose slot `slot`
/// holds cost `d`. A step costs less than the number of buckets, so one
/// subtraction does instead of a division.
#[inline(always)]
pub(super) fn bucket_of(slot: usize, d: Cost, nd: Cost, nb: usize) -> usize {
    let s = slot + (nd - d) as usize;
    if s >= nb { s - nb } else { s }
}

/// What a wavefront does with one step to cell `j` at cost `nd`.
pub(super) trait Relaxer {
    fn step(&mut self, j: usize, nd: Cost);
}

/// Lowers a cell's cost when a step found it cheaper, and queues it. A
/// struct with an always-inlined method rather than a closure, which the
/// compiler left as a call per step (`cargo bench --bench costs`).
struct Relax<'a, H: Fn(usize) -> Cost> {
    dist: &'a mut [Cost],
    touched: &'a mut Vec<u32>,
    buckets: &'a mut [Vec<u32>],
    /// The bucket being scanned, taken out of `buckets`.
    current: &'a mut Vec<u32>,
    slot: usize,
    /// The key of the scanned bucket: a cost, or for
    /// [`compute_toward`](DistanceField::compute_toward) a cost plus the
    /// bound to the target.
    key: Cost,
    /// What a cell's key adds to its cost (nothing, or that bound).
    bound: H,
    pending: &'a mut usize,
}

impl<H: Fn(usize) -> Cost> Relaxer for Relax<'_, H> {
    #[inline(always)]
    fn step(&mut self, j: usize, nd: Cost) {
        let dj = self.dist[j];
        if nd < dj && dj != AVOIDED {
            if dj == UNREACHABLE {
                self.touched.push(j as u32);
            }
            self.dist[j] = nd;
            let s = bucket_of(
                self.slot,
                self.key,
                nd + (self.bound)(j),
                self.buckets.len(),
            );
            if s == self.slot {
                self.current.push(j as u32);
            } else {
                self.buckets[s].push(j as u32);
            }
            *self.pending += 1;
        }
    }
}

/// [`Relax`] that also carries the deciding robot's mark along steps that
/// are tight for the team cost (see [`DistanceField::first_place`]).
struct MarkRelax<'a> {
    dist: &'a mut [Cost],
    marks: &'a mut [u64],
    /// The cell being expanded is marked.
    marked: bool,
    touched: &'a mut Vec<u32>,
    buckets: &'a mut [Vec<u32>],
    current: &'a mut Vec<u32>,
    slot: usize,
    d: Cost,
    pending: &'a mut usize,
}

impl Relaxer for MarkRelax<'_> {
    #[inline(always)]
    fn step(&mut self, j: usize, nd: Cost) {
        let dj = self.dist[j];
        if dj == AVOIDED {
            return;
        }
        let bit = 1u64 << (j % 64);
        if nd < dj {
            if dj == UNREACHABLE {
                self.touched.push(j as u32);
            }
            self.dist[j] = nd;
            // A cheaper way in: the marks of dearer ones no longer count.
            if self.marked {
                self.marks[j / 64] |= bit;
            } else {
                self.marks[j / 64] &= !bit;
            }
            let s = bucket_of(self.slot, self.d, nd, self.buckets.len());
            if s == self.slot {
                self.current.push(j as u32);
            } else {
                self.buckets[s].push(j as u32);
            }
            *self.pending += 1;
        } else if nd == dj && self.marked {
            self.marks[j / 64] |= bit;
        }
    }
}

/// Any cost model: its own step iterator and prices.
pub(super) struct General(pub(super) CostModel);

impl Steps for General {
    #[inline(always)]
    fn each(&self, map: &LocalMap, _: usize, c: Cell, d: Cost, relax: &mut impl Relaxer) {
        let dims = map.dims();
        for n in self.0.steps(map, c) {
            relax.step(dims.index(n), d + self.0.step_cost(map, c, n));
        }
    }
}

/// 4-connected steps that all cost `w`, by index arithmetic.
pub(super) struct Uniform4 {
    pub(super) w: Cost,
    pub(super) width: usize,
    pub(super) height: usize,
}

impl Steps for Uniform4 {
    #[inline(always)]
    fn each(&self, map: &LocalMap, i: usize, c: Cell, d: Cost, relax: &mut impl Relaxer) {
        let (x, y) = (c.x as usize, c.y as usize);
        let nd = d + self.w;
        if y > 0 && map.is_passable_index(i - self.width) {
            relax.step(i - self.width, nd);
        }
        if x + 1 < self.width && map.is_passable_index(i + 1) {
            relax.step(i + 1, nd);
        }
        if y + 1 < self.height && map.is_passable_index(i + self.width) {
            relax.step(i + self.width, nd);
        }
        if x > 0 && map.is_passable_index(i - 1) {
            relax.step(i - 1, nd);
        }
    }
}
