//! MinPos positions by one wavefront that carries robot labels: the
//! candidate where the fewest robots of a team are strictly cheaper than the
//! deciding robot, without one distance field per robot; and greedy's
//! pairs by the same labels, each robot's wave guided toward the candidates
//! ([`Ranks::greedy`]). Owns its scratch buffers; reads a [`LocalMap`]
//! only, never the true world.
//!
//! Why: MinPos re-deciding every step with 64 robots on a 512² map spent
//! nine tenths of its time computing 64 fields per decision. Most of those
//! cells only tell that some robot is ahead; what a decision needs per cell
//! is how many are, and only up to the best position found so far.
//!
//! How (the k-nearest-sources wavefront): one bucket queue for the deciding
//! robot's own costs and one for (cell, robot) labels of the others. A cell
//! keeps the first `behind + 1` distinct robots that reach it, in cost
//! order; those are then the `behind + 1` cheapest robots there (a robot
//! turned away at a full cell is beaten, everywhere past it, by the robots
//! that filled it). Within a cost level the deciding robot goes first, so
//! the labels a cell holds when it arrives are exactly the robots strictly
//! cheaper than it: its position there, capped. Along one of its cheapest
//! paths the set of robots ahead can only grow (a robot ahead at a cell is
//! ahead at every later cell of the path), so its own wave can stop wherever
//! it is too far behind to matter, and the costs it reaches are exact.

mod greedy;

use super::field::{General, Relaxer, Steps, Uniform4, bucket_of};
use super::{Cost, CostModel, UNREACHABLE};
use crate::geom::Cell;
use crate::map::LocalMap;

/// What [`Ranks::best`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rank {
    /// The best candidate: smallest position, then smallest own cost, then
    /// first in reading order; with the deciding robot's cost and position.
    Found {
        /// The candidate chosen.
        target: Cell,
        /// The deciding robot's cost to it.
        cost: Cost,
        /// Robots strictly cheaper than the decider there.
        position: usize,
    },
    /// Every reachable candidate has more than `behind` robots ahead: ask
    /// again with a larger `behind`.
    Beyond,
    /// No candidate is reachable by the deciding robot.
    Unreachable,
}

/// Scratch buffers for [`best`](Self::best), reused across calls (see
/// [`FieldPool`](super::FieldPool), which lends one to every oracle).
#[derive(Clone, Debug, Default)]
pub struct Ranks {
    /// The deciding robot's own costs.
    mine: Vec<Cost>,
    /// Labels per cell (robots other than the deciding one that reached it).
    count: Vec<u16>,
    /// Which robots reached each cell: `words` bits per cell, one per team
    /// member (a robot reaches a cell once, by its cheapest way).
    seen: Vec<u64>,
    words: usize,
    touched: Vec<u32>,
    /// Greedy's targets taken in the current round, one bit per cell.
    used: Vec<u64>,
    my_buckets: Vec<Vec<u32>>,
    their_buckets: Vec<Vec<(u32, u16)>>,
    /// Greedy's guide: each cell's cost to the nearest candidate
    /// ([`UNREACHABLE`] where none is reachable), and the cells written.
    to_goal: Vec<Cost>,
    to_goal_touched: Vec<u32>,
    /// Greedy's labels by guided cost (cost so far plus `to_goal`).
    guided_buckets: Vec<Vec<(u32, u16)>>,
    goal_cells: Vec<Cell>,
    /// How far the guide's wave has expanded (an index into
    /// `to_goal_touched`).
    guide_head: usize,
    /// Cells where a robot's guided wave waits for the guide to arrive.
    source_bits: Vec<u64>,
    /// Labels claimed at the level being worked off.
    claimed: Vec<(u32, u16)>,
    /// MinPos's candidates still open: neither reached by the deciding
    /// robot nor full of robots ahead of it. One bit per cell, and the
    /// cells set.
    open: Vec<u64>,
    open_cells: Vec<u32>,
}

impl Ranks {
    /// Empty buffers, grown on first use.
    pub fn new() -> Self {
        Ranks::default()
    }

    /// Bytes of scratch a search for a team of `robots` needs on a map of
    /// `cells` cells (a caller may prefer another method above some size).
    pub fn scratch_bytes(cells: usize, robots: usize) -> usize {
        cells * (robots.div_ceil(64) * 8 + 6)
    }

    /// MinPos for robot `me` of `team` over `map`, considering positions up
    /// to `behind`: the candidate (`goal`) with the fewest robots strictly
    /// cheaper than `me`, then `me`'s cheapest, then first in reading
    /// order; the same as the team-by-candidates cost matrix gives (every
    /// robot's costs avoiding `avoid`, except at its own cell), whenever
    /// that answer's position is at most `behind`. Every cell satisfying
    /// `goal` is in `candidates`.
    #[allow(clippy::too_many_arguments)]
    pub fn best(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        team: &[Cell],
        me: usize,
        avoid: &[Cell],
        behind: usize,
        candidates: &[Cell],
        goal: impl Fn(Cell) -> bool,
    ) -> Rank {
        let dims = map.dims();
        if team.len() > u16::MAX as usize {
            return Rank::Beyond; // more robots than a count can hold
        }
        let behind = behind.min(team.len().saturating_sub(1));
        let Some(&source) = team.get(me).filter(|c| dims.contains(**c)) else {
            return Rank::Unreachable;
        };
        let avoided = self.prepare(map, team.len(), model, avoid);
        let s = dims.index(source);
        self.mine[s] = 0;
        self.touched.push(s as u32);
        self.my_buckets[0].push(s as u32);
        self.open.resize(dims.len().div_ceil(64), 0);
        for &c in candidates.iter().filter(|&&c| dims.contains(c) && goal(c)) {
            let i = dims.index(c);
            // An avoided cell is never reached, except the robot's own.
            let avoided = i != s && avoided.binary_search(&(i as u32)).is_ok();
            if !avoided && self.open[i / 64] >> (i % 64) & 1 == 0 {
                self.open[i / 64] |= 1 << (i % 64);
                self.open_cells.push(i as u32);
            }
        }
        let mut theirs = 0;
        for (k, &c) in team.iter().enumerate() {
            if k != me && dims.contains(c) {
                let i = dims.index(c);
                if model.uniform4() {
                    // Labels are marked seen when offered (`Theirs::step`).
                    if self.mine[i] == UNREACHABLE && self.count[i] == 0 {
                        self.touched.push(i as u32);
                    }
                    self.seen[i * self.words + k / 64] |= 1 << (k % 64);
                }
                self.their_buckets[0].push((i as u32, k as u16));
                theirs += 1;
            }
        }
        let w = Wave {
            avoided: &avoided,
            seen_at_push: model.uniform4(),
            behind,
            goal,
        };
        let r = if model.uniform4() {
            let steps = Uniform4 {
                w: model.step,
                width: dims.width as usize,
                height: dims.height as usize,
            };
            self.levels(map, &steps, w, theirs)
        } else {
            self.levels(map, &General(model), w, theirs)
        };
        for &i in &self.open_cells {
            self.open[i as usize / 64] = 0;
        }
        self.open_cells.clear();
        r
    }

    /// Closes candidate `i` if still open; true if it was.
    #[inline(always)]
    fn close(&mut self, i: usize) -> bool {
        let (w, bit) = (i / 64, 1u64 << (i % 64));
        let was = self.open[w] & bit != 0;
        self.open[w] &= !bit;
        was
    }

    fn levels<G: Fn(Cell) -> bool>(
        &mut self,
        map: &LocalMap,
        steps: &impl Steps,
        wave: Wave<'_, G>,
        mut their_pending: usize,
    ) -> Rank {
        let width = map.dims().width as usize;
        let nb = self.my_buckets.len();
        let words = self.words;
        let mut my_pending = 1usize;
        // (position, cost, cell) of the best candidate so far.
        let mut best: Option<(usize, Cost, Cell)> = None;
        let mut cap = wave.behind;
        let mut cut = false;
        // The search ends once every candidate is settled: reached by the
        // deciding robot, or holding more robots strictly ahead of it than
        // the position to beat (labels there now are all cheaper than it
        // will ever be).
        let mut open = self.open_cells.len();
        let mut d: Cost = 0;
        while my_pending > 0 && open > 0 {
            let slot = d as usize % nb;
            // The deciding robot's cells of this level first: the labels
            // there now are the robots strictly cheaper.
            let mut bucket = std::mem::take(&mut self.my_buckets[slot]);
            my_pending -= bucket.len();
            for &x in &bucket {
                let i = x as usize;
                if self.mine[i] != d {
                    continue; // stale entry: reached cheaper later
                }
                if self.close(i) {
                    open -= 1;
                }
                let ahead = self.count[i] as usize;
                if ahead > cap {
                    cut = true; // too far behind here, and past here
                    continue;
                }
                let y = i / width;
                let c = Cell::new((i - y * width) as u32, y as u32);
                if (wave.goal)(c) {
                    let better = best.is_none_or(|(p, bd, bc)| {
                        ahead < p || (ahead == p && d == bd && (c.y, c.x) < (bc.y, bc.x))
                    });
                    if better {
                        best = Some((ahead, d, c));
                    }
                }
                let mut relax = Mine {
                    mine: &mut self.mine,
                    touched: &mut self.touched,
                    buckets: &mut self.my_buckets,
                    avoided: wave.avoided,
                    slot,
                    d,
                    pending: &mut my_pending,
                };
                steps.each(map, i, c, d, &mut relax);
            }
            bucket.clear();
            self.my_buckets[slot] = bucket;
            // Then the others' labels of this level.
            let mut bucket = std::mem::take(&mut self.their_buckets[slot]);
            their_pending -= bucket.len();
            for &(x, k) in &bucket {
                let i = x as usize;
                let held = self.count[i] as usize;
                // A cell needs one label more than the deciding robot may
                // have ahead to say it is too far behind there.
                if held > cap || self.mine[i] <= d {
                    continue;
                }
                if !wave.seen_at_push {
                    let (w, bit) = (i * words + k as usize / 64, 1u64 << (k % 64));
                    if self.seen[w] & bit != 0 {
                        continue; // reached cheaper (or as cheap) before
                    }
                    self.seen[w] |= bit;
                    if held == 0 && self.mine[i] == UNREACHABLE {
                        self.touched.push(x);
                    }
                }
                self.count[i] = held as u16 + 1;
                if held == cap && self.close(i) {
                    open -= 1;
                    cut = true;
                }
                let y = i / width;
                let c = Cell::new((i - y * width) as u32, y as u32);
                let mut relax = Theirs {
                    mine: &self.mine,
                    count: &self.count,
                    seen: &mut self.seen,
                    touched: &mut self.touched,
                    seen_at_push: wave.seen_at_push,
                    words,
                    full: cap + 1,
                    buckets: &mut self.their_buckets,
                    avoided: wave.avoided,
                    robot: k,
                    slot,
                    d,
                    pending: &mut their_pending,
                };
                steps.each(map, i, c, d, &mut relax);
            }
            bucket.clear();
            self.their_buckets[slot] = bucket;
            if let Some((p, _, _)) = best {
                if p == 0 {
                    break; // nothing beats position 0 at a higher cost
                }
                // Only a smaller position can beat it from here on.
                if p - 1 < cap {
                    cap = p - 1;
                    for k in 0..self.open_cells.len() {
                        let i = self.open_cells[k] as usize;
                        if self.count[i] as usize > cap && self.close(i) {
                            open -= 1;
                        }
                    }
                }
            }
            d += 1;
        }
        let _ = their_pending;
        match best {
            Some((position, cost, target)) => Rank::Found {
                target,
                cost,
                position,
            },
            None if cut => Rank::Beyond,
            None => Rank::Unreachable,
        }
    }
}

impl Ranks {
    /// Clears what the last search wrote and sizes the buffers; returns the
    /// avoided cells' indices, sorted.
    fn prepare(
        &mut self,
        map: &LocalMap,
        robots: usize,
        model: CostModel,
        avoid: &[Cell],
    ) -> Vec<u32> {
        let dims = map.dims();
        let n = dims.len();
        let words = robots.div_ceil(64).max(1);
        if self.mine.len() != n || self.words != words {
            self.mine = vec![UNREACHABLE; n];
            self.count = vec![0; n];
            self.seen = vec![0; n * words];
            self.used = vec![0; n.div_ceil(64)];
            self.words = words;
            self.touched.clear();
        }
        self.reset();
        let nb = (model.max_step() as usize + 1).max(2);
        self.my_buckets.resize_with(nb, Vec::new);
        self.their_buckets.resize_with(nb, Vec::new);
        let mut avoided: Vec<u32> = avoid
            .iter()
            .filter(|c| dims.contains(**c))
            .map(|&c| dims.index(c) as u32)
            .collect();
        avoided.sort_unstable();
        avoided
    }

    fn reset(&mut self) {
        let words = self.words;
        for &i in &self.touched {
            let i = i as usize;
            self.mine[i] = UNREACHABLE;
            self.count[i] = 0;
            self.seen[i * words..(i + 1) * words].fill(0);
            self.used[i / 64] = 0;
        }
        self.touched.clear();
        for b in self.my_buckets.iter_mut() {
            b.clear();
        }
        for b in self.their_buckets.iter_mut() {
            b.clear();
        }
    }
}

/// What one search looks for.
struct Wave<'a, G> {
    avoided: &'a [u32],
    /// See [`Theirs::seen_at_push`].
    seen_at_push: bool,
    behind: usize,
    goal: G,
}

/// The deciding robot's steps: a plain wavefront over its own costs.
struct Mine<'a> {
    mine: &'a mut [Cost],
    touched: &'a mut Vec<u32>,
    buckets: &'a mut [Vec<u32>],
    avoided: &'a [u32],
    slot: usize,
    d: Cost,
    pending: &'a mut usize,
}

impl Relaxer for Mine<'_> {
    #[inline(always)]
    fn step(&mut self, j: usize, nd: Cost) {
        if !self.avoided.is_empty() && self.avoided.binary_search(&(j as u32)).is_ok() {
            return;
        }
        let dj = self.mine[j];
        if nd < dj {
            if dj == UNREACHABLE {
                self.touched.push(j as u32);
            }
            self.mine[j] = nd;
            // Steps cost 1 to max_step, fewer than the buckets: another
            // slot than the one being scanned.
            let s = bucket_of(self.slot, self.d, nd, self.buckets.len());
            self.buckets[s].push(j as u32);
            *self.pending += 1;
        }
    }
}

/// Another robot's steps: a label offered to a cell not yet full.
struct Theirs<'a> {
    mine: &'a [Cost],
    count: &'a [u16],
    seen: &'a mut [u64],
    touched: &'a mut Vec<u32>,
    /// Steps all cost the same: a robot's first label offered to a cell is
    /// its cheapest there, so it is marked seen when offered.
    seen_at_push: bool,
    words: usize,
    /// Labels that make a cell full.
    full: usize,
    buckets: &'a mut [Vec<(u32, u16)>],
    avoided: &'a [u32],
    robot: u16,
    slot: usize,
    d: Cost,
    pending: &'a mut usize,
}

impl Relaxer for Theirs<'_> {
    #[inline(always)]
    fn step(&mut self, j: usize, nd: Cost) {
        let r = self.robot as usize;
        let (w, bit) = (j * self.words + r / 64, 1u64 << (r % 64));
        if self.count[j] as usize >= self.full || nd >= self.mine[j] || self.seen[w] & bit != 0 {
            return;
        }
        if !self.avoided.is_empty() && self.avoided.binary_search(&(j as u32)).is_ok() {
            return;
        }
        if self.seen_at_push {
            let cell = &self.seen[j * self.words..(j + 1) * self.words];
            if self.count[j] == 0 && self.mine[j] == UNREACHABLE && cell.iter().all(|&b| b == 0) {
                self.touched.push(j as u32);
            }
            self.seen[w] |= bit;
        }
        let s = bucket_of(self.slot, self.d, nd, self.buckets.len());
        self.buckets[s].push((j as u32, self.robot));
        *self.pending += 1;
    }
}
