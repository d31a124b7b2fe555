//! The cost oracle strategies query during a decision: fields cached by
//! source for one map version, cut fields deepened on demand, bounded
//! nearest searches (far ones guided: `guides.rs`), paths. Owns the
//! caches; it may not read the true world or another robot's map.

use super::guide::FrontierGuide;
use super::pool::{Held, Kind, Tag};
use super::{AStar, Cost, CostModel, DistanceField, FieldPool, Rank, UNREACHABLE};
use crate::geom::Cell;
use crate::map::LocalMap;
use nalgebra::DMatrix;
use std::sync::Weak;

mod guides;

/// Cost queries a strategy makes during one decision, over the deciding
/// robot's own map.
///
/// Fields are cached by source cell for one map version, so a strategy
/// asking twice for the same robot's field on the same map pays one
/// wavefront, as long as the buffers survive; the team matrix
/// ([`matrix`](Self::matrix)) reads the fields held and computes the
/// others one after the other on one buffer, without keeping them. The buffers
/// come from a [`FieldPool`] shared by the robots of a run
/// ([`with_pool`](Self::with_pool)) and go back to it at
/// [`release`](Self::release) (the pilot releases after each input), tagged
/// so that this oracle finds them again if nobody reused them. What the pool
/// kept never changes a result, only the time to get it.
#[derive(Debug)]
pub struct CostOracle {
    model: CostModel,
    pool: FieldPool,
    owner: u64,
    version: Option<usize>,
    /// Bumped whenever the avoided cells change: part of every tag.
    avoid_gen: u64,
    avoid: Vec<Cell>,
    /// Fields this oracle holds now, all valid for `version` and `avoid`:
    /// at most one nearest search, and per source at most one full field
    /// and one cut field.
    held: Vec<Held>,
    astar: Option<AStar>,
    /// The last nearest-frontier search, for the steps after it.
    kept: super::keep::KeptNearest,
    /// The (map version, avoided cells, source) of the last cost asked
    /// without a field ([`cost`](Self::cost)).
    lone_cost: Option<(Option<usize>, u64, Cell)>,
    /// Wavefronts computed so far (for the trace and benchmarks).
    pub wavefronts: u64,
    /// The map version and avoided-cells generation of the last question
    /// asked of the pool's shared answers, with the map's fingerprint and
    /// the id of its knowledge there.
    knowledge: Option<((usize, u64), u64, u64)>,
    /// Frontier guides checked against this oracle's maps: (guide, map,
    /// the first word the map lacked, whether it holds the guide's map).
    guide_checks: Vec<(u64, u64, usize, bool)>,
    /// The last target list asked for its cheapest, with a bit a cell
    /// for the cells listed, and whether all lie on the map.
    targets: (Vec<Cell>, Vec<u64>, bool),
    /// The pool's guides as last seen, with the pool's count of changes
    /// (not kept alive here: the pool forgets them).
    guides: (u64, Vec<Weak<FrontierGuide>>),
    /// Far searches left to run without looking for a guide, and the
    /// length of the last such wait (see `guides.rs`).
    guide_skip: (u32, u32),
}

/// Full fields (and, separately, cut fields) one oracle holds at most: the
/// oldest goes back to the pool beyond this.
const MAX_CACHED_FIELDS: usize = 64;

impl CostOracle {
    /// An oracle with a pool of its own.
    pub fn new(model: CostModel) -> Self {
        CostOracle::with_pool(model, FieldPool::new())
    }

    /// An oracle drawing its buffers from `pool`, shared with others.
    pub fn with_pool(model: CostModel, pool: FieldPool) -> Self {
        let owner = pool.register();
        CostOracle {
            model,
            pool,
            owner,
            version: None,
            avoid_gen: 0,
            avoid: Vec::new(),
            held: Vec::new(),
            astar: None,
            kept: Default::default(),
            lone_cost: None,
            wavefronts: 0,
            knowledge: None,
            guide_checks: Vec::new(),
            guides: (0, Vec::new()),
            guide_skip: (0, 0),
            targets: (Vec::new(), Vec::new(), true),
        }
    }

    /// The step prices and movement the oracle plans with.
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
            self.avoid_gen += 1;
            self.invalidate();
        }
    }

    /// The cells plans go around (sorted).
    pub fn avoided(&self) -> &[Cell] {
        &self.avoid
    }

    /// Gives every held field back to the pool, tagged so that this oracle
    /// can take it back while nobody else has needed a buffer. Call it when
    /// a decision is over; the oracle works the same without, holding its
    /// buffers longer.
    pub fn release(&mut self) {
        if self.version.is_none() {
            return self.invalidate();
        }
        let mut held = std::mem::take(&mut self.held);
        for h in held.drain(..) {
            self.pool.give(self.tag(h.kind), h.field);
        }
        self.held = held; // keeps its allocation: this runs after every input
    }

    /// What a held field of `kind` is, for the pool (none before the first
    /// query: nothing to find again).
    fn tag(&self, kind: Kind) -> Option<Tag> {
        self.version.map(|v| Tag {
            owner: self.owner,
            version: (v, self.avoid_gen),
            kind,
        })
    }

    /// The fields held are stale: back to the pool, as plain buffers.
    fn invalidate(&mut self) {
        for h in self.held.drain(..) {
            self.pool.give(None, h.field);
        }
    }

    fn sync(&mut self, map: &LocalMap) {
        let v = map.version();
        if self.version != Some(v) {
            self.invalidate();
            self.version = Some(v);
        }
    }

    /// The held field from `source` of an accepted kind, taken back from the
    /// pool if it is there. Call after [`sync`](Self::sync).
    fn find(&mut self, source: Cell, accept: impl Fn(Kind) -> bool) -> Option<usize> {
        if let Some(k) = self
            .held
            .iter()
            .position(|h| accept(h.kind) && h.field.source() == source)
        {
            return Some(k);
        }
        let v = (self.version?, self.avoid_gen);
        let owner = self.owner;
        let h = self.pool.reclaim(|t, f| {
            t.owner == owner && t.version == v && accept(t.kind) && f.source() == source
        })?;
        self.held.push(h);
        Some(self.held.len() - 1)
    }

    /// Keeps at most `MAX_CACHED_FIELDS` held fields of the kinds accepted,
    /// giving the oldest back to the pool.
    fn cap(&mut self, accept: impl Fn(Kind) -> bool) {
        let n = self.held.iter().filter(|h| accept(h.kind)).count();
        if n >= MAX_CACHED_FIELDS
            && let Some(k) = self.held.iter().position(|h| accept(h.kind))
        {
            let h = self.held.remove(k);
            self.pool.give(self.tag(h.kind), h.field);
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
        let (model, avoid) = (self.model, std::mem::take(&mut self.avoid));
        let r = self.nearest_by(map, from, &goal, |f| {
            f.compute_nearest(map, model, from, &avoid, &goal)
        });
        self.avoid = avoid;
        r
    }

    /// [`nearest`](Self::nearest) with every frontier cell of `map` as a
    /// goal: the same answer, the goal tested by cell index.
    pub fn nearest_frontier(&mut self, map: &LocalMap, from: Cell) -> Option<(Cell, Cost)> {
        let keep = self.kept.is_on() && self.model.uniform4() && self.avoid.is_empty();
        if keep {
            if let Some(r) = self.kept.answer(map, from, self.model.step) {
                return Some(r);
            }
        } else {
            self.kept.forget();
        }
        let (model, avoid) = (self.model, std::mem::take(&mut self.avoid));
        let searched = self.wavefronts;
        let guided = !keep && self.can_guide(map);
        let r = self.nearest_by(
            map,
            from,
            |c| map.is_frontier(c),
            |f| {
                if guided {
                    // Most searches end this close, where a guide cannot save
                    // much: only a search that goes on looks for one.
                    f.nearest_frontier_within(
                        map,
                        model.step,
                        from,
                        &avoid,
                        guides::PLAIN_STEPS * model.step,
                    )
                } else {
                    f.compute_nearest_frontier(map, model, from, &avoid)
                }
            },
        );
        self.avoid = avoid;
        let r = if guided && self.wavefronts > searched {
            self.nearest_far(map, from, r)
        } else {
            r
        };
        if keep {
            match self.held.last() {
                Some(h) if self.wavefronts > searched && matches!(h.kind, Kind::Nearest { .. }) => {
                    self.kept.keep(map, model, &h.field, r)
                }
                _ => self.kept.forget(), // answered from a full field
            }
        }
        r
    }

    /// Keeps each nearest-frontier search for the steps that follow, and
    /// answers from it while nothing that changed can matter (exact: see
    /// `cost/keep.rs`). For a pilot that asks again at every step; the
    /// upkeep is wasted on one that asks only when its target is gone.
    pub fn keep_nearest(&mut self, on: bool) {
        self.kept.set_on(on);
    }

    fn nearest_by(
        &mut self,
        map: &LocalMap,
        from: Cell,
        goal: impl Fn(Cell) -> bool,
        search: impl FnOnce(&mut DistanceField) -> Option<(Cell, Cost)>,
    ) -> Option<(Cell, Cost)> {
        self.sync(map);
        if let Some(k) = self.find(from, |k| k == Kind::Full) {
            // A full field is already there: scan it instead of searching.
            let f = &self.held[k].field;
            let dims = map.dims();
            return (0..dims.len())
                .map(|i| dims.cell(i))
                .filter(|&c| goal(c) && f.cost(c) != UNREACHABLE)
                .min_by_key(|&c| (f.cost(c), c.y, c.x))
                .map(|c| (c, f.cost(c)));
        }
        // One nearest search per oracle: the previous one's buffer, or a
        // spare.
        let nearest = |k: Kind| matches!(k, Kind::Nearest { .. });
        let mut field = match self.held.iter().position(|h| nearest(h.kind)) {
            Some(k) => self.held.remove(k).field,
            None => self.pool.take_recent(map.dims()),
        };
        let r = search(&mut field);
        self.wavefronts += 1;
        self.held.push(Held {
            kind: Kind::Nearest {
                level: r.map_or(UNREACHABLE - 1, |(_, d)| d),
            },
            field,
        });
        r
    }

    /// The distance field from `from` over `map`.
    pub fn field(&mut self, map: &LocalMap, from: Cell) -> &DistanceField {
        self.sync(map);
        if let Some(k) = self.find(from, |k| k == Kind::Full) {
            return &self.held[k].field;
        }
        self.cap(|k| k == Kind::Full);
        let mut f = self.pool.take(map.dims());
        f.compute(map, self.model, from, &self.avoid);
        self.wavefronts += 1;
        self.held.push(Held {
            kind: Kind::Full,
            field: f,
        });
        &self.held.last().expect("just pushed").field
    }

    /// Cost from `from` to `to`, [`UNREACHABLE`] if none. The first such
    /// question from a cell on a map (an auction's bid, asked once per
    /// announcement heard, on a map that learns between) is answered by a
    /// search toward `to`, which stops once no cheaper way is left
    /// instead of covering the whole known area; a second from the same
    /// cell on the same map gets the whole field, kept for the next.
    pub fn cost(&mut self, map: &LocalMap, from: Cell, to: Cell) -> Cost {
        self.sync(map);
        if let Some(k) = self.find(from, |k| k == Kind::Full) {
            return self.held[k].field.cost(to);
        }
        let asked = (self.version, self.avoid_gen, from);
        if self.lone_cost != Some(asked) {
            self.lone_cost = Some(asked);
            let mut f = self.pool.take(map.dims());
            let cost = f.compute_toward(map, self.model, from, &self.avoid, to);
            self.wavefronts += 1;
            self.pool.give(None, f);
            return cost.unwrap_or(UNREACHABLE);
        }
        self.field(map, from).cost(to)
    }

    /// The robots-by-targets cost matrix, one field per robot: a field
    /// this oracle holds for a robot's cell, or else one computed on a
    /// single scratch buffer, row after row. Holding every robot's field
    /// (a mebibyte each on a 512² map) made each decision stream 64 of
    /// them through the caches; one buffer stays in them.
    pub fn matrix(&mut self, map: &LocalMap, robots: &[Cell], targets: &[Cell]) -> DMatrix<Cost> {
        self.sync(map);
        let id = self.knowledge_id(map, targets);
        let mut m = DMatrix::from_element(robots.len(), targets.len(), UNREACHABLE);
        let mut scratch: Option<DistanceField> = None;
        for (i, &r) in robots.iter().enumerate() {
            let f = match self.find(r, |k| k == Kind::Full) {
                Some(k) => &self.held[k].field,
                None => {
                    // A whole row is a row searched to no limit.
                    if self
                        .shared_row(id, targets, r, UNREACHABLE, &mut m, i)
                        .is_some()
                    {
                        continue;
                    }
                    let f = scratch.get_or_insert_with(|| self.pool.take_recent(map.dims()));
                    f.compute(map, self.model, r, &self.avoid);
                    self.wavefronts += 1;
                    for (j, &t) in targets.iter().enumerate() {
                        m[(i, j)] = f.cost(t);
                    }
                    self.keep_row(id, targets, r, (UNREACHABLE, true), &m, i);
                    continue;
                }
            };
            for (j, &t) in targets.iter().enumerate() {
                m[(i, j)] = f.cost(t);
            }
        }
        if let Some(f) = scratch {
            self.pool.give(None, f);
        }
        m
    }

    /// The held field from `r` searched at least to `limit`: a full field,
    /// or a cut one already deep enough, or one cut lower before (carried
    /// on), or a new cut search. Call after [`sync`](Self::sync).
    fn field_within(&mut self, map: &LocalMap, r: Cell, limit: Cost) -> usize {
        let model = self.model;
        let within = |k: Kind| matches!(k, Kind::Within { .. });
        if let Some(k) = self.find(r, |k| k == Kind::Full) {
            return k;
        }
        if let Some(k) = self.find(r, within) {
            if let Kind::Within { limit: lim, done } = self.held[k].kind
                && !done
                && lim < limit
            {
                let h = &mut self.held[k];
                let done = h.field.extend_within(map, model, &self.avoid, limit);
                h.kind = Kind::Within { limit, done };
            }
            return k;
        }
        self.cap(within);
        let mut f = self.pool.take(map.dims());
        let done = f.compute_within(map, model, r, &self.avoid, limit);
        self.wavefronts += 1;
        self.held.push(Held {
            kind: Kind::Within { limit, done },
            field: f,
        });
        self.held.len() - 1
    }

    /// How far the held field `k` is searched: every cost up to the limit
    /// is final, and all of them when the search is done.
    fn searched(&self, k: usize) -> (Cost, bool) {
        match self.held[k].kind {
            Kind::Within { limit, done } => (limit, done),
            _ => (UNREACHABLE, true),
        }
    }

    /// The `k` cheapest of `targets` from `from`, as (index in `targets`,
    /// cost) in target order: those no dearer than the `k`-th cheapest,
    /// ties at that cost included, or every reachable one if there are
    /// fewer. One wavefront, deepened until it has passed `k` targets and
    /// not kept: what an assignment needs when no robot gains from a
    /// dearer target
    /// ([`hungarian_restricted`](crate::strategy::assign::hungarian_restricted)).
    pub fn cheapest(
        &mut self,
        map: &LocalMap,
        from: Cell,
        targets: &[Cell],
        k: usize,
    ) -> Vec<(usize, Cost)> {
        self.sync(map);
        let id = self.knowledge_id(map, targets);
        let shared = self.pool.with_shared(|s| s.cheapest(id, targets, from, k));
        if let Some(answer) = shared {
            return answer;
        }
        let model = self.model;
        let mut scratch = None;
        let counted = k > 0 && model.uniform4() && self.mark_targets(map, targets);
        let (field, lim) = match self.find(from, |k| k == Kind::Full) {
            Some(h) => (&self.held[h].field, UNREACHABLE - 1),
            None if counted => {
                // Stopped at the level by which `k` targets are reached:
                // every target up to it has its cost, as a cut deepened
                // past it would give, without the deepening's overshoot.
                let f = scratch.insert(self.pool.take_recent(map.dims()));
                let (bits, avoid) = (&self.targets.1, &self.avoid);
                let level = f.compute_to_kth(map, model.step, from, avoid, bits, k);
                self.wavefronts += 1;
                (&*f, level.unwrap_or(UNREACHABLE - 1))
            }
            None => {
                let f = scratch.insert(self.pool.take_recent(map.dims()));
                let mut limit = 16 * model.max_step();
                let mut done = f.compute_within(map, model, from, &self.avoid, limit);
                self.wavefronts += 1;
                loop {
                    let within = targets.iter().filter(|&&t| f.cost(t) <= limit).count();
                    if done || within >= k || limit >= UNREACHABLE - 1 {
                        break;
                    }
                    limit = limit.saturating_mul(2).min(UNREACHABLE - 1);
                    done = f.extend_within(map, model, &self.avoid, limit);
                }
                (&*f, if done { UNREACHABLE - 1 } else { limit })
            }
        };
        let mut costs: Vec<Cost> = targets
            .iter()
            .map(|&t| field.cost(t))
            .filter(|&c| c <= lim)
            .collect();
        let bound = match k {
            k if k > 0 && costs.len() >= k => *costs.select_nth_unstable(k - 1).1,
            _ => lim,
        };
        let listed: Vec<(usize, Cost)> = targets
            .iter()
            .enumerate()
            .map(|(j, &t)| (j, field.cost(t)))
            .filter(|&(_, c)| c <= bound)
            .collect();
        if let Some(f) = scratch {
            self.pool.give(None, f);
        }
        self.pool
            .with_shared(|s| s.keep_cheapest(id, targets, from, k, &listed));
        listed
    }

    /// Marks `targets` in [`targets`](Self::targets)' bits (kept while the
    /// list stays the same): false if a cell lies off the map. (A cell
    /// listed twice counts once, so the count stops no sooner than the
    /// list's `k`-th entry: no answer changes.)
    fn mark_targets(&mut self, map: &LocalMap, targets: &[Cell]) -> bool {
        let dims = map.dims();
        let (list, bits, ok) = &mut self.targets;
        if list.as_slice() == targets && bits.len() == dims.len().div_ceil(64) {
            return *ok;
        }
        for c in list.drain(..) {
            if dims.contains(c) {
                let i = dims.index(c);
                bits[i / 64] &= !(1 << (i % 64));
            }
        }
        bits.resize(dims.len().div_ceil(64), 0);
        list.extend_from_slice(targets);
        *ok = targets.iter().all(|&c| dims.contains(c));
        for &c in targets.iter().filter(|&&c| dims.contains(c)) {
            let i = dims.index(c);
            bits[i / 64] |= 1 << (i % 64);
        }
        *ok
    }

    /// Fills row `i` of `m` from a row kept on knowledge `id` from `r`
    /// searched to `limit`: whether that search was done, or `None` (and
    /// `m` untouched) if no such row is kept.
    fn shared_row(
        &self,
        id: u64,
        targets: &[Cell],
        r: Cell,
        limit: Cost,
        m: &mut DMatrix<Cost>,
        i: usize,
    ) -> Option<bool> {
        let mut done = None;
        self.pool.with_shared(|s| {
            s.row(id, targets, r, limit, |row| {
                done = Some(row.done);
                for (j, &c) in row.costs.iter().enumerate() {
                    m[(i, j)] = c;
                }
            })
        });
        done
    }

    /// Keeps row `i` of `m`, from `r` searched to `(limit, done)`, on
    /// knowledge `id` for the other oracles of the pool.
    fn keep_row(
        &self,
        id: u64,
        targets: &[Cell],
        r: Cell,
        (limit, done): (Cost, bool),
        m: &DMatrix<Cost>,
        i: usize,
    ) {
        let row = super::shared::Row {
            from: r,
            limit,
            done,
            costs: m.row(i).iter().copied().collect(),
        };
        self.pool.with_shared(|s| s.keep_row(id, targets, row));
    }

    /// The id of this map's knowledge (with the avoided cells and
    /// `targets`) among the pool's shared answers: fingerprinted once per
    /// map version, then checked against the kept copies in full.
    fn knowledge_id(&mut self, map: &LocalMap, targets: &[Cell]) -> u64 {
        let at = (map.version(), self.avoid_gen);
        let fingerprint = match self.knowledge {
            Some((v, f, id)) if v == at => {
                if self.pool.with_shared(|s| s.holds(id, targets)) {
                    return id;
                }
                f
            }
            _ => super::shared::fingerprint(map),
        };
        let q = super::shared::Question {
            map,
            fingerprint,
            model: self.model,
            avoid: &self.avoid,
            targets,
        };
        let id = self.pool.with_shared(|s| s.knowledge(&q));
        self.knowledge = Some((at, fingerprint, id));
        id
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
        let id = self.knowledge_id(map, targets);
        let mut m = DMatrix::from_element(robots.len(), targets.len(), UNREACHABLE);
        let mut complete = true;
        let any = |k: Kind| matches!(k, Kind::Full | Kind::Within { .. });
        for (i, &r) in robots.iter().enumerate() {
            // A field of its own is carried on; without one, another
            // robot's row cut at this limit on equal knowledge is what a
            // new cut search would give.
            if self.find(r, any).is_none()
                && let Some(done) = self.shared_row(id, targets, r, limit, &mut m, i)
            {
                complete &= done;
                continue;
            }
            let k = self.field_within(map, r, limit);
            let (lim, done) = self.searched(k);
            let h = &self.held[k];
            complete &= done;
            for (j, &t) in targets.iter().enumerate() {
                let c = h.field.cost(t);
                m[(i, j)] = if done || c <= lim { c } else { UNREACHABLE };
            }
            self.keep_row(id, targets, r, (lim, done), &m, i);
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

    /// The cheapest cell satisfying `goal` where robot `me` of `team` has
    /// MinPos position 0, with `me`'s cost to it; `None` if there is none.
    /// One wavefront from the whole team
    /// ([`DistanceField::first_place`]) where the matrix would take one per
    /// robot.
    pub fn first_place(
        &mut self,
        map: &LocalMap,
        team: &[Cell],
        me: usize,
        goal: impl Fn(Cell) -> bool,
    ) -> Option<(Cell, Cost)> {
        self.sync(map);
        let mut f = self.pool.take(map.dims());
        let r = f.first_place(map, self.model, team, me, &self.avoid, goal);
        self.wavefronts += 1;
        // Not a field from one source: nothing to find again.
        self.pool.give(None, f);
        r
    }

    /// MinPos for robot `me` of `team` among the cells satisfying `goal`,
    /// up to position `behind` ([`Ranks::best`](super::Ranks::best)); every
    /// cell satisfying `goal` is in `candidates`.
    pub fn rank(
        &mut self,
        map: &LocalMap,
        team: &[Cell],
        me: usize,
        behind: usize,
        candidates: &[Cell],
        goal: impl Fn(Cell) -> bool,
    ) -> Rank {
        let model = self.model;
        self.with_ranks(map, |r, avoid| {
            r.best(map, model, team, me, avoid, behind, candidates, goal)
        })
    }

    /// Greedy's target for robot `me` of `team` among the `candidates`
    /// cells satisfying `goal` ([`Ranks::greedy`](super::Ranks::greedy)): `None` only when the
    /// team is too large for that search.
    pub fn greedy(
        &mut self,
        map: &LocalMap,
        team: &[Cell],
        me: usize,
        candidates: usize,
        goal: impl Fn(Cell) -> bool,
    ) -> Option<Option<(Cell, Cost)>> {
        let model = self.model;
        self.with_ranks(map, |r, avoid| {
            r.greedy(map, model, team, me, avoid, candidates, goal)
        })
    }

    /// One team wavefront on the pool's [`Ranks`](super::Ranks) scratch,
    /// with the avoided cells.
    fn with_ranks<R>(
        &mut self,
        map: &LocalMap,
        f: impl FnOnce(&mut super::Ranks, &[Cell]) -> R,
    ) -> R {
        self.sync(map);
        let mut r = self.pool.take_ranks();
        let found = f(&mut r, &self.avoid);
        self.wavefronts += 1;
        self.pool.give_ranks(r);
        found
    }

    /// The cheapest path from `from` to `to`, both included.
    pub fn path(&mut self, map: &LocalMap, from: Cell, to: Cell) -> Option<Vec<Cell>> {
        let model = self.model;
        self.sync(map);
        if let Some(k) = self.find(from, |k| matches!(k, Kind::Within { .. }))
            && let Kind::Within { limit, done } = self.held[k].kind
        {
            let f = &self.held[k].field;
            if (done || f.cost(to) <= limit) && f.cost(to) != UNREACHABLE {
                // Exact up to its limit, and a downhill walk from a cell
                // within it only visits cheaper cells.
                return f.path_to(map, model, to);
            }
        }
        if let Some(k) = self.find(from, |k| matches!(k, Kind::Nearest { .. }))
            && let Kind::Nearest { level } = self.held[k].kind
        {
            // Exact up to the goal's level only: beyond it a cell may hold
            // an upper bound, and a walk from there could leave the cheapest
            // path.
            let f = &self.held[k].field;
            if f.cost(to) <= level {
                return f.path_to(map, model, to);
            }
        }
        if let Some(k) = self.find(from, |k| k == Kind::Full) {
            return self.held[k].field.path_to(map, model, to);
        }
        // A search toward `to` gives every cell on a cheapest path its
        // final cost, and the downhill walk from `to` follows only those:
        // the same path as over a full field (measured: 64 robots on a
        // 512² map spent a third of the run on full fields for this, and a
        // tenth on wavefronts to the target's level).
        let mut f = self.pool.take(map.dims());
        f.compute_toward(map, model, from, &self.avoid, to);
        self.wavefronts += 1;
        let path = f.path_to(map, model, to);
        self.pool.give(None, f);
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
