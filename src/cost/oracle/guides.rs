//! The oracle's far nearest searches: guided by a frontier guide of
//! knowledge the robot's map holds (`cost/guide.rs`), and the guides made
//! for the searches to come. Changes how a search runs, never its answer.

use super::{CostOracle, Kind};
use crate::cost::guide::FrontierGuide;
use crate::cost::{Cost, UNREACHABLE};
use crate::geom::Cell;
use crate::map::LocalMap;
use std::sync::Arc;

/// A nearest search runs plain this many steps out before it looks for a
/// frontier guide.
pub(super) const PLAIN_STEPS: Cost = 16;
/// A nearest search is guided only from a cell whose guide reads at least
/// this many steps: closer to a frontier, the plain search is as cheap.
const GUIDE_FROM_STEPS: Cost = 24;
/// A nearest search that visits this many cells makes a new guide of its
/// map (one wavefront over the known area) unless its guide was made on as
/// much knowledge.
const GUIDE_AFTER_CELLS: usize = 16_384;

impl CostOracle {
    /// Can nearest searches on `map` be guided (see `cost/guide.rs`)?
    pub(super) fn can_guide(&self, map: &LocalMap) -> bool {
        self.model.uniform4() && self.model.step > 0 && map.identity().1
    }

    /// Carries a nearest search on past its cut at [`PLAIN_STEPS`] (`r`:
    /// the cut search's answer, its field the last held): guided by a
    /// guide that `map` holds, else plain. Then, if it visited many cells,
    /// makes a guide of `map` for the searches to come, unless its own
    /// guide was made on as much.
    pub(super) fn nearest_far(
        &mut self,
        map: &LocalMap,
        from: Cell,
        r: Option<(Cell, Cost)>,
    ) -> Option<(Cell, Cost)> {
        let paused = matches!(self.held.last(),
            Some(h) if matches!(h.kind, Kind::Nearest { .. }) && h.field.is_paused());
        if !paused {
            return r;
        }
        let guide = self.guide_for(map, from);
        let (step, avoid) = (self.model.step, std::mem::take(&mut self.avoid));
        let h = self.held.last_mut().expect("a nearest search is held");
        let r = match &guide {
            Some(g) => h
                .field
                .compute_nearest_frontier_guided(map, step, from, &avoid, g),
            None => h.field.resume_nearest_frontier(map, step, &avoid),
        };
        h.kind = Kind::Nearest {
            level: r.map_or(UNREACHABLE - 1, |(_, d)| d),
        };
        let visited = h.field.touched().len();
        self.avoid = avoid;
        if visited >= GUIDE_AFTER_CELLS && !guide.is_some_and(|g| g.is_as_recent_as(map)) {
            self.pool
                .add_guide(self.owner, || FrontierGuide::new(map, step));
        }
        r
    }

    /// A frontier guide of the pool that guides `map`, the most recently
    /// useful first, if `from` lies far enough from its frontiers for the
    /// guide to pay.
    fn guide_for(&mut self, map: &LocalMap, from: Cell) -> Option<Arc<FrontierGuide>> {
        if !map.dims().contains(from) {
            return None;
        }
        let at = map.dims().index(from);
        if let Some((n, seen)) = self.pool.guides(self.guides.0) {
            self.guides = (n, seen.iter().map(Arc::downgrade).collect());
            self.guide_skip = (0, 0);
        }
        // After lookups that found nothing, skip as many searches as
        // lookups failed in a row (up to 64): a robot whose teammates'
        // knowledge it does not share pays a lookup now and then only.
        let (left, run) = self.guide_skip;
        if left > 0 {
            self.guide_skip.0 -= 1;
            return None;
        }
        let found = self.lookup_guide(map, at);
        self.guide_skip = match found {
            Some(_) => (0, 0),
            None => {
                let run = (2 * run + 1).min(64);
                (run, run)
            }
        };
        found
    }

    /// The first of the guides seen that guides `map` and reads enough at
    /// cell `at`.
    fn lookup_guide(&mut self, map: &LocalMap, at: usize) -> Option<Arc<FrontierGuide>> {
        let (uid, _) = map.identity();
        let step = self.model.step;
        for g in &self.guides.1 {
            let Some(g) = g.upgrade() else { continue };
            // (Read before the check: for a guide of other knowledge the
            // figure means nothing, but only decides whether to look.)
            if g.at(at) < GUIDE_FROM_STEPS * step {
                continue;
            }
            let k = match self
                .guide_checks
                .iter()
                .position(|c| c.0 == g.id() && c.1 == uid)
            {
                Some(k) => k,
                None => {
                    if self.guide_checks.len() >= 8 {
                        self.guide_checks.remove(0);
                    }
                    self.guide_checks.push((g.id(), uid, 0, false));
                    self.guide_checks.len() - 1
                }
            };
            let c = &mut self.guide_checks[k];
            if !c.3 && c.2 != usize::MAX {
                // A map that only learns goes on holding what it held:
                // compare from the first word it lacked.
                match g.guides_from(map, step, c.2) {
                    Ok(()) => c.3 = true,
                    Err(w) => c.2 = w,
                }
            }
            if c.3 {
                self.pool.used_guide(g.id(), self.owner);
                return Some(g);
            }
        }
        None
    }
}
