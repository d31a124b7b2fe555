//! The cost step of one coordinated decision: every robot's cost to every
//! frontier, by one distance field per robot against the study's one A* per
//! (robot, frontier) pair. 16 robots on the Moving AI map Berlin_1_256,
//! known inside a disc around its centre, which leaves several hundred
//! frontier cells.
//!
//! Run: `cargo bench --bench costs`

use criterion::{Criterion, criterion_group, criterion_main};
use essaim::cost::{CostModel, field_cost_matrix, naive_cost_matrix};
use essaim::geom::{Cell, Dims};
use essaim::map::{CellState, LocalMap};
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

criterion_group!(benches, costs);
criterion_main!(benches);
