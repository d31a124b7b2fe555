//! Path costs over a robot's own map: distance fields (wavefronts), A* for a
//! single path, the naive per-pair reference, and the cost oracle that
//! strategies query.
//!
//! Owns search buffers, reused across calls so that the hot loop allocates
//! nothing per cell. Reads a [`LocalMap`] only; never the true world.
//!
//! | file | owns |
//! |---|---|
//! | `mod.rs` | [`Cost`], the step prices of a [`CostModel`], [`condense`] (paths into legs) |
//! | `field/` | [`DistanceField`]: whole, cut and resumed, and nearest-level wavefronts; the nearest search guided by a frontier guide (`guided.rs`); the search to a robot's k-th target (`counted.rs`) |
//! | `astar.rs` | [`AStar`] for one path |
//! | `naive.rs` | the per-pair reference [`naive_cost_matrix`] and [`field_cost_matrix`] |
//! | `oracle/` | [`CostOracle`], the cached interface strategies query; its far nearest searches and the guides made for them (`guides.rs`) |
//! | `guide.rs` | frontier guides: each cell's cost to the nearest frontier of a map, a lower bound for any map that has learnt more |
//! | `keep.rs` | the nearest frontier kept from one step's search to the next while nothing that changed can matter |
//! | `pool.rs` | [`FieldPool`], the field buffers and frontier guides the oracles of one run share |
//! | `shared.rs` | search answers the oracles of one run share, each kept with a copy of the knowledge it holds for |
//! | `rank/` | [`Ranks`]: MinPos positions by one wavefront carrying robot labels (`mod.rs`), greedy by the same labels with each robot's wave guided toward the candidates (`greedy.rs`) |
//! | `octile.rs` | exact 8-connected costs `a + b√2`, the Moving AI reference |
//!
//! Why fields: a decision needs the cost from every robot to every frontier.
//! One wavefront per robot gives a robot's cost to all cells in one pass,
//! where the study's algorithm 5 pays one A* per (robot, frontier) pair.
//! [`naive_cost_matrix`] keeps that method as the reference the tests and the
//! `costs` benchmark compare against.

mod astar;
mod field;
mod guide;
mod keep;
mod naive;
pub mod octile;
mod oracle;
mod pool;
mod rank;
mod shared;

pub use astar::AStar;
pub use field::DistanceField;
pub use naive::{field_cost_matrix, naive_cost_matrix};
pub use oracle::CostOracle;
pub use pool::FieldPool;
pub use rank::{Rank, Ranks};

/// The straight legs a path is condensed into are the body's vocabulary;
/// re-exported here for the planners that produce them.
pub use crate::body::Leg;
use crate::geom::{Cell, Heading, Movement};
use crate::map::LocalMap;
use serde::{Deserialize, Serialize};

/// A cost in integer units; [`UNREACHABLE`] when there is no path.
pub type Cost = u32;
/// The cost of a cell no path reaches.
pub const UNREACHABLE: Cost = Cost::MAX;
const AVOIDED: Cost = Cost::MAX - 1;

/// The price of one 4-connected step, by the cell stepped onto.
///
/// The default is unit steps everywhere, so costs are path lengths in cells.
/// The study (7.3) makes steps over frontier cells cheaper so that paths sweep
/// through them: e.g. `step: 2, frontier_step: 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostModel {
    /// Price of a step onto an ordinary known free cell.
    pub step: Cost,
    /// Price of a step onto a frontier cell (the study's cheaper sweep
    /// through frontiers when lower than `step`).
    pub frontier_step: Cost,
    /// 4- or 8-connected steps; set from the scenario's `movement`. With
    /// 8-connected movement costs are in units of 1/70 of a step (see
    /// [`STRAIGHT_UNITS`]).
    #[serde(skip)]
    pub movement: Movement,
    /// Optimistic planning (`planner: (unknown_cost: Some(k))`): unknown
    /// cells may be crossed at this price per step, as ROS planners'
    /// `allow_unknown`; `None` (the default) plans through known free
    /// cells only. A plan that meets an obstacle is corrected when the
    /// body stops before it.
    #[serde(skip)]
    pub unknown_step: Option<Cost>,
    /// Which of several cheapest paths a path is; set from the scenario's
    /// `planner.path_ties`.
    #[serde(skip)]
    pub ties: PathTies,
}

/// Which of several equally cheap paths a pilot walks (`planner:
/// (path_ties: ...)`). Costs, and so every strategy's choice, are the same
/// either way; only the cells walked between differ, and with them what a
/// robot sees on the way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathTies {
    /// Walking back from the target, the first predecessor in heading
    /// order (north, east, south, west, then the diagonals).
    #[default]
    Headings,
    /// Walking back from the target, the predecessor first in row-major
    /// order (smallest y, then smallest x): the path a Dijkstra search
    /// whose queue orders equal costs by (row, column) gives, as the peer
    /// multiagent-exploration's does.
    RowMajor,
}

impl Default for CostModel {
    fn default() -> Self {
        CostModel {
            step: 1,
            frontier_step: 1,
            movement: Movement::Four,
            unknown_step: None,
            ties: PathTies::Headings,
        }
    }
}

/// With 8-connected movement, a straight step costs this many units per
/// unit of `step`, a diagonal one [`DIAGONAL_UNITS`]: 99/70 = 1.41429, within
/// 0.003% of √2, so that costs stay integers and a wavefront stays a bucket
/// queue. (`cost::octile` has the exact costs.)
pub const STRAIGHT_UNITS: Cost = 70;
/// See [`STRAIGHT_UNITS`].
pub const DIAGONAL_UNITS: Cost = 99;

impl CostModel {
    #[inline]
    fn weight(&self, map: &LocalMap, c: Cell) -> Cost {
        if let Some(k) = self.unknown_step
            && map.get(c) == crate::map::CellState::Unknown
        {
            k
        } else if self.frontier_step != self.step && map.is_frontier(c) {
            self.frontier_step
        } else {
            self.step
        }
    }

    fn min_weight(&self) -> Cost {
        self.step
            .min(self.frontier_step)
            .min(self.unknown_step.unwrap_or(Cost::MAX))
    }

    /// Every step 4-connected and of one price, over known free cells
    /// only: the searches specialised for it apply.
    #[inline]
    pub(crate) fn uniform4(&self) -> bool {
        self.movement == Movement::Four
            && self.step == self.frontier_step
            && self.unknown_step.is_none()
    }

    /// May a plan cross cell `i`? Known free, or with optimistic planning
    /// anything not known to be an obstacle.
    #[inline]
    fn passable(&self, map: &LocalMap, i: usize) -> bool {
        match self.unknown_step {
            None => map.is_passable_index(i),
            Some(_) => matches!(
                map.get_index(i),
                crate::map::CellState::Free | crate::map::CellState::Unknown
            ),
        }
    }

    pub(crate) fn max_step(&self) -> Cost {
        let w = self
            .step
            .max(self.frontier_step)
            .max(self.unknown_step.unwrap_or(0));
        if self.movement == Movement::Eight {
            w * DIAGONAL_UNITS
        } else {
            w
        }
    }

    /// The cost of stepping from `from` onto `to` (4- or 8-neighbours).
    #[inline]
    fn step_cost(&self, map: &LocalMap, from: Cell, to: Cell) -> Cost {
        let w = self.weight(map, to);
        match self.movement {
            Movement::Four => w,
            Movement::Eight if from.x != to.x && from.y != to.y => w * DIAGONAL_UNITS,
            Movement::Eight => w * STRAIGHT_UNITS,
        }
    }

    /// The cells one step from `c` that a robot may enter: known free (or
    /// unknown, planning optimistically), and for a diagonal step both cells
    /// beside it too.
    fn steps<'m>(&self, map: &'m LocalMap, c: Cell) -> impl Iterator<Item = Cell> + 'm {
        self.steps_or(map, c, None)
    }

    /// [`steps`](Self::steps), with `also` taken as passable: the cell a
    /// robot stands on is where its paths start even when its map reads it
    /// otherwise (another robot's misreading of it, joined in).
    fn steps_or<'m>(
        &self,
        map: &'m LocalMap,
        c: Cell,
        also: Option<Cell>,
    ) -> impl Iterator<Item = Cell> + 'm {
        let model = *self;
        let dims = map.dims();
        let headings: &'static [Heading] = if self.movement == Movement::Eight {
            &Heading::ALL8
        } else {
            &Heading::ORTHOGONAL
        };
        headings.iter().filter_map(move |&h| {
            let n = c.step(h, dims)?;
            if !model.passable(map, dims.index(n)) && Some(n) != also {
                return None;
            }
            if h.is_diagonal() {
                let a = Cell::new(n.x, c.y);
                let b = Cell::new(c.x, n.y);
                if !model.passable(map, dims.index(a)) || !model.passable(map, dims.index(b)) {
                    return None;
                }
            }
            Some(n)
        })
    }

    /// A lower bound of the cost from `a` to `b` (for A*).
    fn heuristic(&self, a: Cell, b: Cell) -> Cost {
        let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
        let w = self.min_weight();
        match self.movement {
            Movement::Four => (dx + dy) * w,
            Movement::Eight => {
                ((dx.max(dy) - dx.min(dy)) * STRAIGHT_UNITS + dx.min(dy) * DIAGONAL_UNITS) * w
            }
        }
    }
}

/// Condenses a 4-connected path into straight legs (the study's `move n`).
/// Returns `None` if two consecutive cells are not 4-neighbours.
pub fn condense(path: &[Cell]) -> Option<Vec<Leg>> {
    let mut legs: Vec<Leg> = Vec::new();
    for w in path.windows(2) {
        let h = Heading::between(w[0], w[1])?;
        match legs.last_mut() {
            Some(l) if l.heading == h => l.cells += 1,
            _ => legs.push(Leg {
                heading: h,
                cells: 1,
            }),
        }
    }
    Some(legs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Dims;
    use crate::map::CellState;

    fn map_from(rows: &[&str]) -> LocalMap {
        let dims = Dims::new(rows[0].len() as u32, rows.len() as u32);
        let mut m = LocalMap::new(dims);
        for (y, r) in rows.iter().enumerate() {
            for (x, ch) in r.chars().enumerate() {
                let s = match ch {
                    '.' => CellState::Free,
                    '#' => CellState::Obstacle,
                    _ => continue,
                };
                m.observe(Cell::new(x as u32, y as u32), s);
            }
        }
        m
    }

    #[test]
    fn field_goes_around_walls() {
        let m = map_from(&[".#...", ".#.#.", "...#."]);
        let mut f = DistanceField::new(m.dims());
        f.compute(&m, CostModel::default(), Cell::new(0, 0), &[]);
        assert_eq!(f.cost(Cell::new(4, 0)), 8);
        assert_eq!(f.cost(Cell::new(1, 0)), UNREACHABLE);
        let p = f
            .path_to(&m, CostModel::default(), Cell::new(4, 2))
            .unwrap();
        assert_eq!(p.len(), 11);
        assert_eq!(
            condense(&p).unwrap(),
            vec![
                Leg {
                    heading: Heading::S,
                    cells: 2
                },
                Leg {
                    heading: Heading::E,
                    cells: 2
                },
                Leg {
                    heading: Heading::N,
                    cells: 2
                },
                Leg {
                    heading: Heading::E,
                    cells: 2
                },
                Leg {
                    heading: Heading::S,
                    cells: 2
                },
            ]
        );
    }

    #[test]
    fn avoided_cells_are_not_entered() {
        let m = map_from(&["....."]);
        let mut f = DistanceField::new(m.dims());
        f.compute(
            &m,
            CostModel::default(),
            Cell::new(0, 0),
            &[Cell::new(2, 0)],
        );
        assert_eq!(f.cost(Cell::new(1, 0)), 1);
        assert_eq!(f.cost(Cell::new(2, 0)), UNREACHABLE);
        assert_eq!(f.cost(Cell::new(4, 0)), UNREACHABLE);
    }

    #[test]
    fn frontier_discount_matches_astar() {
        let m = map_from(&["....?", ".##.?", "....?"]);
        let model = CostModel {
            step: 3,
            frontier_step: 1,
            ..CostModel::default()
        };
        let robots = [Cell::new(0, 0), Cell::new(0, 2)];
        let fr = m.frontier_cells();
        assert_eq!(
            field_cost_matrix(&m, model, &robots, &fr),
            naive_cost_matrix(&m, model, &robots, &fr)
        );
        let mut a = AStar::new(m.dims());
        let (c, p) = a.path(&m, model, Cell::new(0, 0), Cell::new(3, 2)).unwrap();
        assert_eq!(c, 3 + 3 + 1 + 1 + 1);
        assert_eq!(p.len(), 6);
    }
}
