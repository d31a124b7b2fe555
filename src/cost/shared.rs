//! Answers shared between the cost oracles of one run: a search's result
//! kept beside a copy of the knowledge it was computed on, so that another
//! robot asking the same question of a map that holds the same knowledge
//! gets the answer without searching again. Owns the kept answers and those
//! copies; it may not change what any search computes: an answer goes only
//! to a question whose every input (the map's cells, the cost model, the
//! cells avoided, the targets, the source, the count) is equal to the one
//! it answered, compared in full.
//!
//! Why: with a radio that reaches the whole team, the robots deciding in
//! one tick often hold the same map and the same beliefs about their peers'
//! cells. In Hungarian's first 600 ticks with 64 robots on `64room_005` at
//! range 1000, 43% of the searches toward each robot's cheapest frontiers
//! had an equal one earlier in the same tick. What robots share here is
//! only the simulator's work: each robot's answer is the one its own map
//! gives.

use super::{Cost, CostModel};
use crate::geom::{Cell, Dims};
use crate::map::LocalMap;

/// Distinct knowledge states kept (the newest; a tick's deciders rarely
/// hold more than a few).
const KEPT: usize = 8;

/// Answers kept per knowledge state (the oldest go first): a state that
/// lasts while robots move collects one per robot and cell.
const ANSWERS: usize = 1024;

/// Cut-matrix rows kept per knowledge state (a row holds a cost per
/// target).
const ROWS: usize = 512;

/// One state of knowledge and the answers computed on it.
#[derive(Debug)]
struct Knowledge {
    id: u64,
    fingerprint: u64,
    dims: Dims,
    words: Vec<u64>,
    model: CostModel,
    avoid: Vec<Cell>,
    targets: Vec<Cell>,
    /// `cheapest` answers by (source, count), in the order computed.
    cheapest: Vec<(Cell, usize, Listed)>,
    /// Rows of cut matrices: (source, how far searched, done, the costs to
    /// the targets, exact up to that far and [`UNREACHABLE`] beyond).
    ///
    /// [`UNREACHABLE`]: super::UNREACHABLE
    rows: Vec<Row>,
}

/// A cost row from one source, as a field searched to `limit` gives it.
#[derive(Debug)]
pub(super) struct Row {
    pub(super) from: Cell,
    /// Every cost up to it is final, and all of them when `done`
    /// ([`UNREACHABLE`](super::UNREACHABLE) for a search with no limit).
    pub(super) limit: Cost,
    pub(super) done: bool,
    pub(super) costs: Vec<Cost>,
}

/// A `cheapest` answer: (index in the targets, cost).
type Listed = Vec<(usize, Cost)>;

/// The answers kept for a run's oracles (inside their shared pool).
#[derive(Debug, Default)]
pub(super) struct Shared {
    kept: Vec<Knowledge>,
    next_id: u64,
}

/// What a question is asked of, besides its source and count.
pub(super) struct Question<'a> {
    pub(super) map: &'a LocalMap,
    /// The map's [`fingerprint`], computed once per map version.
    pub(super) fingerprint: u64,
    pub(super) model: CostModel,
    pub(super) avoid: &'a [Cell],
    pub(super) targets: &'a [Cell],
}

impl Shared {
    /// The id of the knowledge `q` is asked of, kept from now on if it was
    /// not yet (the oldest state goes beyond [`KEPT`]).
    pub(super) fn knowledge(&mut self, q: &Question<'_>) -> u64 {
        let found = self.kept.iter().position(|k| {
            k.fingerprint == q.fingerprint
                && k.model == q.model
                && k.dims == q.map.dims()
                && k.avoid == q.avoid
                && k.targets == q.targets
                && k.words == q.map.knowledge_words()
        });
        if let Some(i) = found {
            return self.kept[i].id;
        }
        self.next_id += 1;
        if self.kept.len() == KEPT {
            self.kept.remove(0);
        }
        self.kept.push(Knowledge {
            id: self.next_id,
            fingerprint: q.fingerprint,
            dims: q.map.dims(),
            words: q.map.knowledge_words().to_vec(),
            model: q.model,
            avoid: q.avoid.to_vec(),
            targets: q.targets.to_vec(),
            cheapest: Vec::new(),
            rows: Vec::new(),
        });
        self.next_id
    }

    /// The knowledge `id` if it is still kept and its targets are
    /// `targets` (a caller's id stands for its map version and avoided
    /// cells; the targets are checked here).
    fn get(&mut self, id: u64, targets: &[Cell]) -> Option<&mut Knowledge> {
        self.kept
            .iter_mut()
            .find(|k| k.id == id)
            .filter(|k| k.targets == targets)
    }

    /// Whether `id` is kept with these `targets`.
    pub(super) fn holds(&mut self, id: u64, targets: &[Cell]) -> bool {
        self.get(id, targets).is_some()
    }

    /// The `cheapest` answer from `from` for `k` targets on knowledge `id`.
    pub(super) fn cheapest(
        &mut self,
        id: u64,
        targets: &[Cell],
        from: Cell,
        k: usize,
    ) -> Option<Vec<(usize, Cost)>> {
        let kn = self.get(id, targets)?;
        kn.cheapest
            .iter()
            .find(|(c, n, _)| *c == from && *n == k)
            .map(|(_, _, a)| a.clone())
    }

    /// Keeps a `cheapest` answer computed on knowledge `id`.
    pub(super) fn keep_cheapest(
        &mut self,
        id: u64,
        targets: &[Cell],
        from: Cell,
        k: usize,
        answer: &[(usize, Cost)],
    ) {
        if let Some(kn) = self.get(id, targets) {
            if kn.cheapest.len() == ANSWERS {
                kn.cheapest.remove(0);
            }
            kn.cheapest.push((from, k, answer.to_vec()));
        }
    }
}

impl Shared {
    /// A kept row from `from` on knowledge `id` searched to `limit`: what
    /// a new search cut at `limit` gives (a deeper one could say the
    /// search is done where the cut one does not).
    pub(super) fn row(
        &mut self,
        id: u64,
        targets: &[Cell],
        from: Cell,
        limit: Cost,
        out: impl FnOnce(&Row),
    ) -> bool {
        let Some(kn) = self.get(id, targets) else {
            return false;
        };
        match kn.rows.iter().find(|r| r.from == from && r.limit == limit) {
            Some(r) => {
                out(r);
                true
            }
            None => false,
        }
    }

    /// Keeps a row computed on knowledge `id`.
    pub(super) fn keep_row(&mut self, id: u64, targets: &[Cell], row: Row) {
        if let Some(kn) = self.get(id, targets) {
            if kn.rows.len() == ROWS {
                kn.rows.remove(0);
            }
            kn.rows.push(row);
        }
    }
}

/// A hash of a map's cells, to find an equal one quickly (equality is then
/// checked in full). Four lanes, so that the multiplies overlap.
pub(super) fn fingerprint(map: &LocalMap) -> u64 {
    const K: u64 = 0x9E37_79B9_7F4A_7C15;
    let words = map.knowledge_words();
    let mut lanes = [1u64, 2, 3, 4];
    let mut chunks = words.chunks_exact(4);
    for c in &mut chunks {
        for (l, &w) in lanes.iter_mut().zip(c) {
            *l = (*l ^ w).wrapping_mul(K).rotate_left(31);
        }
    }
    for (l, &w) in lanes.iter_mut().zip(chunks.remainder()) {
        *l = (*l ^ w).wrapping_mul(K).rotate_left(31);
    }
    lanes
        .iter()
        .fold(words.len() as u64, |h, &l| (h ^ l).wrapping_mul(K))
}
