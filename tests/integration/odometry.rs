//! Odometry drift (study 2.2): a body whose steps slip or whose
//! turns miss believes what its wheel counts say; its acknowledgements and
//! what it reports seeing are in that belief's frame, and the outcome
//! measures how far belief and truth parted. Zero drift is the perfect
//! body, bit for bit.

use crate::common;

use essaim::body::{Ack, Order};
use essaim::geom::{Cell, Dims, Heading, Pose};
use essaim::world::{BodyTiming, Grid, LineOfSightSensor, World};
use essaim::{Scenario, Simulation};

/// A one-row corridor `len` cells long inside walls, one robot at its west
/// end facing east, with the given odometry.
fn corridor(len: u32, timing: BodyTiming, seed: u64) -> World {
    let dims = Dims::new(len + 2, 3);
    let cells: Vec<bool> = (0..dims.len())
        .map(|i| {
            let c = dims.cell(i);
            c.y != 1 || c.x == 0 || c.x == len + 1
        })
        .collect();
    let start = Pose {
        cell: Cell::new(1, 1),
        heading: Heading::E,
    };
    let mut w = World::new(
        Grid::from_cells(dims, &cells),
        &[start],
        Box::new(LineOfSightSensor::new(1.5)),
        timing,
    );
    w.set_odometry_drift(vec![essaim::engine::odometry_stream(seed, 0)]);
    w
}

/// Runs one order to its end; the acknowledgements it gave.
fn carry_out(w: &mut World, order: Order) -> Vec<Ack> {
    let mut out = w.order(0, order);
    let mut acks = std::mem::take(&mut out.acks);
    while out.wake_in.is_some() {
        out = w.wake(0);
        acks.append(&mut out.acks);
    }
    acks
}

#[test]
fn slipped_steps_come_at_the_rate_asked_and_the_acknowledgement_counts_them_done() {
    let (p, n) = (0.1, 4000u32);
    let mut w = corridor(
        n + 10,
        BodyTiming {
            slip: p,
            ..BodyTiming::default()
        },
        7,
    );
    let acks = carry_out(&mut w, Order::Move { cells: n });
    // The body says it did every step it believes it did.
    assert!(
        matches!(acks.last(), Some(Ack::Moved { asked, done, .. }) if *asked == n && *done == n),
        "{acks:?}"
    );
    let walked = w.pose(0).cell.x - 1;
    let slipped = f64::from(n - walked);
    let (mean, sd) = (f64::from(n) * p, (f64::from(n) * p * (1.0 - p)).sqrt());
    assert!(
        (slipped - mean).abs() <= 3.0 * sd,
        "{slipped} slips in {n} steps, expected {mean} ± {sd:.1}"
    );
    // Belief is where the wheel counts say, the truth behind it.
    assert_eq!(w.believed_pose(0).cell, Cell::new(1 + n, 1));
    assert_eq!(w.pose_error(0), n - walked);
    assert_eq!(
        w.distance(0),
        u64::from(walked),
        "distance is what it truly walked"
    );
}

#[test]
fn a_missed_turn_sends_the_body_another_way_than_it_believes() {
    // Every turn misses: turning south, the body faces east or west.
    let timing = BodyTiming {
        heading_error: 0.999,
        ..BodyTiming::default()
    };
    let mut w = World::new(
        Grid::from_cells(Dims::new(9, 9), &[false; 81]),
        &[Pose {
            cell: Cell::new(4, 4),
            heading: Heading::E,
        }],
        Box::new(LineOfSightSensor::new(1.5)),
        timing,
    );
    w.set_odometry_drift(vec![essaim::engine::odometry_stream(3, 0)]);
    let acks = carry_out(
        &mut w,
        Order::Turn {
            heading: Heading::S,
        },
    );
    assert!(
        matches!(
            acks[..],
            [Ack::Turned {
                heading: Heading::S
            }]
        ),
        "{acks:?}"
    );
    assert_eq!(w.believed_pose(0).heading, Heading::S);
    assert_ne!(w.pose(0).heading, Heading::S);
    carry_out(&mut w, Order::Move { cells: 2 });
    assert_eq!(
        w.believed_pose(0).cell,
        Cell::new(4, 6),
        "belief: two cells south"
    );
    assert_eq!(w.pose(0).cell.y, 4, "truth: east or west along the row");
    assert_eq!(w.pose_error(0), 4);
}

fn with_drift(name: &str, slip: f64, noise: f64, seed: u64) -> essaim::Outcome {
    common::run_imperfect(name, noise, slip, seed)
}

#[test]
fn zero_slip_is_the_perfect_body_bit_for_bit() {
    let plain = Simulation::new(&Scenario::from_file(common::scenario_path("rooms.ron")).unwrap())
        .unwrap()
        .run()
        .outcome;
    let zero = with_drift("rooms.ron", 0.0, 0.0, 1);
    assert_eq!(plain.trace_hash, zero.trace_hash);
    assert_eq!((plain.pose_error_mean, plain.pose_error_max), (0.0, 0));
}

#[test]
fn with_slip_beliefs_drift_maps_go_wrong_and_the_outcome_says_so() {
    let a = with_drift("rooms.ron", 0.02, 0.0, 1);
    let b = with_drift("rooms.ron", 0.02, 0.0, 1);
    assert_eq!(a.trace_hash, b.trace_hash, "drift is drawn from the seed");
    assert!(a.pose_error_max > 0, "{a:?}");
    assert!(a.per_robot.iter().any(|r| r.pose_error > 0));
    // Cells seen from a believed pose that is off land in the wrong place.
    assert!(
        a.map_false_free + a.map_false_obstacle + a.map_conflicts > 0,
        "{a:?}"
    );
    let other = with_drift("rooms.ron", 0.02, 0.0, 2);
    assert_ne!(a.trace_hash, other.trace_hash);
}

#[test]
fn every_shipped_scenario_ends_with_an_honest_reason_under_drift_and_noise() {
    for name in common::top_level_scenarios() {
        let o = with_drift(&name, 0.02, 0.02, 1);
        // "complete" only when the union truly knows every reachable cell.
        assert_eq!(
            o.completed,
            o.explored_fraction == 1.0 && o.reason == essaim::metrics::EndReason::Complete,
            "{name}: {o:?}"
        );
        assert!(o.finished_ticks <= 100_000, "{name}");
    }
}

/// A body turned an eighth off its believed heading bumps into cells its
/// map reads as free, on diagonal steps too: each bump is learnt, so no
/// robot decides the same step again and again within one tick (it once
/// decided up to 200 000 times in a tick, then the run ended `stalled`).
#[test]
fn heading_errors_with_eight_connected_movement_end_without_a_livelock() {
    for seed in 1..=5 {
        let mut s = essaim::Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        s.movement = essaim::geom::Movement::Eight;
        s.body.heading_error = 0.2;
        s.seed = seed;
        s.recheck().unwrap();
        let o = essaim::Simulation::new(&s).unwrap().run().outcome;
        assert_ne!(o.reason, essaim::metrics::EndReason::Stalled, "seed {seed}");
        let decisions: u64 = o.per_robot.iter().map(|r| r.decisions).sum();
        assert!(
            decisions < 20 * (o.finished_ticks + 1) * s.starts.len() as u64 / 10,
            "seed {seed}: {decisions} decisions in {} ticks",
            o.finished_ticks
        );
    }
}
