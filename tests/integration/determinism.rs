//! A run is a pure function of (scenario, seed): the same inputs give the
//! same trace, event for event; other seeds change the runs that draw.

use crate::common;

use essaim::trace::TraceEvent;
use essaim::{Scenario, Simulation};

fn trace_of(s: &Scenario) -> (Vec<TraceEvent>, String) {
    let mut t = Vec::new();
    let run = Simulation::new(s).unwrap().with_trace(&mut t).run();
    (t, run.outcome.trace_hash)
}

#[test]
fn two_runs_give_the_same_trace_event_for_event() {
    for name in common::SHIPPED {
        let s = Scenario::from_file(common::scenario_path(name)).unwrap();
        let (a, ha) = trace_of(&s);
        let (b, hb) = trace_of(&s);
        // Like madsim's check: report the first event that differs, not
        // just that the hashes do.
        if let Some(k) = a.iter().zip(&b).position(|(x, y)| x != y) {
            panic!(
                "{name}: runs diverge at event {k}: {:?} vs {:?}",
                a[k], b[k]
            );
        }
        assert_eq!(a.len(), b.len(), "{name}");
        assert_eq!(ha, hb, "{name}");
    }
}

/// The engine hands a tick's receptions over robot by robot; in queue
/// order, message by message, the run is the same, event for event: on
/// every shipped scenario, and on swarms that hear each other at once,
/// with losses, no latency and a crash.
#[test]
fn receptions_handed_over_robot_by_robot_make_the_queued_run() {
    let queued = |s: &Scenario| {
        let mut t = Vec::new();
        let run = Simulation::new(s)
            .unwrap()
            .with_receptions_in_queue_order()
            .with_trace(&mut t)
            .run();
        (t, run.outcome.trace_hash)
    };
    let mut scenarios: Vec<(String, Scenario)> = common::SHIPPED
        .iter()
        .map(|name| {
            let s = Scenario::from_file(common::scenario_path(name)).unwrap();
            (name.to_string(), s)
        })
        .collect();
    let rows: Vec<String> = (0..24)
        .map(|y| {
            (0..32)
                .map(|x| if x % 8 == 4 && y % 6 != 2 { '#' } else { '.' })
                .collect()
        })
        .collect();
    let swarms = [
        (0, 0.0, "nearest", ""),
        (1, 0.2, "minpos", ""),
        (2, 0.4, "greedy", ""),
        (1, 0.2, "nearest", ", relay_hops: 2"),
        (1, 0.0, "nearest", ", model: central"),
    ];
    for (latency, loss, strategy, more) in swarms {
        let text = format!(
            "Scenario(map: Inline({rows:?}), robots: Around(count: 20, start: (1, 1)), \
             strategy: {strategy:?}, \
             comm: (range: 1000.0, latency: {latency}, loss: constant({loss}){more}), \
             faults: [Crash(robot: 3, at: 25)], seed: 7)"
        );
        let s = Scenario::from_ron(&text, "swarm.ron", std::path::Path::new(".")).unwrap();
        scenarios.push((format!("swarm, latency {latency}, loss {loss}{more}"), s));
    }
    for (name, s) in &scenarios {
        let (a, ha) = trace_of(s);
        let (b, hb) = queued(s);
        if let Some(k) = a.iter().zip(&b).position(|(x, y)| x != y) {
            panic!(
                "{name}: orders diverge at event {k}: {:?} vs {:?}",
                a[k], b[k]
            );
        }
        assert_eq!((a.len(), ha), (b.len(), hb), "{name}");
    }
}

#[test]
fn the_hash_covers_the_trace() {
    let s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    let (t, h) = trace_of(&s);
    let mut hasher = essaim::trace::StableHasher::default();
    for e in &t {
        essaim::trace::hash_event(&mut hasher, e);
    }
    assert_eq!(format!("{:016x}", std::hash::Hasher::finish(&hasher)), h);
}

#[test]
fn another_seed_changes_a_run_that_draws() {
    // In the maze, robots block each other and draw their back-off from
    // their own streams: the seed must show in the trace.
    let mut s = Scenario::from_file(common::scenario_path("maze.ron")).unwrap();
    let (_, h1) = trace_of(&s);
    s.seed = 2;
    let (_, h2) = trace_of(&s);
    assert_ne!(h1, h2);
}

#[test]
fn a_run_without_draws_ignores_the_seed() {
    // One robot is never blocked, so it never draws: the seed cannot matter.
    let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    s.set_robots(essaim::scenario::RobotsSpec::At(vec![(2, 2)]))
        .unwrap();
    let (_, h1) = trace_of(&s);
    s.seed = 99;
    let (_, h2) = trace_of(&s);
    assert_eq!(h1, h2);
}

#[test]
fn robot_streams_are_independent_of_team_size() {
    use rand::RngExt;
    let mut a = essaim::engine::robot_stream(7, 3);
    let mut b = essaim::engine::robot_stream(7, 3);
    let mut c = essaim::engine::robot_stream(7, 4);
    let xa: Vec<u64> = (0..4).map(|_| a.random()).collect();
    let xb: Vec<u64> = (0..4).map(|_| b.random()).collect();
    let xc: Vec<u64> = (0..4).map(|_| c.random()).collect();
    assert_eq!(xa, xb);
    assert_ne!(xa, xc);
}

#[test]
fn the_whole_radio_stays_deterministic() {
    // Every random and stateful part at once: loss bursts, jitter, a
    // bandwidth queue, walls, the relay, a repairing protocol, isolation.
    use essaim::net::ProtocolSpec;
    use essaim::world::Loss;
    for protocol in ["nack", "ack", "anti-entropy"] {
        let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        s.comm.protocol = ProtocolSpec::by_name(protocol).unwrap();
        s.comm.loss = Loss::GilbertElliott {
            good_to_bad: 0.1,
            bad_to_good: 0.3,
            loss_good: 0.05,
            loss_bad: 0.8,
        };
        s.comm.jitter = 2;
        s.comm.bandwidth = Some(400);
        s.comm.line_of_sight = essaim::world::LineOfSight::Attenuate(0.3);
        s.comm.range = 7.0;
        s.comm.relay_hops = 2;
        s.comm.settle_ticks = 100;
        s.isolation.ticks = 25;
        s.recheck().unwrap();
        let (a, ha) = trace_of(&s);
        let (b, hb) = trace_of(&s);
        if let Some(k) = a.iter().zip(&b).position(|(x, y)| x != y) {
            panic!(
                "{protocol}: runs diverge at event {k}: {:?} vs {:?}",
                a[k], b[k]
            );
        }
        assert_eq!(ha, hb, "{protocol}");
        assert!(a.iter().any(|e| matches!(e, TraceEvent::Relay { .. })));
    }
}

#[test]
fn a_progress_callback_changes_nothing_and_reports_in_order() {
    for name in common::SHIPPED {
        let s = Scenario::from_file(common::scenario_path(name)).unwrap();
        let (plain, hash) = trace_of(&s);
        let mut reports = Vec::new();
        let mut t = Vec::new();
        let run = Simulation::new(&s)
            .unwrap()
            .with_progress(7, |p| reports.push(*p))
            .with_trace(&mut t)
            .run();
        assert_eq!(run.outcome.trace_hash, hash, "{name}");
        assert_eq!(t, plain, "{name}: a progress callback changed the trace");
        let end = run.outcome.finished_ticks;
        // At most one report per 7 ticks, none before tick 7, in time
        // order, explored never falling, events never more than the run's.
        for w in reports.windows(2) {
            assert!(w[1].tick / 7 > w[0].tick / 7, "{name}: {:?}", w);
            assert!(w[1].explored >= w[0].explored, "{name}");
            assert!(w[1].events >= w[0].events, "{name}");
        }
        for p in &reports {
            assert!(p.tick >= 7 && p.tick <= s.max_ticks, "{name}: {p:?}");
            assert_eq!(p.max_ticks, s.max_ticks, "{name}");
            assert!(p.events <= run.outcome.events, "{name}");
            assert!(p.explored <= run.outcome.explored_fraction, "{name}");
        }
        // A run of a few hundred ticks reports more than once.
        if end >= 100 {
            assert!(
                reports.len() >= end as usize / 7 / 2,
                "{name}: {} reports in {end} ticks",
                reports.len()
            );
        }
    }
}
