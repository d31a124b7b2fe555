//! Oracles sharing a [`FieldPool`] answer exactly as oracles that keep their
//! buffers to themselves: random maps, random interleavings of two robots'
//! queries, map changes, avoided cells and releases. What the pool kept may
//! change the time a query takes, never its answer.

use essaim::cost::{CostModel, CostOracle, FieldPool};
use essaim::geom::{Cell, Dims};
use essaim::map::{CellState, LocalMap};
use proptest::prelude::*;

const W: u32 = 12;
const H: u32 = 10;

#[derive(Clone, Debug)]
enum Op {
    /// Robot `r`'s map learns a cell.
    Learn(usize, u32, bool),
    Nearest(usize, u32),
    Field(usize, u32, u32),
    Within(usize, Vec<u32>, u32),
    Path(usize, u32, u32),
    Avoid(usize, Vec<u32>),
    Release(usize),
    /// Robot `r` and the other join each other's maps: equal knowledge,
    /// where answers are shared (each map only ever learns, as a robot's
    /// does: an oracle's caches follow one map's versions).
    Share(usize),
    Cheapest(usize, u32, usize),
    Matrix(usize, Vec<u32>),
}

/// Sources from a few cells, free in every start map, so that queries come
/// back to the same source often (which is when a pooled buffer is found
/// again, or wrongly found again).
const SOURCES: [u32; 4] = [13, 26, 58, 101];

fn op() -> impl Strategy<Value = Op> {
    let cell = 0..W * H;
    let source = prop::sample::select(SOURCES.to_vec());
    let r = 0usize..2;
    prop_oneof![
        3 => (r.clone(), cell.clone(), any::<bool>()).prop_map(|(r, c, f)| Op::Learn(r, c, f)),
        2 => (r.clone(), source.clone()).prop_map(|(r, c)| Op::Nearest(r, c)),
        1 => (r.clone(), source.clone(), cell.clone()).prop_map(|(r, a, b)| Op::Field(r, a, b)),
        2 => (r.clone(), prop::collection::vec(source.clone(), 1..4), 0u32..30)
            .prop_map(|(r, s, l)| Op::Within(r, s, l)),
        3 => (r.clone(), source.clone(), cell.clone()).prop_map(|(r, a, b)| Op::Path(r, a, b)),
        1 => (r.clone(), prop::collection::vec(cell.clone(), 0..2)).prop_map(|(r, c)| Op::Avoid(r, c)),
        3 => r.clone().prop_map(Op::Release),
        2 => r.clone().prop_map(Op::Share),
        3 => (r.clone(), source.clone(), 1usize..4).prop_map(|(r, c, k)| Op::Cheapest(r, c, k)),
        1 => (r, prop::collection::vec(source, 1..4)).prop_map(|(r, s)| Op::Matrix(r, s)),
    ]
}

fn start_map(seed: &[u8]) -> LocalMap {
    let dims = Dims::new(W, H);
    let mut m = LocalMap::new(dims);
    for (i, &k) in seed.iter().enumerate() {
        let k = if SOURCES.contains(&(i as u32)) { 0 } else { k };
        match k {
            0..=5 => {
                m.observe(dims.cell(i), CellState::Free);
            }
            6 => {
                m.observe(dims.cell(i), CellState::Obstacle);
            }
            _ => {}
        }
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(384))]

    #[test]
    fn a_shared_pool_never_changes_an_answer(
        seeds in prop::collection::vec(prop::collection::vec(0u8..10, (W * H) as usize), 2),
        ops in prop::collection::vec(op(), 1..60),
        uniform in any::<bool>(),
    ) {
        let model = if uniform {
            CostModel::default()
        } else {
            CostModel { step: 2, frontier_step: 1, ..CostModel::default() }
        };
        let dims = Dims::new(W, H);
        let mut maps: Vec<LocalMap> = seeds.iter().map(|s| start_map(s)).collect();
        let pool = FieldPool::new();
        let mut shared: Vec<CostOracle> =
            (0..2).map(|_| CostOracle::with_pool(model, pool.clone())).collect();
        let mut alone: Vec<CostOracle> = (0..2).map(|_| CostOracle::new(model)).collect();
        let passable = |m: &LocalMap, i: u32| m.get(dims.cell(i as usize)) == CellState::Free;
        let on_free = |m: &LocalMap, sources: Vec<u32>| -> Vec<Cell> {
            sources
                .into_iter()
                .filter(|&c| passable(m, c))
                .map(|c| dims.cell(c as usize))
                .collect()
        };
        for op in ops {
            match op {
                Op::Learn(r, c, free) => {
                    let s = if free { CellState::Free } else { CellState::Obstacle };
                    maps[r].observe(dims.cell(c as usize), s);
                }
                Op::Nearest(r, c) => {
                    if !passable(&maps[r], c) { continue; }
                    let m = &maps[r];
                    let from = dims.cell(c as usize);
                    let a = shared[r].nearest(m, from, |x| m.is_frontier(x));
                    let b = alone[r].nearest(m, from, |x| m.is_frontier(x));
                    prop_assert_eq!(a, b);
                }
                Op::Field(r, c, t) => {
                    if !passable(&maps[r], c) { continue; }
                    let m = &maps[r];
                    let (from, to) = (dims.cell(c as usize), dims.cell(t as usize));
                    let a = shared[r].field(m, from).cost(to);
                    let b = alone[r].field(m, from).cost(to);
                    prop_assert_eq!(a, b);
                }
                Op::Within(r, sources, limit) => {
                    let m = &maps[r];
                    let robots = on_free(m, sources);
                    let targets = m.frontier_cells();
                    let (a, a_all) = shared[r].matrix_within(m, &robots, &targets, limit);
                    let (b, b_all) = alone[r].matrix_within(m, &robots, &targets, limit);
                    // The contract: every pair within the limit exactly; the
                    // whole matrix when it says it is complete. (Whether a
                    // cached full field makes a cut matrix complete early
                    // depends on what was cached, as it always has.)
                    let cut = |x: &essaim::cost::Cost| if *x > limit { u32::MAX } else { *x };
                    prop_assert_eq!(a.map(|x| cut(&x)), b.map(|x| cut(&x)));
                    if a_all && b_all {
                        prop_assert_eq!(a, b);
                    }
                }
                Op::Path(r, c, t) => {
                    if !passable(&maps[r], c) { continue; }
                    let m = &maps[r];
                    let (from, to) = (dims.cell(c as usize), dims.cell(t as usize));
                    let a = shared[r].path(m, from, to);
                    let b = alone[r].path(m, from, to);
                    prop_assert_eq!(a, b);
                }
                Op::Share(r) => {
                    let other = maps[1 - r].clone();
                    maps[r].merge(&other);
                    let joined = maps[r].clone();
                    maps[1 - r].merge(&joined);
                    prop_assert!(maps[0] == maps[1]);
                }
                Op::Cheapest(r, c, k) => {
                    if !passable(&maps[r], c) { continue; }
                    let m = &maps[r];
                    let from = dims.cell(c as usize);
                    let targets = m.frontier_cells();
                    let a = shared[r].cheapest(m, from, &targets, k);
                    let b = alone[r].cheapest(m, from, &targets, k);
                    prop_assert_eq!(a, b);
                }
                Op::Matrix(r, sources) => {
                    let m = &maps[r];
                    let robots = on_free(m, sources);
                    let targets = m.frontier_cells();
                    prop_assert_eq!(
                        shared[r].matrix(m, &robots, &targets),
                        alone[r].matrix(m, &robots, &targets)
                    );
                }
                Op::Avoid(r, cells) => {
                    let cells: Vec<Cell> = cells.into_iter().map(|c| dims.cell(c as usize)).collect();
                    shared[r].set_avoid(cells.clone());
                    alone[r].set_avoid(cells);
                }
                Op::Release(r) => shared[r].release(),
            }
        }
        prop_assert!(pool.spares() <= 2 * 64 + 8, "the pool keeps a bounded number of buffers");
    }
}

#[test]
fn released_buffers_are_found_again_and_lent_to_others() {
    let dims = Dims::new(8, 1);
    let mut m = LocalMap::new(dims);
    for x in 0..6 {
        m.observe(Cell::new(x, 0), CellState::Free);
    }
    let pool = FieldPool::new();
    let mut a = CostOracle::with_pool(CostModel::default(), pool.clone());
    let mut b = CostOracle::with_pool(CostModel::default(), pool.clone());
    a.field(&m, Cell::new(0, 0));
    assert_eq!(a.wavefronts, 1);
    a.release();
    assert_eq!(pool.spares(), 1);
    // Same map, same source: the tagged buffer comes back, no new search.
    a.field(&m, Cell::new(0, 0));
    assert_eq!(a.wavefronts, 1);
    assert_eq!(pool.spares(), 0);
    a.release();
    // Another robot takes the buffer; the first one recomputes, the same.
    b.field(&m, Cell::new(5, 0));
    assert_eq!(pool.spares(), 0);
    assert_eq!(a.field(&m, Cell::new(0, 0)).cost(Cell::new(5, 0)), 5);
    assert_eq!(a.wavefronts, 2);
}

#[test]
fn a_search_another_robot_made_on_an_equal_map_is_not_made_again() {
    let dims = Dims::new(12, 3);
    let mut m = LocalMap::new(dims);
    for y in 0..3 {
        for x in 0..8 {
            m.observe(Cell::new(x, y), CellState::Free);
        }
    }
    let targets = m.frontier_cells();
    let team = [Cell::new(0, 0), Cell::new(3, 1)];
    let pool = FieldPool::new();
    let mut a = CostOracle::with_pool(CostModel::default(), pool.clone());
    let mut b = CostOracle::with_pool(CostModel::default(), pool.clone());
    let listed = a.cheapest(&m, team[0], &targets, 2);
    let cut = a.matrix_within(&m, &team, &targets, 4);
    assert_eq!(a.wavefronts, 3);
    // Robot b holds an equal map of its own: no search.
    let same = m.clone();
    assert_eq!(b.cheapest(&same, team[0], &targets, 2), listed);
    assert_eq!(b.matrix_within(&same, &team, &targets, 4), cut);
    assert_eq!(b.wavefronts, 0);
    // One cell more, or other cells to avoid: searched again.
    let mut more = m.clone();
    more.observe(Cell::new(8, 0), CellState::Free);
    let t2 = more.frontier_cells();
    b.cheapest(&more, team[0], &t2, 2);
    assert_eq!(b.wavefronts, 1);
    b.set_avoid(vec![Cell::new(1, 1)]);
    b.cheapest(&m, team[0], &targets, 2);
    assert_eq!(b.wavefronts, 2);
}
