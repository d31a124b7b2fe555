//! Setting one scenario field by its path (`Scenario::set_field`), as
//! sweep axes do: every section a file has can be reached, values parse
//! with the file's own syntax, and a bad path or value is refused with
//! what there is, leaving the scenario as it was.

use essaim::Scenario;

fn rooms() -> Scenario {
    Scenario::from_file("scenarios/rooms.ron").expect("shipped scenario")
}

#[test]
fn fields_of_every_kind_can_be_set() {
    let mut s = rooms();
    s.set_field("comm.range", "20").unwrap();
    s.set_field("comm.latency", "2").unwrap();
    s.set_field("comm.loss", "constant(0.25)").unwrap();
    s.set_field("sensor.radius", "3").unwrap();
    s.set_field("body.slip", "0.1").unwrap();
    s.set_field("redecide", "every_step").unwrap();
    s.set_field("seed", "9").unwrap();
    s.set_field("strategy", "\"minpos\"").unwrap();
    assert_eq!(s.comm.range, 20.0);
    assert_eq!(s.comm.latency, 2);
    assert_eq!(s.comm.loss, essaim::world::Loss::Constant(0.25));
    assert_eq!(s.sensor.radius, 3.0);
    assert_eq!(s.body.slip, 0.1);
    assert_eq!(s.redecide, essaim::pilot::Redecide::EveryStep);
    assert_eq!((s.seed, s.strategy.as_str()), (9, "minpos"));
    // The same settings written in a scenario file give the same run.
    let mut by_file = rooms();
    by_file.comm.range = 20.0;
    by_file.comm.latency = 2;
    by_file.comm.loss = essaim::world::Loss::Constant(0.25);
    by_file.sensor.radius = 3.0;
    by_file.body.slip = 0.1;
    by_file.redecide = essaim::pilot::Redecide::EveryStep;
    by_file.seed = 9;
    by_file.strategy = "minpos".into();
    let run = |s: &Scenario| essaim::Simulation::new(s).unwrap().run().outcome.trace_hash;
    assert_eq!(run(&s), run(&by_file));
}

#[test]
fn bad_paths_and_values_are_refused_and_change_nothing() {
    let mut s = rooms();
    let before = s.clone();
    let cases = [
        ("comm.rnage", "3", "its fields are"),
        ("com.range", "3", "a path starts with one of"),
        ("comm.range.x", "3", "no field `x`"),
        ("comm.range", "\"far\"", "comm.range = \"far\""),
        ("comm.loss", "Sometimes(0.1)", "comm.loss = Sometimes(0.1)"),
        ("sensor.radius", "0", "radius"),
        ("comm..range", "3", "not a field path"),
        ("strategy", "\"no_such\"", "no_such"),
    ];
    for (path, value, says) in cases {
        let e = s.set_field(path, value).unwrap_err();
        assert!(e.contains(says), "{path} = {value}: {e}");
        assert_eq!(s.comm.range, before.comm.range);
        assert_eq!(s.sensor.radius, before.sensor.radius);
        assert_eq!(s.strategy, before.strategy);
    }
}
