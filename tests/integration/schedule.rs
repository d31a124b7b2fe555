//! The sequential schedule: within a tick robots act in id order, and each
//! acts on what the robots before it sent that tick (latency 0), as grid
//! simulators that move agents one after another do. The default stays
//! simultaneous.

use essaim::trace::TraceEvent;
use essaim::{Scenario, Simulation};
use std::path::Path;

fn trace(schedule: &str) -> (essaim::Outcome, Vec<TraceEvent>) {
    trace_with(&format!("schedule: {schedule},"))
}

/// `scenarios/peers/maze33-4.ron` without its peer settings (schedule,
/// planner, targets: the shipped defaults) and with `fields` added; a
/// `comm` among them replaces the scenario's.
fn trace_with(fields: &str) -> (essaim::Outcome, Vec<TraceEvent>) {
    let (path, mut text) = plain_maze();
    if fields.contains("comm:") {
        text = text.replace("    comm: (range: 1000.0, latency: 0),\n", "");
    }
    let text = text.replacen("Scenario(", &format!("Scenario(\n    {fields}"), 1);
    run_text(&path, &text)
}

/// The shipped maze33-4 scenario's path, and its text with the peer's
/// settings taken out.
fn plain_maze() -> (std::path::PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/peers/maze33-4.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let from = text
        .find("    // The peer's round")
        .expect("the peer settings block");
    let to =
        text.find("    targets: unknown,\n").expect("its end") + "    targets: unknown,\n".len();
    let plain = format!("{}{}", &text[..from], &text[to..]);
    (path, plain)
}

fn run_text(path: &Path, text: &str) -> (essaim::Outcome, Vec<TraceEvent>) {
    let s = Scenario::from_ron(text, "maze33-4.ron", path.parent().unwrap()).unwrap();
    let mut t = Vec::new();
    let run = Simulation::new(&s).unwrap().with_trace(&mut t).run();
    (run.outcome, t)
}

/// For each robot's last decision in a tick: the sends of lower-id robots
/// (of any robot with `all`) made that tick before it, that the robot had
/// not received by then.
fn unheard_before_acting(t: &[TraceEvent]) -> usize {
    unheard(t, false)
}

fn unheard(t: &[TraceEvent], all: bool) -> usize {
    use std::collections::{BTreeMap, BTreeSet};
    let mut misses = 0;
    let mut tick = u64::MAX;
    // (sender, seq) sent this tick, who received what so far, and each
    // robot's misses at its latest decision this tick.
    let mut sent: Vec<(u32, u32)> = Vec::new();
    let mut heard: BTreeSet<(u32, u32, u32)> = BTreeSet::new();
    let mut last: BTreeMap<u32, usize> = BTreeMap::new();
    for e in t {
        let at = match e {
            TraceEvent::Send { tick, .. }
            | TraceEvent::Receive { tick, .. }
            | TraceEvent::Note { tick, .. } => *tick,
            _ => continue,
        };
        if at != tick {
            misses += last.values().sum::<usize>();
            tick = at;
            sent.clear();
            heard.clear();
            last.clear();
        }
        match *e {
            TraceEvent::Send { robot, seq, .. } => sent.push((robot, seq)),
            TraceEvent::Receive {
                robot, from, seq, ..
            } => {
                heard.insert((robot, from, seq));
            }
            TraceEvent::Note {
                robot,
                note: essaim::pilot::Note::Decision { .. },
                ..
            } => {
                let m = sent
                    .iter()
                    .filter(|&&(from, seq)| {
                        (from < robot || (all && from != robot))
                            && !heard.contains(&(robot, from, seq))
                    })
                    .count();
                last.insert(robot, m);
            }
            _ => {}
        }
    }
    misses + last.values().sum::<usize>()
}

#[test]
fn sequential_robots_act_on_what_the_robots_before_them_just_sent() {
    let (seq, t) = trace("sequential");
    assert!(seq.completed, "{:?}", seq.reason);
    assert_eq!(
        unheard_before_acting(&t),
        0,
        "every robot heard its elders first"
    );
    let (sim, t) = trace("simultaneous");
    assert!(sim.completed);
    assert!(
        unheard_before_acting(&t) > 0,
        "simultaneously, robots act before this tick's news reaches them"
    );
    // The default is the simultaneous schedule, bit for bit.
    let (path, text) = plain_maze();
    let (plain, _) = run_text(&path, &text);
    assert_eq!(plain.trace_hash, sim.trace_hash);
}

#[test]
fn the_centralised_baseline_decides_on_everything_the_swarm_knows() {
    let (o, t) = trace_with("comm: (model: central),");
    assert!(o.completed, "{:?}", o.reason);
    assert_eq!(
        unheard(&t, true),
        0,
        "every decision heard every send before it"
    );
    assert_eq!(o.messages_dropped, 0);
    assert_eq!(o.messages_delivered, 3 * o.messages_sent, "four robots");
    // Robots beyond any radio range hear each other all the same.
    let (far, _) = trace_with("comm: (model: central, range: 0.0),");
    assert_eq!(
        far.trace_hash, o.trace_hash,
        "the radio's fields are ignored"
    );
    // Without it, the same radio fields mean nobody hears anybody.
    let (deaf, _) = trace_with("comm: (range: 0.0),");
    assert_eq!(deaf.messages_delivered, 0);
    assert!(deaf.finished_ticks > o.finished_ticks);
}

/// Did robot `q` send after its event at index `at`, and `to` hear that
/// send? (`sends`: (robot, seq, index); `heard`: (robot, from, seq).)
fn told(
    sends: &[(u32, u32, usize)],
    heard: &[(u32, u32, u32)],
    q: u32,
    at: usize,
    to: u32,
) -> bool {
    sends
        .iter()
        .any(|&(s, seq, k)| s == q && k > at && heard.contains(&(to, q, seq)))
}

/// Decisions taken without what another robot had observed earlier in the
/// same tick: for each decision of robot r, each other robot's observation
/// made before it that tick with news for the swarm, unless that robot
/// sent after observing and r heard that send, all before the decision.
fn decided_without_an_earlier_observation(t: &[TraceEvent]) -> usize {
    let mut misses = 0;
    let mut tick = u64::MAX;
    // This tick: (robot, event index) of observations with news, sends
    // (robot, seq, index), receptions (robot, from, seq).
    let mut observed: Vec<(u32, usize)> = Vec::new();
    let mut sends: Vec<(u32, u32, usize)> = Vec::new();
    let mut heard: Vec<(u32, u32, u32)> = Vec::new();
    for (i, e) in t.iter().enumerate() {
        let at = match e {
            TraceEvent::Observe { tick, .. }
            | TraceEvent::Send { tick, .. }
            | TraceEvent::Receive { tick, .. }
            | TraceEvent::Note { tick, .. } => *tick,
            _ => continue,
        };
        if at != tick {
            tick = at;
            observed.clear();
            sends.clear();
            heard.clear();
        }
        match *e {
            TraceEvent::Observe {
                robot,
                new_to_swarm,
                ..
            } if new_to_swarm > 0 => observed.push((robot, i)),
            TraceEvent::Send { robot, seq, .. } => sends.push((robot, seq, i)),
            TraceEvent::Receive {
                robot, from, seq, ..
            } => heard.push((robot, from, seq)),
            TraceEvent::Note {
                robot,
                note: essaim::pilot::Note::Decision { .. },
                ..
            } => {
                misses += observed
                    .iter()
                    .filter(|&&(q, at)| q != robot && !told(&sends, &heard, q, at, robot))
                    .count();
            }
            _ => {}
        }
    }
    misses
}

#[test]
fn in_rounds_every_robot_decides_on_everything_observed_that_tick() {
    // One cell per order, so that each robot moves and senses every tick.
    let (rounds, t) = trace("rounds, planner: (max_move: Some(1))");
    assert!(rounds.completed, "{:?}", rounds.reason);
    assert_eq!(
        decided_without_an_earlier_observation(&t),
        0,
        "every robot spoke after all bodies sensed, before anyone decided"
    );
    // One after another, a robot's own news of the tick often waits for
    // the next tick: it had already spoken when news reached it.
    let (seq, t) = trace("sequential, planner: (max_move: Some(1))");
    assert!(seq.completed, "{:?}", seq.reason);
    assert!(decided_without_an_earlier_observation(&t) > 0);
    // A round is still one tick: one cell a tick for a robot on its way.
    let (r, s) = (rounds.makespan_ticks.unwrap(), seq.makespan_ticks.unwrap());
    assert!(r < s + s / 5, "{r} vs {s} ticks");
}

/// The peer multiagent-exploration's rounds and summed distance on its
/// seed-0 mazes, from running its own code (`move_nf_coverage`, nearest
/// frontier, docs/results/peers.md): (scenario, rounds,
/// cells walked by all agents).
const PEER: [(&str, u64, u64); 6] = [
    ("maze33-4", 138, 542),
    ("maze33-8", 89, 683),
    ("maze65-4", 543, 2164),
    ("maze65-8", 301, 2375),
    ("maze129-4", 2314, 9210),
    ("maze129-8", 1108, 8777),
];

#[test]
fn turn_by_turn_nearest_takes_the_peers_steps_on_its_six_mazes() {
    for (name, rounds, walked) in PEER {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/peers/{name}.ron"));
        let s = Scenario::from_file(&path).unwrap();
        let o = Simulation::new(&s).unwrap().run().outcome;
        assert!(o.completed, "{name}: {:?}", o.reason);
        assert_eq!(
            (o.makespan_ticks, o.total_distance),
            (Some(rounds), walked),
            "{name}: essaim (rounds, cells walked) against the peer's"
        );
    }
}

/// Under `schedule: turns`: for each step, was it ordered in the tick it
/// was made, and did the robot know, when it ordered it, what every robot
/// before it in the round had just seen? Counts the steps for which either
/// fails. A step out of the way of a robot that asked for it (a yield) is
/// taken when asked, not planned: left out.
fn steps_not_planned_in_turn(t: &[TraceEvent]) -> usize {
    use essaim::body::{Ack, Order};
    let mut bad = 0;
    let mut tick = u64::MAX;
    let mut observed: Vec<(u32, usize)> = Vec::new();
    let mut sends: Vec<(u32, u32, usize)> = Vec::new();
    let mut heard: Vec<(u32, u32, u32)> = Vec::new();
    // Per robot, the tick of its last move order.
    let mut ordered_at: std::collections::BTreeMap<u32, Option<u64>> = Default::default();
    let mut yielding = std::collections::BTreeSet::new();
    for (i, e) in t.iter().enumerate() {
        let at = match e {
            TraceEvent::Observe { tick, .. }
            | TraceEvent::Send { tick, .. }
            | TraceEvent::Receive { tick, .. }
            | TraceEvent::Order { tick, .. }
            | TraceEvent::Ack { tick, .. }
            | TraceEvent::Note { tick, .. } => *tick,
            _ => continue,
        };
        if at != tick {
            tick = at;
            observed.clear();
            sends.clear();
            heard.clear();
        }
        match e {
            TraceEvent::Observe {
                robot,
                new_to_swarm,
                ..
            } if *new_to_swarm > 0 => observed.push((*robot, i)),
            TraceEvent::Send { robot, seq, .. } => sends.push((*robot, *seq, i)),
            TraceEvent::Receive {
                robot, from, seq, ..
            } => heard.push((*robot, *from, *seq)),
            TraceEvent::Order {
                robot,
                order: Order::Move { .. },
                ..
            } => {
                if yielding.remove(robot) {
                    ordered_at.insert(*robot, None);
                    continue;
                }
                ordered_at.insert(*robot, Some(tick));
                let unheard = observed
                    .iter()
                    .any(|&(q, at)| q < *robot && !told(&sends, &heard, q, at, *robot));
                bad += unheard as usize;
            }
            TraceEvent::Ack {
                robot,
                ack: Ack::Moved { done, .. },
                ..
            } if *done > 0 => {
                let planned = ordered_at.get(robot).copied().flatten();
                bad += planned.is_some_and(|t| t != tick) as usize;
            }
            TraceEvent::Note {
                robot,
                note: essaim::pilot::Note::Yield { .. },
                ..
            } => {
                yielding.insert(*robot);
            }
            _ => {}
        }
    }
    bad
}

#[test]
fn in_turns_each_robot_plans_and_steps_knowing_what_the_robots_before_it_just_saw() {
    let (turns, t) = trace("turns, planner: (max_move: Some(1))");
    assert!(turns.completed, "{:?}", turns.reason);
    assert_eq!(steps_not_planned_in_turn(&t), 0);
    // In rounds the step is ordered at the end of the tick before.
    let (rounds, t) = trace("rounds, planner: (max_move: Some(1))");
    assert!(rounds.completed, "{:?}", rounds.reason);
    assert!(steps_not_planned_in_turn(&t) > 0);
    // Still one round a tick.
    let (a, b) = (
        turns.makespan_ticks.unwrap(),
        rounds.makespan_ticks.unwrap(),
    );
    assert!(a < b + b / 5 && b < a + a / 5, "{a} vs {b} ticks");
}

/// Under `schedule: turns`, an acknowledgement lost in a robot's turn is
/// asked for again and the robot plans in its next turn: the run ends
/// complete, as under the simultaneous schedule (it once ended `stalled`
/// for nearly every seed, the robot waiting for ever on its open turn).
#[test]
fn lost_acknowledgements_under_turns_end_complete() {
    for seed in 1..=5 {
        let mut s = essaim::Scenario::from_file(crate::common::scenario_path("rooms.ron")).unwrap();
        s.schedule = essaim::engine::Schedule::Turns;
        s.faults = vec![essaim::scenario::Fault::AckLoss(0.1)];
        s.seed = seed;
        s.recheck().unwrap();
        let o = essaim::Simulation::new(&s).unwrap().run().outcome;
        assert_eq!(
            o.reason,
            essaim::metrics::EndReason::Complete,
            "seed {seed}"
        );
    }
}
