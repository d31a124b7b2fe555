//! The isolation behaviour (study section 10): a robot cut off from the
//! others heads back to where it last heard of the nearest one, explores
//! again when it hears someone, and does not flip at the range border.

use crate::common;

use essaim::engine::{Probe, Snapshot};
use essaim::geom::Cell;
use essaim::pilot::Note;
use essaim::trace::TraceEvent;
use essaim::{Outcome, Scenario, Simulation};

struct Poses(Vec<Vec<Cell>>);

impl Probe for Poses {
    fn every(&self) -> u64 {
        1
    }
    fn sample(&mut self, s: &Snapshot<'_>) {
        self.0.push(s.poses.iter().map(|p| p.cell).collect());
    }
}

struct Run {
    outcome: Outcome,
    /// (tick, robot, note) of every isolation note.
    notes: Vec<(u64, u32, Note)>,
    /// Every robot's true cell at every tick.
    poses: Vec<Vec<Cell>>,
}

fn run(s: &Scenario) -> Run {
    let mut trace = Vec::new();
    let mut poses = Poses(Vec::new());
    let outcome = Simulation::new(s)
        .unwrap()
        .with_trace(&mut trace)
        .with_probe(&mut poses)
        .run()
        .outcome;
    let notes = trace
        .into_iter()
        .filter_map(|e| match e {
            TraceEvent::Note { tick, robot, note }
                if matches!(note, Note::Isolated { .. } | Note::Rejoined { .. }) =>
            {
                Some((tick, robot, note))
            }
            _ => None,
        })
        .collect();
    Run {
        outcome,
        notes,
        poses: poses.0,
    }
}

fn flips(r: &Run) -> usize {
    r.notes
        .iter()
        .filter(|n| matches!(n.2, Note::Isolated { .. }))
        .count()
}

fn border(strategy: &str, backoff: u32) -> Scenario {
    let mut s = Scenario::from_file(common::scenario_path("border.ron")).unwrap();
    s.set_strategy(strategy).unwrap();
    s.isolation.backoff = backoff;
    s
}

#[test]
fn hysteresis_bounds_the_flips_at_the_range_border() {
    for strategy in ["minpos", "greedy"] {
        let without = run(&border(strategy, 1));
        let with = run(&border(strategy, 2));
        for r in [&without, &with] {
            assert!(r.outcome.completed, "{strategy}: {:?}", r.outcome.reason);
            assert_eq!(r.outcome.explored_fraction, 1.0);
        }
        // With the silence doubling at each return, a robot can return at
        // most log2(run length / 6) times.
        let per_robot_bound = ((with.outcome.finished_ticks as f64 / 6.0).log2().ceil()) as usize;
        assert!(
            flips(&with) <= 2 * per_robot_bound,
            "{strategy}: {} returns with hysteresis (bound {})",
            flips(&with),
            2 * per_robot_bound
        );
        assert!(
            flips(&without) >= 4 * flips(&with),
            "{strategy}: {} returns without hysteresis, {} with",
            flips(&without),
            flips(&with)
        );
        println!(
            "{strategy}: {} returns without hysteresis (makespan {:?}), {} with (makespan {:?})",
            flips(&without),
            without.outcome.makespan_ticks,
            flips(&with),
            with.outcome.makespan_ticks
        );
    }
}

#[test]
fn an_isolated_robot_heads_for_the_nearest_peer_and_explores_again_when_it_hears_one() {
    let r = run(&border("minpos", 2));
    let (t0, robot, toward) = r
        .notes
        .iter()
        .find_map(|&(t, robot, ref n)| match *n {
            Note::Isolated {
                toward,
                silent_ticks,
                ..
            } => {
                assert!(silent_ticks >= 6);
                Some((t, robot, toward))
            }
            _ => None,
        })
        .expect("the corridor cuts the robots off");
    let (t1, heard) = r
        .notes
        .iter()
        .find_map(|&(t, rb, ref n)| match *n {
            Note::Rejoined { heard, next_after } if rb == robot && t >= t0 => {
                assert_eq!(next_after, 12, "the next return needs twice the silence");
                Some((t, heard))
            }
            _ => None,
        })
        .expect("the isolation ends");
    assert!(heard, "it heard the other robot on the way back");
    // On the way back it never moved away from where it was heading, and
    // got nearer.
    let dist = |t: u64| r.poses[t as usize][robot as usize].manhattan(toward);
    for t in t0..t1 {
        assert!(dist(t + 1) <= dist(t), "tick {t}: moving away");
    }
    assert!(dist(t1) < dist(t0));
    // The other robot really was within radio range again when the
    // message that ended the isolation left (latency 1: one tick before;
    // the sample of a tick is the state at its end, so look at both).
    let other = 1 - robot as usize;
    let gap = (t1 - 2..t1)
        .map(|t| r.poses[t as usize][robot as usize].dist2(r.poses[t as usize][other]))
        .min()
        .unwrap();
    assert!(gap <= 16, "squared distance {gap} beyond the range of 4");
}

#[test]
fn isolation_is_off_by_default_and_every_return_ends() {
    let mut s = border("minpos", 2);
    s.isolation = Default::default();
    let r = run(&s);
    assert_eq!(flips(&r), 0);
    // Every return ends: no robot is still heading back when the run ends.
    let r = run(&border("minpos", 2));
    let isolated = flips(&r);
    let rejoined = r
        .notes
        .iter()
        .filter(|n| matches!(n.2, Note::Rejoined { .. }))
        .count();
    assert_eq!(isolated, rejoined);
}

#[test]
fn isolation_runs_are_deterministic() {
    let a = run(&border("greedy", 2)).outcome.trace_hash;
    let b = run(&border("greedy", 2)).outcome.trace_hash;
    assert_eq!(a, b);
}

#[test]
fn the_border_run_matches_its_snapshot() {
    let s = Scenario::from_file(common::scenario_path("border.ron")).unwrap();
    let run = Simulation::new(&s).unwrap().run();
    let o = &run.outcome;
    let body = format!(
        "{}\n{}",
        essaim::report::ascii_map(&run),
        serde_json::to_string_pretty(o).unwrap()
    );
    common::snapshots().bind(|| insta::assert_snapshot!("border", body));
}
