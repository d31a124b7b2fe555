//! 8-connected path costs: diagonal steps cost √2, and a diagonal step
//! needs both orthogonal neighbours free (no corner cutting), as in the
//! Moving AI benchmarks.
//!
//! Costs are kept exact as `straight + diagonal·√2` with integer counts and
//! compared exactly, so searches are deterministic and agree with the
//! benchmark's optimal lengths to rounding of the final conversion only.

use crate::geom::{Cell, Dims};
use crate::map::LocalMap;
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// An exact octile cost: `straight + diagonal · √2`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Octile {
    /// Straight steps.
    pub straight: u32,
    /// Diagonal steps.
    pub diagonal: u32,
}

impl Octile {
    /// No step.
    pub const ZERO: Octile = Octile {
        straight: 0,
        diagonal: 0,
    };
    const STRAIGHT: Octile = Octile {
        straight: 1,
        diagonal: 0,
    };
    const DIAGONAL: Octile = Octile {
        straight: 0,
        diagonal: 1,
    };

    /// The cost as a number.
    pub fn value(self) -> f64 {
        self.straight as f64 + self.diagonal as f64 * std::f64::consts::SQRT_2
    }

    fn add(self, o: Octile) -> Octile {
        Octile {
            straight: self.straight + o.straight,
            diagonal: self.diagonal + o.diagonal,
        }
    }

    /// The octile distance between two cells on an empty grid (the A*
    /// heuristic: admissible and consistent).
    pub fn distance(a: Cell, b: Cell) -> Octile {
        let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
        Octile {
            straight: dx.max(dy) - dx.min(dy),
            diagonal: dx.min(dy),
        }
    }
}

impl Ord for Octile {
    /// Exact comparison of `a1 + b1·√2` with `a2 + b2·√2`: the sign of
    /// `(a1 − a2) − (b2 − b1)·√2`, decided on integers by squaring.
    fn cmp(&self, o: &Self) -> Ordering {
        let da = self.straight as i128 - o.straight as i128;
        let db = o.diagonal as i128 - self.diagonal as i128;
        // Compare da with db·√2.
        match (da.signum(), db.signum()) {
            (0, 0) => Ordering::Equal,
            (x, y) if x >= 0 && y <= 0 => Ordering::Greater,
            (x, y) if x <= 0 && y >= 0 => Ordering::Less,
            (1, 1) => (da * da).cmp(&(2 * db * db)),
            _ => (2 * db * db).cmp(&(da * da)),
        }
    }
}

impl PartialOrd for Octile {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The 8 moves, orthogonal first (N, E, S, W), then diagonal; with the
/// orthogonal moves a diagonal one needs free.
const MOVES: [(i32, i32); 8] = [
    (0, -1),
    (1, 0),
    (0, 1),
    (-1, 0),
    (1, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
];

fn neighbours8(map: &LocalMap, c: Cell) -> impl Iterator<Item = (Cell, Octile)> + '_ {
    let dims = map.dims();
    let free = move |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < dims.width as i64
            && y < dims.height as i64
            && map.is_passable_index(dims.index(Cell::new(x as u32, y as u32)))
    };
    MOVES.iter().filter_map(move |&(dx, dy)| {
        let (x, y) = (c.x as i64 + dx as i64, c.y as i64 + dy as i64);
        if !free(x, y) {
            return None;
        }
        if dx != 0 && dy != 0 {
            // No corner cutting: both cells beside the diagonal are free.
            if !free(c.x as i64 + dx as i64, c.y as i64)
                || !free(c.x as i64, c.y as i64 + dy as i64)
            {
                return None;
            }
            Some((Cell::new(x as u32, y as u32), Octile::DIAGONAL))
        } else {
            Some((Cell::new(x as u32, y as u32), Octile::STRAIGHT))
        }
    })
}

/// One source's octile cost to every cell (Dijkstra with exact keys),
/// through known free cells.
#[derive(Clone, Debug)]
pub struct OctileField {
    dims: Dims,
    dist: Vec<Option<Octile>>,
    heap: BinaryHeap<Reverse<(Octile, u32)>>,
}

impl OctileField {
    /// A field for maps of `dims`.
    pub fn new(dims: Dims) -> Self {
        OctileField {
            dims,
            dist: vec![None; dims.len()],
            heap: BinaryHeap::new(),
        }
    }

    /// The exact octile cost from `source` to every cell `map` knows free.
    pub fn compute(&mut self, map: &LocalMap, source: Cell) {
        if map.dims() != self.dims {
            *self = OctileField::new(map.dims());
        }
        self.dist.fill(None);
        self.heap.clear();
        let s = self.dims.index(source);
        self.dist[s] = Some(Octile::ZERO);
        self.heap.push(Reverse((Octile::ZERO, s as u32)));
        while let Some(Reverse((d, i))) = self.heap.pop() {
            if self.dist[i as usize] != Some(d) {
                continue;
            }
            let c = self.dims.cell(i as usize);
            for (n, w) in neighbours8(map, c) {
                let j = self.dims.index(n);
                let nd = d.add(w);
                if self.dist[j].is_none_or(|old| nd < old) {
                    self.dist[j] = Some(nd);
                    self.heap.push(Reverse((nd, j as u32)));
                }
            }
        }
    }

    /// Cost to `c`, `None` if unreachable.
    pub fn cost(&self, c: Cell) -> Option<Octile> {
        self.dist[self.dims.index(c)]
    }
}

/// The octile cost of the cheapest path from `from` to `to` by A* with the
/// octile-distance heuristic, `None` if there is none.
pub fn astar(map: &LocalMap, from: Cell, to: Cell) -> Option<Octile> {
    let dims = map.dims();
    let mut g: Vec<Option<Octile>> = vec![None; dims.len()];
    let mut heap = BinaryHeap::new();
    let s = dims.index(from);
    g[s] = Some(Octile::ZERO);
    heap.push(Reverse((
        Octile::distance(from, to),
        Octile::ZERO,
        s as u32,
    )));
    while let Some(Reverse((_, d, i))) = heap.pop() {
        if g[i as usize] != Some(d) {
            continue;
        }
        let c = dims.cell(i as usize);
        if c == to {
            return Some(d);
        }
        for (n, w) in neighbours8(map, c) {
            let j = dims.index(n);
            let nd = d.add(w);
            if g[j].is_none_or(|old| nd < old) {
                g[j] = Some(nd);
                heap.push(Reverse((nd.add(Octile::distance(n, to)), nd, j as u32)));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_order_of_octile_costs() {
        let o = |a, b| Octile {
            straight: a,
            diagonal: b,
        };
        assert!(o(3, 0) > o(0, 2)); // 3 > 2.828
        assert!(o(0, 3) > o(4, 0)); // 4.243 > 4
        assert!(o(1, 1) < o(0, 2)); // 2.414 < 2.828
        assert_eq!(o(2, 1).cmp(&o(2, 1)), Ordering::Equal);
        assert!(o(7, 0) < o(0, 5)); // 7 < 7.071
        assert!(o(0, 5) < o(8, 0));
    }
}
