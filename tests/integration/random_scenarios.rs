//! Random scenarios, as a fuzzer would write them but valid: random maps,
//! strategies, protocols, loss, ranges, sensors, movement, re-decision
//! policies, schedules, planner options, odometry drift and crashes. Each one must load or be refused with a message
//! (never a panic), end with a reason, give the same trace hash twice (and
//! a third time with receptions handed over in queue order), and
//! say `complete` only when the union knows every reachable cell.
//!
//! CI runs 200 cases; a 1,000-case run is
//!
//! ```sh
//! ESSAIM_RANDOM_CASES=1000 cargo test --release --test random_scenarios
//! ```
//!
//! (a few seconds; 1,000 cases passed on 2026-12-16, and 20,000). A failure prints the scenario
//! text and proptest's seed, which reproduce it.

use essaim::metrics::EndReason;
use essaim::{Scenario, Simulation};
use proptest::prelude::*;
use std::path::Path;

const PROTOCOLS: [&str; 7] = [
    "delta",
    "full(period: 7)",
    "buffer(k: 3)",
    "radius(radius: 3)",
    "nack(period: 8, history: 16, timeout: 9)",
    "ack(period: 6, timeout: 11)",
    "anti_entropy(period: 9)",
];
const REDECIDE: [&str; 4] = ["target_gone", "on_arrival", "every_step", "every(5)"];
const SCHEDULES: [&str; 4] = ["simultaneous", "sequential", "rounds", "turns"];
const PLANNERS: [&str; 4] = [
    "()",
    "(max_move: Some(1))",
    "(robots_as_obstacles: true, path_ties: row_major)",
    "(robots_as_obstacles: true, unknown_cost: Some(1), max_move: Some(2))",
];

fn map_rows(w: usize, h: usize, cells: &[bool]) -> Vec<String> {
    (0..h)
        .map(|y| {
            (0..w)
                .map(|x| {
                    let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                    if border || cells[y * w + x] { '#' } else { '.' }
                })
                .collect()
        })
        .collect()
}

prop_compose! {
    fn scenario()(
        w in 4usize..24,
        h in 4usize..18,
        cells in prop::collection::vec(prop::bool::weighted(0.25), 24 * 18),
        robots in 1usize..6,
        strategy in prop::sample::select(crate::common::strategies()),
        protocol in prop::sample::select(PROTOCOLS.to_vec()),
        redecide in prop::sample::select(REDECIDE.to_vec()),
        loss in prop_oneof![Just(0.0), 0.0f64..0.6],
        range in prop_oneof![Just(0.0), 1.0f64..12.0, Just(1000.0)],
        bump in prop::bool::weighted(0.2),
        radius in 1.0f64..4.0,
        eight in prop::bool::weighted(0.3),
        crash in prop::option::weighted(0.3, (0usize..6, 0u64..200)),
        latency in 0u64..3,
        schedule in prop::sample::select(SCHEDULES.to_vec()),
        planner in prop::sample::select(PLANNERS.to_vec()),
        drift in prop_oneof![3 => Just((0.0, 0.0)), 1 => (0.0f64..0.1, 0.0f64..0.1)],
        noise in prop_oneof![3 => Just(0.0), 1 => 0.0f64..0.1],
        mapping in prop_oneof![
            3 => Just("ternary".to_string()),
            1 => (1u8..=15, 1u8..=15).prop_map(|(m, c)| format!("occupancy(margin: {}, cap: {c})", m.min(c))),
        ],
        seed in any::<u64>(),
    ) -> String {
        let rows = map_rows(w, h, &cells);
        let sensor = if bump {
            "(model: bump)".to_string()
        } else {
            format!("(radius: {radius:.2}, noise: (false_free: {noise:.3}, false_obstacle: {noise:.3}))")
        };
        let faults = match crash {
            Some((r, at)) if r < robots => format!("[Crash(robot: {r}, at: {at})]"),
            _ => "[]".into(),
        };
        // The first free cell is the start; fewer free cells than robots
        // is an error the loader must report.
        let start = rows
            .iter()
            .enumerate()
            .find_map(|(y, r)| r.find('.').map(|x| (x, y)))
            .unwrap_or((1, 1));
        format!(
            "Scenario(map: Inline({rows:?}), robots: Around(count: {robots}, start: {start:?}), \
             strategy: {strategy:?}, redecide: {redecide}, movement: {}, sensor: {sensor}, \
             comm: (range: {range:.2}, latency: {latency}, loss: constant({loss:.3}), protocol: {protocol}, settle_ticks: 30), \
             schedule: {schedule}, planner: {planner}, body: (slip: {:.3}, heading_error: {:.3}), \
             faults: {faults}, mapping: {mapping}, seed: {seed}, max_ticks: 4000)",
            if eight { "eight" } else { "four" },
            drift.0,
            drift.1,
        )
    }
}

fn cases() -> u32 {
    std::env::var("ESSAIM_RANDOM_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn any_valid_scenario_runs_twice_the_same_and_says_what_happened(text in scenario()) {
        let s = match Scenario::from_ron(&text, "random.ron", Path::new(".")) {
            Ok(s) => s,
            Err(e) => {
                // Only an impossible map or placement may be refused: the
                // rest of the text is valid by construction.
                let m = e.to_string();
                prop_assert!(
                    m.contains("free cells are reachable") || m.contains("start cell") || m.contains("no free cell"),
                    "{m}\n{text}"
                );
                return Ok(());
            }
        };
        let a = Simulation::new(&s).unwrap().run().outcome;
        let b = Simulation::new(&s).unwrap().run().outcome;
        prop_assert_eq!(&a.trace_hash, &b.trace_hash, "{}", text);
        // Receptions handed over in queue order, message by message: the
        // same run as robot by robot.
        let queued = Simulation::new(&s).unwrap().with_receptions_in_queue_order().run().outcome;
        prop_assert_eq!(&a.trace_hash, &queued.trace_hash, "{}", text);
        prop_assert_eq!(a.completed, a.reason == EndReason::Complete, "{}", text);
        if a.completed {
            prop_assert_eq!(a.explored_fraction, 1.0, "{}", text);
        }
        prop_assert!(a.finished_ticks <= 4000 + 30, "{:?}\n{}", a, text);
    }
}
