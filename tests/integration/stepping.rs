//! A run driven step by step (one tick at a time, or to a tick and then to
//! the end) is the run `Simulation::run` makes alone: the same outcome,
//! trace hash included, for every shipped scenario under strategies that
//! talk over the radio, crash, stop at `max_ticks` or run in turns; and the
//! views between steps are the run's state.

use essaim::Simulation;
use essaim::scenario::Scenario;

fn scenarios() -> Vec<Scenario> {
    let mut out = Vec::new();
    for name in crate::common::SHIPPED
        .iter()
        .chain(&["border.ron", "png_lse_arena.ron"])
    {
        let base = Scenario::from_file(crate::common::scenario_path(name)).unwrap();
        for strategy in ["nearest", "minpos", "auction"] {
            let mut s = base.clone();
            s.set_strategy(strategy).unwrap();
            out.push(s);
        }
    }
    // A robot crashing, a run cut at max_ticks, robots in turns.
    let mut crash = Scenario::from_file(crate::common::scenario_path("rooms.ron")).unwrap();
    crash.faults = vec![essaim::scenario::Fault::Crash { robot: 1, at: 40 }];
    out.push(crash);
    let mut cut = Scenario::from_file(crate::common::scenario_path("maze.ron")).unwrap();
    cut.max_ticks = 60;
    out.push(cut);
    let mut turns = Scenario::from_file(crate::common::scenario_path("rooms.ron")).unwrap();
    turns.schedule = essaim::scenario::Schedule::Turns;
    out.push(turns);
    out
}

#[test]
fn a_run_stepped_tick_by_tick_is_the_run() {
    for s in scenarios() {
        let whole = Simulation::new(&s).unwrap().run().outcome;
        let mut sim = Simulation::new(&s).unwrap();
        let mut ticks = 0u64;
        while !sim.is_done() {
            sim.step();
            ticks += 1;
            assert_eq!(sim.tick(), Some(ticks - 1));
            assert!(ticks < 1_000_000, "{}: never done", s.name);
        }
        let stepped = sim.run().outcome;
        assert_eq!(stepped, whole, "{} {}", s.name, s.strategy);
    }
}

#[test]
fn a_run_advanced_to_a_tick_then_run_is_the_run() {
    for s in scenarios() {
        let whole = Simulation::new(&s).unwrap().run().outcome;
        for stop in [0, 1, 7, 30] {
            let mut sim = Simulation::new(&s).unwrap();
            sim.run_until(stop);
            sim.run_until(stop); // again: nothing more
            assert_eq!(sim.tick(), Some(stop));
            assert_eq!(sim.run().outcome, whole, "{} stopped at {stop}", s.name);
        }
    }
}

#[test]
fn views_between_steps_are_the_runs_state() {
    let s = Scenario::from_file(crate::common::scenario_path("rooms.ron")).unwrap();
    let mut sim = Simulation::new(&s).unwrap();
    assert!(sim.robot_map(0).is_none() && sim.explored_fraction() == 0.0);
    let mut last = 0.0;
    let mut known = 0;
    for _ in 0..40 {
        sim.step();
        let seen = sim.explored_fraction();
        assert!(seen >= last, "coverage never shrinks");
        last = seen;
        let k = sim.robot_map(0).unwrap().known_count();
        assert!(k >= known, "a robot's map never forgets here");
        known = k;
    }
    assert!(last > 0.0);
    assert!(sim.robot_map(s.starts.len()).is_none());
    let pose = sim.pose(0).unwrap();
    let end = sim.run();
    assert!(end.outcome.completed);
    // The pose read at tick 39 is one the robot's trail went through.
    assert!(end.paths[0].iter().any(|c| c == pose.cell));
}
