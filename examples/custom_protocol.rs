//! A dissemination protocol of your own, without touching the engine.
//!
//! ```text
//!   robot i (pilot)                                   robot j (pilot)
//!  ┌──────────────────────────────┐   Message       ┌──────────────────────┐
//!  │ local map ──▶ DeltaThenDigest├──(payload)──▶ ch │ DeltaThenDigest      │
//!  │   own cells since last send  │   radio: range, │  .incoming: join the │
//!  │   + whole map every k ticks  │   loss, relay   │   cells into its map │
//!  └──────────────────────────────┘                 └──────────────────────┘
//! ```
//!
//! `DeltaThenDigest` sends the robot's own new cells with every broadcast
//! (cheap, like `delta` without relay) and, every `period` ticks, the whole
//! map if it changed since the last time (like `full`, but only when there
//! is something new): losses are healed by the next full map. It sees only
//! its robot's map and the messages it received.
//!
//! Run: `cargo run --release --example custom_protocol`

use essaim::map::{LocalMap, Mark};
use essaim::net::{Message, Payload, Protocol, ProtocolSpec};
use essaim::world::Loss;
use essaim::{Scenario, Simulation};

struct DeltaThenDigest {
    period: u64,
    sent_up_to: Mark,
    /// Map version and tick of the last full map sent.
    last_full: Option<(usize, u64)>,
}

impl DeltaThenDigest {
    fn full_due(&self, map: &LocalMap, now: u64) -> bool {
        match self.last_full {
            None => true,
            Some((version, at)) => version != map.version() && now >= at + self.period,
        }
    }
}

impl Protocol for DeltaThenDigest {
    fn name(&self) -> &'static str {
        "delta-then-digest"
    }

    fn has_news(&self, map: &LocalMap, now: u64) -> bool {
        map.has_own_changes_since(self.sent_up_to) || self.full_due(map, now)
    }

    fn outgoing(&mut self, map: &LocalMap, now: u64) -> Payload {
        let payload = if self.full_due(map, now) {
            self.last_full = Some((map.version(), now));
            map.full_delta()
        } else {
            map.delta_since(self.sent_up_to, true)
        };
        self.sent_up_to = map.mark();
        Payload::Delta(payload)
    }

    fn incoming(&mut self, msg: &Message, map: &mut LocalMap, _now: u64) -> usize {
        msg.payload.apply_to(map)
    }

    fn heartbeat(&self) -> Option<u64> {
        Some(self.period)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/rooms.ron");
    let mut scenario = Scenario::from_file(path)?;
    scenario.comm.loss = Loss::Constant(0.3);
    // Periodic protocols never fall silent: end runs 200 ticks after the
    // robots stop.
    scenario.comm.settle_ticks = 200;
    println!("rooms, loss 0.3, seeds 1..=5");
    println!(
        "{:<18} {:>9} {:>9} {:>10} {:>9}",
        "protocol", "makespan", "finished", "bytes", "mean div"
    );
    let builtin = |name: &str| ProtocolSpec::by_name(name).expect("a built-in protocol");
    for name in ["delta", "full", "delta-then-digest"] {
        let (mut makespan, mut finished, mut bytes, mut div) = (0.0, 0.0, 0.0, 0.0);
        let seeds = 5;
        for seed in 1..=seeds {
            scenario.seed = seed;
            if name != "delta-then-digest" {
                scenario.comm.protocol = builtin(name);
            }
            let mut sim = Simulation::new(&scenario)?;
            if name == "delta-then-digest" {
                sim = sim.with_protocol(|_robot, _team| {
                    Box::new(DeltaThenDigest {
                        period: 10,
                        sent_up_to: Mark::default(),
                        last_full: None,
                    })
                });
            }
            let o = sim.run().outcome;
            makespan += o.makespan_ticks.unwrap_or(o.finished_ticks) as f64;
            finished += o.finished_ticks as f64;
            bytes += o.bytes_sent as f64;
            div += o.mean_divergence;
        }
        let n = seeds as f64;
        println!(
            "{:<18} {:>9.1} {:>9.1} {:>10.0} {:>9.4}",
            name,
            makespan / n,
            finished / n,
            bytes / n,
            div / n
        );
    }
    Ok(())
}
