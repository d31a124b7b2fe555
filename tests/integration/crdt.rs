//! The local map is a state-based CRDT: merge is commutative, associative
//! and idempotent, and deltas applied in any order, with duplicates, give
//! the same map; so do the messages of the protocols that number deltas
//! (nack, ack, anti-entropy, buffer).

use essaim::geom::{Cell, Dims};
use essaim::map::{CellState, Delta, LocalMap, Mark};
use proptest::prelude::*;

const DIMS: Dims = Dims::new(9, 7);

fn state() -> impl Strategy<Value = CellState> {
    prop_oneof![Just(CellState::Free), Just(CellState::Obstacle)]
}

/// A map built from a list of observations.
fn map() -> impl Strategy<Value = LocalMap> {
    prop::collection::vec((0..DIMS.width, 0..DIMS.height, state()), 0..40).prop_map(|obs| {
        let mut m = LocalMap::new(DIMS);
        for (x, y, s) in obs {
            m.observe(Cell::new(x, y), s);
        }
        m
    })
}

fn merged(a: &LocalMap, b: &LocalMap) -> LocalMap {
    let mut m = a.clone();
    m.merge(b);
    m
}

proptest! {
    #[test]
    fn merge_is_commutative(a in map(), b in map()) {
        prop_assert_eq!(merged(&a, &b), merged(&b, &a));
    }

    #[test]
    fn merge_is_associative(a in map(), b in map(), c in map()) {
        prop_assert_eq!(merged(&merged(&a, &b), &c), merged(&a, &merged(&b, &c)));
    }

    #[test]
    fn merge_is_idempotent(a in map(), b in map()) {
        prop_assert_eq!(merged(&a, &a), a.clone());
        let ab = merged(&a, &b);
        prop_assert_eq!(merged(&ab, &b), ab);
    }

    #[test]
    fn merge_is_the_cellwise_join(a in map(), b in map()) {
        let m = merged(&a, &b);
        for y in 0..DIMS.height {
            for x in 0..DIMS.width {
                let c = Cell::new(x, y);
                prop_assert_eq!(m.get(c), a.get(c).join(b.get(c)));
            }
        }
    }

    #[test]
    fn deltas_in_any_order_with_duplicates_give_the_same_map(
        sources in prop::collection::vec(map(), 1..5),
        order in prop::collection::vec(0usize..100, 0..30),
    ) {
        let deltas: Vec<Delta> = sources.iter().map(|m| m.delta_since(Mark::default(), false)).collect();
        let mut expected = LocalMap::new(DIMS);
        for m in &sources {
            expected.merge(m);
        }
        // Every delta at least once, then the shuffled extras (duplicates).
        let mut got = LocalMap::new(DIMS);
        let mut seq: Vec<usize> = order.iter().map(|k| k % deltas.len()).collect();
        seq.extend(0..deltas.len());
        for k in seq {
            got.apply(&deltas[k]);
        }
        prop_assert_eq!(&got, &expected);
        // Frontiers are a function of the state, not of the arrival order.
        prop_assert_eq!(got.frontier_cells(), expected.frontier_cells());
    }

    #[test]
    fn a_delta_joins_as_its_cells_one_by_one(
        a in map(),
        cells in prop::collection::vec((0u32..70, prop_oneof![
            Just(CellState::Free),
            Just(CellState::Obstacle),
            Just(CellState::Conflict),
        ]), 0..60),
    ) {
        // `apply` skips the stretches of a delta that fall in one word its
        // map already holds (indices 63..70 are off this 9×7 map, and the
        // map's last word is only partly used). The reference joins each
        // cell as a delta of its own.
        let delta = Delta::new(cells.clone());
        let mut got = a.clone();
        let mark = got.mark();
        let learnt = got.apply(&delta);
        let mut want = a.clone();
        let mut want_learnt = 0;
        for c in cells {
            want_learnt += want.apply(&Delta::new(vec![c]));
        }
        prop_assert_eq!(learnt, want_learnt);
        prop_assert_eq!(&got, &want);
        // The change log, in order: what the robot forwards next.
        prop_assert_eq!(got.delta_since(mark, false), want.delta_since(mark, false));
        prop_assert_eq!(got.frontier_cells(), want.frontier_cells());
        // Applying it again teaches nothing.
        prop_assert_eq!(got.apply(&delta), 0);
    }

    #[test]
    fn a_delta_since_a_mark_carries_what_was_learnt_after_it(a in map(), b in map()) {
        let mut m = a.clone();
        let mark = m.mark();
        m.merge(&b);
        let mut rebuilt = a.clone();
        rebuilt.apply(&m.delta_since(mark, false));
        prop_assert_eq!(rebuilt, m);
    }

    #[test]
    fn incremental_frontiers_match_a_full_scan(a in map()) {
        let scan: Vec<Cell> = (0..DIMS.len())
            .map(|i| DIMS.cell(i))
            .filter(|&c| a.get(c) == CellState::Free
                && DIMS.neighbours4(c).any(|(_, n)| a.get(n) == CellState::Unknown))
            .collect();
        prop_assert_eq!(a.frontier_cells(), scan);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The protocols that number their deltas apply what they receive
    /// whatever the order and however many copies arrive: every message a
    /// sender produced, delivered shuffled with duplicates, leaves the
    /// receiver with the sender's map.
    #[test]
    fn numbered_protocols_accept_any_order_and_duplicates(
        cells in prop::collection::vec((0u32..9, 0u32..7, state()), 1..40),
        perm in prop::collection::vec(any::<prop::sample::Index>(), 0..60),
        protocol in 0usize..4,
    ) {
        use essaim::net::{Message, Payload, ProtocolSpec};
        let spec = [
            ProtocolSpec::by_name("nack").unwrap(),
            ProtocolSpec::by_name("ack").unwrap(),
            ProtocolSpec::by_name("anti-entropy").unwrap(),
            ProtocolSpec::Buffer { k: 1 },
        ][protocol];
        let mut sender = spec.build(0, 2);
        let mut receiver = spec.build(1, 2);
        let mut sent_map = LocalMap::new(DIMS);
        let mut payloads: Vec<Payload> = Vec::new();
        for (t, &(x, y, st)) in cells.iter().enumerate() {
            sent_map.observe(Cell::new(x, y), st);
            if sender.has_news(&sent_map, t as u64) {
                payloads.push(sender.outgoing(&sent_map, t as u64));
            }
        }
        let mut order: Vec<usize> = (0..payloads.len()).collect();
        // Shuffle by the drawn indices, then add duplicates.
        for (k, ix) in perm.iter().enumerate() {
            let n = order.len();
            if n > 1 {
                order.swap(k % n, ix.index(n));
            }
        }
        order.extend(perm.iter().map(|ix| ix.index(payloads.len())));
        let mut got = LocalMap::new(DIMS);
        for (t, k) in order.into_iter().enumerate() {
            let msg = Message::new(0, k as u32, Cell::new(0, 0), payloads[k].clone());
            receiver.incoming(&msg, &mut got, 1000 + t as u64);
        }
        prop_assert_eq!(got, sent_map);
    }
}

#[derive(Clone, Debug)]
enum FrontierOp {
    /// Observe a cell (free or obstacle).
    See(u32, bool),
    /// Learn a whole rectangle at once (enough changes, on a large map, to
    /// overflow the change journal).
    Rect(u32, u32, u32, u32, bool),
    /// From now on, leave out cells whose index is a multiple of k.
    Exclude(u32),
    Update,
}

fn frontier_op(w: u32, h: u32) -> impl Strategy<Value = FrontierOp> {
    prop_oneof![
        6 => (0..w * h, any::<bool>()).prop_map(|(c, f)| FrontierOp::See(c, f)),
        1 => (0..w, 0..h, 1..w, 1..h, any::<bool>())
            .prop_map(|(x, y, dx, dy, f)| FrontierOp::Rect(x, y, dx, dy, f)),
        1 => (2u32..9).prop_map(FrontierOp::Exclude),
        3 => Just(FrontierOp::Update),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The incrementally kept frontier list is always the full listing.
    #[test]
    fn the_updated_frontier_list_is_the_full_listing(
        ops in prop::collection::vec(frontier_op(90, 70), 1..120),
    ) {
        let dims = Dims::new(90, 70);
        let mut m = LocalMap::new(dims);
        let (mut list, mut scratch) = (Vec::new(), Vec::new());
        let mut excluded: Vec<u32> = Vec::new();
        let keep = |excluded: &[u32], c: Cell| {
            let i = dims.index(c) as u32;
            excluded.iter().all(|k| !i.is_multiple_of(*k))
        };
        for op in ops {
            match op {
                FrontierOp::See(c, free) => {
                    let s = if free { CellState::Free } else { CellState::Obstacle };
                    m.observe(dims.cell(c as usize), s);
                }
                FrontierOp::Rect(x, y, dx, dy, free) => {
                    let s = if free { CellState::Free } else { CellState::Obstacle };
                    for yy in y..(y + dy).min(70) {
                        for xx in x..(x + dx).min(90) {
                            m.observe(Cell::new(xx, yy), s);
                        }
                    }
                }
                FrontierOp::Exclude(k) => {
                    excluded.push(k);
                    list.retain(|&c| keep(&excluded, c));
                }
                FrontierOp::Update => {
                    m.update_frontier_list(&mut list, &mut scratch, |c| keep(&excluded, c));
                    let mut full = m.frontier_cells();
                    full.retain(|&c| keep(&excluded, c));
                    prop_assert_eq!(&list, &full);
                }
            }
        }
    }
}
