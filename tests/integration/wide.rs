//! Robots bigger than a cell (`body: (size: k)`): a k×k body never
//! covers a wall or another robot's body, at any tick of any run; it
//! senses from its centre and plans on its configuration space, so it
//! explores a room it fits through; impossible starts and settings are
//! refused, naming the robot and the cell. A one-cell body is the
//! default, bit for bit (`.ci/check-trace-hashes`).

use essaim::engine::{Probe, Snapshot};
use essaim::{Scenario, Simulation};
use proptest::prelude::*;

/// Checks every tick that no body covers a wall or the map's edge and that
/// no two bodies overlap.
struct Bodies {
    half: u32,
    bad: Vec<String>,
}

impl Probe for Bodies {
    fn every(&self) -> u64 {
        1
    }
    fn sample(&mut self, s: &Snapshot<'_>) {
        let h = self.half;
        let d = s.grid.dims();
        for (r, p) in s.poses.iter().enumerate() {
            let c = p.cell;
            if c.x < h || c.y < h || c.x + h >= d.width || c.y + h >= d.height {
                self.bad.push(format!(
                    "tick {}: robot {r} at {c} crosses the edge",
                    s.tick
                ));
                continue;
            }
            for y in c.y - h..=c.y + h {
                for x in c.x - h..=c.x + h {
                    if s.grid.is_obstacle(essaim::geom::Cell::new(x, y)) {
                        self.bad.push(format!(
                            "tick {}: robot {r} at {c} covers a wall at ({x}, {y})",
                            s.tick
                        ));
                    }
                }
            }
            for (o, q) in s.poses.iter().enumerate().skip(r + 1) {
                if q.cell.x.abs_diff(c.x) <= 2 * h && q.cell.y.abs_diff(c.y) <= 2 * h {
                    self.bad.push(format!(
                        "tick {}: robots {r} at {c} and {o} at {} overlap",
                        s.tick, q.cell
                    ));
                }
            }
        }
    }
}

fn rows(w: usize, h: usize, walls: &[bool]) -> Vec<String> {
    (0..h)
        .map(|y| {
            (0..w)
                .map(|x| {
                    let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                    // Scattered walls, never next to the start corner.
                    if border || (walls[y * w + x] && (x > 6 || y > 6)) {
                        '#'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]
    #[test]
    fn bodies_never_cover_walls_or_each_other(
        w in 12usize..30,
        h in 12usize..22,
        walls in prop::collection::vec(prop::bool::weighted(0.08), 30 * 22),
        robots in 1usize..5,
        size in prop::sample::select(vec![3u32, 5]),
        strategy in prop::sample::select(vec!["nearest", "greedy", "minpos", "random"]),
        seed in 0u64..1000,
    ) {
        let map = rows(w, h, &walls);
        let half = (size - 1) / 2;
        let text = format!(
            "Scenario(map: Inline({map:?}), robots: Around(count: {robots}, start: ({c}, {c})), \
             body: (size: {size}), sensor: (radius: {r}.0), strategy: {strategy:?}, seed: {seed}, max_ticks: 3000)",
            c = half + 1,
            r = half + 2,
        );
        let s = match Scenario::from_ron(&text, "wide.ron", ".".as_ref()) {
            Ok(s) => s,
            // Too many bodies to fit apart around the start: a refusal.
            Err(e) => {
                prop_assert!(e.to_string().contains("fit apart"), "{e}");
                return Ok(());
            }
        };
        let mut probe = Bodies { half, bad: Vec::new() };
        let run = Simulation::new(&s).unwrap().with_probe(&mut probe).run();
        prop_assert!(probe.bad.is_empty(), "{:?}", &probe.bad[..probe.bad.len().min(5)]);
        // The same run again: the same trace.
        let again = Simulation::new(&s).unwrap().run();
        prop_assert_eq!(&again.outcome.trace_hash, &run.outcome.trace_hash);
        prop_assert_ne!(run.outcome.reason, essaim::metrics::EndReason::Stalled);
        // (Whether they move depends on the walls: a few scattered cells
        // can close every way a 5×5 body has out of its corner.)
    }
}

#[test]
fn a_wide_body_explores_a_room_it_fits_through() {
    let map = [
        "####################",
        "#..................#",
        "#..................#",
        "#..................#",
        "#......######......#",
        "#......#....#......#",
        "#......#....#......#",
        "#..................#",
        "#..................#",
        "#..................#",
        "####################",
    ];
    let text =
        format!("Scenario(map: Inline({map:?}), robots: At([(2, 2), (6, 2)]), body: (size: 3))");
    let s = Scenario::from_ron(&text, "room.ron", ".".as_ref()).unwrap();
    let mut probe = Bodies {
        half: 1,
        bad: Vec::new(),
    };
    let run = Simulation::new(&s).unwrap().with_probe(&mut probe).run();
    assert!(probe.bad.is_empty(), "{:?}", probe.bad);
    assert!(run.outcome.completed, "{:?}", run.outcome.reason);
    // The 4-wide alcove (x 8..11, y 5..6), open below, is known to its
    // corners: a 3×3 body fits in.
    let u = run.union_map();
    assert!(u.get(essaim::geom::Cell::new(8, 5)).is_known());
    // The body size is in the model: the same map with one-cell bodies is
    // another run.
    let mut one = s.clone();
    one.body.size = 1;
    one.recheck().unwrap();
    let small = Simulation::new(&one).unwrap().run().outcome;
    assert_ne!(small.trace_hash, run.outcome.trace_hash);
}

#[test]
fn impossible_wide_bodies_are_refused_with_the_robot_and_the_cell() {
    let rows = ["#######", "#.....#", "#.....#", "#.....#", "#######"];
    let map = format!("map: Inline({rows:?})");
    let err = |rest: &str| {
        Scenario::from_ron(&format!("Scenario({map}, {rest})"), "w.ron", ".".as_ref())
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        err("robots: At([(1, 1)]), body: (size: 3)"),
        "w.ron: robot 0 at (1, 1): its 3×3 body covers a wall at (0, 0)"
    );
    assert_eq!(
        err("robots: At([(2, 2), (3, 2)]), body: (size: 3)"),
        "w.ron: robot 1 at (3, 2): its 3×3 body overlaps robot 0's at (2, 2)"
    );
    assert_eq!(
        err("robots: At([(2, 2)]), body: (size: 4)"),
        "w.ron: body.size is 4; expected an odd number of cells from 1 to 9 (a body is centred on its cell)"
    );
    assert_eq!(
        err("robots: At([(2, 2)]), body: (size: 3), movement: eight"),
        "w.ron: body.size 3 needs movement: four (a wide body's diagonal steps are not modelled)"
    );
    assert_eq!(
        err("robots: At([(2, 2)]), body: (size: 3), sensor: (radius: 1.0)"),
        "w.ron: body.size 3 needs a line_of_sight sensor of radius at least 2, to see past its own body"
    );
    assert!(err("robots: Around(count: 3, start: (2, 2)), body: (size: 3)").contains("fit apart"),);
    // Fits: one 3×3 body in the 5×3 room.
    Scenario::from_ron(
        &format!("Scenario({map}, robots: At([(2, 2)]), body: (size: 3))"),
        "w.ron",
        ".".as_ref(),
    )
    .unwrap();
}
