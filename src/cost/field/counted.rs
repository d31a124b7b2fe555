//! The breadth-first search that stops at the first cost level by which
//! it has reached `k` of a set of target cells: what a robot's `k`
//! cheapest targets need, without the overshoot of a cut deepened by
//! doubling. Owns only the search; which targets and how many are the
//! oracle's.

use super::{Cell, Cost, DistanceField, LocalMap, UNREACHABLE, each_neighbour4};
use crate::geom::FastDiv;

impl DistanceField {
    /// A breadth-first search from `source` (uniform 4-connected steps of
    /// `step`, never entering `avoid`) that stops once the levels it has
    /// completed hold `k` of the cells whose bit is set in `targets` (one
    /// bit a cell): every cell up to the returned cost then has its final
    /// cost (cells beyond read [`UNREACHABLE`] or a cost above it). Returns
    /// that cost, or `None` when the search ran out of cells first (the
    /// field is then complete).
    pub(crate) fn compute_to_kth(
        &mut self,
        map: &LocalMap,
        step: Cost,
        source: Cell,
        avoid: &[Cell],
        targets: &[u64],
        k: usize,
    ) -> Option<Cost> {
        self.start(map, source, 2, 0);
        self.mark_avoided(avoid);
        let (width, height) = (map.dims().width as usize, map.dims().height as usize);
        let div = FastDiv::new(width as u64);
        // The touched list is the queue, level after level (as in `bfs4`).
        let first = std::mem::take(&mut self.buckets[0]);
        let mut lo = self.touched.len();
        self.touched.extend_from_slice(&first);
        let mut hi = self.touched.len();
        self.buckets[0] = first;
        self.buckets[0].clear();
        let (mut d, mut reached) = (0, 0usize);
        let is_target = |i: usize| targets[i / 64] >> (i % 64) & 1 != 0;
        let r = loop {
            if lo == hi {
                break None;
            }
            reached += self.touched[lo..hi]
                .iter()
                .filter(|&&i| is_target(i as usize))
                .count();
            if reached >= k {
                break Some(d);
            }
            let nd = d + step;
            for q in lo..hi {
                let i = self.touched[q] as usize;
                let y = div.div(i as u64) as usize;
                let x = i - y * width;
                each_neighbour4(i, x, y, width, height, |j| {
                    if self.dist[j] == UNREACHABLE && map.is_passable_index(j) {
                        self.dist[j] = nd;
                        self.touched.push(j as u32);
                    }
                });
            }
            (lo, hi) = (hi, self.touched.len());
            d = nd;
        };
        self.exhausted = r.is_none();
        self.clear_avoided(avoid);
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::{CostModel, CostOracle};
    use crate::geom::Dims;
    use crate::map::CellState;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// On random maps, targets and counts: the search stops at the first
    /// level by which `k` targets are reached, with the full field's costs
    /// up to it; and an oracle's `k` cheapest targets are the full field's
    /// (ties at the `k`-th cost included), whether its targets are listed
    /// once or not.
    fn check(seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dims = Dims::new(rng.random_range(2..30), rng.random_range(2..20));
        let mut map = LocalMap::new(dims);
        for i in 0..dims.len() {
            if rng.random_bool(0.8) {
                let s = if rng.random_bool(0.75) {
                    CellState::Free
                } else {
                    CellState::Obstacle
                };
                map.observe(dims.cell(i), s);
            }
        }
        let step = [1, 4][rng.random_range(0..2)];
        let model = CostModel {
            step,
            frontier_step: step,
            ..CostModel::default()
        };
        let source = dims.cell(rng.random_range(0..dims.len()));
        let avoid: Vec<Cell> = (0..rng.random_range(0..3))
            .map(|_| dims.cell(rng.random_range(0..dims.len())))
            .collect();
        let mut targets: Vec<Cell> = (0..rng.random_range(0..25))
            .map(|_| dims.cell(rng.random_range(0..dims.len())))
            .collect();
        if rng.random_bool(0.7) {
            targets.sort();
            targets.dedup();
        }
        let k = rng.random_range(0..targets.len() + 3);
        let mut full = DistanceField::new(dims);
        full.compute(&map, model, source, &avoid);
        let mut bits = vec![0u64; dims.len().div_ceil(64)];
        let mut distinct = targets.clone();
        distinct.sort();
        distinct.dedup();
        for &t in &distinct {
            let i = dims.index(t);
            bits[i / 64] |= 1 << (i % 64);
        }
        let mut f = DistanceField::new(dims);
        let level = f.compute_to_kth(&map, step, source, &avoid, &bits, k);
        let reached = |d: Cost| distinct.iter().filter(|&&t| full.cost(t) <= d).count();
        match level {
            Some(d) => {
                assert!(reached(d) >= k, "seed {seed}");
                assert!(
                    d == 0 || reached(d - step) < k,
                    "seed {seed}: not the first level"
                );
                for i in 0..dims.len() {
                    let c = dims.cell(i);
                    if full.cost(c) <= d || f.cost(c) <= d {
                        assert_eq!(f.cost(c), full.cost(c), "seed {seed}");
                    }
                }
            }
            None => {
                assert!(reached(UNREACHABLE - 1) < k, "seed {seed}");
                for i in 0..dims.len() {
                    assert_eq!(f.cost(dims.cell(i)), full.cost(dims.cell(i)), "seed {seed}");
                }
            }
        }
        let mut oracle = CostOracle::new(model);
        oracle.set_avoid(avoid);
        let got = oracle.cheapest(&map, source, &targets, k);
        let mut costs: Vec<Cost> = targets
            .iter()
            .map(|&t| full.cost(t))
            .filter(|&c| c != UNREACHABLE)
            .collect();
        costs.sort();
        if k > 0 {
            let bound = if costs.len() >= k {
                costs[k - 1]
            } else {
                UNREACHABLE - 1
            };
            let want: Vec<(usize, Cost)> = targets
                .iter()
                .enumerate()
                .map(|(j, &t)| (j, full.cost(t)))
                .filter(|&(_, c)| c <= bound)
                .collect();
            assert_eq!(got, want, "seed {seed}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        #[test]
        fn a_search_to_the_kth_target_stops_where_it_has_them(seed: u64) {
            check(seed);
        }
    }
}
