//! A* for one path over a robot's map, buffers reused across calls (a
//! generation stamp spares clearing them). Owns the search buffers; it may
//! not read the true world.

use super::{Cost, CostModel};
use crate::geom::{Cell, Dims};
use crate::map::LocalMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
    /// A search for maps of `dims`, its buffers allocated once.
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
