//! Swarm scale: the first ticks of a run on generated rooms maps (from
//! `essaim generate`): nearest at 16, 64 and 256 robots with the default
//! radio (range 10), and greedy at 16 and 64 with a radio that reaches
//! everyone (every robot hears every broadcast: the heaviest fan-out, and
//! every peer in every decision). A fixed number of ticks, so that a figure
//! is a cost per tick and its growth with the team shows directly.
//!
//! The second group is the comparison the project is used for: nearest,
//! greedy, MinPos and Hungarian with 64 robots on Moving AI `64room_005`
//! (512², robots around (5, 5), a radio that reaches everyone), over the
//! first 200 ticks, in robot-ticks per second (criterion's throughput).
//!
//! Run: `cargo bench --bench scale` (`cargo run --release --example
//! results -- scale` times whole runs with peak memory).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use essaim::geom::Cell;
use essaim::scenario::generate::{Kind, MapSpec, generate};
use essaim::{Scenario, Simulation};

fn scenario(side: u32, robots: usize, strategy: &str, range: Option<f64>, ticks: u64) -> Scenario {
    let grid = generate(&MapSpec {
        kind: Kind::Rooms,
        width: side,
        height: side,
        seed: 1,
        ..MapSpec::default()
    })
    .expect("a valid map spec");
    let mut s = Scenario::from_grid(
        grid,
        "rooms",
        "benches/scale.rs",
        robots,
        Some(Cell::new(5, 5)),
    )
    .expect("room for the robots");
    s.set_strategy(strategy).expect("a shipped strategy");
    if let Some(r) = range {
        s.comm.range = r;
    }
    s.max_ticks = ticks;
    s.recheck().expect("valid");
    s
}

fn scale(c: &mut Criterion) {
    let mut g = c.benchmark_group("scale");
    g.sample_size(10);
    let runs: [(&str, u32, usize, Option<f64>, u64); 7] = [
        ("nearest", 256, 16, None, 300),
        ("nearest", 256, 64, None, 300),
        ("nearest", 256, 256, None, 300),
        ("nearest", 512, 64, None, 300),
        ("nearest", 512, 256, None, 300),
        ("greedy", 256, 16, Some(1000.0), 100),
        ("greedy", 256, 64, Some(1000.0), 100),
    ];
    for (strategy, side, robots, range, ticks) in runs {
        let s = scenario(side, robots, strategy, range, ticks);
        let radio = range.map_or("range 10".to_string(), |r| format!("range {r}"));
        g.bench_with_input(
            BenchmarkId::new(
                format!("{strategy} {ticks} ticks {radio}"),
                format!("{side}x{side}/{robots}"),
            ),
            &s,
            |b, s| b.iter(|| Simulation::new(s).unwrap().run().outcome.events),
        );
    }
    g.finish();
}

/// Robot-ticks per second of the strategies users compare, 64 robots on
/// `64room_005`, range 1000, the first 200 ticks.
fn strategies_at_64(c: &mut Criterion) {
    let mut g = c.benchmark_group("64room_005 64 robots range 1000, 200 ticks");
    g.sample_size(10);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/scale/64room-r1000.ron"
    );
    let base = Scenario::from_file(path).expect("the shipped scale scenario");
    let ticks = 200;
    g.throughput(Throughput::Elements(ticks * base.starts.len() as u64));
    for strategy in ["nearest", "greedy", "minpos", "hungarian"] {
        let mut s = base.clone();
        s.set_strategy(strategy).expect("a shipped strategy");
        s.max_ticks = ticks;
        s.recheck().expect("valid");
        g.bench_with_input(BenchmarkId::from_parameter(strategy), &s, |b, s| {
            b.iter(|| Simulation::new(s).unwrap().run().outcome.events)
        });
    }
    g.finish();
}

criterion_group!(benches, scale, strategies_at_64);
criterion_main!(benches);
