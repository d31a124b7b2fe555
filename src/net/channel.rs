//! Channel models: who hears a broadcast, and after how many ticks.
//!
//! A channel is handed the sender's and every other robot's true cell (it is
//! the physics of the radio) and the robots' channel RNG stream. It must draw
//! in a fixed order (per receiver, in id order) so that a run stays a pure
//! function of its seed.

use super::RobotId;
use crate::geom::Cell;
use crate::world::Grid;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A broadcast as the channel sees it.
#[derive(Clone, Copy, Debug)]
pub struct Transmission {
    pub tick: u64,
    pub from: RobotId,
    /// The sender's true cell.
    pub at: Cell,
    pub bytes: usize,
}

/// One robot that will hear a broadcast, `delay` ticks after it was sent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reception {
    pub to: RobotId,
    pub delay: u64,
}

/// A radio channel model. Implement it to add loss, line of sight, jitter or
/// bandwidth limits without touching the engine.
pub trait Channel: Send {
    fn name(&self) -> &'static str;
    /// Decides who hears `tx`. `others` lists every other robot's id and true
    /// cell in id order. Pushes the receptions into `out` (in `others` order)
    /// and returns the number of robots that would have been in reach but
    /// lost the message.
    fn transmit(
        &mut self,
        tx: &Transmission,
        others: &[(RobotId, Cell)],
        grid: &Grid,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<Reception>,
    ) -> usize;
}

/// The simplest radio: every robot within `range` cells (Euclidean, between
/// cell centres) hears every broadcast, `latency` ticks later. No loss.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitDisk {
    pub range: f64,
    pub latency: u64,
}

impl UnitDisk {
    /// Is `b` within range of `a`? Compares squared distances, so integer
    /// positions give exact answers.
    pub fn in_range(&self, a: Cell, b: Cell) -> bool {
        (a.dist2(b) as f64) <= self.range * self.range
    }
}

impl Channel for UnitDisk {
    fn name(&self) -> &'static str {
        "unit_disk"
    }
    fn transmit(
        &mut self,
        tx: &Transmission,
        others: &[(RobotId, Cell)],
        _grid: &Grid,
        _rng: &mut ChaCha8Rng,
        out: &mut Vec<Reception>,
    ) -> usize {
        out.extend(
            others
                .iter()
                .filter(|&&(_, c)| self.in_range(tx.at, c))
                .map(|&(to, _)| Reception {
                    to,
                    delay: self.latency,
                }),
        );
        0
    }
}
