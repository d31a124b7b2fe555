//! The run in progress as the page sees it while it goes: the tick, the
//! explored fraction and its curve, where the robots stand and the cells
//! the swarm has learnt, published from the run's thread by a probe and
//! read by `GET /api/live?from=K` as what changed since the page's last
//! read. Owns that shared state; it changes nothing in the run (a probe
//! reads, and what it publishes is an observer's view no robot sees).

use crate::engine::{Probe, Snapshot};
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Ticks between two looks at the run.
const EVERY: u64 = 5;
/// Wall time between two publications: what a page can draw, and a bound
/// on the cost of listing the cells learnt on a big map.
const PUBLISH: Duration = Duration::from_millis(100);

/// What the page has been told so far, shared by the run and the server.
#[derive(Default)]
pub(super) struct Live {
    tick: u64,
    explored: f64,
    width: u32,
    height: u32,
    poses: Vec<(u32, u32)>,
    /// (tick, explored fraction), one per publication.
    curve: Vec<(u64, f64)>,
    /// Cells the swarm learnt, in the order they were published: the index
    /// with the wall bit (`2·i + 1` a wall, `2·i` free).
    cells: Vec<u64>,
}

/// The answer to `/api/live?from=K`: the state now, and the cells and
/// curve points after the page's `K`-th cell and point.
#[derive(Serialize)]
pub(super) struct LiveView<'a> {
    tick: u64,
    explored: f64,
    width: u32,
    height: u32,
    poses: &'a [(u32, u32)],
    curve: &'a [(u64, f64)],
    cells: &'a [u64],
    /// Pass back as `from` next time.
    next: usize,
    next_curve: usize,
}

impl Live {
    /// What changed after `from` cells and `from_curve` curve points.
    pub(super) fn view(&self, from: usize, from_curve: usize) -> LiveView<'_> {
        let from = from.min(self.cells.len());
        let from_curve = from_curve.min(self.curve.len());
        LiveView {
            tick: self.tick,
            explored: self.explored,
            width: self.width,
            height: self.height,
            poses: &self.poses,
            curve: &self.curve[from_curve..],
            cells: &self.cells[from..],
            next: self.cells.len(),
            next_curve: self.curve.len(),
        }
    }
}

/// The probe that publishes: the tick every look, the rest at most every
/// [`PUBLISH`].
pub(super) struct LiveProbe {
    pub(super) live: Arc<Mutex<Live>>,
    pub(super) tick: Arc<AtomicU64>,
    /// Cells already published.
    told: Vec<bool>,
    last: Option<Instant>,
}

impl LiveProbe {
    pub(super) fn new(live: Arc<Mutex<Live>>, tick: Arc<AtomicU64>) -> LiveProbe {
        LiveProbe {
            live,
            tick,
            told: Vec::new(),
            last: None,
        }
    }
}

impl Probe for LiveProbe {
    fn every(&self) -> u64 {
        EVERY
    }

    fn sample(&mut self, s: &Snapshot<'_>) {
        self.tick.store(s.tick, Ordering::Relaxed);
        if self.last.is_some_and(|t| t.elapsed() < PUBLISH) {
            return;
        }
        self.last = Some(Instant::now());
        let dims = s.grid.dims();
        if self.told.len() != dims.len() {
            self.told = vec![false; dims.len()];
        }
        let mut learnt = Vec::new();
        for (i, told) in self.told.iter_mut().enumerate() {
            if !*told && s.coverage.is_known(i) {
                *told = true;
                learnt.push(2 * i as u64 + s.grid.is_obstacle(dims.cell(i)) as u64);
            }
        }
        let explored = s.coverage.explored_fraction();
        let mut l = self.live.lock().unwrap_or_else(|p| p.into_inner());
        l.tick = s.tick;
        l.explored = explored;
        l.width = dims.width;
        l.height = dims.height;
        l.poses = s.poses.iter().map(|p| (p.cell.x, p.cell.y)).collect();
        l.curve.push((s.tick, explored));
        l.cells.append(&mut learnt);
    }
}
