//! A strategy registered by name is accepted by every entry point —
//! scenario text, `Simulation::new`, experiments, sweeps read from a file
//! — and decides as the strategy it wraps; an unknown name is an error
//! everywhere (a sweep built in code included), never a panic.

use essaim::Simulation;
use essaim::scenario::Scenario;
use essaim::strategy::{self, Decision, DecisionContext, Nearest, RegisterError, Strategy};
use essaim::sweep::{self, RunOptions, Sweep};
use std::path::Path;

/// Nearest under another name, counting nothing of its own: its runs must
/// be nearest's runs.
struct Twin(Nearest);

impl Strategy for Twin {
    fn name(&self) -> &str {
        "registered-twin"
    }
    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        self.0.decide(ctx)
    }
}

fn register_twin() {
    match strategy::register("registered-twin", "nearest, registered by a test", || {
        Box::new(Twin(Nearest))
    }) {
        Ok(()) | Err(RegisterError::Taken { .. }) => {}
        Err(e) => panic!("{e}"),
    }
}

fn maze() -> Scenario {
    Scenario::from_file(crate::common::scenario_path("maze.ron")).unwrap()
}

#[test]
fn a_registered_strategy_runs_from_scenario_text_and_decides_as_the_one_it_wraps() {
    register_twin();
    assert!(strategy::names().iter().any(|n| n == "registered-twin"));
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(dir.join("corridor.ron"))
        .unwrap()
        .replace("strategy: \"nearest\"", "strategy: \"registered-twin\"");
    let twin = Scenario::from_ron(&text, "corridor.ron", &dir).unwrap();
    let mut near = twin.clone();
    near.set_strategy("nearest").unwrap();
    let (a, b) = (
        Simulation::new(&twin).unwrap().run().outcome,
        Simulation::new(&near).unwrap().run().outcome,
    );
    assert_eq!(a.makespan_ticks, b.makespan_ticks);
    assert_eq!(a.total_distance, b.total_distance);
    assert_eq!(a.decisions, b.decisions);
    // Experiments take it beside the built-in ones.
    let names = vec!["nearest".to_string(), "registered-twin".to_string()];
    let outs = essaim::experiment::run_all(&maze(), &names, 2).unwrap();
    assert_eq!(outs.len(), 4);
    assert_eq!(outs[0].makespan_ticks, outs[2].makespan_ticks);
    assert_eq!(outs[1].makespan_ticks, outs[3].makespan_ticks);
}

#[test]
fn a_sweep_file_runs_a_registered_strategy() {
    register_twin();
    let dir = std::env::temp_dir().join(format!("essaim-registry-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/maze.ron");
    let text = format!(
        "Sweep(scenarios: [{scen:?}], strategies: [\"nearest\", \"registered-twin\"], seeds: 2)"
    );
    let sw = Sweep::from_ron(&text, "s.ron", &dir).unwrap();
    let opts = RunOptions {
        out: dir.join("out"),
        jobs: 2,
        shard: None,
        on_progress: None,
    };
    let report = sweep::run(&sw, &opts).unwrap();
    assert_eq!(report.rows.len(), 4);
    let makespans = |name: &str| -> Vec<Option<u64>> {
        report
            .rows
            .iter()
            .filter(|r| r.strategy == name)
            .map(|r| r.makespan_ticks)
            .collect()
    };
    let (twin, near) = (makespans("registered-twin"), makespans("nearest"));
    assert_eq!(twin.len(), 2);
    assert_eq!(twin, near);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_names_are_errors_everywhere() {
    let mut s = maze();
    s.strategy = "not-registered".into();
    let e = Simulation::new(&s)
        .err()
        .expect("an unknown strategy is refused");
    assert!(
        e.to_string().contains("unknown strategy `not-registered`"),
        "{e}"
    );
    let err = essaim::experiment::run_all(&maze(), &["not-registered".to_string()], 1);
    assert!(err.is_err());
    // A sweep built in code bypasses the file's checks: running it must
    // still end in an error, not a panic in a worker thread.
    let mut sw = Sweep::from_ron(
        &format!(
            "Sweep(scenarios: [{:?}], strategies: [\"nearest\"], seeds: 1)",
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/maze.ron")
        ),
        "s.ron",
        Path::new("."),
    )
    .unwrap();
    sw.jobs[0].strategy = "not-registered".into();
    let out = std::env::temp_dir().join(format!("essaim-registry-bad-{}", std::process::id()));
    let opts = RunOptions {
        out: out.clone(),
        jobs: 1,
        shard: None,
        on_progress: None,
    };
    let Err(e) = sweep::run(&sw, &opts) else {
        panic!("a sweep with an unknown strategy ran")
    };
    assert!(
        e.to_string().contains("unknown strategy `not-registered`"),
        "{e}"
    );
    assert!(sweep::coverage_by_robots(&sw).is_err());
    sw.jobs[0].strategy = "nearest".into();
    sw.jobs[0].scenario = 7;
    assert!(sweep::run(&sw, &opts).is_err());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn names_are_checked_when_registered() {
    let make = || Box::new(Nearest) as Box<dyn Strategy>;
    assert_eq!(
        strategy::register("nearest", "again", make),
        Err(RegisterError::Taken {
            kind: "strategy",
            name: "nearest".into()
        })
    );
    for bad in ["", "two words", "9lives", "semi;colon"] {
        assert_eq!(
            strategy::register(bad, "bad", make),
            Err(RegisterError::BadName {
                kind: "strategy",
                name: bad.into()
            })
        );
    }
    strategy::register("registered-once", "once", make).unwrap();
    assert_eq!(
        strategy::register("registered-once", "twice", make),
        Err(RegisterError::Taken {
            kind: "strategy",
            name: "registered-once".into()
        })
    );
}

/// `delta` under another name: its runs must be `delta`'s runs.
fn register_delta_twin() {
    use essaim::net::{DeltaBroadcast, Protocol};
    match essaim::net::register_protocol("delta-twin", "delta, registered by a test", |_, _| {
        Box::new(DeltaBroadcast::default()) as Box<dyn Protocol>
    }) {
        Ok(()) | Err(RegisterError::Taken { .. }) => {}
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_registered_protocol_runs_from_scenario_text_sweeps_and_by_name() {
    register_delta_twin();
    let text = std::fs::read_to_string(crate::common::scenario_path("maze.ron"))
        .unwrap()
        .replacen(
            "Scenario(",
            "Scenario(\n    comm: (protocol: registered(\"delta-twin\")),",
            1,
        );
    let base = crate::common::scenario_path("maze.ron");
    let s = Scenario::from_ron(&text, "maze-twin.ron", base.parent().unwrap()).unwrap();
    assert_eq!(s.comm.protocol.name(), "delta-twin");
    let twin = Simulation::new(&s).unwrap().run().outcome;
    let plain = Simulation::new(&maze()).unwrap().run().outcome;
    assert_eq!(
        twin.trace_hash, plain.trace_hash,
        "the same protocol under a name"
    );
    // By name: sweeps and the command line's --protocol.
    let spec = essaim::net::ProtocolSpec::by_name("delta-twin").unwrap();
    assert_eq!(spec, s.comm.protocol);
    let sw = Sweep::builder()
        .scenario(maze())
        .strategies(["nearest"])
        .protocols(["delta", "delta-twin"])
        .seeds(1)
        .build()
        .unwrap();
    let out = std::env::temp_dir().join(format!("essaim-proto-twin-{}", std::process::id()));
    let r = sweep::run(
        &sw,
        &RunOptions {
            out: out.clone(),
            jobs: 1,
            shard: None,
            on_progress: None,
        },
    )
    .unwrap();
    assert_eq!(r.rows[1].protocol, "delta-twin");
    assert_eq!(r.rows[0].trace_hash, r.rows[1].trace_hash);
    std::fs::remove_dir_all(out).ok();
    // Unknown in a file: the file's error, with the names there are.
    let bad = text.replace("delta-twin", "nope");
    let e = Scenario::from_ron(&bad, "bad.ron", base.parent().unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no protocol registered as `nope`") && e.contains("delta-twin"),
        "{e}"
    );
    let e = essaim::net::ProtocolSpec::by_name("nope").unwrap_err();
    assert!(e.contains("delta, full") && e.contains("delta-twin"), "{e}");
    assert!(matches!(
        essaim::net::register_protocol("delta", "", |_, _| Box::new(
            essaim::net::DeltaBroadcast::default()
        )),
        Err(RegisterError::Taken { .. })
    ));
}
