//! A whole run per strategy on `rooms.ron` and on `maze.ron`.
//!
//! Run: `cargo bench --bench exploration`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use essaim::{Scenario, Simulation, strategy};

fn exploration(c: &mut Criterion) {
    for scenario in ["rooms", "maze"] {
        let path = format!("{}/scenarios/{scenario}.ron", env!("CARGO_MANIFEST_DIR"));
        let base = Scenario::from_file(&path).expect("shipped scenario");
        let mut g = c.benchmark_group(format!("run_{scenario}"));
        g.sample_size(20);
        for name in strategy::BUILT_IN.iter().map(|b| b.0) {
            let mut s = base.clone();
            s.set_strategy(name).unwrap();
            g.bench_with_input(BenchmarkId::from_parameter(name), &s, |b, s| {
                b.iter(|| Simulation::new(s).unwrap().run().outcome.makespan_ticks)
            });
        }
        g.finish();
    }
}

criterion_group!(benches, exploration);
criterion_main!(benches);
