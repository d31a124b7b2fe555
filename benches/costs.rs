//! The cost step of one coordinated decision: every robot's cost to every
//! frontier, by one distance field per robot against the study's one A* per
//! (robot, frontier) pair. 16 robots on the Moving AI map Berlin_1_256,
//! known inside a disc around its centre, which leaves several hundred
//! frontier cells.
//!
//! Then the two per-message costs of a swarm, each next to the plain
//! computation it replaced: a peer's path (a search toward the target
//! against a wavefront to the target's level, same path), and a received
//! delta that teaches nothing (the word summary against a check per cell).
//!
//! And the long nearest search of a robot far from the last frontier
//! (64room_005 known but for one corner room), the search a 64-robot run
//! spends a quarter of its time in, and the same robot re-deciding at
//! each step of its way there: a search each step against the kept one.
//!
//! Run: `cargo bench --bench costs`

use criterion::{Criterion, criterion_group, criterion_main};
use essaim::cost::{CostModel, CostOracle, DistanceField, field_cost_matrix, naive_cost_matrix};
use essaim::geom::{Cell, Dims};
use essaim::map::{CellState, Delta, LocalMap};
use std::hint::black_box;
use std::path::Path;

fn setup() -> (LocalMap, Vec<Cell>, Vec<Cell>) {
    let grid = essaim::scenario::load_map_file(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/movingai/Berlin_1_256.map"
    )))
    .expect("the benchmark map ships in tests/data");
    let dims: Dims = grid.dims();
    let centre = Cell::new(dims.width / 2, dims.height / 2);
    let r2 = 90u64 * 90;
    let mut map = LocalMap::new(dims);
    for i in 0..dims.len() {
        let c = dims.cell(i);
        if c.dist2(centre) <= r2 {
            map.observe(
                c,
                if grid.is_obstacle(c) {
                    CellState::Obstacle
                } else {
                    CellState::Free
                },
            );
        }
    }
    // 16 robots on known free cells reachable from the centre area, spread
    // over the disc in a fixed order.
    let (reach, _) = grid.reachable_from(&grid.bfs_order(centre, 1));
    let candidates: Vec<Cell> = (0..dims.len())
        .map(|i| dims.cell(i))
        .filter(|&c| map.get(c) == CellState::Free && reach[dims.index(c)])
        .collect();
    let robots: Vec<Cell> = (0..16)
        .map(|k| candidates[k * candidates.len() / 16])
        .collect();
    let frontiers = map.frontier_cells();
    (map, robots, frontiers)
}

fn costs(c: &mut Criterion) {
    let (map, robots, frontiers) = setup();
    let model = CostModel::default();
    assert_eq!(
        field_cost_matrix(&map, model, &robots, &frontiers),
        naive_cost_matrix(&map, model, &robots, &frontiers)
    );
    let mut g = c.benchmark_group(format!("cost_matrix_16x{}_berlin256", frontiers.len()));
    g.sample_size(10);
    g.bench_function("fields", |b| {
        b.iter(|| field_cost_matrix(black_box(&map), model, &robots, &frontiers))
    });
    g.bench_function("naive_astar_per_pair", |b| {
        b.iter(|| naive_cost_matrix(black_box(&map), model, &robots, &frontiers))
    });
    g.finish();
}

fn per_message(c: &mut Criterion) {
    let (map, robots, frontiers) = setup();
    let model = CostModel::default();
    // A peer's path across the known disc: from the first robot to the
    // frontier cell farthest from it.
    let from = robots[0];
    let mut full = DistanceField::new(map.dims());
    full.compute(&map, model, from, &[]);
    let to = *frontiers
        .iter()
        .filter(|&&f| full.cost(f) != essaim::cost::UNREACHABLE)
        .max_by_key(|&&f| full.cost(f))
        .expect("a reachable frontier");
    let mut toward = DistanceField::new(map.dims());
    let mut level = DistanceField::new(map.dims());
    toward.compute_toward(&map, model, from, &[], to);
    level.compute_nearest(&map, model, from, &[], |c| c == to);
    assert_eq!(
        toward.path_to(&map, model, to),
        full.path_to(&map, model, to)
    );
    assert_eq!(
        level.path_to(&map, model, to),
        full.path_to(&map, model, to)
    );
    let mut g = c.benchmark_group(format!("peer_path_cost_{}_berlin256", full.cost(to)));
    g.bench_function("toward_target", |b| {
        b.iter(|| {
            toward.compute_toward(black_box(&map), model, from, &[], to);
            toward.path_to(&map, model, to)
        })
    });
    g.bench_function("wavefront_to_level", |b| {
        b.iter(|| {
            level.compute_nearest(black_box(&map), model, from, &[], |c| c == to);
            level.path_to(&map, model, to)
        })
    });
    g.finish();
    // A broadcast of 150 cells the receiver knows already, in the order a
    // sensor learns them (rows of a disc): the common case of a swarm that
    // hears everyone.
    let dims = map.dims();
    let centre = dims.index(Cell::new(dims.width / 2, dims.height / 2));
    let cells: Vec<(u32, CellState)> = (0..dims.len())
        .filter(|&i| map.get_index(i).is_known())
        .filter(|&i| {
            i.abs_diff(centre) % dims.width as usize <= 7
                && i.abs_diff(centre) < 10 * dims.width as usize
        })
        .take(150)
        .map(|i| (i as u32, map.get_index(i)))
        .collect();
    let delta = Delta::new(cells.clone());
    let mut receiver = map.clone();
    assert_eq!(receiver.apply(&delta), 0);
    let mut g = c.benchmark_group(format!("known_delta_{}_cells", cells.len()));
    g.bench_function("word_summary", |b| {
        b.iter(|| receiver.apply(black_box(&delta)))
    });
    g.bench_function("cell_by_cell_check", |b| {
        b.iter(|| {
            black_box(&cells)
                .iter()
                .filter(|&&(i, s)| map.get_index(i as usize).join(s) != map.get_index(i as usize))
                .count()
        })
    });
    g.finish();
}

/// A robot at (5, 5) on 64room_005, every cell known but those of the
/// far corner (x and y from 448): its nearest frontier is across the map.
fn nearest_far(c: &mut Criterion) {
    let grid = essaim::scenario::load_map_file(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/movingai/64room_005.map"
    )))
    .expect("the benchmark map ships in tests/data");
    let dims = grid.dims();
    let mut map = LocalMap::new(dims);
    for i in 0..dims.len() {
        let c = dims.cell(i);
        if c.x < 448 || c.y < 448 {
            let s = if grid.is_obstacle(c) {
                CellState::Obstacle
            } else {
                CellState::Free
            };
            map.observe(c, s);
        }
    }
    let model = CostModel::default();
    let from = Cell::new(5, 5);
    let mut by_index = DistanceField::new(dims);
    let mut by_closure = DistanceField::new(dims);
    let found = by_index.compute_nearest_frontier(&map, model, from, &[]);
    assert_eq!(
        found,
        by_closure.compute_nearest(&map, model, from, &[], |c| map.is_frontier(c))
    );
    let (_, cost) = found.expect("the corner's frontier is reachable");
    let mut g = c.benchmark_group(format!("nearest_frontier_{cost}_64room"));
    g.bench_function("bfs_by_index", |b| {
        b.iter(|| by_index.compute_nearest_frontier(black_box(&map), model, from, &[]))
    });
    g.bench_function("bucket_search_closure", |b| {
        b.iter(|| {
            by_closure.compute_nearest(black_box(&map), model, from, &[], |c| map.is_frontier(c))
        })
    });
    g.finish();

    // Re-deciding at each of the first 50 steps of the way there, as a
    // pilot with `redecide: every_step` does: a search each step, against
    // the search kept while nothing that changed can matter
    // (`CostOracle::keep_nearest`; here nothing changes on the way).
    let mut guide = CostOracle::new(model);
    let (target, _) = guide.nearest_frontier(&map, from).expect("found above");
    let path = guide.path(&map, from, target).expect("a path to it");
    let walk = &path[..50.min(path.len())];
    let mut g = c.benchmark_group(format!("nearest_every_step_{}_steps_64room", walk.len()));
    let mut fresh = CostOracle::new(model);
    g.bench_function("a_search_each_step", |b| {
        b.iter(|| {
            for &at in walk {
                black_box(fresh.nearest_frontier(black_box(&map), at));
            }
        })
    });
    let mut kept = CostOracle::new(model);
    kept.keep_nearest(true);
    for &at in walk {
        assert_eq!(
            kept.nearest_frontier(&map, at),
            fresh.nearest_frontier(&map, at),
            "the kept search answers as a fresh one"
        );
    }
    g.bench_function("search_kept", |b| {
        b.iter(|| {
            for &at in walk {
                black_box(kept.nearest_frontier(black_box(&map), at));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, costs, per_message, nearest_far);
criterion_main!(benches);
