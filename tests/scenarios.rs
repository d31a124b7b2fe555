//! Every shipped scenario completes with nearest; its final map and outcome
//! are pinned by a snapshot (a snapshot change is a behaviour change).

mod common;

use essaim::{Scenario, Simulation, report};

#[test]
fn shipped_scenarios_complete_and_match_their_snapshots() {
    for name in common::SHIPPED {
        let s = Scenario::from_file(common::scenario_path(name)).unwrap();
        assert_eq!(s.strategy, "nearest");
        let run = Simulation::new(&s).unwrap().run();
        let o = &run.outcome;
        assert!(o.completed, "{name}: {:?}", o.reason);
        assert_eq!(o.explored_fraction, 1.0, "{name}");
        assert!(o.makespan_ticks.unwrap() <= o.finished_ticks, "{name}");
        assert_eq!(
            o.total_distance,
            o.per_robot.iter().map(|r| r.distance).sum::<u64>()
        );
        let body = format!(
            "{}\n{}",
            report::ascii_map(&run),
            serde_json::to_string_pretty(o).unwrap()
        );
        common::snapshots().bind(|| {
            insta::assert_snapshot!(name.trim_end_matches(".ron"), body);
        });
    }
}

#[test]
fn the_built_in_default_is_rooms() {
    // The binary embeds scenarios/rooms.ron; make sure it parses without
    // its directory around (inline map, no file references).
    let text = std::fs::read_to_string(common::scenario_path("rooms.ron")).unwrap();
    let s = Scenario::from_ron(&text, "built in", std::path::Path::new("/nonexistent")).unwrap();
    assert_eq!(s.starts.len(), 4);
}

#[test]
fn bump_sensor_explores_by_touch() {
    // The study's robots have no range sensor: they learn walls by bumping.
    let rows = ["#######", "#.....#", "#.#.#.#", "#.....#", "#######"];
    let text = format!(
        "Scenario(map: Inline({rows:?}), robots: At([(1, 1), (5, 3)]), sensor: (model: bump))"
    );
    let s = Scenario::from_ron(&text, "bump", ".".as_ref()).unwrap();
    let run = Simulation::new(&s).unwrap().run();
    assert!(run.outcome.completed, "{:?}", run.outcome.reason);
    // Every free cell is stood on or known free, every wall next to a free
    // cell has been bumped into: no frontier left in the union.
    assert_eq!(run.union_map().frontier_count(), 0);
    assert_eq!(run.outcome.explored_fraction, 1.0);
}
