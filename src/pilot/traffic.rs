//! Traffic between robots: blocked by a robot (say so, wait, retry, plan
//! around it, give up a target out of reach), and making way for a robot
//! that is blocked by this one. It may not read where robots really are.

use super::peers::chebyshev;
use super::{Explorer, Note, Outbox, Tick, planning};
use crate::body::Leg;
use crate::geom::Cell;
use crate::ids::RobotId;
use crate::map::CellState;
use crate::strategy::PeerBelief;
use rand::RngExt;

/// A robot in the cell ahead stopped our move: which cell, how many times.
#[derive(Clone, Copy, Debug)]
pub(super) struct Blocked {
    pub(super) cell: Cell,
    pub(super) retries: u32,
}

/// A peer said that this robot stands in its way.
#[derive(Clone, Copy, Debug)]
pub(super) struct YieldRequest {
    pub(super) from: RobotId,
    pub(super) at: Cell,
    pub(super) target: Option<Cell>,
}

impl Explorer {
    pub(super) fn blocked_delay(&mut self) -> Tick {
        let w = self.cfg.blocked_wait;
        w + self.rng.random_range(0..=w)
    }

    pub(super) fn on_blocked_by_robot(&mut self, now: Tick, out: &mut Outbox) {
        let Some(pose) = self.pose else { return };
        self.legs.clear();
        let Some(ahead) = pose.cell.step(pose.heading, self.map.dims()) else {
            return;
        };
        let retries = match self.blocked {
            Some(b) if b.cell == ahead => b.retries + 1,
            _ => 1,
        };
        self.blocked = Some(Blocked {
            cell: ahead,
            retries,
        });
        self.blocked_flag = Some(ahead);
        self.maybe_broadcast(now, out);
        if retries > self.cfg.blocked_retries {
            self.blocked = None;
            self.stuck_rounds += 1;
            if self.stuck_rounds >= self.cfg.blocked_retries.max(1)
                && let Some(t) = self.target
            {
                // Planned around robots round after round without moving a
                // cell: this target is out of reach for now, give it up.
                self.stuck_rounds = 0;
                if let Err(k) = self.abandoned.binary_search(&t) {
                    self.abandoned.insert(k, t);
                }
            }
            self.blocked_avoid = vec![ahead];
            self.costs.set_avoid(vec![ahead]);
            self.avoid_until = now + self.cfg.avoid_ticks;
            self.act(now, "blocked: plan around", out);
        } else {
            let d = self.blocked_delay();
            self.wait(d, out);
        }
    }

    /// Steps aside for a robot that found this one in its way. Returns true
    /// if an order was sent.
    pub(super) fn try_yield(&mut self, now: Tick, req: YieldRequest, out: &mut Outbox) -> bool {
        let Some(pose) = self.pose else { return false };
        let h = self.cfg.body.half();
        let near = if h == 0 {
            req.at.manhattan(pose.cell) == 1
        } else {
            chebyshev(req.at, pose.cell) <= 2 * h + 1
        };
        if !near {
            return false; // it has moved on, or so have we
        }
        if let Some(b) = self.blocked
            && b.cell == req.at
            && self.id < req.from
        {
            return false; // head-on: the smaller id keeps the way
        }
        let on_their_path: Vec<Cell> = match req.target {
            Some(t) => self
                .costs
                .path(planning(&self.cspace, &self.map), req.at, t)
                .unwrap_or_default(),
            None => Vec::new(),
        };
        let dims = self.map.dims();
        let fresh = |p: &PeerBelief| now.saturating_sub(p.heard_at) <= self.cfg.peer_fresh_ticks;
        // A wide body is in the way of every path cell within its reach of
        // the other's body.
        let in_way = |n: Cell| {
            if h == 0 {
                on_their_path.contains(&n)
            } else {
                on_their_path.iter().any(|&c| chebyshev(c, n) <= 2 * h)
            }
        };
        let on_peer = |p: &PeerBelief, n: Cell| {
            if h == 0 {
                p.cell == n
            } else {
                p.id != req.from && chebyshev(p.cell, n) <= 2 * h
            }
        };
        let best = dims
            .neighbours4(pose.cell)
            .filter(|&(_, n)| {
                n != req.at && planning(&self.cspace, &self.map).get(n) == CellState::Free
            })
            .filter(|&(_, n)| !self.peers.iter().any(|p| on_peer(p, n) && fresh(p)))
            .min_by_key(|&(h, n)| (in_way(n), std::cmp::Reverse(n.dist2(req.at)), h));
        let Some((h, to)) = best else { return false };
        self.counters.yields += 1;
        out.notes.push(Note::Yield {
            for_robot: req.from,
            to,
        });
        self.legs.clear();
        self.legs.push_back(Leg {
            heading: h,
            cells: 1,
        });
        self.waiting = false;
        self.wait_epoch += 1; // forget any wait in progress
        self.after_yield = true;
        self.issue_next(out);
        true
    }
}
