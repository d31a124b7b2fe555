//! A whole run per shipped scenario, with the scenario's own settings
//! (nearest, default radio).
//!
//! Run: `cargo bench --bench runs`

use criterion::{Criterion, criterion_group, criterion_main};
use essaim::{Scenario, Simulation};

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("whole_run");
    for name in ["corridor", "t_junction", "maze", "rooms", "open"] {
        let path = format!("{}/scenarios/{name}.ron", env!("CARGO_MANIFEST_DIR"));
        let s = Scenario::from_file(&path).expect("shipped scenario");
        g.bench_function(name, |b| {
            b.iter(|| Simulation::new(&s).unwrap().run().outcome.makespan_ticks)
        });
    }
    g.finish();
}

criterion_group!(benches, runs);
criterion_main!(benches);
