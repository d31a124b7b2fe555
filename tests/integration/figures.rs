//! The study's figures (section 6.7) as known answers: each map is built so
//! that the behaviour the study describes follows from the algorithms'
//! definitions, and the tests assert that behaviour on where the robots
//! really go (their paths, rebuilt from the acknowledgements in the trace).

use crate::common;

use essaim::body::Ack;
use essaim::geom::{Cell, Pose};
use essaim::pilot::Note;
use essaim::trace::TraceEvent;
use essaim::{Scenario, Simulation};

/// Each robot's cells, in order, from its body's acknowledgements.
fn paths(s: &Scenario, trace: &[TraceEvent]) -> Vec<Vec<Cell>> {
    let mut poses: Vec<Pose> = s.starts.clone();
    let mut out: Vec<Vec<Cell>> = s.starts.iter().map(|p| vec![p.cell]).collect();
    for e in trace {
        if let TraceEvent::Ack { robot, ack, .. } = e {
            let r = *robot as usize;
            match ack {
                Ack::Turned { heading } => poses[r].heading = *heading,
                Ack::Moved { done, .. } => {
                    for _ in 0..*done {
                        let c = poses[r].cell.step(poses[r].heading, s.grid.dims()).unwrap();
                        poses[r].cell = c;
                        out[r].push(c);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Runs a figure with a strategy; returns the paths and the trace.
fn run(file: &str, strategy: &str) -> (Vec<Vec<Cell>>, Vec<TraceEvent>) {
    let mut s = Scenario::from_file(common::scenario_path(&format!("figures/{file}"))).unwrap();
    s.set_strategy(strategy).unwrap();
    let mut t = Vec::new();
    let o = Simulation::new(&s)
        .unwrap()
        .with_trace(&mut t)
        .run()
        .outcome;
    assert!(o.completed, "{file} {strategy}: {:?}", o.reason);
    assert_eq!(o.explored_fraction, 1.0, "{file} {strategy}");
    (paths(&s, &t), t)
}

/// Each robot's target at its first decision taken after it could have
/// heard every other robot (broadcasts of tick 0 arrive at tick 1).
fn informed_targets(trace: &[TraceEvent], robots: usize) -> Vec<Cell> {
    (0..robots as u32)
        .map(|r| {
            trace
                .iter()
                .find_map(|e| match e {
                    TraceEvent::Note {
                        tick,
                        robot,
                        note: Note::Decision { target, .. },
                    } if *robot == r && *tick >= 2 => Some(target.expect("a frontier is left")),
                    _ => None,
                })
                .expect("robot decided after tick 2")
        })
        .collect()
}

/// The index of the first region (by predicate) each robot enters.
fn first_region(paths: &[Vec<Cell>], regions: &[&dyn Fn(Cell) -> bool]) -> Vec<Option<usize>> {
    paths
        .iter()
        .map(|p| p.iter().find_map(|&c| regions.iter().position(|r| r(c))))
        .collect()
}

/// Fig. 3: a corridor, four robots nearer its left end. Every robot is
/// cheaper to the left frontier, so nearest sends all of them left; the two
/// robots on the right are first (position 0) or second for the right
/// frontier and behind more robots for the left one, so MinPos splits them.
#[test]
fn fig3_corridor_nearest_all_left_minpos_both_ways() {
    let left = |c: Cell| c.x <= 3;
    let right = |c: Cell| c.x >= 36;
    let regions: [&dyn Fn(Cell) -> bool; 2] = [&left, &right];
    let (p, _) = run("fig3_corridor.ron", "nearest");
    assert_eq!(
        first_region(&p, &regions),
        vec![Some(0); 4],
        "nearest: everyone to the left end first"
    );
    let (p, _) = run("fig3_corridor.ron", "minpos");
    assert_eq!(
        first_region(&p, &regions),
        vec![Some(0), Some(0), Some(1), Some(1)],
        "minpos: two each way"
    );
}

/// Fig. 4: an asymmetric T, two robots coming up the stem, the right arm
/// nearer. Both head right; as soon as the first turns right, the second is
/// no longer behind it for the left arm (position 0) and takes it. Nearest
/// keeps both on the right.
#[test]
fn fig4_t_second_robot_takes_the_other_arm_with_minpos() {
    let left = |c: Cell| c.y == 2 && c.x < 20;
    let right = |c: Cell| c.y == 2 && c.x > 20;
    let regions: [&dyn Fn(Cell) -> bool; 2] = [&left, &right];
    let (p, _) = run("fig4_t.ron", "nearest");
    assert_eq!(
        first_region(&p, &regions),
        vec![Some(1), Some(1)],
        "nearest: both turn right"
    );
    let (p, t) = run("fig4_t.ron", "minpos");
    assert_eq!(
        first_region(&p, &regions),
        vec![Some(1), Some(0)],
        "minpos: the second turns left"
    );
    // It re-decided while moving: its target was on the right before.
    let targets: Vec<Cell> = t
        .iter()
        .filter_map(|e| match e {
            TraceEvent::Note {
                robot: 1,
                note: Note::Decision {
                    target: Some(c), ..
                },
                ..
            } => Some(*c),
            _ => None,
        })
        .collect();
    let first_left = targets
        .iter()
        .position(|c| c.x < 20)
        .expect("robot 1 aims left at some point");
    assert!(
        targets[..first_left].iter().any(|c| c.x > 20),
        "robot 1 first aimed right: {targets:?}"
    );
}

/// Fig. 5: the east fork is cheaper than the west frontier for both robots.
/// Greedy gives them the two branches (distinct frontiers, one direction);
/// for MinPos the rear robot is behind for both branches but first for the
/// west frontier (distinct directions).
#[test]
fn fig5_greedy_one_direction_minpos_distinct_directions() {
    let west = |c: Cell| c.x <= 4;
    let (_, t) = run("fig5_directions.ron", "greedy");
    let g = informed_targets(&t, 2);
    assert!(g.iter().all(|&c| !west(c)), "greedy: both east {g:?}");
    assert_ne!(g[0], g[1], "greedy: distinct frontiers");
    let (_, t) = run("fig5_directions.ron", "minpos");
    let m = informed_targets(&t, 2);
    assert!(
        !west(m[0]) && west(m[1]),
        "minpos: front robot east, rear robot west {m:?}"
    );
    let (_, t) = run("fig5_directions.ron", "nearest");
    let n = informed_targets(&t, 2);
    assert_eq!(n[0], n[1], "nearest: both to the same frontier {n:?}");
}

/// Fig. 6: three east branches, one west frontier, three robots. Greedy
/// covers the three branches; MinPos sends the rearmost robot west (it is
/// first there) and the middle one behind the front robot, leaving east
/// frontiers without a robot.
#[test]
fn fig6_greedy_covers_the_branches_minpos_orphans_some() {
    let west = |c: Cell| c.x <= 4;
    let branches = [Cell::new(31, 2), Cell::new(31, 6), Cell::new(31, 10)];
    let (_, t) = run("fig6_orphans.ron", "greedy");
    let g = informed_targets(&t, 3);
    let mut sorted = g.clone();
    sorted.sort();
    let mut expect = branches.to_vec();
    expect.sort();
    assert_eq!(sorted, expect, "greedy: one robot per east branch {g:?}");
    let (_, t) = run("fig6_orphans.ron", "minpos");
    let m = informed_targets(&t, 3);
    assert!(west(m[2]), "minpos: the rearmost robot goes west {m:?}");
    let orphans = branches.iter().filter(|b| !m.contains(b)).count();
    assert!(orphans >= 1, "minpos leaves an east branch orphaned {m:?}");
}
