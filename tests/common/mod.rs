//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The names of the scenarios directly in `scenarios/` (not the sweep
/// files), sorted; at least ten of them.
pub fn top_level_scenarios() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".ron") && !n.contains("sweep"))
        .collect();
    names.sort();
    assert!(names.len() >= 10, "{names:?}");
    names
}

pub fn scenario_path(name: &str) -> PathBuf {
    root().join("scenarios").join(name)
}

/// insta settings that store snapshots in the top-level `snapshots/`.
pub fn snapshots() -> insta::Settings {
    let mut s = insta::Settings::clone_current();
    s.set_snapshot_path(root().join("snapshots"));
    s.set_prepend_module_to_snapshot(true);
    s
}

/// The shipped scenario `name` run with seed `seed`, its sensor misreading
/// either way with probability `noise` and its bodies slipping with
/// probability `slip`.
pub fn run_imperfect(name: &str, noise: f64, slip: f64, seed: u64) -> essaim::Outcome {
    let mut s = essaim::Scenario::from_file(scenario_path(name)).unwrap();
    s.sensor.noise.false_free = noise;
    s.sensor.noise.false_obstacle = noise;
    s.body.slip = slip;
    s.seed = seed;
    s.recheck().unwrap();
    essaim::Simulation::new(&s).unwrap().run().outcome
}

pub const SHIPPED: &[&str] = &[
    "corridor.ron",
    "t_junction.ron",
    "maze.ron",
    "rooms.ron",
    "open.ron",
];

/// A partly known random map for property tests: each cell unknown (a
/// fifth), free (three fifths) or an obstacle (a fifth).
pub fn known_map(
    w: u32,
    h: u32,
) -> impl proptest::strategy::Strategy<Value = essaim::map::LocalMap> {
    use essaim::geom::Dims;
    use essaim::map::{CellState, LocalMap};
    use proptest::prelude::*;
    prop::collection::vec(0u8..10, (w * h) as usize).prop_map(move |v| {
        let dims = Dims::new(w, h);
        let mut m = LocalMap::new(dims);
        for (i, k) in v.into_iter().enumerate() {
            let s = match k {
                0..=5 => CellState::Free,
                6..=7 => CellState::Obstacle,
                _ => continue,
            };
            m.observe(dims.cell(i), s);
        }
        m
    })
}

/// The built-in strategies' names: what "every strategy" means in a test
/// binary where other tests register strategies of their own.
pub fn strategies() -> Vec<&'static str> {
    essaim::strategy::BUILT_IN.iter().map(|b| b.0).collect()
}
