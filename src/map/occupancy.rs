//! The probabilistic map (`mapping: occupancy(...)`, study 2.3): per cell,
//! evidence counted from observations, merged across robots so that the
//! map stays a CRDT, and a thresholded view (unknown, free, obstacle,
//! conflict) that frontiers, planners, strategies and protocols read as
//! they read the ternary map.
//!
//! # The representation, and why
//!
//! A cell holds two saturating counts in one byte: *hits* (observations of
//! an obstacle, high nibble) and *misses* (observations of free space, low
//! nibble), each at most `cap` (≤ 15). A robot's own observation adds one
//! to its count; a delta or a whole map from another robot is joined by
//! the **componentwise maximum**. The state space (pairs ordered
//! componentwise) is a join-semilattice, every update only moves a cell up
//! it, and the join is its least upper bound, so the merge is commutative,
//! associative and idempotent: the same message heard twice, late, or
//! through a relay changes nothing the first copy did not. The price of
//! the maximum instead of a sum: evidence is never counted twice, but
//! observations made concurrently by two robots count once (a robot that
//! hears another's counts and then observes adds to them, so evidence
//! gathered one after the other does add up). Exact sums would need a
//! count per origin robot, robots × cells bytes per robot (64 robots on a
//! 512² map: 16 MiB each instead of 256 KiB).
//!
//! The view: no evidence is `Unknown`; evidence one way only is `Free` or
//! `Obstacle` as it says; once both ways were observed, misses ≥ hits +
//! `margin` is `Free`, hits ≥ misses + `margin` is `Obstacle`, and anything
//! closer is `Conflict` (impassable, as under ternary mapping). With a
//! perfect sensor every observation of a cell agrees, so the view is the
//! ternary map's whatever the margin; with noise a misread is outvoted
//! instead of poisoning the cell for good.
//!
//! Cost per cell per robot: one byte beside the 2-bit view (10 bits in
//! all, five times the ternary map: 320 KiB for a 512² map), and one byte
//! more per cell on the wire. The view can go
//! back (free to conflict to obstacle and back), so a cell's evidence
//! changing enters the change log even when its view stands: deltas carry
//! evidence until every count reaches `cap`, which bounds the extra
//! traffic at 2 × `cap` changes a cell.

use super::{CellState, LocalMap};
use serde::{Deserialize, Serialize};

/// How a map turns observations into cell states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Mapping {
    /// Each cell is the lattice join of its observations (default): one
    /// misread makes a `Conflict` for good.
    #[default]
    Ternary,
    /// Evidence counts per cell, thresholded: see the module doc and
    /// [`Occupancy`] for the two settings (`occupancy()` for the defaults).
    Occupancy {
        /// Once a cell was observed both ways, how far one count must lead
        /// the other for it to be free or a wall.
        #[serde(default = "default_margin")]
        margin: u8,
        /// Where each count saturates.
        #[serde(default = "default_cap")]
        cap: u8,
    },
}

fn default_margin() -> u8 {
    1
}
fn default_cap() -> u8 {
    15
}

impl Mapping {
    /// The occupancy settings, if this is occupancy mapping.
    pub fn occupancy(&self) -> Option<Occupancy> {
        match *self {
            Mapping::Ternary => None,
            Mapping::Occupancy { margin, cap } => Some(Occupancy { margin, cap }),
        }
    }
}

/// The thresholds of occupancy mapping.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Occupancy {
    /// Once a cell was observed both ways, how many more observations one
    /// way than the other make it free or an obstacle (default 1).
    /// Evidence one way only needs no margin.
    pub margin: u8,
    /// Where the counts saturate, 1 to 15 (default 15).
    pub cap: u8,
}

impl Default for Occupancy {
    fn default() -> Self {
        Occupancy {
            margin: default_margin(),
            cap: default_cap(),
        }
    }
}

impl Occupancy {
    /// `Err` with what is wrong, for scenario checks.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=15).contains(&self.cap) {
            return Err(format!(
                "mapping: occupancy cap {} is out of range; expected 1 to 15 (counts are 4 bits)",
                self.cap
            ));
        }
        if !(1..=self.cap).contains(&self.margin) {
            return Err(format!(
                "mapping: occupancy margin {} is out of range; expected 1 to cap ({})",
                self.margin, self.cap
            ));
        }
        Ok(())
    }

    /// The view of a cell with evidence `e`. Evidence one way only is
    /// taken as it is (a perfect sensor maps as under ternary mapping,
    /// whatever the margin); once both ways were observed, one count must
    /// lead the other by `margin` for the cell to be free or a wall.
    #[inline]
    pub fn view(&self, e: u8) -> CellState {
        let (h, m) = (e >> 4, e & 15);
        if h == 0 && m == 0 {
            CellState::Unknown
        } else if h == 0 || m >= h + self.margin {
            CellState::Free
        } else if m == 0 || h >= m + self.margin {
            CellState::Obstacle
        } else {
            CellState::Conflict
        }
    }

    /// The evidence a state stands for when it comes without any (prior
    /// knowledge: certain; a delta a protocol built from states alone: one
    /// observation).
    fn evidence_of(&self, s: CellState, n: u8) -> u8 {
        match s {
            CellState::Unknown => 0,
            CellState::Free => n,
            CellState::Obstacle => n << 4,
            CellState::Conflict => (n << 4) | n,
        }
    }
}

/// The counts of a map under occupancy mapping.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Evidence {
    pub(super) spec: Occupancy,
    /// Per cell, hits << 4 | misses.
    pub(super) counts: Vec<u8>,
}

/// The componentwise maximum of two evidence bytes.
#[inline]
fn join(a: u8, b: u8) -> u8 {
    ((a >> 4).max(b >> 4) << 4) | (a & 15).max(b & 15)
}

impl LocalMap {
    /// This map under occupancy mapping from now on: what it knows already
    /// (a floor plan) counts as certain (`cap` observations).
    pub fn with_occupancy(mut self, spec: Occupancy) -> LocalMap {
        let counts = (0..self.dims.len())
            .map(|i| spec.evidence_of(self.get_index(i), spec.cap))
            .collect();
        self.evidence = Some(Box::new(Evidence { spec, counts }));
        self
    }

    /// Cell `i`'s evidence (hits, misses), under occupancy mapping.
    pub fn evidence_at(&self, i: usize) -> Option<(u8, u8)> {
        let e = self.evidence.as_ref()?.counts[i];
        Some((e >> 4, e & 15))
    }

    /// A robot's own observation under occupancy mapping; true if the view
    /// changed.
    pub(super) fn observe_evidence(&mut self, i: usize, s: CellState) -> bool {
        let Some(ev) = self.evidence.as_mut() else {
            return false;
        };
        let cap = ev.spec.cap;
        let old = ev.counts[i];
        let (mut h, mut m) = (old >> 4, old & 15);
        if matches!(s, CellState::Obstacle | CellState::Conflict) {
            h = (h + 1).min(cap);
        }
        if matches!(s, CellState::Free | CellState::Conflict) {
            m = (m + 1).min(cap);
        }
        self.set_evidence(i, (h << 4) | m, false)
    }

    /// Joins evidence `e` into cell `i` (from another robot); true if the
    /// view changed.
    pub(super) fn join_evidence(&mut self, i: usize, e: u8) -> bool {
        let Some(ev) = self.evidence.as_ref() else {
            return false;
        };
        let cap = ev.spec.cap;
        let capped = ((e >> 4).min(cap) << 4) | (e & 15).min(cap);
        let new = join(ev.counts[i], capped);
        self.set_evidence(i, new, true)
    }

    /// The evidence byte a delta cell without evidence stands for.
    pub(super) fn evidence_from_state(&self, s: CellState) -> u8 {
        self.evidence
            .as_ref()
            .map_or(0, |ev| ev.spec.evidence_of(s, 1))
    }

    /// Sets cell `i`'s evidence; a change enters the change log (so that
    /// deltas carry it) and the view follows. True if the view changed.
    fn set_evidence(&mut self, i: usize, new: u8, from_peer: bool) -> bool {
        let Some(ev) = self.evidence.as_mut() else {
            return false;
        };
        if ev.counts[i] == new {
            return false;
        }
        ev.counts[i] = new;
        let view = ev.spec.view(new);
        self.overwrite_index(i, view, from_peer)
    }

    /// The evidence bytes of these cells, for a delta.
    pub(super) fn evidence_for(&self, cells: &[(u32, CellState)]) -> Option<Vec<u8>> {
        let ev = self.evidence.as_ref()?;
        Some(cells.iter().map(|&(i, _)| ev.counts[i as usize]).collect())
    }
}
