//! Noisy sensing (study 2.3): misread cells, drawn from each
//! robot's own noise stream, joined into the ternary map as they come; the
//! outcome counts where final maps are wrong. Zero noise is the perfect
//! sensor, bit for bit.

use crate::common;

use essaim::metrics::EndReason;
use essaim::{Scenario, Simulation};

fn with_noise(name: &str, p: f64, seed: u64) -> essaim::Outcome {
    common::run_imperfect(name, p, 0.0, seed)
}

#[test]
fn zero_noise_is_the_perfect_sensor_bit_for_bit() {
    let plain = Simulation::new(&Scenario::from_file(common::scenario_path("rooms.ron")).unwrap())
        .unwrap()
        .run()
        .outcome;
    let zero = with_noise("rooms.ron", 0.0, 1);
    assert_eq!(plain.trace_hash, zero.trace_hash);
    assert_eq!(
        (
            plain.map_false_free,
            plain.map_false_obstacle,
            plain.map_conflicts
        ),
        (0, 0, 0),
        "a perfect sensor leaves no wrong cell"
    );
}

#[test]
fn noisy_runs_are_reproducible_and_their_wrong_cells_counted() {
    let a = with_noise("rooms.ron", 0.01, 1);
    let b = with_noise("rooms.ron", 0.01, 1);
    let c = with_noise("rooms.ron", 0.01, 2);
    assert_eq!(a.trace_hash, b.trace_hash, "same seed, same misreadings");
    assert_ne!(
        a.trace_hash, c.trace_hash,
        "another seed, other misreadings"
    );
    let mut errors = 0;
    for name in common::SHIPPED {
        let o = with_noise(name, 0.02, 1);
        // An honest end: never the cut-off on these small maps, and
        // complete only when everything reachable is known (robots stuck
        // behind a misread wall end "stalled" or "unreachable" even when
        // the union is whole).
        assert_ne!(o.reason, EndReason::MaxTicks, "{name}");
        assert!(
            o.reason != EndReason::Complete || o.explored_fraction == 1.0,
            "{name}: {:?} at {}",
            o.reason,
            o.explored_fraction
        );
        // The union over robots lies between the worst robot and the sum.
        for (union, each) in [
            (
                o.map_false_free,
                o.per_robot
                    .iter()
                    .map(|r| r.map_false_free)
                    .collect::<Vec<_>>(),
            ),
            (
                o.map_false_obstacle,
                o.per_robot.iter().map(|r| r.map_false_obstacle).collect(),
            ),
            (
                o.map_conflicts,
                o.per_robot.iter().map(|r| r.map_conflicts).collect(),
            ),
        ] {
            assert!(union >= *each.iter().max().unwrap(), "{name}");
            assert!(union <= each.iter().sum::<u64>(), "{name}");
        }
        errors += o.map_false_free + o.map_false_obstacle + o.map_conflicts;
    }
    assert!(errors > 0, "2% misreadings leave wrong cells somewhere");
}

#[test]
fn a_probability_outside_0_to_1_is_refused() {
    let text = "Scenario(map: Inline([\"...\"]), robots: At([(0, 0)]), sensor: (noise: (false_obstacle: 1.5)))";
    let e = Scenario::from_ron(text, "x.ron", ".".as_ref())
        .unwrap_err()
        .to_string();
    assert!(e.contains("false_obstacle is 1.5"), "{e}");
}

#[test]
fn the_time_series_counts_wrong_cells_as_they_come() {
    let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    s.sensor.noise.false_obstacle = 0.02;
    s.recheck().unwrap();
    let mut ts = essaim::report::TimeSeries::new(25);
    let o = Simulation::new(&s)
        .unwrap()
        .with_probe(&mut ts)
        .run()
        .outcome;
    let csv = ts.to_csv();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<u64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            ["map_false_free", "map_false_obstacle", "map_conflicts"]
                .iter()
                .map(|n| f[col(n)].parse().unwrap())
                .collect()
        })
        .collect();
    // The last row is the end of the run: the outcome's counts.
    assert_eq!(
        rows.last().unwrap(),
        &vec![o.map_false_free, o.map_false_obstacle, o.map_conflicts]
    );
    assert!(
        rows.last().unwrap().iter().sum::<u64>() > 0,
        "2% of free cells read as walls leave some wrong"
    );
}
