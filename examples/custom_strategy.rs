//! A strategy of your own, without touching the engine.
//!
//! ```text
//!   robot i's view only                        the engine
//!  ┌─────────────────────────────────┐        ┌──────────────────┐
//!  │ local map ── frontiers ─┐       │ Order  │ true world,      │
//!  │ beliefs of peers ───────┼─▶ AvoidOthers ─┼─▶ bodies, radio  │
//!  │ cost oracle (fields) ───┘       │ ◀──────┤ acks, messages   │
//!  └─────────────────────────────────┘        └──────────────────┘
//! ```
//!
//! `AvoidOthers` is nearest-frontier with a penalty for frontiers close to
//! what the other robots last announced as their targets, so that robots
//! that hear each other spread out. It sees only what its robot heard: a
//! robot out of radio range is invisible to it. Registered by name, it runs
//! from a scenario file that names it, against `nearest` over ten seeds,
//! and in a sweep over the radio range.
//!
//! Run: `cargo run --release --example custom_strategy`

use essaim::cost::UNREACHABLE;
use essaim::strategy::{Decision, DecisionContext, Strategy};
use essaim::sweep::{self, Sweep};
use essaim::{Scenario, Simulation, experiment};

struct AvoidOthers {
    /// Cost units added per cell of closeness to another robot's target,
    /// within `radius` cells.
    weight: u32,
    radius: u32,
}

impl Strategy for AvoidOthers {
    fn name(&self) -> &str {
        "avoid-others"
    }

    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        let field = ctx.costs.field(ctx.map, ctx.position);
        let intentions: Vec<_> = ctx.peers.iter().filter_map(|p| p.intention).collect();
        ctx.frontiers
            .iter()
            .map(|&f| (f, field.cost(f)))
            .filter(|&(_, cost)| cost != UNREACHABLE)
            .map(|(f, cost)| {
                let crowd: u32 = intentions
                    .iter()
                    .map(|t| self.radius.saturating_sub(t.manhattan(f)))
                    .sum();
                (cost + self.weight * crowd, f, cost)
            })
            // Ties: the first frontier in reading order.
            .min_by_key(|&(score, f, _)| (score, f.y, f.x))
            .map(|(_, target, cost)| Decision { target, cost })
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Registered once, by name, it is a strategy like the built-in ones.
    essaim::strategy::register("avoid-others", "nearest, away from peers' targets", || {
        Box::new(AvoidOthers {
            weight: 2,
            radius: 6,
        })
    })?;

    // A scenario file may name it.
    let dir = std::env::temp_dir().join(format!("essaim-custom-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let rooms = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/rooms.ron");
    let text = std::fs::read_to_string(rooms)?
        .replace("strategy: \"nearest\"", "strategy: \"avoid-others\"");
    let file = dir.join("rooms-avoid.ron");
    std::fs::write(&file, text)?;
    let scenario = Scenario::from_file(&file)?;
    let one = Simulation::new(&scenario)?.run().outcome;
    let makespan = one
        .makespan_ticks
        .map_or("never".into(), |t| format!("{t} ticks"));
    println!(
        "{}: {} robots, makespan {makespan}, {} cells walked\n",
        scenario.origin, one.robots, one.total_distance
    );

    // Against nearest over ten seeds, as `essaim compare` does.
    let names = ["nearest".to_string(), "avoid-others".to_string()];
    let runs = experiment::run_all(&scenario, &names, 10)?;
    print!(
        "{}",
        experiment::summary_table(&experiment::summarise(&scenario, &runs, &names))
    );

    // And in a sweep over the radio range, as `essaim sweep` runs one.
    let sweep = Sweep::builder()
        .scenario(scenario)
        .strategies(names)
        .vary("comm.range", ["3.0", "10.0", "30.0"])
        .seeds(5)
        .build()?;
    let report = sweep::run(
        &sweep,
        &sweep::RunOptions {
            out: dir.join("sweep"),
            jobs: 0,
            shard: None,
            on_progress: None,
        },
    )?;
    print!("\n{}", sweep::summary_table(&report.summary));
    println!("\nrows in {}", dir.join("sweep/results.csv").display());
    Ok(())
}
