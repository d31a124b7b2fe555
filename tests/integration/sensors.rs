//! Sensor footprints: the line-of-sight disc's alternatives, rays (the
//! peer multiagent-exploration's star) and the square window
//! (Explore-Bench's), cell by cell on small maps, and their scenario
//! syntax and errors.

use essaim::Scenario;
use essaim::geom::{Cell, Dims, Heading, Pose};
use essaim::map::CellState;
use essaim::world::{Grid, RaySensor, SenseEvent, Sensor, SquareSensor};
use std::collections::BTreeSet;

/// A grid from rows, `#` an obstacle.
fn grid(rows: &[&str]) -> Grid {
    let dims = Dims::new(rows[0].len() as u32, rows.len() as u32);
    let cells: Vec<bool> = rows
        .iter()
        .flat_map(|r| r.chars().map(|c| c == '#'))
        .collect();
    Grid::from_cells(dims, &cells)
}

/// What `sensor` sees from (x, y), as offsets from it, with the states.
fn seen(sensor: &dyn Sensor, g: &Grid, x: u32, y: u32) -> BTreeSet<(i32, i32, bool)> {
    let mut out = Vec::new();
    let pose = Pose {
        cell: Cell::new(x, y),
        heading: Heading::E,
    };
    sensor.sense(g, SenseEvent::Start(pose), &mut out);
    let set: BTreeSet<_> = out
        .iter()
        .map(|&(c, st)| {
            (
                c.x as i32 - x as i32,
                c.y as i32 - y as i32,
                st == CellState::Obstacle,
            )
        })
        .collect();
    assert_eq!(set.len(), out.len(), "no cell reported twice: {out:?}");
    set
}

fn open(n: usize) -> Vec<String> {
    vec![".".repeat(n); n]
}

#[test]
fn eight_rays_of_two_see_the_peers_seventeen_cells() {
    let rows = open(9);
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let g = grid(&rows);
    let s = seen(&RaySensor::new(8, 2, false), &g, 4, 4);
    let mut want = BTreeSet::from([(0, 0, false)]);
    for k in 1..=2 {
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (-1, 1),
            (1, -1),
            (-1, -1),
        ] {
            want.insert((dx * k, dy * k, false));
        }
    }
    assert_eq!(s, want);
    assert!(!s.contains(&(1, 2, false)), "never a knight's move away");
    // Four rays: the axes only.
    assert_eq!(seen(&RaySensor::new(4, 2, false), &g, 4, 4).len(), 9);
    // At the map's edge a ray just ends.
    assert_eq!(seen(&RaySensor::new(8, 2, false), &g, 0, 0).len(), 7);
}

#[test]
fn a_ray_stops_at_the_first_obstacle_and_sees_it() {
    let g = grid(&[".......", "...#...", ".......", "......."]);
    let s = seen(&RaySensor::new(4, 3, false), &g, 3, 3);
    // North: (3, 2) free, (3, 1) the obstacle, (3, 0) behind it unseen.
    assert!(s.contains(&(0, -1, false)));
    assert!(s.contains(&(0, -2, true)));
    assert!(!s.iter().any(|&(dx, dy, _)| (dx, dy) == (0, -3)));
}

#[test]
fn corner_checks_decide_whether_a_diagonal_ray_passes_between_two_walls() {
    // (3, 2) and (2, 3) touch at a corner on the way from (2, 2) to (3, 3).
    let g = grid(&[".....", ".....", "...#.", "..#..", "....."]);
    let peer = seen(&RaySensor::new(8, 2, false), &g, 2, 2);
    assert!(peer.contains(&(1, 1, false)) && peer.contains(&(2, 2, false)));
    let checked = seen(&RaySensor::new(8, 2, true), &g, 2, 2);
    assert!(!checked.iter().any(|&(dx, dy, _)| (dx, dy) == (1, 1)));
    // Only that ray changes.
    assert_eq!(peer.len(), checked.len() + 2);
}

#[test]
fn the_square_window_sees_every_cell_of_its_square_in_line_of_sight() {
    let rows = open(9);
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let g = grid(&rows);
    let s = seen(&SquareSensor::new(2), &g, 4, 4);
    assert_eq!(s.len(), 25, "the whole 5 x 5 square, corners included");
    assert!(s.contains(&(2, 2, false)) && s.contains(&(-2, 1, false)));
    // A wall east of the robot hides what is right behind it.
    let g = grid(&[
        ".......", ".......", ".......", "....#..", ".......", ".......", ".......",
    ]);
    let s = seen(&SquareSensor::new(3), &g, 3, 3);
    assert!(s.contains(&(1, 0, true)));
    assert!(
        !s.iter()
            .any(|&(dx, dy, _)| (dx, dy) == (2, 0) || (dx, dy) == (3, 0))
    );
    assert!(s.contains(&(3, 3, false)));
}

#[test]
fn footprints_are_chosen_in_the_scenario_and_checked() {
    let scenario = |sensor: &str| {
        let text = format!(
            "Scenario(map: Inline([\"#######\", \"#.....#\", \"#.....#\", \"#######\"]), robots: At([(1, 1)]), sensor: {sensor})"
        );
        Scenario::from_ron(&text, "s.ron", ".".as_ref())
    };
    for ok in [
        "(model: rays(count: 8, range: 2))",
        "(model: rays(count: 4, range: 3, corners: true))",
        "(model: square(half: 2))",
    ] {
        let s = scenario(ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
        let run = essaim::Simulation::new(&s).unwrap().run();
        assert!(run.outcome.completed, "{ok}: {:?}", run.outcome.reason);
    }
    for (bad, says) in [
        ("(model: rays(count: 6, range: 2))", "count must be 4"),
        (
            "(model: rays(count: 8, range: 0))",
            "range must be 1 to 256",
        ),
        ("(model: square(half: 0))", "half the side must be 1 to 256"),
        (
            "(model: square(side: 3))",
            "field named `side` in `square`, expected `half`",
        ),
    ] {
        let e = scenario(bad).unwrap_err().to_string();
        assert!(e.contains(says), "{bad}: {e}");
        assert!(e.starts_with("s.ron"), "{bad}: {e}");
    }
}

/// Three cells straight ahead (a camera), each missed with probability
/// one half from the robot's own sensor stream; records who sensed when.
struct Camera {
    calls: std::sync::Arc<std::sync::Mutex<Vec<(u32, u64)>>>,
}

impl Sensor for Camera {
    fn name(&self) -> &'static str {
        "camera"
    }
    fn sense(&self, _: &Grid, _: SenseEvent, _: &mut Vec<(Cell, CellState)>) {
        unreachable!("the world calls sense_in")
    }
    fn sense_in(
        &self,
        grid: &Grid,
        event: SenseEvent,
        at: essaim::world::SenseContext<'_>,
        out: &mut Vec<(Cell, CellState)>,
    ) {
        use essaim::rand::RngExt;
        self.calls.lock().unwrap().push((at.robot, at.tick));
        let Some(pose) = event.standing() else { return };
        out.push((pose.cell, CellState::Free));
        let mut c = pose.cell;
        for _ in 0..3 {
            let Some(n) = c.step(pose.heading, grid.dims()) else {
                return;
            };
            let missed: bool = at.rng.random_bool(0.5);
            if grid.is_obstacle(n) {
                if !missed {
                    out.push((n, CellState::Obstacle));
                }
                return;
            }
            if !missed {
                out.push((n, CellState::Free));
            }
            c = n;
        }
    }
    fn directional(&self) -> bool {
        true
    }
}

#[test]
fn a_registered_directional_sensor_senses_on_turns_with_its_own_stream() {
    let calls = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = calls.clone();
    match essaim::world::register_sensor("camera-test", "three cells ahead", move |_| {
        Box::new(Camera { calls: log.clone() }) as Box<dyn Sensor>
    }) {
        Ok(()) | Err(essaim::names::RegisterError::Taken { .. }) => {}
        Err(e) => panic!("{e}"),
    }
    let text = r#"Scenario(
        map: Inline([".......", ".##.##.", "......."]),
        robots: At([(0, 0), (6, 2)]),
        sensor: (model: registered("camera-test"), radius: 3.0),
    )"#;
    let run = |seed: u64| {
        let mut s = Scenario::from_ron(text, "camera.ron", ".".as_ref()).unwrap();
        s.seed = seed;
        let mut trace = Vec::new();
        let o = essaim::Simulation::new(&s)
            .unwrap()
            .with_trace(&mut trace)
            .run()
            .outcome;
        (o, trace)
    };
    calls.lock().unwrap().clear();
    let (a, trace) = run(1);
    let seen: Vec<(u32, u64)> = std::mem::take(&mut *calls.lock().unwrap());
    assert!(a.completed, "{:?}", a.reason);
    assert_eq!(run(1).0, a, "the same seed, the same run");
    assert_ne!(
        run(2).0.trace_hash,
        a.trace_hash,
        "the sensor's draws follow the seed"
    );
    // Both robots sense at tick 0, and the ticks it is told only grow.
    assert!(seen.contains(&(0, 0)) && seen.contains(&(1, 0)));
    assert!(seen.windows(2).all(|w| w[0].1 <= w[1].1));
    // A turn in place shows the camera something: an observation comes
    // with (just before) the turn's acknowledgement.
    use essaim::trace::TraceEvent;
    let turned_and_saw = trace.windows(2).any(|w| {
        matches!(
            (&w[0], &w[1]),
            (TraceEvent::Observe { robot: r, .. }, TraceEvent::Ack { robot: q, ack: essaim::body::Ack::Turned { .. }, .. }) if r == q
        )
    });
    assert!(turned_and_saw);
    let e = Scenario::from_ron(&text.replace("camera-test", "nope"), "x.ron", ".".as_ref())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no sensor registered as `nope`") && e.contains("camera-test"),
        "{e}"
    );
}
