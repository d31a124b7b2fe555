//! Channel models: who hears a broadcast, and after how many ticks.
//!
//! A channel is handed the sender's and every other robot's true cell (it is
//! the physics of the radio) and the robots' channel RNG stream. It must draw
//! in a fixed order (per receiver, in id order) so that a run stays a pure
//! function of its seed.

use super::Grid;
use crate::geom::Cell;
use crate::ids::RobotId;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A broadcast as the channel sees it.
#[derive(Clone, Copy, Debug)]
pub struct Transmission {
    /// The tick it is sent at.
    pub tick: u64,
    /// The sender.
    pub from: RobotId,
    /// The sender's true cell.
    pub at: Cell,
    /// Its size by the wire layout.
    pub bytes: usize,
}

/// One robot that will hear a broadcast, `delay` ticks after it was sent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reception {
    /// The receiver.
    pub to: RobotId,
    /// Ticks after the send it arrives.
    pub delay: u64,
}

/// A radio channel model. Implement it to add loss, line of sight, jitter or
/// bandwidth limits without touching the engine.
pub trait Channel: Send {
    /// A short name, for reports.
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

    /// The robots that were in reach of the last [`transmit`](Self::transmit)
    /// but lost it, in id order, if this channel keeps them (for replays
    /// that draw lost receptions; never read by the run). Default: not kept.
    fn last_lost(&self) -> &[RobotId] {
        &[]
    }
}

/// The simplest radio: every robot within `range` cells (Euclidean, between
/// cell centres) hears every broadcast, `latency` ticks later. No loss.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitDisk {
    /// Cells between centres within which a broadcast is heard.
    pub range: f64,
    /// Ticks a reception takes.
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

/// Line-of-sight rule between two robots (the segment between cell
/// centres, the same symmetric walk as the sensors).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineOfSight {
    /// Walls do not matter.
    #[default]
    Ignore,
    /// Any obstacle cell on the segment cuts the link.
    Block,
    /// Each obstacle cell crossed multiplies the delivery probability by
    /// `1 − per_wall`.
    Attenuate(f64),
}

/// Message loss on a link that is in range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Loss {
    /// Every reception in range arrives.
    #[default]
    None,
    /// Each reception is lost with this probability.
    Constant(f64),
    /// Certain delivery up to `r0` cells, then a linear fall to zero at the
    /// range.
    Ramp(f64),
    /// Bursty loss (Gilbert–Elliott), a two-state chain per ordered link,
    /// stepped once per message on that link.
    GilbertElliott {
        /// Probability of going from the good state to the bad one.
        good_to_bad: f64,
        /// Probability of going back.
        bad_to_good: f64,
        /// Loss probability in the good state.
        loss_good: f64,
        /// Loss probability in the bad state.
        loss_bad: f64,
    },
}

/// What happens to bytes beyond a robot's bandwidth in a tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Overflow {
    /// The message waits for the next ticks with room (later delivery).
    #[default]
    Queue,
    /// The message is dropped for every receiver.
    Drop,
}

/// A time window in which some robots hear nothing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Blackout {
    /// Robot `robot` hears nothing during ticks `from..=to`.
    Robot {
        /// The robot.
        robot: RobotId,
        /// The first tick.
        from: u64,
        /// The last tick.
        to: u64,
    },
    /// Robots standing in the rectangle `(x0, y0, x1, y1)` hear nothing
    /// during ticks `from..=to`.
    Area {
        /// `(x0, y0, x1, y1)`, corners included.
        rect: (u32, u32, u32, u32),
        /// The first tick.
        from: u64,
        /// The last tick.
        to: u64,
    },
}

/// The radio of a scenario: a unit disk of `range` cells, with optional
/// line of sight, loss, latency jitter, a per-robot bandwidth cap and
/// blackouts, composed in that order. Every random draw comes from the
/// channel stream, per (message, receiver) in receiver-id order, so a run
/// stays a function of its seed.
#[derive(Clone, Debug)]
pub struct Radio {
    /// Cells between centres within which a broadcast is heard.
    pub range: f64,
    /// Ticks a reception takes.
    pub latency: u64,
    /// Extra latency drawn uniformly in `0..=jitter` ticks per reception.
    pub jitter: u64,
    /// What walls between sender and receiver do.
    pub line_of_sight: LineOfSight,
    /// Loss on a link in range.
    pub loss: Loss,
    /// Bytes a robot may send per tick (`None`: no limit).
    pub bandwidth: Option<u64>,
    /// What happens beyond the bandwidth.
    pub overflow: Overflow,
    /// Robots or areas that hear nothing for a while.
    pub blackouts: Vec<Blackout>,
    /// Gilbert–Elliott state per ordered link (true = bad), by
    /// `from * robots + to`; grown on demand.
    bad: Vec<bool>,
    /// Per sender: the first tick with room, and the bytes already used in
    /// it.
    budget: Vec<(u64, u64)>,
    /// Who lost the last transmission ([`Channel::last_lost`]).
    lost: Vec<RobotId>,
    /// The robots in range of the transmission at hand.
    reach: Vec<(RobotId, Cell)>,
}

impl Radio {
    /// A lossless unit disk of `range` cells with `latency` ticks.
    pub fn new(range: f64, latency: u64) -> Self {
        Radio {
            range,
            latency,
            jitter: 0,
            line_of_sight: LineOfSight::Ignore,
            loss: Loss::None,
            bandwidth: None,
            overflow: Overflow::Queue,
            blackouts: Vec::new(),
            bad: Vec::new(),
            budget: Vec::new(),
            lost: Vec::new(),
            reach: Vec::new(),
        }
    }

    fn deaf(&self, to: RobotId, at: Cell, tick: u64) -> bool {
        self.blackouts.iter().any(|b| match *b {
            Blackout::Robot {
                robot,
                from,
                to: end,
            } => robot == to && (from..=end).contains(&tick),
            Blackout::Area {
                rect: (x0, y0, x1, y1),
                from,
                to: end,
            } => {
                (from..=end).contains(&tick)
                    && (x0..=x1).contains(&at.x)
                    && (y0..=y1).contains(&at.y)
            }
        })
    }

    /// Ticks the message waits for bandwidth, or `None` if it is dropped.
    fn bandwidth_delay(&mut self, tx: &Transmission) -> Option<u64> {
        let Some(cap) = self.bandwidth else {
            return Some(0);
        };
        let k = tx.from as usize;
        if self.budget.len() <= k {
            self.budget.resize(k + 1, (0, 0));
        }
        let (mut tick, mut used) = self.budget[k];
        if tick < tx.tick {
            (tick, used) = (tx.tick, 0);
        }
        let bytes = tx.bytes as u64;
        match self.overflow {
            Overflow::Drop => {
                if tick > tx.tick || used + bytes > cap {
                    return None;
                }
                self.budget[k] = (tick, used + bytes);
                Some(0)
            }
            Overflow::Queue => {
                // Fill the current tick, then whole ticks, at `cap` bytes
                // each; the message leaves in the tick its last byte does.
                let mut left = bytes;
                loop {
                    let room = cap.saturating_sub(used);
                    if left <= room {
                        used += left;
                        break;
                    }
                    left -= room;
                    tick += 1;
                    used = 0;
                }
                self.budget[k] = (tick, used);
                Some(tick - tx.tick)
            }
        }
    }
}

fn chance(rng: &mut ChaCha8Rng, p: f64) -> bool {
    use rand::RngExt;
    // One draw whatever p is, so that changing a probability does not shift
    // the draws of the links after it.
    let u: f64 = rng.random();
    u < p
}

impl Channel for Radio {
    fn name(&self) -> &'static str {
        "radio"
    }

    fn transmit(
        &mut self,
        tx: &Transmission,
        others: &[(RobotId, Cell)],
        grid: &Grid,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<Reception>,
    ) -> usize {
        // The range test in integers (the same answer as `UnitDisk`'s for
        // integer squared distances), listed once: this runs for every
        // broadcast, against every robot.
        let r2 = self.range * self.range;
        let limit = if r2 >= 0.0 {
            r2.min(u64::MAX as f64) as u64
        } else {
            0
        };
        let mut reach = std::mem::take(&mut self.reach);
        reach.clear();
        if r2 >= 0.0 {
            reach.extend(
                others
                    .iter()
                    .copied()
                    .filter(|&(_, c)| tx.at.dist2(c) <= limit),
            );
        }
        self.lost.clear();
        let lost = self.receive(tx, &reach, others.len() + 1, grid, rng, out);
        self.reach = reach;
        lost
    }

    fn last_lost(&self) -> &[RobotId] {
        &self.lost
    }
}

impl Radio {
    /// [`Channel::transmit`] for the robots in range, `reach`, of a team
    /// of `n`.
    fn receive(
        &mut self,
        tx: &Transmission,
        reach: &[(RobotId, Cell)],
        n: usize,
        grid: &Grid,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<Reception>,
    ) -> usize {
        use rand::RngExt;
        let in_range = || reach.iter().copied();
        if reach.is_empty() {
            return 0;
        }
        let reach = reach.len();
        let Some(wait) = self.bandwidth_delay(tx) else {
            self.lost.extend(in_range().map(|(to, _)| to));
            return reach;
        };
        let mut lost = 0;
        for (to, at) in in_range() {
            let mut p = 1.0;
            match self.line_of_sight {
                LineOfSight::Ignore => {}
                LineOfSight::Block => {
                    if !grid.line_of_sight(tx.at, at) {
                        p = 0.0;
                    }
                }
                LineOfSight::Attenuate(per_wall) => {
                    let mut walls = 0;
                    crate::geom::line_of_sight(tx.at, at, |c| {
                        walls += grid.is_obstacle(c) as i32;
                        false
                    });
                    p *= (1.0 - per_wall).powi(walls);
                }
            }
            match self.loss {
                Loss::None => {}
                Loss::Constant(q) => p *= 1.0 - q,
                Loss::Ramp(r0) => {
                    let d = (tx.at.dist2(at) as f64).sqrt();
                    if d > r0 && self.range > r0 {
                        p *= ((self.range - d) / (self.range - r0)).clamp(0.0, 1.0);
                    }
                }
                Loss::GilbertElliott {
                    good_to_bad,
                    bad_to_good,
                    loss_good,
                    loss_bad,
                } => {
                    let link = tx.from as usize * n + to as usize;
                    if self.bad.len() <= link {
                        self.bad.resize(link + 1, false);
                    }
                    let flip = chance(
                        rng,
                        if self.bad[link] {
                            bad_to_good
                        } else {
                            good_to_bad
                        },
                    );
                    if flip {
                        self.bad[link] = !self.bad[link];
                    }
                    p *= 1.0 - if self.bad[link] { loss_bad } else { loss_good };
                }
            }
            let delivered = chance(rng, p);
            let extra = if self.jitter > 0 {
                rng.random_range(0..=self.jitter)
            } else {
                0
            };
            if delivered && !self.deaf(to, at, tx.tick + self.latency + wait + extra) {
                out.push(Reception {
                    to,
                    delay: self.latency + wait + extra,
                });
            } else {
                lost += 1;
                self.lost.push(to);
            }
        }
        lost
    }
}
