//! Outcomes never claim what did not happen: a run
//! is `complete` only when the union of the robots' maps knows every
//! reachable free cell; otherwise its reason says why not; and events that
//! would come after the run (beyond `max_ticks`, after everyone stopped)
//! change neither the outcome nor the trace.

use essaim::metrics::EndReason;
use essaim::{Outcome, Scenario, Simulation};
use std::path::Path;

fn run(text: &str) -> Outcome {
    let s = Scenario::from_ron(text, "test.ron", Path::new(env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{e}"));
    Simulation::new(&s).unwrap().run().outcome
}

/// `scenarios/rooms.ron` with `extra` fields spliced in.
fn rooms_with(extra: &str) -> String {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/rooms.ron"))
            .unwrap();
    text.replacen("Scenario(", &format!("Scenario(\n    {extra}"), 1)
}

#[test]
fn a_bump_robot_blocked_by_a_robot_tries_its_other_sides() {
    // Two robots nose to tail in a corridor, no radio: the front one used
    // to retry the side where its teammate stood, give up, and the run said
    // "complete" at 40% (`scenarios/maze.ron` the same way: 2%).
    let o = run(
        "Scenario(map: Inline([\"###\", \"#.#\", \"#.#\", \"#.#\", \"#.#\", \"#.#\", \"###\"]), \
         robots: At([(1, 1), (1, 2)]), sensor: (model: bump), comm: (range: 0.0))",
    );
    assert_eq!(
        (o.reason, o.explored_fraction),
        (EndReason::Complete, 1.0),
        "{o:?}"
    );
    let maze =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/maze.ron"))
            .unwrap()
            .replacen(
                "Scenario(",
                "Scenario(\n    sensor: (model: bump), comm: (range: 0.0),",
                1,
            );
    let o = run(&maze);
    assert_eq!(
        (o.reason, o.explored_fraction),
        (EndReason::Complete, 1.0),
        "{o:?}"
    );
}

#[test]
fn every_robot_crashed_at_the_start_is_not_complete() {
    let o = run(&rooms_with(
        "faults: [Crash(robot: 0, at: 0), Crash(robot: 1, at: 0), Crash(robot: 2, at: 0), Crash(robot: 3, at: 0)],",
    ));
    assert_eq!(o.reason, EndReason::AllCrashed, "{o:?}");
    assert!(!o.completed);
    assert!(o.explored_fraction < 1.0);
}

#[test]
fn events_after_the_end_change_nothing() {
    let plain = run(&rooms_with(""));
    assert_eq!(plain.reason, EndReason::Complete);
    // A crash long after everyone stopped, beyond max_ticks: the run is
    // complete, not cut off at max_ticks.
    let late = run(&rooms_with(
        "faults: [Crash(robot: 1, at: 18446744073709551615)],",
    ));
    assert_eq!(late.reason, EndReason::Complete, "{late:?}");
    assert!(late.completed);
    assert_eq!(late.finished_ticks, plain.finished_ticks);
    assert_eq!(late.trace_hash, plain.trace_hash);
    // A crash within max_ticks but after everyone stopped, with nothing
    // else left to happen: it must not move the end event (or the hash).
    let after = run(&rooms_with("faults: [Crash(robot: 2, at: 15000)],"));
    assert_eq!(after.reason, EndReason::Complete, "{after:?}");
    assert_eq!(after.finished_ticks, plain.finished_ticks);
    assert_eq!(after.trace_hash, plain.trace_hash);
    // A timer far beyond max_ticks (a long isolation silence).
    let timer = run(&rooms_with("isolation: (ticks: 100000, backoff: 2),"));
    assert_eq!(timer.reason, EndReason::Complete, "{timer:?}");
    assert!(timer.finished_ticks < 20000, "{timer:?}");
}

#[test]
fn complete_always_means_every_reachable_cell_known() {
    // Configurations that could claim "complete" with most of the map
    // unknown (a bump sensor without radio stops at the first robot in its
    // way), and ordinary ones.
    let maze =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/maze.ron"))
            .unwrap();
    for extra in [
        "",
        "sensor: (model: bump), comm: (range: 0.0),",
        "comm: (range: 0.0),",
    ] {
        for text in [
            rooms_with(extra),
            maze.replacen("Scenario(", &format!("Scenario(\n    {extra}"), 1),
        ] {
            let o = run(&text);
            assert_eq!(
                o.completed,
                o.reason == EndReason::Complete && o.explored_fraction == 1.0,
                "{extra}: {o:?}"
            );
            if o.reason == EndReason::Complete {
                assert_eq!(o.explored_fraction, 1.0, "{extra}: {o:?}");
            }
        }
    }
}

/// The map is fully known at tick 830 while a bump robot could keep
/// retrying the side a teammate stood on until max_ticks: the run must end,
/// completed.
#[test]
fn the_hungarian_bump_livelock_ends() {
    let maze =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/maze.ron"))
            .unwrap();
    let text: String = maze
        .lines()
        .filter(|l| !["seed:", "max_ticks:", "strategy:"].iter().any(|k| l.trim_start().starts_with(k)))
        .collect::<Vec<_>>()
        .join("\n")
        .replacen(
            "Scenario(",
            "Scenario(\n    strategy: \"hungarian\", redecide: every_step, movement: eight, sensor: (model: bump), \
             comm: (protocol: full(period: 10), loss: constant(0.3), line_of_sight: block, bandwidth: Some(200), \
             overflow: drop, range: 6.0, settle_ticks: 50), seed: 843054388038, max_ticks: 60000,",
            1,
        );
    let o = run(&text);
    assert_eq!(o.reason, EndReason::Complete, "{o:?}");
    assert!(o.finished_ticks < 5000, "{o:?}");
}

/// Alternates between its first two frontier cells (in the map's order) at
/// every decision: the study's oscillating robot (6.2), on purpose.
struct Torn(u64);
impl essaim::strategy::Strategy for Torn {
    fn name(&self) -> &str {
        "torn"
    }
    fn decide(
        &mut self,
        ctx: &mut essaim::strategy::DecisionContext<'_>,
    ) -> Option<essaim::strategy::Decision> {
        let mut f: Vec<_> = ctx.frontiers.to_vec();
        f.sort_by_key(|c| (c.y, c.x));
        self.0 += 1;
        let target = *f.get((self.0 % 2) as usize).or(f.first())?;
        Some(essaim::strategy::Decision { target, cost: 0 })
    }
}

#[test]
fn oscillations_count_a_robot_going_back_to_the_target_it_just_left() {
    let text = "Scenario(map: Inline([\"##########################\", \"#........................#\", \"##########################\"]), robots: At([(12, 1)]), redecide: every_step, max_ticks: 400)";
    let s = Scenario::from_ron(text, "torn.ron", Path::new(".")).unwrap();
    let torn = Simulation::new(&s)
        .unwrap()
        .with_strategy("torn", |_| Box::new(Torn(0)))
        .run()
        .outcome;
    // None → A, A → B: no oscillation yet; from then on a change goes back
    // to the target left at the change before, except when the frontier
    // cell it left has moved on (its end of the corridor was seen further).
    assert!(
        4 * torn.oscillations >= 3 * torn.target_changes
            && torn.oscillations + 2 <= torn.target_changes,
        "{} oscillations in {} changes",
        torn.oscillations,
        torn.target_changes
    );
    assert_eq!(torn.per_robot[0].oscillations, torn.oscillations);
    let nearest = run(text);
    assert_eq!(
        nearest.oscillations, 0,
        "nearest keeps to one end: {nearest:?}"
    );
}
