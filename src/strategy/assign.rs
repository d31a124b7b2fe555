//! Assignment cores: pure functions from a robots × targets cost matrix
//! (rows robots, columns targets, [`UNREACHABLE`] where there is no path)
//! to one target column per robot. The strategies call them with the
//! matrix a robot computed over its own map; the tests call them with the
//! study's worked example (section 6.1).
//!
//! Every tie is broken by the lowest row, then the lowest column, so the
//! results are deterministic.

use crate::cost::{Cost, UNREACHABLE};
use nalgebra::DMatrix;

/// One target column per robot row, or `None`.
pub type Assignment = Vec<Option<usize>>;

/// Sum of the assigned costs (unassigned robots count nothing).
pub fn total_cost(c: &DMatrix<Cost>, a: &Assignment) -> u64 {
    a.iter()
        .enumerate()
        .filter_map(|(i, j)| j.map(|j| c[(i, j)] as u64))
        .sum()
}

/// Each robot its cheapest target, ignoring the others.
pub fn nearest(c: &DMatrix<Cost>) -> Assignment {
    (0..c.nrows()).map(|i| nearest_row(c, i)).collect()
}

/// Robot `i`'s cheapest reachable target.
pub fn nearest_row(c: &DMatrix<Cost>, i: usize) -> Option<usize> {
    (0..c.ncols())
        .filter(|&j| c[(i, j)] != UNREACHABLE)
        .min_by_key(|&j| (c[(i, j)], j))
}

/// The study's per-frontier scan (6.1): take the targets in order and give
/// each to its cheapest robot if that robot is still free.
pub fn frontier_scan(c: &DMatrix<Cost>) -> Assignment {
    let mut a = vec![None; c.nrows()];
    for j in 0..c.ncols() {
        let best = (0..c.nrows())
            .filter(|&i| c[(i, j)] != UNREACHABLE)
            .min_by_key(|&i| (c[(i, j)], i));
        if let Some(i) = best
            && a[i].is_none()
        {
            a[i] = Some(j);
        }
    }
    a
}

/// Greedy (6.4): repeatedly the cheapest (robot, target) pair among free
/// robots and unused targets; when targets run out before robots, start
/// again from the full set. Stops early once robot `stop_at` is assigned, if
/// given.
pub fn greedy_until(c: &DMatrix<Cost>, stop_at: Option<usize>) -> Assignment {
    let (n, m) = (c.nrows(), c.ncols());
    let mut a = vec![None; n];
    // Pairs sorted once by (cost, robot, target); a pass takes the ones
    // whose robot and target are both still free.
    let mut pairs: Vec<(Cost, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in 0..m {
            if c[(i, j)] != UNREACHABLE {
                pairs.push((c[(i, j)], i, j));
            }
        }
    }
    pairs.sort_unstable();
    let mut used = vec![false; m];
    let mut left_in_round = m;
    loop {
        let mut progress = false;
        for &(_, i, j) in &pairs {
            if a[i].is_some() || used[j] {
                continue;
            }
            a[i] = Some(j);
            used[j] = true;
            left_in_round -= 1;
            progress = true;
            if stop_at == Some(i) {
                return a;
            }
            if left_in_round == 0 {
                break;
            }
        }
        let waiting = (0..n).any(|i| a[i].is_none() && (0..m).any(|j| c[(i, j)] != UNREACHABLE));
        if !waiting || !progress {
            return a;
        }
        used.fill(false);
        left_in_round = m;
    }
}

/// Greedy over the whole team.
/// How the first pass of [`greedy_until`] ends for robot `me` over the
/// pairs present in `c`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FirstPass {
    /// `me` got this target in the first pass.
    Assigned(usize),
    /// Every target was taken before `me` got one (the full algorithm
    /// starts a second round).
    RoundEnded,
    /// The pairs ran out first: with more pairs, `me` may still be served.
    NeedMore,
}

/// The first pass of [`greedy_until`] stopped at `me`. Over a matrix
/// holding only the pairs up to some cost (the cheapest ones, all of them),
/// `Assigned` is exactly what `greedy_until` over the whole matrix returns
/// for `me`, since it takes pairs cheapest first and stops there.
pub fn greedy_first_pass(c: &DMatrix<Cost>, me: usize) -> FirstPass {
    let (n, m) = (c.nrows(), c.ncols());
    let mut pairs: Vec<(Cost, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in 0..m {
            if c[(i, j)] != UNREACHABLE {
                pairs.push((c[(i, j)], i, j));
            }
        }
    }
    pairs.sort_unstable();
    let mut taken = vec![false; n];
    let mut used = vec![false; m];
    let mut left = m;
    for &(_, i, j) in &pairs {
        if taken[i] || used[j] {
            continue;
        }
        if i == me {
            return FirstPass::Assigned(j);
        }
        taken[i] = true;
        used[j] = true;
        left -= 1;
        if left == 0 {
            return FirstPass::RoundEnded;
        }
    }
    FirstPass::NeedMore
}

/// The study's greedy (6.4): repeatedly the cheapest remaining (robot,
/// frontier) pair, frontiers reused in rounds when robots outnumber them.
pub fn greedy(c: &DMatrix<Cost>) -> Assignment {
    greedy_until(c, None)
}

/// Unreachable pairs cost this much in the Hungarian method: more than any
/// real path sum, small enough that sums never overflow.
const HUNGARIAN_BIG: i64 = 1 << 40;

/// The optimal min-sum assignment (Kuhn-Munkres, from the `pathfinding`
/// crate). When robots outnumber targets, the targets are repeated so that
/// several robots may share one, as greedy does. Robots left with only
/// unreachable targets get `None`.
pub fn hungarian(c: &DMatrix<Cost>) -> Assignment {
    let (n, m) = (c.nrows(), c.ncols());
    if n == 0 || m == 0 {
        return vec![None; n];
    }
    // kuhn_munkres_min wants rows <= columns; repeating the targets is the
    // padding that keeps every robot assignable.
    let copies = n.div_ceil(m);
    let cols = m * copies;
    let w = pathfinding::matrix::Matrix::from_fn(n, cols, |(i, k)| {
        let v = c[(i, k % m)];
        if v == UNREACHABLE {
            HUNGARIAN_BIG
        } else {
            v as i64
        }
    });
    let (_, cols_of) = pathfinding::kuhn_munkres::kuhn_munkres_min(&w);
    cols_of
        .into_iter()
        .enumerate()
        .map(|(i, k)| (c[(i, k % m)] != UNREACHABLE).then_some(k % m))
        .collect()
}

/// Robot `i`'s position for target `j` (MinPos, 6.7): how many robots are
/// strictly cheaper than it there.
pub fn position(c: &DMatrix<Cost>, i: usize, j: usize) -> usize {
    let own = c[(i, j)];
    (0..c.nrows())
        .filter(|&k| k != i && c[(k, j)] < own)
        .count()
}

/// MinPos for robot `i`: the reachable target with the smallest position,
/// ties to the smallest own cost, then the lowest column.
pub fn minpos_row(c: &DMatrix<Cost>, i: usize) -> Option<usize> {
    (0..c.ncols())
        .filter(|&j| c[(i, j)] != UNREACHABLE)
        .min_by_key(|&j| (position(c, i, j), c[(i, j)], j))
}

/// The optimal min-sum assignment from each robot's cheapest targets
/// alone: `c` holds, in row `i`, robot `i`'s costs to its `n` cheapest
/// targets (`n` the number of robots, ties at the `n`-th cost included;
/// all its reachable targets if it has fewer) and [`UNREACHABLE`]
/// elsewhere, as [`CostOracle::cheapest`](crate::cost::CostOracle::cheapest)
/// lists them. `None` when those targets are fewer than the robots (then
/// only the whole matrix will do).
///
/// Why the dearer targets can be left out: in an assignment of distinct
/// targets, a robot holding a target dearer than its `n`-th cheapest
/// leaves at least one of those `n` free (the others hold `n − 1`
/// targets), and moving it there costs strictly less. So every optimal
/// assignment of the whole matrix uses only the pairs in `c`, and an
/// optimum over the columns `c` uses is an optimum of the whole matrix.
/// When several assignments are optimal, which one Kuhn-Munkres returns
/// depends on the columns it is given: ties go to the first optimum it
/// finds over the columns listed, in target order.
pub fn hungarian_restricted(c: &DMatrix<Cost>) -> Option<Assignment> {
    let cols: Vec<usize> = (0..c.ncols())
        .filter(|&j| c.column(j).iter().any(|&v| v != UNREACHABLE))
        .collect();
    if cols.len() < c.nrows() {
        return None;
    }
    let sub = DMatrix::from_fn(c.nrows(), cols.len(), |i, k| c[(i, cols[k])]);
    Some(
        hungarian(&sub)
            .into_iter()
            .map(|a| a.map(|k| cols[k]))
            .collect(),
    )
}

/// MinPos for robot `i` over a matrix cut at `limit` (every entry above it
/// reads [`UNREACHABLE`], the same cut for every robot): `Some(answer)` when
/// the cut settles it, the same as [`minpos_row`] over the whole matrix;
/// `None` when a frontier beyond the cut could still do better.
///
/// A frontier within the cut for `i` has its exact position (a robot
/// strictly cheaper than `i` there is within the cut too). One beyond it
/// costs `i` more than any within, and every robot within the cut for it is
/// strictly cheaper than `i`: that count bounds its position from below. If
/// no such bound is below the best position found, the best stands.
pub fn minpos_row_within(c: &DMatrix<Cost>, i: usize) -> Option<Option<usize>> {
    let best = (0..c.ncols())
        .filter(|&j| c[(i, j)] != UNREACHABLE)
        .min_by_key(|&j| (position(c, i, j), c[(i, j)], j))?;
    let p = position(c, i, best);
    let settled = (0..c.ncols())
        .filter(|&j| c[(i, j)] == UNREACHABLE)
        .all(|j| {
            (0..c.nrows())
                .filter(|&k| k != i && c[(k, j)] != UNREACHABLE)
                .count()
                >= p
        });
    settled.then_some(Some(best))
}

/// MinPos for every robot.
pub fn minpos(c: &DMatrix<Cost>) -> Assignment {
    (0..c.nrows()).map(|i| minpos_row(c, i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The study's worked example (6.1): 3 robots, 4 frontiers.
    fn study() -> DMatrix<Cost> {
        DMatrix::from_row_slice(3, 4, &[20, 20, 15, 19, 25, 15, 10, 16, 24, 19, 11, 15])
    }

    #[test]
    fn the_per_frontier_scan_costs_50() {
        let a = frontier_scan(&study());
        assert_eq!(a, vec![Some(0), Some(1), Some(3)]);
        assert_eq!(total_cost(&study(), &a), 50);
    }

    #[test]
    fn greedy_costs_45() {
        let a = greedy(&study());
        assert_eq!(a, vec![Some(0), Some(2), Some(3)]);
        assert_eq!(total_cost(&study(), &a), 45);
    }

    #[test]
    fn hungarian_finds_the_optimum_45() {
        let a = hungarian(&study());
        assert_eq!(total_cost(&study(), &a), 45);
        // No assignment of distinct frontiers does better.
        let c = study();
        let mut best = u64::MAX;
        for x in 0..4 {
            for y in 0..4 {
                for z in 0..4 {
                    if x != y && y != z && x != z {
                        best = best.min(total_cost(&c, &vec![Some(x), Some(y), Some(z)]));
                    }
                }
            }
        }
        assert_eq!(best, 45);
    }

    #[test]
    fn minpos_assigns_r1_f1_r2_f3_r3_f4() {
        assert_eq!(minpos(&study()), vec![Some(0), Some(2), Some(3)]);
    }

    #[test]
    fn nearest_sends_everyone_to_f3() {
        assert_eq!(nearest(&study()), vec![Some(2), Some(2), Some(2)]);
    }

    #[test]
    fn more_robots_than_targets_reuse_them() {
        let c = DMatrix::from_row_slice(3, 1, &[5, 1, 9]);
        assert_eq!(greedy(&c), vec![Some(0), Some(0), Some(0)]);
        assert_eq!(hungarian(&c), vec![Some(0), Some(0), Some(0)]);
        let c = DMatrix::from_row_slice(3, 2, &[1, 9, 2, 3, 4, 8]);
        // Round 1: r0-t0 (1), r1-t1 (3); round 2: r2-t0 (4).
        assert_eq!(greedy(&c), vec![Some(0), Some(1), Some(0)]);
    }

    #[test]
    fn unreachable_targets_are_never_assigned() {
        let u = UNREACHABLE;
        let c = DMatrix::from_row_slice(2, 2, &[u, u, 3, u]);
        assert_eq!(nearest(&c), vec![None, Some(0)]);
        assert_eq!(greedy(&c), vec![None, Some(0)]);
        assert_eq!(hungarian(&c), vec![None, Some(0)]);
        assert_eq!(minpos(&c), vec![None, Some(0)]);
    }
}
