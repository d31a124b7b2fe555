//! The cost of each dissemination protocol: a whole `rooms` run (4 robots,
//! nearest) at loss 0.3, settling 200 ticks; and a large one (Berlin_1_256,
//! 8 robots), where gaps run into the thousands and the repair
//! bookkeeping of `nack` and `anti-entropy` shows.
//!
//! Run: `cargo bench --bench protocols`

use criterion::{Criterion, criterion_group, criterion_main};
use essaim::net::ProtocolSpec;
use essaim::world::Loss;
use essaim::{Scenario, Simulation};

fn with_protocol(base: &Scenario, name: &str) -> Scenario {
    let mut s = base.clone();
    s.comm.protocol = ProtocolSpec::by_name(name).expect("a built-in protocol");
    s.comm.loss = Loss::Constant(0.3);
    s.comm.settle_ticks = 200;
    s.recheck().expect("valid");
    s
}

fn protocols(c: &mut Criterion) {
    let rooms = Scenario::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/rooms.ron"))
        .expect("shipped scenario");
    let mut g = c.benchmark_group("rooms_loss_0.3");
    for name in ProtocolSpec::NAMES {
        let s = with_protocol(&rooms, name);
        g.bench_function(name, |b| {
            b.iter(|| Simulation::new(&s).unwrap().run().outcome.bytes_sent)
        });
    }
    g.finish();

    let berlin = Scenario::from_map_file(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/movingai/Berlin_1_256.map"
        ),
        8,
        None,
    )
    .expect("benchmark map");
    let mut g = c.benchmark_group("berlin_8_robots_loss_0.3");
    g.sample_size(10);
    // `full` is left out: 22 s a run, all of it in joining whole maps.
    for name in ["delta", "nack", "ack", "anti-entropy"] {
        let s = with_protocol(&berlin, name);
        g.bench_function(name, |b| {
            b.iter(|| Simulation::new(&s).unwrap().run().outcome.bytes_sent)
        });
    }
    g.finish();
}

criterion_group!(benches, protocols);
criterion_main!(benches);
