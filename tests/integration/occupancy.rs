//! Occupancy mapping (`mapping: occupancy(...)`) is still a CRDT: merge is
//! commutative, associative and idempotent, a cell's evidence is the
//! componentwise maximum, deltas delivered in any order, duplicated or
//! relayed give the map of the merge, and the frontier kept up to date
//! matches a full scan although the view can go back. With a perfect sensor
//! its view is the ternary map's; with noise a misread is outvoted; every
//! shipped scenario ends honestly under noise and drift.

use essaim::geom::{Cell, Dims};
use essaim::map::{CellState, Delta, LocalMap, Mark, Occupancy};
use proptest::prelude::*;

use crate::common;

const DIMS: Dims = Dims::new(8, 6);

fn spec() -> impl Strategy<Value = Occupancy> {
    (1u8..=15)
        .prop_flat_map(|cap| (1u8..=cap, Just(cap)))
        .prop_map(|(margin, cap)| Occupancy { margin, cap })
}

type Obs = Vec<(u32, u32, bool)>;

fn obs() -> impl Strategy<Value = Obs> {
    // Few cells, many observations: cells are seen several times, both ways.
    prop::collection::vec((0..DIMS.width, 0..DIMS.height, any::<bool>()), 0..60)
}

fn build(spec: Occupancy, obs: &Obs) -> LocalMap {
    let mut m = LocalMap::new(DIMS).with_occupancy(spec);
    for &(x, y, wall) in obs {
        let s = if wall {
            CellState::Obstacle
        } else {
            CellState::Free
        };
        m.observe(Cell::new(x, y), s);
    }
    m
}

fn merged(a: &LocalMap, b: &LocalMap) -> LocalMap {
    let mut m = a.clone();
    m.merge(b);
    m
}

/// The frontier from the view alone: free cells with an unknown 4-neighbour.
fn scanned_frontier(m: &LocalMap) -> Vec<Cell> {
    (0..DIMS.len())
        .map(|i| DIMS.cell(i))
        .filter(|&c| {
            m.get(c) == CellState::Free
                && DIMS
                    .neighbours4(c)
                    .any(|(_, n)| m.get(n) == CellState::Unknown)
        })
        .collect()
}

proptest! {
    #[test]
    fn merge_is_commutative_associative_and_idempotent(
        spec in spec(), a in obs(), b in obs(), c in obs(),
    ) {
        let (a, b, c) = (build(spec, &a), build(spec, &b), build(spec, &c));
        prop_assert_eq!(merged(&a, &b), merged(&b, &a));
        prop_assert_eq!(merged(&merged(&a, &b), &c), merged(&a, &merged(&b, &c)));
        prop_assert_eq!(merged(&a, &a), a.clone());
        let ab = merged(&a, &b);
        prop_assert_eq!(merged(&ab, &b), ab);
    }

    #[test]
    fn a_cell_holds_the_largest_counts_and_shows_their_view(spec in spec(), a in obs(), b in obs()) {
        let (a, b) = (build(spec, &a), build(spec, &b));
        let m = merged(&a, &b);
        for i in 0..DIMS.len() {
            let (ha, ma) = a.evidence_at(i).unwrap();
            let (hb, mb) = b.evidence_at(i).unwrap();
            let (h, mi) = m.evidence_at(i).unwrap();
            prop_assert_eq!((h, mi), (ha.max(hb), ma.max(mb)));
            prop_assert!(h <= spec.cap && mi <= spec.cap);
            prop_assert_eq!(m.get_index(i), spec.view(h << 4 | mi));
        }
    }

    #[test]
    fn deltas_in_any_order_duplicated_or_relayed_give_the_map_of_the_merge(
        spec in spec(),
        sources in prop::collection::vec((obs(), obs()), 1..4),
        order in prop::collection::vec(0usize..100, 0..30),
    ) {
        // Each source observes, sends a delta, observes again and sends
        // what changed since: the deltas of a protocol's broadcasts.
        let mut deltas: Vec<Delta> = Vec::new();
        let mut finals = Vec::new();
        for (first, then) in &sources {
            let mut m = build(spec, first);
            deltas.push(m.delta_since(Mark::default(), false));
            let mark = m.mark();
            for &(x, y, wall) in then {
                m.observe(Cell::new(x, y), if wall { CellState::Obstacle } else { CellState::Free });
            }
            deltas.push(m.delta_since(mark, false));
            finals.push(m);
        }
        let mut expected = LocalMap::new(DIMS).with_occupancy(spec);
        for m in &finals {
            expected.merge(m);
        }
        let mut got = LocalMap::new(DIMS).with_occupancy(spec);
        let mut seq: Vec<usize> = order.iter().map(|k| k % deltas.len()).collect();
        seq.extend(0..deltas.len());
        for k in seq {
            got.apply(&deltas[k]);
        }
        prop_assert_eq!(&got, &expected);
        prop_assert_eq!(got.frontier_cells(), scanned_frontier(&got));
        // Relayed: a robot that heard them all forwards what it learnt; a
        // third robot that hears only that has the same map.
        let mut third = LocalMap::new(DIMS).with_occupancy(spec);
        third.apply(&got.delta_since(Mark::default(), false));
        prop_assert_eq!(&third, &expected);
    }

    #[test]
    fn the_frontier_follows_a_view_that_goes_back(spec in spec(), a in obs(), b in obs()) {
        let mut m = build(spec, &a);
        prop_assert_eq!(m.frontier_cells(), scanned_frontier(&m));
        for &(x, y, wall) in &b {
            m.observe(Cell::new(x, y), if wall { CellState::Obstacle } else { CellState::Free });
            prop_assert_eq!(m.frontier_cells(), scanned_frontier(&m));
            prop_assert_eq!(m.frontier_count(), scanned_frontier(&m).len());
        }
        let known = (0..DIMS.len()).filter(|&i| m.get_index(i).is_known()).count();
        prop_assert_eq!(m.known_count(), known);
    }

    #[test]
    fn with_a_perfect_sensor_the_view_is_the_ternary_map(
        spec in spec(),
        walls in prop::collection::vec(any::<bool>(), DIMS.len()),
        seen in prop::collection::vec(0..DIMS.len(), 0..80),
    ) {
        // Whatever the margin: evidence that always agrees needs none.
        let mut occ = LocalMap::new(DIMS).with_occupancy(spec);
        let mut ter = LocalMap::new(DIMS);
        for &i in &seen {
            let s = if walls[i] { CellState::Obstacle } else { CellState::Free };
            occ.observe(DIMS.cell(i), s);
            ter.observe(DIMS.cell(i), s);
        }
        for i in 0..DIMS.len() {
            prop_assert_eq!(occ.get_index(i), ter.get_index(i));
        }
        prop_assert_eq!(occ.frontier_cells(), ter.frontier_cells());
    }
}

#[test]
fn a_misread_is_outvoted_where_the_ternary_map_keeps_a_conflict() {
    let c = Cell::new(2, 2);
    let mut occ = LocalMap::new(DIMS).with_occupancy(Occupancy::default());
    let mut ter = LocalMap::new(DIMS);
    for s in [CellState::Obstacle, CellState::Free, CellState::Free] {
        occ.observe(c, s);
        ter.observe(c, s);
    }
    assert_eq!(ter.get(c), CellState::Conflict);
    assert_eq!(occ.get(c), CellState::Free);
    assert_eq!(occ.evidence_at(DIMS.index(c)), Some((1, 2)));
    // A robot that saw it as a wall twice, merged: a tie is a conflict.
    let mut other = LocalMap::new(DIMS).with_occupancy(Occupancy::default());
    other.observe(c, CellState::Obstacle);
    other.observe(c, CellState::Obstacle);
    occ.merge(&other);
    assert_eq!(occ.evidence_at(DIMS.index(c)), Some((2, 2)));
    assert_eq!(occ.get(c), CellState::Conflict);
    occ.observe(c, CellState::Free);
    assert_eq!(occ.get(c), CellState::Free);
    // Hearing the other robot's delta again changes nothing.
    let again = other.delta_since(Mark::default(), false);
    assert_eq!(occ.apply(&again), 0);
    assert_eq!(occ.evidence_at(DIMS.index(c)), Some((2, 3)));
}

#[test]
fn evidence_travels_on_the_wire_and_is_counted() {
    let mut m = LocalMap::new(DIMS).with_occupancy(Occupancy::default());
    m.observe(Cell::new(0, 0), CellState::Free);
    m.observe(Cell::new(1, 0), CellState::Obstacle);
    let d = m.delta_since(Mark::default(), false);
    assert_eq!(
        d.evidence().unwrap().collect::<Vec<_>>(),
        vec![(0, 1), (1, 0)]
    );
    assert_eq!(d.wire_size(), 4 + 4 * 2 + 2);
    let t = {
        let mut t = LocalMap::new(DIMS);
        t.observe(Cell::new(0, 0), CellState::Free);
        t.delta_since(Mark::default(), false)
    };
    assert!(t.evidence().is_none());
    assert_eq!(t.wire_size(), 4 + 4);
}

#[test]
fn scenarios_read_check_and_write_the_mapping() {
    use essaim::Scenario;
    let text =
        "Scenario(map: Inline([\"....\"]), robots: At([(0, 0)]), mapping: occupancy(margin: 2))";
    let s = Scenario::from_ron(text, "m.ron", ".".as_ref()).unwrap();
    assert_eq!(
        s.mapping.occupancy(),
        Some(Occupancy { margin: 2, cap: 15 })
    );
    let f = essaim::scenario::ScenarioFile::parse(text, "m.ron").unwrap();
    assert!(
        f.to_ron().contains("mapping: occupancy(margin:2,cap:15)"),
        "{}",
        f.to_ron()
    );
    let bad =
        "Scenario(map: Inline([\"....\"]), robots: At([(0, 0)]), mapping: occupancy(cap: 16))";
    let e = Scenario::from_ron(bad, "m.ron", ".".as_ref())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "m.ron: mapping: occupancy cap 16 is out of range; expected 1 to 15 (counts are 4 bits)"
    );
    let bad =
        "Scenario(map: Inline([\"....\"]), robots: At([(0, 0)]), mapping: occupancy(margin: 0))";
    let e = Scenario::from_ron(bad, "m.ron", ".".as_ref())
        .unwrap_err()
        .to_string();
    assert!(e.contains("margin 0 is out of range"), "{e}");
}

#[test]
fn every_shipped_scenario_ends_honestly_with_occupancy_under_noise_and_drift() {
    let dir = common::root().join("scenarios");
    for name in common::top_level_scenarios() {
        let mut s = essaim::Scenario::from_file(dir.join(&name)).unwrap();
        s.mapping = essaim::map::Mapping::Occupancy { margin: 1, cap: 15 };
        s.sensor.noise.false_free = 0.02;
        s.sensor.noise.false_obstacle = 0.02;
        s.body.slip = 0.02;
        s.recheck().unwrap();
        let o = essaim::Simulation::new(&s).unwrap().run().outcome;
        // "complete" only when the union truly knows every reachable cell;
        // never a stall (a controller looping on a cell whose view flips).
        assert_eq!(
            o.completed,
            o.explored_fraction == 1.0 && o.reason == essaim::metrics::EndReason::Complete,
            "{name}: {o:?}"
        );
        assert_ne!(o.reason, essaim::metrics::EndReason::Stalled, "{name}");
        assert!(o.finished_ticks <= s.max_ticks, "{name}");
    }
}

/// The known answer of the README's table (seeds 1–5): at a misreading in
/// twenty, `nearest` on `rooms` completes once with the ternary map, every
/// time with the occupancy map, and leaves far fewer cells in conflict.
#[test]
fn with_a_perfect_sensor_every_margin_runs_as_the_first() {
    let run = |margin: u8| {
        let mut s = essaim::Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        s.mapping = essaim::map::Mapping::Occupancy { margin, cap: 15 };
        s.recheck().unwrap();
        essaim::Simulation::new(&s).unwrap().run().outcome
    };
    let first = run(1);
    assert!(first.completed);
    for margin in [2, 3, 15] {
        let o = run(margin);
        assert_eq!(o.trace_hash, first.trace_hash, "margin {margin}");
    }
}

#[test]
fn occupancy_completes_rooms_at_five_percent_noise_where_ternary_does_not() {
    let runs = |mapping: essaim::map::Mapping| -> Vec<essaim::Outcome> {
        (1..=5)
            .map(|seed| {
                let mut s =
                    essaim::Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
                s.sensor.noise.false_free = 0.05;
                s.sensor.noise.false_obstacle = 0.05;
                s.mapping = mapping;
                s.seed = seed;
                s.recheck().unwrap();
                essaim::Simulation::new(&s).unwrap().run().outcome
            })
            .collect()
    };
    let t = runs(essaim::map::Mapping::Ternary);
    let o = runs(essaim::map::Mapping::Occupancy { margin: 1, cap: 15 });
    let complete = |v: &[essaim::Outcome]| v.iter().filter(|x| x.completed).count();
    assert_eq!((complete(&t), complete(&o)), (1, 5));
    let conflicts = |v: &[essaim::Outcome]| v.iter().map(|x| x.map_conflicts).sum::<u64>();
    assert!(
        conflicts(&o) * 5 < conflicts(&t),
        "{} vs {}",
        conflicts(&o),
        conflicts(&t)
    );
}
