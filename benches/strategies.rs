//! Decision time of the coordinated strategies against nearest, on the same
//! inputs: one robot's local map (a random field of obstacles, known inside
//! a disc), the same team positions, a fresh cost oracle per decision (the
//! map changes between two decisions, so no field survives).
//!
//! Run: `cargo bench --bench strategies`

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use essaim::geom::{Cell, Dims};
use essaim::map::{CellState, LocalMap};
use essaim::strategy::{self, PeerBelief, Situation};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Input {
    map: LocalMap,
    frontiers: Vec<Cell>,
    me: Cell,
    peers: Vec<PeerBelief>,
}

fn input(robots: usize, side: u32) -> Input {
    let dims = Dims::new(side, side);
    let mut rng = ChaCha8Rng::seed_from_u64(side as u64);
    let centre = Cell::new(side / 2, side / 2);
    let r = (side as f64 * 0.4) as u64;
    let mut map = LocalMap::new(dims);
    for i in 0..dims.len() {
        let c = dims.cell(i);
        if c.dist2(centre) <= r * r {
            let wall = c != centre && rng.random_range(0..100) < 12;
            map.observe(
                c,
                if wall {
                    CellState::Obstacle
                } else {
                    CellState::Free
                },
            );
        }
    }
    let free: Vec<Cell> = (0..dims.len())
        .map(|i| dims.cell(i))
        .filter(|&c| map.get(c) == CellState::Free)
        .collect();
    // The deciding robot stands at the centre, the others on free cells
    // drawn at random inside the known disc.
    let mut team: Vec<Cell> = vec![centre];
    while team.len() < robots {
        let c = free[rng.random_range(0..free.len())];
        if !team.contains(&c) {
            team.push(c);
        }
    }
    let peers = team[1..]
        .iter()
        .enumerate()
        .map(|(k, &cell)| PeerBelief {
            id: k as u32 + 1,
            cell,
            heard_at: 0,
            intention: None,
        })
        .collect();
    Input {
        frontiers: map.frontier_cells(),
        map,
        me: team[0],
        peers,
    }
}

fn strategies(c: &mut Criterion) {
    for (robots, side) in [(4usize, 64u32), (16, 256), (64, 512)] {
        let inp = input(robots, side);
        let mut g = c.benchmark_group(format!(
            "decision_{robots}robots_{side}x{side}_{}frontiers",
            inp.frontiers.len()
        ));
        g.sample_size(10);
        for name in ["nearest", "greedy", "minpos", "hungarian"] {
            let make = strategy::by_name(name).unwrap();
            g.bench_with_input(BenchmarkId::from_parameter(name), &inp, |b, inp| {
                b.iter_batched(
                    || {
                        let mut at = Situation::new(inp.map.clone(), inp.me)
                            .with_peers(inp.peers.iter().map(|p| (p.id, p.cell)));
                        at.tick = 10;
                        // The candidates as a list, as a pilot gives them.
                        at.all_frontiers = false;
                        (make(), at)
                    },
                    |(mut s, mut at)| at.decide(s.as_mut()),
                    BatchSize::SmallInput,
                )
            });
        }
        g.finish();
    }
}

criterion_group!(benches, strategies);
criterion_main!(benches);
