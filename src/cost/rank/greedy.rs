//! Greedy by wavefronts from the whole team at once, on the scratch of
//! [`Ranks`]: pairs (robot, target) level by level in the matrix's order,
//! each robot's wave guided toward the candidates where the steps are
//! uniform. Reads a [`LocalMap`] only, never the true world.

use super::super::field::{General, Relaxer, Steps, Uniform4, bucket_of, each_neighbour4};
use super::super::{Cost, CostModel, UNREACHABLE};
use super::Ranks;
use crate::geom::Cell;
use crate::map::LocalMap;

impl Ranks {
    /// Greedy allocation for robot `me` of `team` ([`assign::greedy_until`]
    /// over the team-by-candidates matrix, stopped at `me`), by wavefronts
    /// from the whole team at once: pairs come out level by level in the
    /// matrix's (cost, robot, target) order, a robot's wave stops once it is
    /// served, and a round that used up every one of the `candidates`
    /// targets starts again with the robots left. `Some(answer)` (the target
    /// and `me`'s cost to it, or `None` when greedy leaves `me` without
    /// one); `None` only for a team too large for the labels.
    ///
    /// [`assign::greedy_until`]: crate::strategy::assign::greedy_until
    #[allow(clippy::too_many_arguments)]
    pub fn greedy(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        team: &[Cell],
        me: usize,
        avoid: &[Cell],
        candidates: usize,
        goal: impl Fn(Cell) -> bool,
    ) -> Option<Option<(Cell, Cost)>> {
        if team.len() > u16::MAX as usize || me >= team.len() {
            return None;
        }
        let dims = map.dims();
        let avoided = self.prepare(map, team.len(), model, avoid);
        let mut served = vec![false; team.len()];
        let guided = model.uniform4() && self.collect_goals(map, candidates, &goal);
        loop {
            let r = if guided {
                self.seed_guide(map, false);
                self.greedy_round_guided(
                    map,
                    model.step,
                    team,
                    me,
                    &avoided,
                    candidates,
                    &mut served,
                )
            } else if model.uniform4() {
                let steps = Uniform4 {
                    w: model.step,
                    width: dims.width as usize,
                    height: dims.height as usize,
                };
                self.greedy_round(
                    map,
                    &steps,
                    team,
                    me,
                    &avoided,
                    candidates,
                    &goal,
                    &mut served,
                )
            } else {
                let steps = General(model);
                self.greedy_round(
                    map,
                    &steps,
                    team,
                    me,
                    &avoided,
                    candidates,
                    &goal,
                    &mut served,
                )
            };
            match r {
                Round::Me(answer) => return Some(Some(answer)),
                // Nobody was served: nobody ever will be (greedy_until stops).
                Round::Over { progress: false } => return Some(None),
                Round::Over { progress: true } => {
                    self.reset();
                }
            }
        }
    }

    /// One round of greedy over the robots not yet `served`.
    #[allow(clippy::too_many_arguments)]
    fn greedy_round(
        &mut self,
        map: &LocalMap,
        steps: &impl Steps,
        team: &[Cell],
        me: usize,
        avoided: &[u32],
        candidates: usize,
        goal: &impl Fn(Cell) -> bool,
        served: &mut [bool],
    ) -> Round {
        let dims = map.dims();
        let width = dims.width as usize;
        let nb = self.their_buckets.len();
        let words = self.words;
        let mut pending = 0usize;
        for (k, &c) in team.iter().enumerate() {
            if !served[k] && dims.contains(c) {
                self.their_buckets[0].push((dims.index(c) as u32, k as u16));
                pending += 1;
            }
        }
        let mut left = candidates;
        let mut progress = false;
        // Pairs (robot, target) of the level being scanned.
        let mut pairs: Vec<(u16, u32, u32, u32)> = Vec::new();
        let mut d: Cost = 0;
        while pending > 0 {
            let slot = d as usize % nb;
            let mut bucket = std::mem::take(&mut self.their_buckets[slot]);
            pending -= bucket.len();
            for &(x, k) in &bucket {
                let i = x as usize;
                if served[k as usize] {
                    continue; // its wave stops once it has a target
                }
                let (w, bit) = (i * words + k as usize / 64, 1u64 << (k % 64));
                if self.seen[w] & bit != 0 {
                    continue; // reached cheaper (or as cheap) before
                }
                mark(&mut self.seen, &mut self.touched, words, i, w, bit);
                let y = i / width;
                let c = Cell::new((i - y * width) as u32, y as u32);
                if goal(c) {
                    pairs.push((k, c.y, c.x, x));
                }
                let mut relax = Team {
                    seen: &self.seen,
                    words,
                    buckets: &mut self.their_buckets,
                    avoided,
                    robot: k,
                    slot,
                    d,
                    pending: &mut pending,
                };
                steps.each(map, i, c, d, &mut relax);
            }
            bucket.clear();
            self.their_buckets[slot] = bucket;
            let mut taken = 0;
            let end = self.take_pairs(&mut pairs, d, me, served, &mut left, &mut taken);
            progress |= taken > 0;
            if let Some(end) = end {
                return end.or_over(progress);
            }
            d += 1;
        }
        Round::Over { progress }
    }

    /// Greedy's choices among the pairs (robot, row, column, cell) of cost
    /// `d`, in the matrix's order (robot, then target in reading order):
    /// each robot not yet served takes its first target not yet used.
    /// Ends the round when `me` is served (its target at cost `d`) or the
    /// last of the `left` candidates is taken; counts the robots served
    /// in `taken`. Clears `pairs`.
    fn take_pairs(
        &mut self,
        pairs: &mut Vec<(u16, u32, u32, u32)>,
        d: Cost,
        me: usize,
        served: &mut [bool],
        left: &mut usize,
        taken: &mut usize,
    ) -> Option<LevelEnd> {
        pairs.sort_unstable();
        let mut end = None;
        for &(k, y, x, i) in pairs.iter() {
            let (k, i) = (k as usize, i as usize);
            let (w, bit) = (i / 64, 1u64 << (i % 64));
            if served[k] || self.used[w] & bit != 0 {
                continue;
            }
            if k == me {
                end = Some(LevelEnd::Me((Cell::new(x, y), d)));
                break;
            }
            served[k] = true;
            self.used[w] |= bit;
            *taken += 1;
            *left -= 1;
            if *left == 0 {
                end = Some(LevelEnd::Spent);
                break;
            }
        }
        pairs.clear();
        end
    }

    /// The candidates the guide of
    /// [`greedy_round_guided`](Self::greedy_round_guided) grows from, into
    /// `goal_cells`. False (and nothing to guide by) when the `candidates`
    /// cells satisfying `goal` are not all frontier cells of `map`, the
    /// only cells it looks at.
    fn collect_goals(
        &mut self,
        map: &LocalMap,
        candidates: usize,
        goal: &impl Fn(Cell) -> bool,
    ) -> bool {
        let n = map.dims().len();
        if self.to_goal.len() != n {
            self.to_goal = vec![UNREACHABLE; n];
            self.to_goal_touched.clear();
            self.source_bits = vec![0; n.div_ceil(64)];
        }
        let mut cells = std::mem::take(&mut self.goal_cells);
        map.frontier_cells_into(&mut cells);
        cells.retain(|&c| goal(c));
        self.goal_cells = cells;
        self.goal_cells.len() == candidates
    }

    /// Starts the guide again from the candidates (`unused_only`: those
    /// this round has not given to a robot yet): cost 0 at each, the rest
    /// grown on demand by [`grow_guide`](Self::grow_guide).
    fn seed_guide(&mut self, map: &LocalMap, unused_only: bool) {
        let dims = map.dims();
        for &i in &self.to_goal_touched {
            self.to_goal[i as usize] = UNREACHABLE;
        }
        self.to_goal_touched.clear();
        self.guide_head = 0;
        for &c in &self.goal_cells {
            let i = dims.index(c);
            if unused_only && self.used[i / 64] >> (i % 64) & 1 == 1 {
                continue;
            }
            self.to_goal[i] = 0;
            self.to_goal_touched.push(i as u32);
        }
    }

    /// Grows the guide (a breadth-first wave from every candidate over the
    /// passable cells, 4-connected steps of cost `w`) until every cell
    /// within `upto` of a candidate has its cost there; returns false once
    /// the wave has nothing left to grow. Cells marked in `source_bits`
    /// that get their cost are pushed to `resolved`.
    fn grow_guide(&mut self, map: &LocalMap, w: Cost, upto: Cost, resolved: &mut Vec<u32>) -> bool {
        let dims = map.dims();
        let (width, height) = (dims.width as usize, dims.height as usize);
        // The touched list is the wave's FIFO: uniform steps, so cells come
        // out level by level, and those below `upto - w` are expanded.
        let queue = &mut self.to_goal_touched;
        while self.guide_head < queue.len() {
            let i = queue[self.guide_head] as usize;
            let nd = self.to_goal[i] + w;
            if nd > upto {
                return true;
            }
            self.guide_head += 1;
            let (x, y) = (i % width, i / width);
            each_neighbour4(i, x, y, width, height, |j| {
                if self.to_goal[j] == UNREACHABLE && map.is_passable_index(j) {
                    self.to_goal[j] = nd;
                    queue.push(j as u32);
                    let (s, bit) = (j / 64, 1u64 << (j % 64));
                    if self.source_bits[s] & bit != 0 {
                        self.source_bits[s] &= !bit;
                        resolved.push(j as u32);
                    }
                }
            });
        }
        false
    }

    /// One round of greedy over the robots not yet `served`, each robot's
    /// wave guided toward the candidates (A* with `to_goal` as the
    /// estimate), for 4-connected uniform steps of cost `w`.
    ///
    /// Why it gives the pairs [`greedy_round`](Self::greedy_round) gives:
    /// `to_goal` is each cell's exact cost to the nearest candidate without
    /// the avoided cells, so it never overestimates what is left of a
    /// robot's way to any candidate, and it drops by at most `w` a step
    /// (consistent). Labels then come out in order of their guided cost
    /// (cost so far plus `to_goal`), each (robot, cell) first by a cheapest
    /// way, and at a candidate (`to_goal` 0) the guided cost is the cost:
    /// every pair of one cost comes out in that cost's level, as in the
    /// plain waves, and they are taken in the same (cost, robot, target)
    /// order. A label where no candidate is reachable leads to no pair and
    /// is dropped.
    ///
    /// The guide is grown only as far as the levels reached need (a step
    /// from level `d` reads costs up to `d + w`): a round that ends at
    /// level `d` has looked only at cells within `d + w` of a candidate,
    /// and each robot's wave only at cells on its ways toward candidates.
    ///
    /// Once the candidates near the robots are taken, the guide still
    /// points at them and the waves left spread around them. After more
    /// labels than twice the guide's cells (and than half the map's), the
    /// round starts its waves again
    /// from the robots left, guided toward the candidates not yet taken
    /// only (when one was taken since the waves started: the guide is then
    /// another): every pair of those robots with a taken candidate is skipped
    /// anyway, and none with a free one lies below the level reached (it
    /// would have been taken), so the waves started again give the pairs
    /// still to come, in the same order.
    ///
    /// A label of robot `k` is dropped at a cell `me` reached more cheaply
    /// (or as cheaply, `me` first in id order), its cost there recorded in
    /// `mine` when `me`'s own label came out. Every pair `(k, f)` the label
    /// led to then costs at least `(me, f)` and comes after it in the
    /// matrix's order: when `me`'s pair came out, `f` was used or `me` took
    /// it and the round ended, so greedy skips `(k, f)` in either case, and
    /// `k` is served by the same pairs as before. A later, dearer label of
    /// `k` there (its cheap ways all dropped) gives only such pairs too.
    ///
    /// Plain waves with 64 robots on a 512² map spent most of their visits
    /// on the cells away from the candidates (`cargo run --release
    /// --example scale -- --map 64room --robots 64 --range 1000 --strategy
    /// greedy`).
    #[allow(clippy::too_many_arguments)]
    fn greedy_round_guided(
        &mut self,
        map: &LocalMap,
        w: Cost,
        team: &[Cell],
        me: usize,
        avoided: &[u32],
        candidates: usize,
        served: &mut [bool],
    ) -> Round {
        let mut left = candidates;
        let mut progress = false;
        loop {
            // Twice the guide's cells, and at least half the map's: a start
            // again costs about what the guide has grown so far.
            let budget = self.to_goal_touched.len().max(map.dims().len() / 4) * 2;
            let end = self.guided_waves(
                map,
                w,
                team,
                me,
                avoided,
                served,
                &mut left,
                &mut progress,
                budget,
            );
            match end {
                Some(r) => return r,
                None => {
                    // Start the waves again: their marks go, the targets
                    // taken stay.
                    let words = self.words;
                    for &i in &self.touched {
                        let i = i as usize;
                        self.seen[i * words..(i + 1) * words].fill(0);
                    }
                    self.seed_guide(map, true);
                }
            }
        }
    }

    /// The waves of [`greedy_round_guided`](Self::greedy_round_guided) from
    /// the robots not yet `served`; `None` when more than `budget` labels
    /// have come out at the end of a level and a candidate was taken since
    /// they started, for the round to start them again.
    #[allow(clippy::too_many_arguments)]
    fn guided_waves(
        &mut self,
        map: &LocalMap,
        w: Cost,
        team: &[Cell],
        me: usize,
        avoided: &[u32],
        served: &mut [bool],
        left: &mut usize,
        progress: &mut bool,
        budget: usize,
    ) -> Option<Round> {
        let dims = map.dims();
        let (width, height) = (dims.width as usize, dims.height as usize);
        // A step between passable cells raises the guided cost by 0 to 2w.
        let nb = 2 * w as usize + 1;
        if self.guided_buckets.len() != nb {
            self.guided_buckets = vec![Vec::new(); nb];
        }
        for b in self.guided_buckets.iter_mut() {
            b.clear();
        }
        let words = self.words;
        let me_bit = 1u64 << (me % 64);
        let is_avoided =
            |j: usize| !avoided.is_empty() && avoided.binary_search(&(j as u32)).is_ok();
        // Where each robot's wave starts: (cell, robot, cost so far). A
        // robot on a cell it does not know as free starts from its
        // passable neighbours, one step in (its own cell is no candidate).
        let mut starts: Vec<(u32, u16, Cost)> = Vec::new();
        for (k, &c) in team.iter().enumerate() {
            if served[k] || !dims.contains(c) {
                continue;
            }
            let i = dims.index(c);
            if map.is_passable_index(i) {
                starts.push((i as u32, k as u16, 0));
                continue;
            }
            let (wi, bit) = (i * words + k / 64, 1u64 << (k % 64));
            mark(&mut self.seen, &mut self.touched, words, i, wi, bit);
            let (x, y) = (i % width, i / width);
            each_neighbour4(i, x, y, width, height, |j| {
                if map.is_passable_index(j) && !is_avoided(j) {
                    starts.push((j as u32, k as u16, w));
                }
            });
        }
        // Starts wait until the guide reaches their cell; then they join
        // the level of their guided cost (never one already passed: a
        // start the guide had not reached by level d - 1 lies more than
        // d - 1 + w from every candidate).
        let mut waiting: Vec<(u32, u16, Cost)> = Vec::new();
        let mut ready: Vec<(Cost, u16, u32)> = Vec::new();
        for &(i, k, g) in &starts {
            self.source_bits[i as usize / 64] |= 1u64 << (i % 64);
            waiting.push((i, k, g));
        }
        let mut resolved: Vec<u32> = Vec::new();
        let mut pending = 0usize;
        let mut labels = 0usize;
        let mut taken = 0usize;
        let mut pairs: Vec<(u16, u32, u32, u32)> = Vec::new();
        let mut d: Cost = 0;
        let mut first = true;
        let result = loop {
            let growing = self.grow_guide(map, w, d + w, &mut resolved);
            // Starts already inside the guide (seeded candidates, or
            // reached by an earlier round's growth) are found the first
            // time; later, only when the guide reached one.
            if first || !resolved.is_empty() {
                first = false;
                resolved.clear();
                waiting.retain(|&(i, k, g)| {
                    let h = self.to_goal[i as usize];
                    if h == UNREACHABLE {
                        return true;
                    }
                    ready.push((g + h, k, i));
                    false
                });
            }
            if pending == 0 {
                // Nothing queued: on to the next start's level, or as far
                // as the guide is sure no waiting start lies before (one
                // still waiting is more than d + w from every candidate).
                let next = ready.iter().map(|r| r.0).min();
                debug_assert!(next.is_none_or(|f| f >= d), "a start's level was passed");
                match next {
                    Some(f) if f == d => {}
                    Some(f) if f <= d + w + 1 || !growing => {
                        d = f;
                        continue;
                    }
                    _ if growing => {
                        d += w + 1;
                        continue;
                    }
                    _ => {
                        break Some(Round::Over {
                            progress: *progress,
                        });
                    }
                }
            }
            let slot = d as usize % nb;
            let mut bucket = std::mem::take(&mut self.guided_buckets[slot]);
            ready.retain(|&(f, k, i)| {
                if f == d {
                    bucket.push((i, k));
                    pending += 1;
                }
                f != d
            });
            // Steps that keep the guided cost push onto this level's own
            // bucket: it is worked off until empty.
            // Labels a step gave this same level are claimed at once (a
            // label's cost so far is its level less its guide, so no other
            // way in can be cheaper) and kept apart: they need no check
            // when they come out, and a cell reached twice at one level is
            // queued once.
            let mut claimed = std::mem::take(&mut self.claimed);
            loop {
                let (x, k) = if let Some(e) = claimed.pop() {
                    e
                } else if let Some((x, k)) = bucket.pop() {
                    pending -= 1;
                    let i = x as usize;
                    if served[k as usize] {
                        continue;
                    }
                    let (wi, bit) = (i * words + k as usize / 64, 1u64 << (k % 64));
                    if self.seen[wi] & bit != 0 {
                        continue;
                    }
                    mark(&mut self.seen, &mut self.touched, words, i, wi, bit);
                    (x, k)
                } else {
                    break;
                };
                let i = x as usize;
                let h = self.to_goal[i];
                let g = d - h;
                if k as usize == me {
                    self.mine[i] = g;
                } else if self.seen[i * words + me / 64] & me_bit != 0
                    && (self.mine[i] < g || (self.mine[i] == g && me < k as usize))
                {
                    continue; // `me` is ahead here: see the function's doc
                }
                labels += 1;
                let y = i / width;
                let xx = i - y * width;
                if h == 0 {
                    pairs.push((k, y as u32, xx as u32, x));
                }
                let mut step = |j: usize, claimed: &mut Vec<(u32, u16)>| {
                    let (wj, bit) = (j * words + k as usize / 64, 1u64 << (k % 64));
                    if self.seen[wj] & bit != 0 {
                        return;
                    }
                    // Unreached by the guide grown to d + w: no candidate
                    // can be reached from there (a neighbour of a cell
                    // within d of one is within d + w). The guide crosses
                    // passable cells only.
                    let hj = self.to_goal[j];
                    if hj == UNREACHABLE || is_avoided(j) {
                        return;
                    }
                    let nf = g + w + hj;
                    if nf == d {
                        mark(&mut self.seen, &mut self.touched, words, j, wj, bit);
                        claimed.push((j as u32, k));
                    } else {
                        let s = bucket_of(slot, d, nf, nb);
                        self.guided_buckets[s].push((j as u32, k));
                        pending += 1;
                    }
                };
                each_neighbour4(i, xx, y, width, height, |j| step(j, &mut claimed));
            }
            self.claimed = claimed;
            self.guided_buckets[slot] = bucket;
            let end = self
                .take_pairs(&mut pairs, d, me, served, left, &mut taken)
                .map(|e| e.or_over(*progress || taken > 0));
            *progress |= taken > 0;
            if end.is_some() {
                break end;
            }
            // Only when a candidate was taken since the waves started does
            // starting again change their guide.
            if labels > budget && taken > 0 {
                break None;
            }
            d += 1;
        };
        for &(i, _, _) in &starts {
            self.source_bits[i as usize / 64] = 0;
        }
        result
    }
}

/// Marks cell `i` as reached by the robot of bit `bit` in word `word` of
/// `seen` (`words` words a cell), noting the cell in `touched` the first
/// time any robot reaches it, for the reset.
#[inline(always)]
fn mark(seen: &mut [u64], touched: &mut Vec<u32>, words: usize, i: usize, word: usize, bit: u64) {
    if seen[i * words..(i + 1) * words].iter().all(|&b| b == 0) {
        touched.push(i as u32);
    }
    seen[word] |= bit;
}

/// How a level's pairs ended a greedy round.
enum LevelEnd {
    /// `me` got this target, at this cost.
    Me((Cell, Cost)),
    /// The last candidate was taken.
    Spent,
}

impl LevelEnd {
    fn or_over(self, progress: bool) -> Round {
        match self {
            LevelEnd::Me(answer) => Round::Me(answer),
            LevelEnd::Spent => Round::Over { progress },
        }
    }
}

/// How a greedy round ended.
enum Round {
    /// `me` got this target, at this cost.
    Me((Cell, Cost)),
    /// Every target was used, or the pairs ran out, before `me` was served.
    Over { progress: bool },
}

/// A robot's step in a greedy round: every robot's wave is whole until it
/// is served.
struct Team<'a> {
    seen: &'a [u64],
    words: usize,
    buckets: &'a mut [Vec<(u32, u16)>],
    avoided: &'a [u32],
    robot: u16,
    slot: usize,
    d: Cost,
    pending: &'a mut usize,
}

impl Relaxer for Team<'_> {
    #[inline(always)]
    fn step(&mut self, j: usize, nd: Cost) {
        let r = self.robot as usize;
        if self.seen[j * self.words + r / 64] >> (r % 64) & 1 == 1 {
            return;
        }
        if !self.avoided.is_empty() && self.avoided.binary_search(&(j as u32)).is_ok() {
            return;
        }
        let s = bucket_of(self.slot, self.d, nd, self.buckets.len());
        self.buckets[s].push((j as u32, self.robot));
        *self.pending += 1;
    }
}
