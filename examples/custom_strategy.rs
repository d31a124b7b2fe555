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
//! robot out of radio range is invisible to it.
//!
//! Run: `cargo run --release --example custom_strategy`

use essaim::cost::UNREACHABLE;
use essaim::strategy::{Decision, DecisionContext, Strategy};
use essaim::{Scenario, Simulation};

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
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/rooms.ron");
    let scenario = Scenario::from_file(path)?;
    let nearest = Simulation::new(&scenario)?.run().outcome;
    let custom = Simulation::new(&scenario)?
        .with_strategy("avoid-others", |_robot| {
            Box::new(AvoidOthers {
                weight: 2,
                radius: 6,
            })
        })
        .run()
        .outcome;
    println!(
        "{:<14} {:>9} {:>9} {:>9}",
        "strategy", "makespan", "distance", "overlap"
    );
    for o in [&nearest, &custom] {
        let makespan = o
            .makespan_ticks
            .map_or("never".to_string(), |t| t.to_string());
        println!(
            "{:<14} {:>9} {:>9} {:>9}",
            o.strategy, makespan, o.total_distance, o.overlap_cells
        );
    }
    Ok(())
}
