//! The README's results table: makespan per strategy, mean ± 95% CI over
//! seeds 1..=20, on every shipped scenario with 2, 4, 8 and 16 robots
//! (placed around robot 0's start, in BFS order).
//!
//! ```text
//!  scenario × robots ──▶ experiment::run_all (strategies × seeds, on all cores)
//!                     ──▶ experiment::summarise ──▶ one Markdown row
//! ```
//!
//! Run: `cargo run --release --example results_table`

use essaim::scenario::RobotsSpec;
use essaim::{Scenario, experiment, strategy};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds = 20;
    let names: Vec<String> = strategy::names().into_iter().map(String::from).collect();
    println!("| scenario | robots | {} |", names.join(" | "));
    println!("|---|---|{}", "---|".repeat(names.len()));
    for scenario in ["corridor", "t_junction", "maze", "rooms", "open"] {
        let path = format!("{}/scenarios/{scenario}.ron", env!("CARGO_MANIFEST_DIR"));
        let base = Scenario::from_file(&path)?;
        let start = base.starts[0].cell;
        for robots in [2usize, 4, 8, 16] {
            let mut s = base.clone();
            s.set_robots(RobotsSpec::Around {
                count: robots,
                start: (start.x, start.y),
            })?;
            let runs = experiment::run_all(&s, &names, seeds)?;
            let rows = experiment::summarise(&runs, &names);
            let best = rows
                .iter()
                .map(|r| r.makespan_mean)
                .fold(f64::INFINITY, f64::min);
            let cells: Vec<String> = rows
                .iter()
                .map(|r| {
                    let mut c = format!("{:.0} ± {:.0}", r.makespan_mean, r.makespan_ci95);
                    if r.completed < r.runs {
                        c.push_str(&format!(" ({}/{} done)", r.completed, r.runs));
                    }
                    if r.makespan_mean == best {
                        format!("**{c}**")
                    } else {
                        c
                    }
                })
                .collect();
            println!("| {scenario} | {robots} | {} |", cells.join(" | "));
        }
    }
    Ok(())
}
