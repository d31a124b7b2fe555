//! Distributed auctions over the radio (study 6.6).
//!
//! ```text
//!  discoverer                         other robots in range
//!  ── Announce(id, target) ─────────▶  bid = own path cost to target
//!  ◀──────────────── Bid(id, cost) ──
//!  (deadline) winner = cheapest bid, own cost included, ties to the lower id
//!  ── Award(id, winner, target) ────▶  the winner keeps the best target it won
//! ```
//!
//! Nothing waits for a message: a robot that has won nothing (yet) goes to
//! its nearest frontier that is not awarded to another robot, and awards
//! expire, so lost announcements, bids or awards never block anyone.

use super::{Decision, DecisionContext, Strategy};
use crate::cost::{Cost, UNREACHABLE};
use crate::geom::Cell;
use crate::net::{RobotId, StrategyMessage};

const ANNOUNCE: u8 = 1;
const BID: u8 = 2;
const AWARD: u8 = 3;

#[derive(Clone, Debug)]
struct Running {
    id: u32,
    target: Cell,
    deadline: u64,
    bids: Vec<(Cost, RobotId)>,
}

#[derive(Clone, Copy, Debug)]
struct Award {
    target: Cell,
    winner: RobotId,
    at: u64,
}

/// The auction strategy. Each robot auctions the frontier segments it sees
/// that nobody has auctioned yet (target: the segment's cell nearest the
/// auctioneer), bids its path cost on every announcement it hears, and
/// goes to the cheapest still-open target it won.
#[derive(Clone, Debug)]
pub struct Auction {
    /// Ticks an auctioneer waits for bids (default 3: a round trip at the
    /// default latency of 1, plus one tick of slack).
    pub bid_window: u64,
    /// Ticks after which an award no longer binds (default 200).
    pub award_ttl: u64,
    next_id: u32,
    running: Vec<Running>,
    /// Targets announced by anyone, with the tick heard.
    announced: Vec<(Cell, u64)>,
    awards: Vec<Award>,
    /// The tick the lists were last rid of what expired: nothing more
    /// expires within a tick, and every strategy message heard asks.
    expired_at: Option<u64>,
}

impl Default for Auction {
    fn default() -> Self {
        Auction {
            bid_window: 3,
            award_ttl: 200,
            next_id: 0,
            running: Vec::new(),
            announced: Vec::new(),
            awards: Vec::new(),
            expired_at: None,
        }
    }
}

fn cell_index(ctx: &DecisionContext<'_>, c: Cell) -> u32 {
    ctx.map.dims().index(c) as u32
}

fn index_cell(ctx: &DecisionContext<'_>, i: u32) -> Option<Cell> {
    let d = ctx.map.dims();
    ((i as usize) < d.len()).then(|| d.cell(i as usize))
}

impl Auction {
    fn expire(&mut self, now: u64) {
        // What is added at `now` expires later: a second pass in one tick
        // would remove nothing (64 robots hear thousands of bids a tick,
        // and a pass over every list for each was two thirds of a run).
        if self.expired_at == Some(now) {
            return;
        }
        self.expired_at = Some(now);
        let ttl = self.award_ttl;
        self.awards.retain(|a| now < a.at + ttl);
        self.announced.retain(|&(_, t)| now < t + ttl);
    }

    /// The cells announced, sorted: one lookup a segment cell, where a scan
    /// of every announcement for each was most of a 64-robot decision.
    fn announced_cells(&self) -> Vec<Cell> {
        let mut cells: Vec<Cell> = self.announced.iter().map(|&(a, _)| a).collect();
        cells.sort_unstable();
        cells.dedup();
        cells
    }

    /// Closes the auctions whose deadline has passed.
    fn close_auctions(&mut self, ctx: &mut DecisionContext<'_>) {
        let now = ctx.tick;
        let mut k = 0;
        while k < self.running.len() {
            if self.running[k].deadline > now {
                k += 1;
                continue;
            }
            let a = self.running.remove(k);
            let own = ctx.costs.cost(ctx.map, ctx.position, a.target);
            let mut bids = a.bids;
            if own != UNREACHABLE {
                bids.push((own, ctx.me));
            }
            if let Some(&(_, winner)) = bids.iter().min() {
                self.awards.push(Award {
                    target: a.target,
                    winner,
                    at: now,
                });
                ctx.outbox.push(StrategyMessage {
                    kind: AWARD,
                    values: vec![a.id, winner, cell_index(ctx, a.target)],
                });
            }
        }
    }

    /// Announces the segments nobody has auctioned.
    fn announce_new(&mut self, ctx: &mut DecisionContext<'_>) {
        let segments = ctx.map.frontier_segments();
        let mut announced = self.announced_cells();
        let is_announced = |a: &[Cell], c: &Cell| a.binary_search(c).is_ok();
        for seg in segments {
            let field = ctx.costs.field(ctx.map, ctx.position);
            let Some(&target) = seg
                .cells
                .iter()
                .filter(|&&c| field.cost(c) != UNREACHABLE)
                .min_by_key(|c| (field.cost(**c), c.y, c.x))
            else {
                continue;
            };
            if is_announced(&announced, &target)
                || seg.cells.iter().any(|c| is_announced(&announced, c))
            {
                continue;
            }
            let id = self.next_id;
            self.next_id += 1;
            self.announced.push((target, ctx.tick));
            if let Err(k) = announced.binary_search(&target) {
                announced.insert(k, target);
            }
            self.running.push(Running {
                id,
                target,
                deadline: ctx.tick + self.bid_window,
                bids: Vec::new(),
            });
            ctx.outbox.push(StrategyMessage {
                kind: ANNOUNCE,
                values: vec![id, cell_index(ctx, target)],
            });
        }
    }
}

impl Strategy for Auction {
    fn name(&self) -> &str {
        "auction"
    }

    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        self.expire(ctx.tick);
        self.close_auctions(ctx);
        self.announce_new(ctx);
        let is_frontier = |c: Cell| {
            ctx.frontiers
                .binary_search_by_key(&(c.y, c.x), |f| (f.y, f.x))
                .is_ok()
        };
        let field = ctx.costs.field(ctx.map, ctx.position);
        // The best target this robot won that is still a frontier.
        let won = self
            .awards
            .iter()
            .filter(|a| a.winner == ctx.me && is_frontier(a.target))
            .map(|a| Decision {
                target: a.target,
                cost: field.cost(a.target),
            })
            .filter(|d| d.cost != UNREACHABLE)
            .min_by_key(|d| (d.cost, d.target.y, d.target.x));
        if won.is_some() {
            return won;
        }
        // Otherwise the nearest frontier not awarded to someone else (near a
        // target awarded to another robot counts as awarded): the cells
        // within a step of others' targets, sorted, one lookup a frontier.
        let mut near_awards: Vec<Cell> = Vec::new();
        for a in self.awards.iter().filter(|a| a.winner != ctx.me) {
            let t = a.target;
            near_awards.push(t);
            near_awards.push(Cell::new(t.x + 1, t.y));
            near_awards.push(Cell::new(t.x, t.y + 1));
            if t.x > 0 {
                near_awards.push(Cell::new(t.x - 1, t.y));
            }
            if t.y > 0 {
                near_awards.push(Cell::new(t.x, t.y - 1));
            }
        }
        near_awards.sort_unstable();
        near_awards.dedup();
        let taken = |c: Cell| near_awards.binary_search(&c).is_ok();
        let free = ctx
            .frontiers
            .iter()
            .filter(|&&f| !taken(f))
            .map(|&f| Decision {
                target: f,
                cost: field.cost(f),
            })
            .filter(|d| d.cost != UNREACHABLE)
            .min_by_key(|d| d.cost);
        free.or_else(|| {
            ctx.frontiers
                .iter()
                .map(|&f| Decision {
                    target: f,
                    cost: field.cost(f),
                })
                .filter(|d| d.cost != UNREACHABLE)
                .min_by_key(|d| d.cost)
        })
    }

    fn on_message(
        &mut self,
        ctx: &mut DecisionContext<'_>,
        from: RobotId,
        msg: &StrategyMessage,
    ) -> bool {
        self.expire(ctx.tick);
        match (msg.kind, msg.values.as_slice()) {
            (ANNOUNCE, &[id, target]) => {
                let Some(t) = index_cell(ctx, target) else {
                    return false;
                };
                self.announced.push((t, ctx.tick));
                let cost = ctx.costs.cost(ctx.map, ctx.position, t);
                if cost != UNREACHABLE {
                    ctx.outbox.push(StrategyMessage {
                        kind: BID,
                        values: vec![from, id, cost],
                    });
                }
                false
            }
            (BID, &[auctioneer, id, cost]) if auctioneer == ctx.me => {
                if let Some(a) = self.running.iter_mut().find(|a| a.id == id) {
                    a.bids.push((cost, from));
                }
                false
            }
            (AWARD, &[_, winner, target]) => {
                let Some(t) = index_cell(ctx, target) else {
                    return false;
                };
                self.awards.push(Award {
                    target: t,
                    winner,
                    at: ctx.tick,
                });
                // Winning changes this robot's plan; losing a target it was
                // heading for does too.
                winner == ctx.me || ctx.current_target.is_some_and(|c| c.manhattan(t) <= 1)
            }
            _ => false,
        }
    }

    fn next_wakeup(&self) -> Option<u64> {
        self.running.iter().map(|a| a.deadline).min()
    }
}
