//! Acting on a stepped run between ticks (`Simulation::act`): a door
//! closed, a robot crashed and revived, a blackout begun and ended. The
//! same script gives the same run; each action is traced first of the tick
//! after the step it follows; what it changes shows in the run; an action
//! that does not fit is refused and changes nothing.

use essaim::engine::Action;
use essaim::geom::Cell;
use essaim::trace::TraceEvent;
use essaim::{Outcome, Scenario, Simulation};

fn rooms() -> Scenario {
    Scenario::from_file(crate::common::scenario_path("rooms.ron")).unwrap()
}

/// The door between the two upper rooms of `rooms`.
const DOOR: Cell = Cell::new(16, 5);

fn tick_of(e: &TraceEvent) -> u64 {
    match *e {
        TraceEvent::Order { tick, .. }
        | TraceEvent::Ack { tick, .. }
        | TraceEvent::Observe { tick, .. }
        | TraceEvent::Send { tick, .. }
        | TraceEvent::Receive { tick, .. }
        | TraceEvent::Note { tick, .. }
        | TraceEvent::End { tick, .. }
        | TraceEvent::AckLost { tick, .. }
        | TraceEvent::Relay { tick, .. }
        | TraceEvent::Act { tick, .. } => tick,
    }
}

/// Runs `rooms` with `script` (tick, action), the actions taken once the
/// run has stepped to their tick; the outcome and the trace.
fn scripted(script: &[(u64, Action)]) -> (Outcome, Vec<TraceEvent>) {
    scripted_as(script, false)
}

/// [`scripted`], with receptions handed over in queue order if `queued`.
fn scripted_as(script: &[(u64, Action)], queued: bool) -> (Outcome, Vec<TraceEvent>) {
    let s = rooms();
    let mut trace = Vec::new();
    let mut sim = Simulation::new(&s).unwrap();
    if queued {
        sim = sim.with_receptions_in_queue_order();
    }
    let mut sim = sim.with_trace(&mut trace);
    for &(t, a) in script {
        sim.run_until(t);
        sim.act(a).unwrap_or_else(|e| panic!("{a:?} at {t}: {e}"));
    }
    let o = sim.run().outcome;
    (o, trace)
}

#[test]
fn a_door_closed_at_tick_100_is_reproducible_and_traced_first_of_tick_101() {
    let (a, trace) = scripted(&[(100, Action::Close(DOOR))]);
    let (b, again) = scripted(&[(100, Action::Close(DOOR))]);
    assert_eq!(a, b);
    assert_eq!(trace, again);
    let plain = Simulation::new(&rooms()).unwrap().run().outcome;
    assert_ne!(a.trace_hash, plain.trace_hash);
    assert!(a.completed, "the other rooms are still reachable");
    let k = trace
        .iter()
        .position(|e| matches!(e, TraceEvent::Act { .. }))
        .expect("traced");
    assert!(matches!(
        trace[k],
        TraceEvent::Act {
            tick: 101,
            action: Action::Close(DOOR)
        }
    ));
    assert!(trace[..k].iter().all(|e| tick_of(e) <= 100));
    assert!(trace[k + 1..].iter().all(|e| tick_of(e) >= 101));
}

#[test]
fn doors_closed_before_the_start_shut_the_robots_in_their_room() {
    // The top-left room's two doors, before tick 0.
    let (o, _) = scripted(&[
        (0, Action::Close(DOOR)),
        (0, Action::Close(Cell::new(7, 12))),
    ]);
    let plain = Simulation::new(&rooms()).unwrap().run().outcome;
    assert!(o.completed);
    assert_eq!(o.explored_fraction, 1.0);
    assert!(
        o.reachable_cells < plain.reachable_cells / 3,
        "{}",
        o.reachable_cells
    );
    // Opened again later: the run covers the whole map once more.
    let (reopened, _) = scripted(&[
        (0, Action::Close(DOOR)),
        (0, Action::Close(Cell::new(7, 12))),
        (30, Action::Open(Cell::new(7, 12))),
    ]);
    assert_eq!(
        reopened.reachable_cells,
        plain.reachable_cells - 1,
        "the door stays shut"
    );
    assert!(reopened.completed);
}

#[test]
fn a_robot_crashed_stands_still_and_once_revived_explores_again() {
    let s = rooms();
    let mut sim = Simulation::new(&s).unwrap();
    sim.run_until(20);
    sim.act(Action::Crash(0)).unwrap();
    sim.run_until(21);
    let at = sim.pose(0).unwrap();
    assert!(sim.has_crashed(0));
    let decided = sim.last_decision(0);
    sim.run_until(80);
    assert_eq!(sim.pose(0).unwrap(), at, "a crashed body does not move");
    assert_eq!(sim.last_decision(0), decided, "nor does its pilot decide");
    sim.act(Action::Revive(0)).unwrap();
    sim.run_until(120);
    assert!(!sim.has_crashed(0));
    assert_ne!(sim.pose(0).unwrap().cell, at.cell, "revived, it moves on");
    assert!(sim.last_decision(0).unwrap().tick > 80);
    let o = sim.run().outcome;
    assert!(o.completed);
    let crashed_for_good = scripted(&[(20, Action::Crash(0))]).0;
    assert!(o.per_robot[0].decisions > crashed_for_good.per_robot[0].decisions);
}

#[test]
fn a_robot_in_a_blackout_hears_nothing_until_it_ends() {
    let (o, trace) = scripted(&[(10, Action::BlackoutStart(1)), (50, Action::BlackoutEnd(1))]);
    let heard = |from: u64, to: u64| {
        trace.iter().any(|e| {
            matches!(*e, TraceEvent::Receive { tick, robot: 1, .. } if (from..=to).contains(&tick))
        })
    };
    assert!(heard(0, 10) && !heard(11, 50) && heard(51, u64::MAX));
    let plain = Simulation::new(&rooms()).unwrap().run().outcome;
    assert!(o.messages_dropped > plain.messages_dropped);
    assert!(o.completed);
}

#[test]
fn actions_that_do_not_fit_are_refused_and_change_nothing() {
    let s = rooms();
    let plain = Simulation::new(&s).unwrap().run().outcome;
    let mut sim = Simulation::new(&s).unwrap();
    sim.run_until(5);
    let start = s.starts[2].cell;
    let on_robot = sim.pose(2).unwrap().cell;
    for (a, says) in [
        (Action::Revive(1), "has not crashed"),
        (Action::Crash(9), "no robot 9"),
        (Action::BlackoutEnd(0), "not in a blackout"),
        (Action::Close(Cell::new(40, 3)), "outside the 33×25 map"),
        (Action::Close(Cell::new(0, 0)), "is an obstacle already"),
        (Action::Open(Cell::new(1, 1)), "is free already"),
        (Action::Close(on_robot), "robot 2 stands on"),
    ] {
        let e = sim.act(a).unwrap_err().to_string();
        assert!(e.contains(says), "{a:?}: {e} (start {start:?})");
    }
    // Against the actions already taken since the last step.
    sim.act(Action::Crash(3)).unwrap();
    assert!(
        sim.act(Action::Crash(3))
            .unwrap_err()
            .to_string()
            .contains("crashed already")
    );
    sim.act(Action::Revive(3)).unwrap();
    let o = sim.run().outcome;
    assert!(o.completed);
    assert_ne!(
        o.trace_hash, plain.trace_hash,
        "a crash and revival is a change"
    );
    // Once over, nothing more.
    let mut done = Simulation::new(&s).unwrap();
    while !done.is_done() {
        done.step();
    }
    assert!(
        done.act(Action::Crash(0))
            .unwrap_err()
            .to_string()
            .contains("over")
    );
}

/// Crashes, revivals, doors and blackouts change which robots hear and
/// answer in a tick: receptions handed over robot by robot still make the
/// run that handing them over message by message makes, event for event.
#[test]
fn receptions_handed_over_robot_by_robot_make_the_queued_run() {
    let script = [
        (15, Action::BlackoutStart(2)),
        (20, Action::Crash(0)),
        (40, Action::Close(DOOR)),
        (45, Action::BlackoutEnd(2)),
        (60, Action::Revive(0)),
        (61, Action::BlackoutStart(3)),
        (90, Action::Open(DOOR)),
        (95, Action::BlackoutEnd(3)),
    ];
    let (grouped, grouped_trace) = scripted_as(&script, false);
    let (queued, queued_trace) = scripted_as(&script, true);
    assert_eq!(grouped, queued);
    assert_eq!(grouped_trace, queued_trace);
    assert!(grouped.completed);
}
