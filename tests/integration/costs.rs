//! Distance fields give exactly the costs of one A* per (robot, frontier)
//! pair, on random maps; the bounded nearest search and the cost-limited
//! matrices (and greedy and MinPos over them) agree with full fields;
//! oracles sharing a pool answer as each would alone; line of sight is
//! symmetric.

use essaim::cost::{
    AStar, CostModel, CostOracle, DistanceField, FieldPool, PathTies, UNREACHABLE,
    field_cost_matrix, naive_cost_matrix,
};
use essaim::geom::{Cell, Dims, Movement, line_of_sight};
use essaim::map::{CellState, LocalMap};
use proptest::prelude::*;

use crate::common::known_map;

fn model() -> impl Strategy<Value = CostModel> {
    prop_oneof![
        Just(CostModel::default()),
        Just(CostModel {
            step: 2,
            frontier_step: 1,
            ..CostModel::default()
        }),
        Just(CostModel {
            step: 3,
            frontier_step: 5,
            ..CostModel::default()
        }),
        // Uniform steps of 3: the specialised uniform loop with a weight
        // other than one.
        Just(CostModel {
            step: 3,
            frontier_step: 3,
            ..CostModel::default()
        }),
        // Optimistic planning: unknown cells crossed at the step's price
        // (the peer's "unknown is free"), or dearer.
        Just(CostModel {
            unknown_step: Some(1),
            ..CostModel::default()
        }),
        Just(CostModel {
            step: 2,
            frontier_step: 1,
            unknown_step: Some(4),
            ..CostModel::default()
        })
    ]
}

/// A map known but for a few scattered cells: frontiers far apart, so that
/// searches for the nearest few go deeper than their first cut.
fn sparse_frontiers(w: u32, h: u32) -> impl Strategy<Value = LocalMap> {
    prop::collection::vec(0u16..1000, (w * h) as usize).prop_map(move |v| {
        let dims = Dims::new(w, h);
        let mut m = LocalMap::new(dims);
        for (i, k) in v.into_iter().enumerate() {
            match k {
                0..750 => m.observe(dims.cell(i), CellState::Free),
                750..995 => m.observe(dims.cell(i), CellState::Obstacle),
                _ => continue,
            };
        }
        m
    })
}

fn free_cells(m: &LocalMap) -> Vec<Cell> {
    let d = m.dims();
    (0..d.len())
        .map(|i| d.cell(i))
        .filter(|&c| m.get(c) == CellState::Free)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fields_equal_naive_astar(m in known_map(14, 11), model in model(), picks in prop::collection::vec(any::<prop::sample::Index>(), 1..5)) {
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let robots: Vec<Cell> = picks.iter().map(|p| free[p.index(free.len())]).collect();
        let frontiers = m.frontier_cells();
        prop_assert_eq!(field_cost_matrix(&m, model, &robots, &frontiers), naive_cost_matrix(&m, model, &robots, &frontiers));
    }

    #[test]
    fn field_paths_cost_what_the_field_says(m in known_map(12, 12), model in model(), pick in any::<prop::sample::Index>()) {
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let src = free[pick.index(free.len())];
        let mut f = DistanceField::new(m.dims());
        f.compute(&m, model, src, &[]);
        let mut a = AStar::new(m.dims());
        for &t in &free {
            match f.path_to(&m, model, t) {
                None => prop_assert_eq!(f.cost(t), UNREACHABLE),
                Some(p) => {
                    prop_assert_eq!(p[0], src);
                    prop_assert_eq!(*p.last().unwrap(), t);
                    let price = |c: Cell| match model.unknown_step {
                        Some(k) if m.get(c) == CellState::Unknown => k,
                        _ if model.step != model.frontier_step && m.is_frontier(c) => model.frontier_step,
                        _ => model.step,
                    };
                    let cost: u32 = p[1..].iter().map(|&c| price(c)).sum();
                    prop_assert_eq!(cost, f.cost(t));
                    prop_assert_eq!(a.cost(&m, model, src, t), Some(cost));
                }
            }
        }
    }

    #[test]
    fn row_major_ties_walk_the_path_of_a_dijkstra_queue_ordered_by_row_and_column(
        m in known_map(13, 11),
        unknown_free in any::<bool>(),
        pick in any::<prop::sample::Index>(),
    ) {
        // The reference is written as the peer writes its planner: a heap
        // of (cost, (row, column)), a parent set on a strict improvement,
        // the path read back from the target through the parents.
        let model = CostModel {
            unknown_step: unknown_free.then_some(1),
            ties: PathTies::RowMajor,
            ..CostModel::default()
        };
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let src = free[pick.index(free.len())];
        let d = m.dims();
        let passable = |y: i64, x: i64| {
            x >= 0 && y >= 0 && (x as u32) < d.width && (y as u32) < d.height && match m.get(Cell::new(x as u32, y as u32)) {
                CellState::Free => true,
                CellState::Unknown => unknown_free,
                _ => false,
            }
        };
        let mut dist = std::collections::BTreeMap::new();
        let mut parent = std::collections::BTreeMap::new();
        let mut heap = std::collections::BinaryHeap::new();
        let s = (src.y as i64, src.x as i64);
        dist.insert(s, 0u32);
        heap.push(std::cmp::Reverse((0u32, s)));
        while let Some(std::cmp::Reverse((c, (y, x)))) = heap.pop() {
            for (dy, dx) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                let n = (y + dy, x + dx);
                if passable(n.0, n.1) && dist.get(&n).is_none_or(|&old| c + 1 < old) {
                    dist.insert(n, c + 1);
                    parent.insert(n, (y, x));
                    heap.push(std::cmp::Reverse((c + 1, n)));
                }
            }
        }
        let mut f = DistanceField::new(d);
        f.compute(&m, model, src, &[]);
        for &t in &free {
            let mut want = vec![(t.y as i64, t.x as i64)];
            while let Some(&p) = parent.get(want.last().unwrap()) {
                want.push(p);
            }
            want.reverse();
            let got: Option<Vec<(i64, i64)>> = f
                .path_to(&m, model, t)
                .map(|p| p.iter().map(|c| (c.y as i64, c.x as i64)).collect());
            if dist.contains_key(&(t.y as i64, t.x as i64)) {
                prop_assert_eq!(got, Some(want), "to {:?}", t);
            } else {
                prop_assert_eq!(got, None);
            }
        }
    }

    #[test]
    fn a_search_toward_a_target_walks_the_full_fields_path(
        m in known_map(15, 12),
        model in model(),
        eight in any::<bool>(),
        pick in any::<prop::sample::Index>(),
        avoid in prop::collection::vec((0u32..15, 0u32..12), 0..4),
    ) {
        // The path a robot computes for a peer that asked it to make way:
        // the same cells, in the same order, as over a full field, for
        // every target, avoided cells and 8-connected steps included.
        let model = CostModel {
            movement: if eight { Movement::Eight } else { Movement::Four },
            ..model
        };
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let src = free[pick.index(free.len())];
        let avoid: Vec<Cell> = avoid.into_iter().map(|(x, y)| Cell::new(x, y)).collect();
        let mut full = DistanceField::new(m.dims());
        full.compute(&m, model, src, &avoid);
        let mut toward = DistanceField::new(m.dims());
        for i in 0..m.dims().len() {
            let t = m.dims().cell(i);
            let cost = toward.compute_toward(&m, model, src, &avoid, t);
            let want = (full.cost(t) != UNREACHABLE).then(|| full.cost(t));
            prop_assert_eq!(cost, want, "cost to {:?}", t);
            prop_assert_eq!(toward.path_to(&m, model, t), full.path_to(&m, model, t), "path to {:?}", t);
        }
    }

    #[test]
    fn bounded_nearest_agrees_with_a_full_field(m in known_map(16, 12), model in model(), pick in any::<prop::sample::Index>()) {
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let src = free[pick.index(free.len())];
        let frontiers = m.frontier_cells();
        let mut full = DistanceField::new(m.dims());
        full.compute(&m, model, src, &[]);
        let expected = frontiers.iter().filter(|&&f| full.cost(f) != UNREACHABLE).min_by_key(|f| (full.cost(**f), f.y, f.x)).map(|&f| (f, full.cost(f)));
        let mut oracle = CostOracle::new(model);
        let got = oracle.nearest(&m, src, |c| frontiers.contains(&c));
        prop_assert_eq!(got, expected);
        if let Some((t, c)) = got {
            let p = oracle.path(&m, src, t).unwrap();
            prop_assert_eq!(p[0], src);
            prop_assert_eq!(*p.last().unwrap(), t);
            let w = |c: Cell| if model.step != model.frontier_step && m.is_frontier(c) { model.frontier_step } else { model.step };
            prop_assert_eq!(p[1..].iter().map(|&c| w(c)).sum::<u32>(), c, "the bounded path costs what the search said");
            prop_assert_eq!(full.cost(t), c);
        }
        // The same search with the map's frontier bits as its goal test, on
        // a fresh oracle and on one whose buffer a search from elsewhere
        // left dirty, and around avoided cells: the same answer and path.
        let mut again = CostOracle::new(model);
        let other = free[(pick.index(free.len()) + 1) % free.len()];
        again.nearest(&m, other, |c| frontiers.contains(&c));
        again.release();
        for o in [&mut CostOracle::new(model), &mut again] {
            prop_assert_eq!(o.nearest_frontier(&m, src), got);
            if let Some((t, _)) = got {
                prop_assert_eq!(o.path(&m, src, t), oracle.path(&m, src, t));
            }
        }
        let avoid: Vec<Cell> = free.iter().copied().filter(|&c| c != src).step_by(7).collect();
        let mut a = CostOracle::new(model);
        a.set_avoid(avoid.clone());
        let mut b = CostOracle::new(model);
        b.set_avoid(avoid);
        prop_assert_eq!(a.nearest_frontier(&m, src), b.nearest(&m, src, |c| frontiers.contains(&c)));
    }

    #[test]
    fn cost_limited_matrices_hold_exactly_the_cheap_pairs_and_greedy_and_minpos_agree(
        m in known_map(16, 12),
        model in model(),
        picks in prop::collection::vec(any::<prop::sample::Index>(), 1..6),
        limit in 0u32..40,
    ) {
        use essaim::strategy::assign::{FirstPass, greedy_first_pass, greedy_until};
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let robots: Vec<Cell> = picks.iter().map(|p| free[p.index(free.len())]).collect();
        let frontiers = m.frontier_cells();
        let full = field_cost_matrix(&m, model, &robots, &frontiers);
        let mut oracle = CostOracle::new(model);
        let (cut, complete) = oracle.matrix_within(&m, &robots, &frontiers, limit);
        if complete {
            prop_assert_eq!(&cut, &full);
        } else {
            for (c, f) in cut.iter().zip(full.iter()) {
                prop_assert_eq!(*c, if *f <= limit { *f } else { UNREACHABLE });
            }
        }
        // Whatever the first pass over the cheap pairs assigns is what
        // greedy over the whole matrix assigns.
        for me in 0..robots.len() {
            if let FirstPass::Assigned(j) = greedy_first_pass(&cut, me) {
                prop_assert_eq!(greedy_until(&full, Some(me))[me], Some(j));
            }
        }
        // MinPos over the cut, when it says it is settled, is MinPos over
        // the whole matrix.
        for me in 0..robots.len() {
            if let Some(j) = essaim::strategy::assign::minpos_row_within(&cut, me) {
                prop_assert_eq!(j, essaim::strategy::assign::minpos_row(&full, me));
            }
        }
        // A path from a cost-limited field is the full field's path.
        for (i, &r) in robots.iter().enumerate() {
            for (j, &t) in frontiers.iter().enumerate() {
                if cut[(i, j)] != UNREACHABLE {
                    let mut fresh = CostOracle::new(model);
                    prop_assert_eq!(oracle.path(&m, r, t), fresh.path(&m, r, t));
                }
            }
        }
    }

    #[test]
    fn oracles_sharing_a_pool_answer_as_each_would_alone(
        m in prop_oneof![known_map(16, 12), sparse_frontiers(64, 48)],
        model in model(),
        picks in prop::collection::vec(any::<prop::sample::Index>(), 1..5),
        learn in any::<prop::sample::Index>(),
        as_wall in any::<bool>(),
        avoid_pick in any::<prop::sample::Index>(),
    ) {
        // Another robot's map: the same knowledge and one cell more.
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let dims = m.dims();
        let unknown: Vec<Cell> = (0..dims.height)
            .flat_map(|y| (0..dims.width).map(move |x| Cell::new(x, y)))
            .filter(|&c| m.get(c) == CellState::Unknown)
            .collect();
        let mut m2 = m.clone();
        if !unknown.is_empty() {
            let s = if as_wall { CellState::Obstacle } else { CellState::Free };
            m2.observe(unknown[learn.index(unknown.len())], s);
        }
        let robots: Vec<Cell> = picks.iter().map(|p| free[p.index(free.len())]).collect();
        let avoid = vec![free[avoid_pick.index(free.len())]];
        let alone = |map: &LocalMap, avoid: &[Cell], r: Cell, targets: &[Cell], k: usize| {
            let mut o = CostOracle::new(model);
            o.set_avoid(avoid.to_vec());
            o.cheapest(map, r, targets, k)
        };
        let pool = FieldPool::new();
        let mut a = CostOracle::with_pool(model, pool.clone());
        let mut b = CostOracle::with_pool(model, pool.clone());
        let t1 = m.frontier_cells();
        let t2 = m2.frontier_cells();
        let k = robots.len();
        for &r in &robots {
            prop_assert_eq!(a.cheapest(&m, r, &t1, k), alone(&m, &[], r, &t1, k));
            // The same question of an equal map: answered from the pool.
            prop_assert_eq!(b.cheapest(&m.clone(), r, &t1, k), alone(&m, &[], r, &t1, k));
            prop_assert_eq!(b.cheapest(&m2, r, &t2, k), alone(&m2, &[], r, &t2, k));
            prop_assert_eq!(b.cheapest(&m2, r, &t1, k + 1), alone(&m2, &[], r, &t1, k + 1));
            prop_assert_eq!(a.cheapest(&m, r, &t1[1..], k), alone(&m, &[], r, &t1[1..], k));
        }
        a.set_avoid(avoid.clone());
        for &r in &robots {
            prop_assert_eq!(a.cheapest(&m, r, &t1, k), alone(&m, &avoid, r, &t1, k));
            prop_assert_eq!(b.cheapest(&m, r, &t1, k), alone(&m, &[], r, &t1, k));
            prop_assert_eq!(a.cheapest(&m2, r, &t2, k), alone(&m2, &avoid, r, &t2, k));
        }
        // Cut matrices, the limit doubling as a decision deepens them.
        let mut solo = CostOracle::new(model);
        let mut solo2 = CostOracle::new(model);
        let mut c = CostOracle::with_pool(model, pool.clone());
        for limit in [2, 4, 8, 64] {
            let want = solo.matrix_within(&m, &robots, &t1, limit);
            prop_assert_eq!(b.matrix_within(&m, &robots, &t1, limit), want.clone());
            prop_assert_eq!(c.matrix_within(&m.clone(), &robots, &t1, limit), want);
            let want2 = solo2.matrix_within(&m2, &robots, &t2, limit);
            prop_assert_eq!(c.matrix_within(&m2, &robots, &t2, limit), want2);
        }
        // Whole matrices.
        let whole = CostOracle::new(model).matrix(&m, &robots, &t1);
        prop_assert_eq!(b.matrix(&m, &robots, &t1), whole.clone());
        let mut d = CostOracle::with_pool(model, pool.clone());
        prop_assert_eq!(d.matrix(&m.clone(), &robots, &t1), whole);
        prop_assert_eq!(d.matrix(&m2, &robots, &t2), CostOracle::new(model).matrix(&m2, &robots, &t2));
    }

    #[test]
    fn each_robots_cheapest_targets_give_the_whole_matrixs_optimum(
        m in prop_oneof![known_map(16, 12), sparse_frontiers(64, 48)],
        model in model(),
        picks in prop::collection::vec(any::<prop::sample::Index>(), 1..7),
        k_extra in 0usize..3,
        avoid_pick in any::<prop::sample::Index>(),
    ) {
        use essaim::strategy::assign::{hungarian, hungarian_restricted, total_cost};
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let robots: Vec<Cell> = picks.iter().map(|p| free[p.index(free.len())]).collect();
        let frontiers = m.frontier_cells();
        let mut oracle = CostOracle::new(model);
        oracle.set_avoid(vec![free[avoid_pick.index(free.len())]]);
        let mut fields = CostOracle::new(model);
        fields.set_avoid(oracle.avoided().to_vec());
        let full = fields.matrix(&m, &robots, &frontiers);
        let k = robots.len() + k_extra;
        let mut cut = full.map(|_| UNREACHABLE);
        for (i, &r) in robots.iter().enumerate() {
            let listed = oracle.cheapest(&m, r, &frontiers, k);
            // Exactly the targets no dearer than the k-th cheapest.
            let mut row: Vec<_> = full.row(i).iter().copied().filter(|&c| c != UNREACHABLE).collect();
            row.sort_unstable();
            let bound = row.get(k - 1).copied().unwrap_or(UNREACHABLE - 1);
            let want: Vec<(usize, u32)> = (0..frontiers.len())
                .filter(|&j| full[(i, j)] <= bound)
                .map(|j| (j, full[(i, j)]))
                .collect();
            prop_assert_eq!(&listed, &want);
            for (j, c) in listed {
                cut[(i, j)] = c;
            }
        }
        // With lists as long as the team, the restricted optimum is an
        // optimum of the whole matrix, and uses no pair left out.
        if frontiers.len() >= robots.len()
            && let Some(a) = hungarian_restricted(&cut)
        {
            let best = hungarian(&full);
            prop_assert_eq!(total_cost(&full, &a), total_cost(&full, &best));
            prop_assert_eq!(
                a.iter().filter(|j| j.is_some()).count(),
                best.iter().filter(|j| j.is_some()).count()
            );
            let mut used: Vec<usize> = a.iter().flatten().copied().collect();
            let n_used = used.len();
            used.sort_unstable();
            used.dedup();
            prop_assert_eq!(used.len(), n_used);
        }
    }

    #[test]
    fn a_cut_search_carried_on_equals_one_cut_higher(
        m in known_map(16, 12),
        model in model(),
        pick in any::<prop::sample::Index>(),
        l1 in 0u32..30,
        more in 0u32..30,
        avoid_pick in any::<prop::sample::Index>(),
    ) {
        let free = free_cells(&m);
        prop_assume!(free.len() > 1);
        let src = free[pick.index(free.len())];
        let avoid = [free[avoid_pick.index(free.len())]];
        let l2 = l1 + more;
        let mut carried = DistanceField::new(m.dims());
        carried.compute_within(&m, model, src, &avoid, l1);
        let done = carried.extend_within(&m, model, &avoid, l2);
        let mut direct = DistanceField::new(m.dims());
        let direct_done = direct.compute_within(&m, model, src, &avoid, l2);
        prop_assert_eq!(done, direct_done);
        let mut full = DistanceField::new(m.dims());
        full.compute(&m, model, src, &avoid);
        for &c in &free {
            let want = if full.cost(c) <= l2 { full.cost(c) } else { UNREACHABLE };
            let cut = |f: &DistanceField| if f.cost(c) <= l2 { f.cost(c) } else { UNREACHABLE };
            prop_assert_eq!(cut(&carried), want);
            prop_assert_eq!(cut(&direct), want);
            if done {
                prop_assert_eq!(carried.cost(c), full.cost(c));
            }
        }
    }

    /// An oracle's single costs (a search toward the target the first time
    /// a cell asks on a map, the whole field after) are the full field's,
    /// under every cost model, with avoided cells beside the source (a
    /// robot in the way), while the map learns.
    #[test]
    fn single_costs_are_the_full_fields(m in known_map(13, 10), model in model(), picks in prop::collection::vec(any::<prop::sample::Index>(), 2..12), blocked in prop::collection::vec(any::<bool>(), 24), learn in prop::collection::vec((any::<prop::sample::Index>(), any::<bool>()), 0..6)) {
        let mut m = m;
        let dims = m.dims();
        let mut oracle = CostOracle::new(model);
        let cell = |p: &prop::sample::Index| dims.cell(p.index(dims.len()));
        for (round, pair) in picks.chunks(2).enumerate() {
            let from = cell(&pair[0]);
            let avoid: Vec<Cell> = dims
                .neighbours4(from)
                .map(|(_, n)| n)
                .zip(&blocked[4 * (round % 6)..])
                .filter(|&(_, &b)| b)
                .map(|(n, _)| n)
                .collect();
            oracle.set_avoid(avoid.clone());
            // The first question from a cell is the one searched toward its
            // target: beyond an avoided neighbour, or the neighbour itself.
            let beyond = avoid.iter().map(|&a| {
                let c = |v: u32, f: u32| (2 * v).saturating_sub(f);
                Cell::new(c(a.x, from.x).min(dims.width - 1), c(a.y, from.y).min(dims.height - 1))
            });
            let targets = pair.iter().map(cell).chain([cell(&picks[picks.len() - 1])]);
            let first_asked: Vec<Cell> = beyond.chain(avoid.iter().copied()).collect();
            for (k, to) in first_asked.iter().copied().chain(targets).enumerate() {
                if k > 0 && k < first_asked.len() {
                    // A fresh oracle for each, so that each is asked first.
                    oracle.release();
                    oracle = CostOracle::new(model);
                    oracle.set_avoid(avoid.clone());
                }
                let mut full = DistanceField::new(dims);
                full.compute(&m, model, from, &avoid);
                for _ in 0..3 {
                    prop_assert_eq!(oracle.cost(&m, from, to), full.cost(to));
                }
            }
            if let Some(&(i, obstacle)) = learn.get(round) {
                let s = if obstacle { CellState::Obstacle } else { CellState::Free };
                m.observe(cell(&i), s);
            }
            oracle.release();
        }
    }

    #[test]
    fn line_of_sight_is_symmetric(walls in prop::collection::vec(any::<bool>(), 100), ax in 0u32..10, ay in 0u32..10, bx in 0u32..10, by in 0u32..10) {
        let blocked = |c: Cell| walls[(c.y * 10 + c.x) as usize];
        let (a, b) = (Cell::new(ax, ay), Cell::new(bx, by));
        prop_assert_eq!(line_of_sight(a, b, blocked), line_of_sight(b, a, blocked));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// 8-connected fields price a path 70 a straight step and 99 a diagonal
    /// one: on these maps that is exactly 70 s + 99 d of the true octile
    /// optimum s + d·√2, and the per-pair A* agrees.
    #[test]
    fn eight_connected_fields_follow_the_exact_octile_costs(m in known_map(15, 12), pick in any::<prop::sample::Index>()) {
        use essaim::cost::octile::OctileField;
        use essaim::geom::Movement;
        let free = free_cells(&m);
        prop_assume!(!free.is_empty());
        let src = free[pick.index(free.len())];
        let model = CostModel { movement: Movement::Eight, ..CostModel::default() };
        let mut f = DistanceField::new(m.dims());
        f.compute(&m, model, src, &[]);
        let mut exact = OctileField::new(m.dims());
        exact.compute(&m, src);
        let mut a = AStar::new(m.dims());
        for &t in &free {
            match exact.cost(t) {
                None => prop_assert_eq!(f.cost(t), UNREACHABLE),
                Some(o) => {
                    prop_assert_eq!(f.cost(t), 70 * o.straight + 99 * o.diagonal);
                    prop_assert_eq!(a.cost(&m, model, src, t), Some(f.cost(t)));
                    let p = f.path_to(&m, model, t).unwrap();
                    prop_assert_eq!(p.len() as u32, o.straight + o.diagonal + 1);
                }
            }
        }
    }
}

#[test]
fn field_costs_match_astar_on_a_real_map() {
    // Berlin_1_256 (Moving AI), fully known: fields against per-pair A*.
    let grid = essaim::scenario::load_map_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/movingai/Berlin_1_256.map"
    )))
    .unwrap();
    let dims = grid.dims();
    let mut m = LocalMap::new(dims);
    for i in 0..dims.len() {
        let c = dims.cell(i);
        m.observe(
            c,
            if grid.is_obstacle(c) {
                CellState::Obstacle
            } else {
                CellState::Free
            },
        );
    }
    let free = free_cells(&m);
    let robots: Vec<Cell> = (0..4).map(|k| free[k * free.len() / 4]).collect();
    let targets: Vec<Cell> = (0..60).map(|k| free[(k * 7919) % free.len()]).collect();
    assert_eq!(
        field_cost_matrix(&m, CostModel::default(), &robots, &targets),
        naive_cost_matrix(&m, CostModel::default(), &robots, &targets)
    );
}

#[test]
fn optimistic_planning_crosses_unknown_cells_at_their_price() {
    // Known free on both sides of an unknown band, a known wall below it:
    //   . . ? ? . .
    //   # # # # # #
    let dims = Dims::new(6, 2);
    let mut m = LocalMap::new(dims);
    for x in [0, 1, 4, 5] {
        m.observe(Cell::new(x, 0), CellState::Free);
    }
    for x in 0..6 {
        m.observe(Cell::new(x, 1), CellState::Obstacle);
    }
    let (a, b) = (Cell::new(0, 0), Cell::new(5, 0));
    let cost = |unknown_step| {
        CostOracle::new(CostModel {
            unknown_step,
            ..CostModel::default()
        })
        .cost(&m, a, b)
    };
    assert_eq!(cost(None), UNREACHABLE, "through known cells only: no way");
    assert_eq!(cost(Some(1)), 5);
    assert_eq!(cost(Some(3)), 1 + 3 + 3 + 1 + 1);
    let mut o = CostOracle::new(CostModel {
        unknown_step: Some(1),
        ..CostModel::default()
    });
    let path = o.path(&m, a, b).expect("a path through the unknown");
    assert!(path.contains(&Cell::new(2, 0)) && path.contains(&Cell::new(3, 0)));
    // An obstacle, once known, is never crossed.
    m.observe(Cell::new(3, 0), CellState::Obstacle);
    let mut o = CostOracle::new(CostModel {
        unknown_step: Some(1),
        ..CostModel::default()
    });
    assert_eq!(o.cost(&m, a, b), UNREACHABLE);
}

#[test]
fn a_robot_on_a_cell_its_map_reads_blocked_still_gets_its_path() {
    // Another robot misread this robot's cell as an obstacle, and the join
    // made it a conflict: the robot still stands there, and its nearest
    // frontier's path must start there (an empty path would leave a noisy
    // run stalled with a target and no order).
    let dims = essaim::geom::Dims::new(5, 1);
    let mut m = LocalMap::with_prior(
        dims,
        (0..4).map(|x| (Cell::new(x, 0), essaim::map::CellState::Free)),
    );
    m.observe(Cell::new(1, 0), essaim::map::CellState::Obstacle);
    assert_eq!(m.get(Cell::new(1, 0)), essaim::map::CellState::Conflict);
    let mut oracle = CostOracle::new(CostModel::default());
    let from = Cell::new(1, 0);
    let (t, cost) = oracle
        .nearest(&m, from, |c| m.is_frontier(c))
        .expect("the frontier at (3, 0)");
    assert_eq!((t, cost), (Cell::new(3, 0), 2));
    assert_eq!(
        oracle.path(&m, from, t),
        Some(vec![Cell::new(1, 0), Cell::new(2, 0), Cell::new(3, 0)])
    );
}

/// Robots far from the frontiers of a large known area ask their oracles
/// (one pool) for the nearest frontier and the path to it while their
/// maps learn, one robot a step behind the other: the oracles make
/// frontier guides and search with them, and every answer and path is the
/// plain breadth-first search's.
#[test]
fn nearest_searches_guided_by_older_knowledge_answer_as_plain_ones() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    // Past the oracles' threshold for making a guide (16 384 cells).
    let dims = Dims::new(260, 150);
    let wall = |c: Cell| (c.x % 20 == 10 && c.y % 30 != 5) || (c.y % 24 == 12 && c.x % 25 != 3);
    let mut lead = LocalMap::new(dims);
    for y in 0..dims.height {
        for x in 0..dims.width - 40 {
            let c = Cell::new(x, y);
            lead.observe(
                c,
                if wall(c) {
                    CellState::Obstacle
                } else {
                    CellState::Free
                },
            );
        }
    }
    let mut lag = lead.clone();
    let pool = FieldPool::new();
    let model = CostModel::default();
    let mut oracles = [
        CostOracle::with_pool(model, pool.clone()),
        CostOracle::with_pool(model, pool.clone()),
    ];
    let mut guided_far = 0;
    let mut explored = dims.width - 40;
    for round in 0..60 {
        // The lead explores the next columns and a few cells beyond; the
        // lag hears of them a round later.
        let before = lead.clone();
        let seen = |c: Cell, m: &mut LocalMap| {
            m.observe(
                c,
                if wall(c) {
                    CellState::Obstacle
                } else {
                    CellState::Free
                },
            );
        };
        for _ in 0..rng.random_range(0..3) {
            if explored < dims.width {
                (0..dims.height).for_each(|y| seen(Cell::new(explored, y), &mut lead));
                explored += 1;
            }
        }
        for _ in 0..rng.random_range(0..50) {
            let x = rng.random_range(explored.min(dims.width - 1)..dims.width);
            seen(Cell::new(x, rng.random_range(0..dims.height)), &mut lead);
        }
        for (k, map) in [&lead, &lag].into_iter().enumerate() {
            let free: Vec<Cell> = (0..dims.len())
                .map(|i| dims.cell(i))
                .filter(|&c| map.is_passable_index(dims.index(c)) && c.x < 40)
                .collect();
            let from = free[rng.random_range(0..free.len())];
            let avoid: Vec<Cell> = if round % 3 == 0 {
                vec![Cell::new(from.x + 1, from.y)]
            } else {
                Vec::new()
            };
            oracles[k].set_avoid(avoid.clone());
            let got = oracles[k].nearest_frontier(map, from);
            let mut plain = DistanceField::new(dims);
            let want = plain.compute_nearest_frontier(map, model, from, &avoid);
            assert_eq!(got, want, "round {round}, robot {k}");
            if let Some((t, d)) = want {
                guided_far += usize::from(d > 40);
                assert_eq!(oracles[k].path(map, from, t), plain.path_to(map, model, t));
            }
            oracles[k].release();
        }
        lag.merge(&before);
    }
    assert!(guided_far > 40, "{guided_far} far searches");
}
