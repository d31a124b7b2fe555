//! The nearest-frontier search as an A* guided by a frontier guide
//! (`cost/guide.rs`): the breadth-first search's answer, for the cost of
//! the cells on the cheapest ways toward the frontiers rather than of every
//! cell closer than the answer. Owns only the search; the guide and when to
//! use one are the oracle's.

use super::{AVOIDED, Cell, Cost, DistanceField, LocalMap, UNREACHABLE, each_neighbour4};
use crate::cost::guide::FrontierGuide;
use crate::geom::FastDiv;

impl DistanceField {
    /// [`compute_nearest_frontier`](Self::compute_nearest_frontier) on the
    /// uniform 4-connected model of step `step`, stopped before the first
    /// level dearer than `limit`: `None` then, and the search
    /// [paused](Self::is_paused) where [`resume_nearest_frontier`](Self::resume_nearest_frontier)
    /// carries it on.
    pub(crate) fn nearest_frontier_within(
        &mut self,
        map: &LocalMap,
        step: Cost,
        source: Cell,
        avoid: &[Cell],
        limit: Cost,
    ) -> Option<(Cell, Cost)> {
        self.start(map, source, 2, 0);
        self.mark_avoided(avoid);
        let r = self.bfs4(map, step, limit, |i, _, _| map.is_frontier_index(i));
        self.clear_avoided(avoid);
        r
    }

    /// Carries a paused [`nearest_frontier_within`](Self::nearest_frontier_within)
    /// to its end, over the same map and avoided cells: the answer and
    /// field of the search never cut.
    pub(crate) fn resume_nearest_frontier(
        &mut self,
        map: &LocalMap,
        step: Cost,
        avoid: &[Cell],
    ) -> Option<(Cell, Cost)> {
        let (d, lo, hi) = self.level.take()?;
        self.mark_avoided(avoid);
        let r = self.bfs4_levels(
            map,
            step,
            |i, _, _| map.is_frontier_index(i),
            UNREACHABLE - 1,
            d,
            lo,
            hi,
        );
        self.clear_avoided(avoid);
        r
    }

    /// Did the last breadth-first search stop at its cost limit?
    pub(crate) fn is_paused(&self) -> bool {
        self.level.is_some()
    }

    /// [`compute_nearest_frontier`](Self::compute_nearest_frontier) on the
    /// uniform 4-connected model of step `step`, guided by `guide` (which
    /// must [guide](FrontierGuide::guides) `map`): the same answer, and
    /// every cost the field then holds is final and no dearer than the
    /// answer, so a walk back from any of them is the breadth-first field's.
    ///
    /// Cells are settled by increasing cost plus guide (`f`), each at its
    /// true cost (the guide is a consistent lower bound), a whole `f` level
    /// at a time: the level of the first goal holds every goal of that cost
    /// and every cell of every cheapest way to them, so the goal kept, the
    /// first in reading order, is the breadth-first search's. Costs written
    /// for a dearer `f` are then cleared: they may be upper bounds.
    pub(crate) fn compute_nearest_frontier_guided(
        &mut self,
        map: &LocalMap,
        step: Cost,
        source: Cell,
        avoid: &[Cell],
        guide: &FrontierGuide,
    ) -> Option<(Cell, Cost)> {
        // Three buckets: a step changes the guide by at most one step, so
        // `f` grows by 0, 1 or 2 steps.
        self.start(map, source, 3, 0);
        self.mark_avoided(avoid);
        let (width, height) = (map.dims().width as usize, map.dims().height as usize);
        let div = FastDiv::new(width as u64);
        let s = map.dims().index(source);
        let mut f = guide.at(s);
        let mut found: Option<usize> = None;
        let mut cur = 0;
        // The buckets and costs as locals: the loop below is the search.
        let mut buckets: [Vec<u32>; 3] = [0, 1, 2].map(|k| std::mem::take(&mut self.buckets[k]));
        let (dist, touched) = (&mut self.dist, &mut self.touched);
        if f != UNREACHABLE {
            loop {
                let mut k = 0;
                while k < buckets[cur].len() {
                    let i = buckets[cur][k] as usize;
                    k += 1;
                    let g = dist[i];
                    if g + guide.at(i) != f {
                        continue; // settled since at a lower `f`
                    }
                    if map.is_frontier_index(i) {
                        found = Some(found.map_or(i, |b| b.min(i)));
                        continue;
                    }
                    let y = div.div(i as u64) as usize;
                    let x = i - y * width;
                    let ng = g + step;
                    each_neighbour4(i, x, y, width, height, |j| {
                        let dj = dist[j];
                        if dj == AVOIDED || ng >= dj || !map.is_passable_index(j) {
                            return;
                        }
                        let h = guide.at(j);
                        if h == UNREACHABLE {
                            return; // no frontier lies beyond
                        }
                        let nf = ng + h;
                        debug_assert!(nf >= f && nf <= f + 2 * step, "guide not consistent");
                        let b = if nf == f {
                            0
                        } else if found.is_some() {
                            return;
                        } else if nf == f + step {
                            1
                        } else {
                            2
                        };
                        if dj == UNREACHABLE {
                            touched.push(j as u32);
                        }
                        dist[j] = ng;
                        buckets[(cur + b) % 3].push(j as u32);
                    });
                }
                if found.is_some() {
                    break;
                }
                buckets[cur].clear();
                if buckets.iter().all(Vec::is_empty) {
                    break;
                }
                cur = (cur + 1) % 3;
                f += step;
            }
        }
        for (k, b) in buckets.into_iter().enumerate() {
            self.buckets[k] = b;
        }
        self.clear_avoided(avoid);
        // Costs written for a dearer `f` than the last level settled may be
        // upper bounds.
        if f != UNREACHABLE {
            for &i in &self.touched {
                let i = i as usize;
                let d = self.dist[i];
                if d != UNREACHABLE && d + guide.at(i) > f {
                    self.dist[i] = UNREACHABLE;
                }
            }
        }
        self.exhausted = found.is_none();
        found.map(|i| (map.dims().cell(i), f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::CostModel;
    use crate::geom::Dims;
    use crate::map::CellState;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A map that knows a random part of a random grid, and one that has
    /// learnt more of it since (some cells seen both free and blocked).
    fn maps(rng: &mut ChaCha8Rng) -> (LocalMap, LocalMap) {
        let dims = Dims::new(rng.random_range(3..40), rng.random_range(3..30));
        let blocked: Vec<bool> = (0..dims.len()).map(|_| rng.random_bool(0.25)).collect();
        let mut old = LocalMap::new(dims);
        let known = rng.random_range(0.0..1.0);
        let state = |i: usize| {
            if blocked[i] {
                CellState::Obstacle
            } else {
                CellState::Free
            }
        };
        for i in 0..dims.len() {
            if rng.random_bool(known) {
                old.observe(dims.cell(i), state(i));
            }
        }
        let mut new = old.clone();
        for _ in 0..rng.random_range(0..dims.len()) {
            let i = rng.random_range(0..dims.len());
            let s = if rng.random_bool(0.05) {
                CellState::Obstacle
            } else {
                state(i)
            };
            new.observe(dims.cell(i), s);
        }
        (old, new)
    }

    /// Guided by a guide of the map itself, of an older map or of an
    /// empty one, with robots in the way or not: the breadth-first
    /// search's answer, and only final costs no dearer than it, from which
    /// every walk back is the full field's.
    fn check(seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (old, map) = maps(&mut rng);
        let dims = map.dims();
        let step = [1, 3, 10][rng.random_range(0..3)];
        let model = CostModel {
            step,
            frontier_step: step,
            ..CostModel::default()
        };
        let free: Vec<usize> = (0..dims.len())
            .filter(|&i| map.is_passable_index(i))
            .collect();
        if free.is_empty() {
            return;
        }
        let guides = [
            FrontierGuide::new(&map, model.step),
            FrontierGuide::new(&old, model.step),
            FrontierGuide::new(&LocalMap::new(dims), model.step),
        ];
        for _ in 0..4 {
            let source = dims.cell(free[rng.random_range(0..free.len())]);
            let avoid: Vec<Cell> = (0..rng.random_range(0..4))
                .map(|_| dims.cell(rng.random_range(0..dims.len())))
                .filter(|&c| c != source)
                .collect();
            let mut plain = DistanceField::new(dims);
            let want = plain.compute_nearest_frontier(&map, model, source, &avoid);
            let mut full = DistanceField::new(dims);
            full.compute(&map, model, source, &avoid);
            for guide in &guides {
                assert!(guide.guides_from(&map, model.step, 0).is_ok());
                let mut f = DistanceField::new(dims);
                let got =
                    f.compute_nearest_frontier_guided(&map, model.step, source, &avoid, guide);
                assert_eq!(got, want, "seed {seed}");
                let level = want.map_or(UNREACHABLE - 1, |(_, d)| d);
                for i in 0..dims.len() {
                    let c = dims.cell(i);
                    if f.cost(c) == UNREACHABLE {
                        continue;
                    }
                    assert_eq!(f.cost(c), full.cost(c), "seed {seed}: cost at {c:?}");
                    assert!(f.cost(c) <= level, "seed {seed}");
                    assert_eq!(
                        f.path_to(&map, model, c),
                        full.path_to(&map, model, c),
                        "seed {seed}"
                    );
                }
                if let Some((t, _)) = want {
                    assert_eq!(f.path_to(&map, model, t), plain.path_to(&map, model, t));
                }
            }
            // Cut, then carried on: the search never cut.
            let mut cut = DistanceField::new(dims);
            let limit = rng.random_range(0..20) * model.step;
            let mut got = cut.nearest_frontier_within(&map, model.step, source, &avoid, limit);
            if got.is_none() && cut.is_paused() {
                got = cut.resume_nearest_frontier(&map, model.step, &avoid);
            }
            assert_eq!(got, want, "seed {seed}");
            let level = want.map_or(UNREACHABLE - 1, |(_, d)| d);
            for i in 0..dims.len() {
                let c = dims.cell(i);
                if plain.cost(c) <= level || cut.cost(c) <= level {
                    assert_eq!(cut.cost(c), plain.cost(c), "seed {seed}");
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        #[test]
        fn guided_nearest_searches_answer_as_the_plain_one(seed: u64) {
            check(seed);
        }
    }

    #[test]
    fn a_guide_of_knowledge_the_map_lacks_is_refused() {
        let dims = Dims::new(8, 2);
        let mut a = LocalMap::new(dims);
        let b = LocalMap::new(dims);
        a.observe(Cell::new(7, 1), CellState::Free);
        let g = FrontierGuide::new(&a, 1);
        assert_eq!(g.guides_from(&b, 1, 0), Err(0));
        assert!(g.guides_from(&a, 1, 0).is_ok());
        assert!(g.guides_from(&a, 2, 0).is_err(), "another step price");
    }
}
