//! MinPos and greedy by wavefronts from the whole team at once
//! ([`CostOracle::first_place`], [`CostOracle::rank`],
//! [`CostOracle::greedy`]) answer exactly as the team-by-candidates matrix
//! of full distance fields does: random maps, teams (robots sharing cells,
//! standing on walls or unknown cells), avoided cells, candidate subsets and
//! cost models (uneven frontier prices, 8-connected steps). Enough cases
//! that greedy's guided waves start again (after more labels than the
//! guide has cells) a few dozen times.

use essaim::cost::{Cost, CostModel, CostOracle, Rank, UNREACHABLE};
use essaim::geom::{Cell, Dims, Movement};
use essaim::map::{CellState, LocalMap};
use essaim::strategy::assign;
use proptest::prelude::*;

const W: u32 = 11;
const H: u32 = 9;

#[derive(Clone, Debug)]
struct Case {
    cells: Vec<u8>,
    team: Vec<u32>,
    me: usize,
    avoid: Vec<u32>,
    /// Which frontier cells are candidates (cycled over them).
    keep: Vec<bool>,
    step: Cost,
    frontier_step: Cost,
    eight: bool,
    /// Optimistic planning: unknown cells crossed at this price.
    unknown: Option<Cost>,
}

fn case() -> impl Strategy<Value = Case> {
    let n = (W * H) as usize;
    (
        prop::collection::vec(0u8..10, n),
        prop::collection::vec(0..W * H, 1..12),
        any::<prop::sample::Index>(),
        prop::collection::vec(0..W * H, 0..3),
        // Most frontier cells, or a few (then robots outnumber targets and
        // greedy goes to further rounds).
        prop_oneof![
            prop::collection::vec(prop::bool::weighted(0.85), 1..6),
            prop::collection::vec(prop::bool::weighted(0.1), 4..16),
        ],
        1u32..4,
        1u32..4,
        prop::bool::weighted(0.25),
        prop_oneof![3 => Just(None), 1 => (1u32..4).prop_map(Some)],
    )
        .prop_map(
            |(cells, team, me, avoid, keep, step, frontier_step, eight, unknown)| Case {
                me: me.index(team.len()),
                cells,
                team,
                avoid,
                keep,
                step,
                frontier_step,
                eight,
                unknown,
            },
        )
}

fn map_of(c: &Case) -> LocalMap {
    let dims = Dims::new(W, H);
    let mut m = LocalMap::new(dims);
    for (i, &k) in c.cells.iter().enumerate() {
        match k {
            0..=5 => {
                m.observe(dims.cell(i), CellState::Free);
            }
            6 | 7 => {
                m.observe(dims.cell(i), CellState::Obstacle);
            }
            _ => {}
        }
    }
    m
}

/// (target, cost, position) by the matrix, or None.
fn reference(
    oracle: &mut CostOracle,
    map: &LocalMap,
    team: &[Cell],
    me: usize,
    targets: &[Cell],
) -> Option<(Cell, Cost, usize)> {
    let c = oracle.matrix(map, team, targets);
    let j = assign::minpos_row(&c, me)?;
    let cost = c[(me, j)];
    if cost == UNREACHABLE {
        return None;
    }
    let position = (0..team.len())
        .filter(|&k| k != me && c[(k, j)] < cost)
        .count();
    Some((targets[j], cost, position))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(5000))]

    #[test]
    fn one_wavefront_gives_the_matrix_answer(c in case()) {
        let dims = Dims::new(W, H);
        let map = map_of(&c);
        let model = CostModel {
            step: c.step,
            frontier_step: c.frontier_step,
            movement: if c.eight { Movement::Eight } else { Movement::Four },
            unknown_step: c.unknown,
            ..CostModel::default()
        };
        let team: Vec<Cell> = c.team.iter().map(|&i| dims.cell(i as usize)).collect();
        let frontier: Vec<Cell> = (0..dims.len())
            .map(|i| dims.cell(i))
            .filter(|&f| map.is_frontier(f))
            .collect();
        let targets: Vec<Cell> = frontier
            .iter()
            .enumerate()
            .filter(|(k, _)| c.keep[k % c.keep.len()])
            .map(|(_, &f)| f)
            .collect();
        let goal = |x: Cell| targets.binary_search_by_key(&(x.y, x.x), |f| (f.y, f.x)).is_ok();
        let mut oracle = CostOracle::new(model);
        oracle.set_avoid(c.avoid.iter().map(|&i| dims.cell(i as usize)).collect());
        let want = reference(&mut oracle, &map, &team, c.me, &targets);

        let first = oracle.first_place(&map, &team, c.me, goal);
        match want {
            Some((t, cost, 0)) => prop_assert_eq!(first, Some((t, cost))),
            _ => prop_assert_eq!(first, None),
        }
        let all = oracle.rank(&map, &team, c.me, team.len(), &targets, goal);
        match want {
            Some((target, cost, position)) => {
                prop_assert_eq!(all, Rank::Found { target, cost, position })
            }
            None => prop_assert_eq!(all, Rank::Unreachable),
        }
        // Greedy, every round, stopped at `me`.
        let m = oracle.matrix(&map, &team, &targets);
        let g = assign::greedy_until(&m, Some(c.me))[c.me]
            .map(|j| (targets[j], m[(c.me, j)]))
            .filter(|&(_, cost)| cost != UNREACHABLE);
        prop_assert_eq!(oracle.greedy(&map, &team, c.me, targets.len(), goal), Some(g));
        for behind in 0..3 {
            let r = oracle.rank(&map, &team, c.me, behind, &targets, goal);
            match want {
                Some((target, cost, position)) if position <= behind => {
                    prop_assert_eq!(r, Rank::Found { target, cost, position })
                }
                Some(_) => prop_assert_eq!(r, Rank::Beyond),
                None => prop_assert!(r == Rank::Unreachable || r == Rank::Beyond, "{:?}", r),
            }
        }
    }
}
