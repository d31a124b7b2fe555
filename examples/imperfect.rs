//! What the probabilistic map buys: every (map, strategy, sensor noise,
//! odometry slip) of the README's "Imperfect robots" table, run with
//! ternary and with occupancy mapping over a few seeds, printed as one
//! Markdown row per setting (ternary → occupancy in each cell).
//!
//! ```text
//!  scenarios/{rooms, movingai_maze}.ron × {nearest, minpos}
//!    × noise {0, 0.01, 0.05} × slip {0, 0.01, 0.05} × {ternary, occupancy} × seeds
//!      ──▶ Simulation::run (in parallel; each run is a function of its seed)
//!      ──▶ complete runs, explored, makespan, cells wrong ──▶ one row
//! ```
//!
//! ```sh
//! cargo run --release --example imperfect              # 20 seeds: 1 440 runs, about 8 s on two cores
//! cargo run --release --example imperfect -- --seeds 5  # the seeds of the README's earlier tables
//! ```

use essaim::map::{Mapping, Occupancy};
use essaim::{Outcome, Scenario, Simulation};
use rayon::prelude::*;

fn run(map: &str, strategy: &str, noise: f64, slip: f64, mapping: Mapping, seed: u64) -> Outcome {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{map}.ron"));
    let mut s = Scenario::from_file(path).expect("a shipped scenario");
    s.set_strategy(strategy).expect("a known strategy");
    s.sensor.noise.false_free = noise;
    s.sensor.noise.false_obstacle = noise;
    s.body.slip = slip;
    s.mapping = mapping;
    s.seed = seed;
    s.recheck().expect("a valid setting");
    Simulation::new(&s).expect("a known strategy").run().outcome
}

/// "complete n/k", explored, makespan over the runs that reached it, and
/// the mean cells wrong (false free / false obstacle / conflicts).
fn summary(runs: &[Outcome]) -> (String, String, String, String) {
    let k = runs.len() as f64;
    let complete = runs.iter().filter(|o| o.completed).count();
    let explored = runs.iter().map(|o| o.explored_fraction).sum::<f64>() / k;
    let reached: Vec<u64> = runs.iter().filter_map(|o| o.makespan_ticks).collect();
    let makespan = if reached.is_empty() {
        "–".to_string()
    } else {
        format!(
            "{:.0}",
            reached.iter().sum::<u64>() as f64 / reached.len() as f64
        )
    };
    let mean = |f: fn(&Outcome) -> u64| runs.iter().map(f).sum::<u64>() as f64 / k;
    let wrong = format!(
        "{:.0}/{:.0}/{:.0}",
        mean(|o| o.map_false_free),
        mean(|o| o.map_false_obstacle),
        mean(|o| o.map_conflicts)
    );
    (
        format!("{complete}/{}", runs.len()),
        format!("{:.1}%", 100.0 * explored),
        makespan,
        wrong,
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args
        .iter()
        .position(|a| a == "--seeds")
        .and_then(|k| args.get(k + 1))
        .map(|v| v.parse().expect("--seeds N"))
        .unwrap_or(20);
    let occupancy = Mapping::Occupancy {
        margin: Occupancy::default().margin,
        cap: Occupancy::default().cap,
    };
    let mut settings = Vec::new();
    for map in ["rooms", "movingai_maze"] {
        for strategy in ["nearest", "minpos"] {
            for noise in [0.0, 0.01, 0.05] {
                for slip in [0.0, 0.01, 0.05] {
                    settings.push((map, strategy, noise, slip));
                }
            }
        }
    }
    let jobs: Vec<(usize, Mapping, u64)> = (0..settings.len())
        .flat_map(|k| {
            [Mapping::Ternary, occupancy]
                .into_iter()
                .flat_map(move |m| (1..=seeds).map(move |seed| (k, m, seed)))
        })
        .collect();
    let t0 = std::time::Instant::now();
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|&(k, m, seed)| {
            let (map, strategy, noise, slip) = settings[k];
            run(map, strategy, noise, slip, m, seed)
        })
        .collect();
    println!(
        "| map | strategy | noise | slip | runs complete | explored (union) | makespan where reached | cells wrong: false free / false obstacle / conflicts |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let per = seeds as usize;
    for (k, &(map, strategy, noise, slip)) in settings.iter().enumerate() {
        let base = k * 2 * per;
        let t = summary(&outcomes[base..base + per]);
        let o = summary(&outcomes[base + per..base + 2 * per]);
        println!(
            "| {map} | {strategy} | {noise} | {slip} | {} → {} | {} → {} | {} → {} | {} → {} |",
            t.0, o.0, t.1, o.1, t.2, o.2, t.3, o.3
        );
    }
    eprintln!(
        "{} runs ({} seeds) in {:.1} s; each cell: ternary → occupancy(margin: 1, cap: 15)",
        outcomes.len(),
        seeds,
        t0.elapsed().as_secs_f64()
    );
}
