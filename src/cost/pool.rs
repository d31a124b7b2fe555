//! Distance-field buffers shared by the cost oracles of one simulation, so
//! that a swarm keeps a few dense fields in all rather than several per
//! robot. Owns spare buffers and the tags that let an oracle find its own
//! search again; it may not change what any search computes.
//!
//! Why: a field is one `u32` per map cell (1 MiB on a 512² map). Kept per
//! robot (its last search, its cached fields of peers, their spares), 64
//! robots held hundreds of MiB, and a coordinated strategy re-deciding every
//! step (one field per peer per robot) gigabytes. The engine runs one robot
//! at a time, so the buffers a decision needs can come from one pool and go
//! back to it afterwards. A buffer goes back *tagged* with its owner, the map
//! version and what it holds, so that the same oracle can take it back
//! untouched if nobody needed a buffer since (a cache); if somebody did, the
//! owner recomputes the same field. Results never depend on what the pool
//! kept: only the time to get them.

use super::Cost;
use super::DistanceField;
use super::Ranks;
use super::guide::FrontierGuide;
use super::shared::Shared;
use crate::geom::Dims;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// What a pooled field holds (its source is in the field itself).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// Exact costs to every reachable cell.
    Full,
    /// A nearest-goal search: exact up to `level`, the goal's cost (all of
    /// it when no goal was reachable).
    Nearest { level: Cost },
    /// Exact up to `limit` (everything when `done`), resumable.
    Within { limit: Cost, done: bool },
}

/// Whose search a pooled buffer holds, and for which map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Tag {
    pub(super) owner: u64,
    /// The owner's map version and avoided-cells generation.
    pub(super) version: (usize, u64),
    pub(super) kind: Kind,
}

/// A field with what it holds.
#[derive(Clone, Debug)]
pub(super) struct Held {
    pub(super) kind: Kind,
    pub(super) field: DistanceField,
}

#[derive(Debug, Default)]
struct Slots {
    /// Spare buffers, least recently returned first; a tag says what a
    /// buffer still holds.
    free: Vec<(Option<Tag>, DistanceField)>,
    next_owner: u64,
    /// The scratch of MinPos position searches, lent to one oracle at a
    /// time.
    ranks: Option<Ranks>,
    /// Spares kept beyond this many are dropped (memory back to the system).
    keep: usize,
    /// Search answers shared by the oracles, with the knowledge they hold
    /// for.
    shared: Shared,
    /// Frontier guides for nearest searches, the least recently useful
    /// first, and the searches they guided since the last was made.
    /// Each with the oracle that made it.
    guides: Vec<(Arc<FrontierGuide>, u64)>,
    uses_since_build: u64,
}

/// Searches of other robots than their makers' the guides must have
/// guided since the last one was made for another to be made: a guide
/// costs a wavefront over the known area, and pays where robots share it
/// (robots that hear each other). A robot alone makes guides of knowledge
/// no other holds, which go stale around it as it explores.
const GUIDE_USES_PER_BUILD: u64 = 8;

/// Frontier guides a pool keeps (a guide is a cost a cell: 1 MiB on 512²).
const MAX_GUIDES: usize = 4;

/// A pool of distance-field buffers, shared (cloned) by the oracles of the
/// robots of one run. Cloning shares the pool; [`FieldPool::new`] makes a
/// separate one.
///
/// ```
/// use essaim::cost::{CostModel, CostOracle, FieldPool};
/// let pool = FieldPool::new();
/// let a = CostOracle::with_pool(CostModel::default(), pool.clone());
/// let b = CostOracle::with_pool(CostModel::default(), pool.clone());
/// # let _ = (a, b);
/// ```
#[derive(Clone, Debug)]
pub struct FieldPool(Arc<Mutex<Slots>>, Arc<AtomicU64>);

impl Default for FieldPool {
    fn default() -> Self {
        FieldPool::new()
    }
}

/// Spares a pool keeps by default: enough for a coordinated strategy's
/// fields of a large team within one decision.
const DEFAULT_KEEP: usize = 320;

impl FieldPool {
    /// An empty pool; buffers are made on first loan.
    pub fn new() -> Self {
        FieldPool(
            Arc::new(Mutex::new(Slots {
                free: Vec::new(),
                next_owner: 0,
                ranks: None,
                keep: DEFAULT_KEEP,
                shared: Shared::default(),
                guides: Vec::new(),
                uses_since_build: 0,
            })),
            Arc::default(),
        )
    }

    fn slots(&self) -> std::sync::MutexGuard<'_, Slots> {
        // A panic elsewhere cannot leave the slots half-changed (every
        // change is one push or one remove), so a poisoned lock is usable.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A new owner id, one per oracle.
    pub(super) fn register(&self) -> u64 {
        let mut s = self.slots();
        s.next_owner += 1;
        s.next_owner
    }

    /// Takes back the most recently returned buffer whose tag and field
    /// satisfy `matches` (an oracle asking for one of its own searches).
    pub(super) fn reclaim(&self, matches: impl Fn(Tag, &DistanceField) -> bool) -> Option<Held> {
        let mut s = self.slots();
        let k = s
            .free
            .iter()
            .rposition(|(t, f)| t.is_some_and(|t| matches(t, f)))?;
        let (t, field) = s.free.remove(k);
        Some(Held {
            kind: t.expect("matched a tag").kind,
            field,
        })
    }

    /// A buffer for a new search on maps of `dims`: the least recently
    /// returned spare, or a new one.
    pub(super) fn take(&self, dims: Dims) -> DistanceField {
        let mut s = self.slots();
        match s.free.iter().position(|(_, f)| f.dims() == dims) {
            Some(k) => s.free.remove(k).1,
            None => DistanceField::new(dims),
        }
    }

    /// The buffer given back last, whatever it holds: the one most likely
    /// still in the processor's caches.
    pub(super) fn take_recent(&self, dims: Dims) -> DistanceField {
        let mut s = self.slots();
        match s.free.iter().rposition(|(_, f)| f.dims() == dims) {
            Some(k) => s.free.remove(k).1,
            None => DistanceField::new(dims),
        }
    }

    /// Gives a buffer back, tagged with what it holds (`None`: nothing
    /// worth finding again).
    pub(super) fn give(&self, tag: Option<Tag>, field: DistanceField) {
        let mut s = self.slots();
        s.free.push((tag, field));
        if s.free.len() > s.keep {
            s.free.remove(0);
        }
    }

    /// The position-search scratch (a new one if it is lent out).
    pub(super) fn take_ranks(&self) -> Ranks {
        self.slots().ranks.take().unwrap_or_default()
    }

    /// Gives the position-search scratch back.
    pub(super) fn give_ranks(&self, r: Ranks) {
        self.slots().ranks = Some(r);
    }

    /// The answers shared by this pool's oracles, locked for `f`.
    pub(super) fn with_shared<R>(&self, f: impl FnOnce(&mut Shared) -> R) -> R {
        f(&mut self.slots().shared)
    }

    /// Marks a guide as the most recently useful, `user` (an oracle's
    /// owner id) having searched with it.
    pub(super) fn used_guide(&self, id: u64, user: u64) {
        let mut s = self.slots();
        if let Some(k) = s.guides.iter().position(|g| g.0.id() == id) {
            let g = s.guides.remove(k);
            s.uses_since_build += u64::from(g.1 != user);
            s.guides.push(g);
        }
    }

    /// The frontier guides kept, the most recently useful first, if they
    /// changed since `seen` (a number [`guides`](Self::guides) returns).
    pub(super) fn guides(&self, seen: u64) -> Option<(u64, Vec<Arc<FrontierGuide>>)> {
        let now = self.1.load(Ordering::Acquire);
        (now != seen).then(|| {
            let s = self.slots();
            let guides = s.guides.iter().rev().map(|g| Arc::clone(&g.0)).collect();
            (self.1.load(Ordering::Acquire), guides)
        })
    }

    /// Keeps a guide made by `make` for oracle `maker` (forgetting the
    /// least recently useful beyond [`MAX_GUIDES`]) unless the guides kept
    /// have not yet guided enough other robots' searches to be worth
    /// another.
    pub(super) fn add_guide(&self, maker: u64, make: impl FnOnce() -> FrontierGuide) {
        let mut s = self.slots();
        if !s.guides.is_empty() && s.uses_since_build < GUIDE_USES_PER_BUILD {
            return;
        }
        s.uses_since_build = 0;
        s.guides.push((Arc::new(make()), maker));
        if s.guides.len() > MAX_GUIDES {
            s.guides.remove(0);
        }
        self.1.fetch_add(1, Ordering::Release);
    }

    /// Spare buffers held now (for tests and measurements).
    pub fn spares(&self) -> usize {
        self.slots().free.len()
    }
}
