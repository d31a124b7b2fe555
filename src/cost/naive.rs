//! The study's per-pair method kept as the reference: one A* per (robot,
//! frontier) pair, and the same matrix from one field per robot, which the
//! tests and the `costs` benchmark compare. Owns no state; strategies may
//! not call it (it is the slow baseline, not a planner).

use super::{AStar, Cost, CostModel, DistanceField, UNREACHABLE};
use crate::geom::Cell;
use crate::map::LocalMap;
use nalgebra::DMatrix;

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
