//! `nearest` re-deciding every step keeps its last search while nothing
//! that changed can matter (`cost/keep.rs`): an oracle that keeps answers
//! exactly as a fresh search, over random maps, walks along the path, jumps,
//! cells learnt (conflicts included), avoided cells and cost models; and it
//! does skip searches where it should.

use essaim::cost::{CostModel, CostOracle};
use essaim::geom::{Cell, Dims, Movement};
use essaim::map::{CellState, LocalMap};
use proptest::prelude::*;

use crate::common::known_map;

fn models() -> impl Strategy<Value = CostModel> {
    prop_oneof![
        3 => Just(CostModel::default()),
        1 => Just(CostModel {
            step: 3,
            frontier_step: 3,
            ..CostModel::default()
        }),
        // Models the kept search does not cover: it must stand aside.
        1 => Just(CostModel {
            movement: Movement::Eight,
            ..CostModel::default()
        }),
        1 => Just(CostModel {
            unknown_step: Some(2),
            ..CostModel::default()
        }),
    ]
}

fn fresh(model: CostModel, map: &LocalMap, from: Cell, avoid: &[Cell]) -> Option<(Cell, u32)> {
    let mut o = CostOracle::new(model);
    o.set_avoid(avoid.to_vec());
    o.nearest_frontier(map, from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn a_kept_search_answers_as_a_fresh_one(
        mut map in known_map(13, 11),
        model in models(),
        ops in prop::collection::vec((0u8..14, 0usize..143, any::<bool>()), 1..80),
    ) {
        let dims = map.dims();
        let Some(start) = (0..dims.len()).find(|&i| map.get(dims.cell(i)) == CellState::Free) else {
            return Ok(());
        };
        let mut at = dims.cell(start);
        let mut kept = CostOracle::new(model);
        kept.keep_nearest(true);
        let mut avoid: Vec<Cell> = Vec::new();
        let mut trail = vec![at];
        for (step, &(kind, k, wall)) in ops.iter().enumerate() {
            let got = kept.nearest_frontier(&map, at);
            let want = fresh(model, &map, at, &avoid);
            prop_assert_eq!(got, want, "step {} from {:?}", step, at);
            let c = dims.cell(k % dims.len());
            match kind {
                // Mostly: one step along the path the pilot would walk.
                0..=6 => {
                    if let Some((t, _)) = want {
                        let mut o = CostOracle::new(model);
                        o.set_avoid(avoid.clone());
                        if let Some(p) = o.path(&map, at, t).filter(|p| p.len() > 1) {
                            at = p[1];
                            trail.push(at);
                        }
                    }
                }
                // A cell learnt, anywhere: free, a wall, or a conflict
                // with what the map held.
                7..=9 => {
                    map.observe(c, if wall { CellState::Obstacle } else { CellState::Free });
                }
                // Pushed aside, or made way: somewhere off the path.
                10 => {
                    if map.get(c) == CellState::Free {
                        at = c;
                        trail = vec![at];
                    }
                }
                // Pushed back the way it came, a few cells.
                11 | 12 => {
                    let back = (k % 4 + 1).min(trail.len() - 1);
                    trail.truncate(trail.len() - back);
                    at = *trail.last().expect("the start stays");
                }
                // A robot in the way for a while, then not.
                _ => {
                    avoid = if avoid.is_empty() && c != at { vec![c] } else { Vec::new() };
                    kept.set_avoid(avoid.clone());
                }
            }
        }
    }
}

/// A corridor of `len` known free cells along row 1, walled above and
/// below, then four unknown cells.
fn corridor(len: u32) -> LocalMap {
    let dims = Dims::new(len + 4, 3);
    let mut m = LocalMap::new(dims);
    for x in 0..len + 4 {
        m.observe(Cell::new(x, 0), CellState::Obstacle);
        m.observe(Cell::new(x, 2), CellState::Obstacle);
    }
    for x in 0..len {
        m.observe(Cell::new(x, 1), CellState::Free);
    }
    m
}

#[test]
fn walking_toward_the_target_searches_once_until_news_comes_near() {
    let mut map = corridor(40);
    let mut o = CostOracle::new(CostModel::default());
    o.keep_nearest(true);
    // The frontier is the corridor's last known cell, (39, 1).
    let mut at = Cell::new(0, 1);
    for k in 0..20u32 {
        assert_eq!(
            o.nearest_frontier(&map, at),
            Some((Cell::new(39, 1), 39 - k))
        );
        at = Cell::new(k + 1, 1);
    }
    assert_eq!(o.wavefronts, 1, "twenty steps along the path, one search");
    // News far from everything the search reached changes nothing...
    let mut far = LocalMap::new(map.dims());
    far.observe(Cell::new(43, 1), CellState::Obstacle);
    map.merge(&far);
    assert_eq!(o.nearest_frontier(&map, at), Some((Cell::new(39, 1), 19)));
    assert_eq!(o.wavefronts, 1);
    // ...news next to the target forces a search (here: the corridor goes
    // on, and the target is no longer a frontier).
    map.observe(Cell::new(40, 1), CellState::Free);
    assert_eq!(o.nearest_frontier(&map, at), Some((Cell::new(40, 1), 20)));
    assert_eq!(o.wavefronts, 2);
    // Off the path (behind where it was): a search again.
    assert_eq!(
        o.nearest_frontier(&map, Cell::new(5, 1)),
        Some((Cell::new(40, 1), 35))
    );
    assert_eq!(o.wavefronts, 3);
    // An oracle that does not keep searches at every step.
    let mut plain = CostOracle::new(CostModel::default());
    for x in 20..25 {
        plain.nearest_frontier(&map, Cell::new(x, 1));
    }
    assert_eq!(plain.wavefronts, 5);
}

#[test]
fn a_forgotten_change_log_means_a_new_search() {
    // 80×80 known cells: enough log entries for the map to forget some.
    let dims = Dims::new(81, 80);
    let mut map = LocalMap::new(dims);
    for y in 0..80 {
        for x in 0..80 {
            map.observe(Cell::new(x, y), CellState::Free);
        }
    }
    let mut o = CostOracle::new(CostModel::default());
    o.keep_nearest(true);
    let at = Cell::new(0, 0);
    let first = o.nearest_frontier(&map, at);
    assert_eq!(first.map(|f| f.1), Some(79));
    map.observe(Cell::new(80, 79), CellState::Obstacle);
    map.forget_before(map.mark());
    assert_eq!(
        o.nearest_frontier(&map, at),
        fresh(CostModel::default(), &map, at, &[])
    );
    assert_eq!(
        o.wavefronts, 2,
        "the log since the search is gone: search again"
    );
}

#[test]
fn pushed_back_past_a_wall_seen_behind_it_searches_again() {
    // Near the end of the corridor, a wall read where the robot passed
    // (a conflict) is too far behind to matter, and is let pass...
    let mut map = corridor(40);
    let mut o = CostOracle::new(CostModel::default());
    o.keep_nearest(true);
    for x in 0..=37 {
        assert_eq!(
            o.nearest_frontier(&map, Cell::new(x, 1)),
            Some((Cell::new(39, 1), 39 - x))
        );
    }
    map.observe(Cell::new(10, 1), CellState::Obstacle);
    assert_eq!(
        o.nearest_frontier(&map, Cell::new(37, 1)),
        Some((Cell::new(39, 1), 2))
    );
    assert_eq!(o.wavefronts, 1);
    // ...until the robot is pushed back behind it: the way is shut.
    let back = Cell::new(5, 1);
    assert_eq!(o.nearest_frontier(&map, back), None);
    assert_eq!(fresh(CostModel::default(), &map, back, &[]), None);
}
