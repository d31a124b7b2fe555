//! The explorer's decision loop: when it runs its strategy (start, arrival,
//! news, re-decision while moving), what the strategy sees, and the plan it
//! turns the choice into. It may not name the world or the engine.

use super::{
    Explorer, Note, Outbox, Pending, Redecide, TIMER_REDECIDE, TIMER_STRATEGY, Tick, planning,
    planning_mut, token,
};
use crate::body::{Leg, Observation, Order};
use crate::cost::condense;
use crate::geom::Cell;
use crate::map::CellState;
use crate::net::Message;
use crate::strategy::{DecisionContext, Strategy, Targets};

impl Explorer {
    /// The controller is idle (no order pending): do the next thing.
    pub(super) fn act(&mut self, now: Tick, cause: &'static str, out: &mut Outbox) {
        if self.pending.is_some() || self.stopping || self.pose.is_none() {
            return;
        }
        if self.phase.turn_open || (self.cfg.turns && self.after_yield && !self.legs.is_empty()) {
            // In its turn, the body has turned: now the step. (A step out
            // of another robot's way is taken when asked, not planned.)
            self.issue_next(out);
            return;
        }
        if self.cfg.round_decisions && !self.phase.in_round_end {
            // Once every robot has moved and sensed this tick (the first
            // reason given is the one noted).
            if self.phase.round_cause.is_none() {
                self.phase.round_cause = Some(cause);
            }
            self.ask_round_end(out);
            return;
        }
        if let Some(req) = self.yield_request.take()
            && self.try_yield(now, req, out)
        {
            return;
        }
        if self.waiting {
            return;
        }
        if self.cfg.max_move.is_some()
            && !self.legs.is_empty()
            && self.target.is_some_and(|t| !self.still_a_target(t))
        {
            // Short orders: look before each one. News heard between two
            // steps may have taken the target away.
            self.legs.clear();
            self.decide(now, "target gone", out);
        } else if self.legs.is_empty() {
            let keep = std::mem::take(&mut self.stood_behind_robots)
                && self.target.is_some_and(|t| self.still_a_target(t));
            if !keep {
                self.decide(now, cause, out);
            }
        }
        if self.cfg.turns {
            // The step is planned and ordered in this robot's turn.
            if (self.target.is_some() || !self.legs.is_empty()) && !self.phase.turn_requested {
                self.phase.turn_requested = true;
                out.phases.ask(super::PhaseRequest::NextTurn);
            }
            return;
        }
        self.issue_next(out);
    }

    /// Under `schedule: turns`, its turn: a path to the target on what it
    /// knows now (the robots before it this round included), and the
    /// first step of it. No path: it stands still this round (as the peer
    /// multiagent-exploration's agents do), and chooses again at the end.
    pub(super) fn plan_turn(&mut self, now: Tick, out: &mut Outbox) {
        if self.pending.is_some() || self.stopping {
            return;
        }
        let Some(pose) = self.pose else { return };
        // No target: heading back to the others (isolation), on the legs
        // planned for that.
        let t = self.target.unwrap_or(pose.cell);
        if t != pose.cell {
            if self.cfg.robots_as_obstacles {
                self.avoid_peers(now, pose.cell);
            }
            self.legs.clear();
            if let Some(path) = self
                .costs
                .path(planning(&self.cspace, &self.map), pose.cell, t)
            {
                self.legs.extend(condense(&path).unwrap_or_default());
            }
        }
        if self.legs.is_empty() {
            // Only robots in the way (as the peer's agents, it keeps its
            // target and waits for them to move on), or no way at all (it
            // chooses again at the end of the round).
            if t != pose.cell && !self.costs.avoided().is_empty() {
                let avoid = self.costs.avoided().to_vec();
                self.costs.set_avoid(Vec::new());
                self.stood_behind_robots = self
                    .costs
                    .path(planning(&self.cspace, &self.map), pose.cell, t)
                    .is_some();
                self.costs.set_avoid(avoid);
            }
            if self.phase.round_cause.is_none() {
                self.phase.round_cause = Some("stood still");
            }
            self.ask_round_end(out);
            return;
        }
        self.phase.turn_open = true;
        self.issue_next(out);
    }

    /// Under `schedule: rounds`: be called back once every robot has had
    /// its turn this tick.
    pub(super) fn ask_round_end(&mut self, out: &mut Outbox) {
        if !self.phase.round_requested {
            self.phase.round_requested = true;
            out.phases.ask(super::PhaseRequest::RoundEnd);
        }
    }

    /// With `robots_as_obstacles`: the cells to plan around are the
    /// peers' last heard cells, those heard recently enough, and the cell
    /// a robot blocked us at while that lasts.
    fn avoid_peers(&mut self, now: Tick, here: Cell) {
        let fresh = self.cfg.peer_fresh_ticks;
        let mut avoid: Vec<Cell> = self
            .peers
            .iter()
            .filter(|p| now.saturating_sub(p.heard_at) <= fresh && p.cell != here)
            .map(|p| p.cell)
            .collect();
        if now < self.avoid_until {
            avoid.extend_from_slice(&self.blocked_avoid);
        }
        self.costs.set_avoid(avoid);
    }

    /// Runs the strategy and plans a path to its choice. A change back to
    /// the target given up at the previous change, within
    /// [`super::OSCILLATION_WINDOW`] ticks, counts as an oscillation (study 6.2:
    /// a robot torn between two frontiers).
    pub(super) fn decide(&mut self, now: Tick, cause: &str, out: &mut Outbox) {
        self.decide_unless_kept(now, cause, None, out);
    }

    /// [`decide`](Self::decide), except that if the target comes out as
    /// `route_to`, no path is planned: the caller keeps the route it has
    /// (re-deciding every step, the plan was thrown away unless the target
    /// changed).
    fn decide_unless_kept(
        &mut self,
        now: Tick,
        cause: &str,
        route_to: Option<Cell>,
        out: &mut Outbox,
    ) {
        let Some(pose) = self.pose else { return };
        if self.cfg.robots_as_obstacles {
            self.avoid_peers(now, pose.cell);
        } else if now >= self.avoid_until && !self.costs.avoided().is_empty() {
            self.costs.set_avoid(Vec::new());
        }
        self.refresh_candidates(pose.cell);
        self.legs.clear();
        if self.rejoin_plan(now, pose.cell, out) {
            // Heading back: no target, so that the strategies of the others
            // do not count this robot on a frontier.
            self.target = None;
            self.done = false;
            self.maybe_broadcast(now, out);
            return;
        }
        let decision = self.with_strategy(now, pose.cell, |strategy, ctx| strategy.decide(ctx));
        self.schedule_strategy_wakeup(now, out);
        self.counters.decisions += 1;
        let new_target = decision.map(|d| d.target);
        if new_target != self.target {
            self.counters.target_changes += 1;
            if let (Some(n), Some((back, left))) = (new_target, self.left_target)
                && n == back
                && now - left <= super::OSCILLATION_WINDOW
            {
                self.counters.oscillations += 1;
            }
            if let Some(old) = self.target {
                self.left_target = Some((old, now));
            }
        }
        out.notes.push(Note::Decision {
            target: new_target,
            cost: decision.map(|d| d.cost),
            candidates: self.candidates,
            cause: cause.to_string(),
        });
        self.target = new_target;
        self.legs.clear();
        match new_target {
            None => {
                if self.costs.avoided().is_empty() {
                    self.done = true;
                } else if self.cfg.robots_as_obstacles && now >= self.avoid_until {
                    // Behind robots that will move on: look again soon,
                    // give nothing up (a robot that stopped for good goes
                    // quiet, and is no longer planned around once its
                    // news is stale). Done if no frontier is reachable
                    // even through the robots.
                    self.costs.set_avoid(Vec::new());
                    let map = planning(&self.cspace, &self.map);
                    let behind_robots = self
                        .costs
                        .nearest(map, pose.cell, |c| map.is_frontier(c))
                        .is_some();
                    if !behind_robots {
                        self.done = true;
                    } else {
                        let d = self.blocked_delay();
                        self.wait(d, out);
                    }
                } else if self.stuck_rounds >= self.cfg.blocked_retries.max(1) {
                    // Every frontier left lies behind robots that did not
                    // make way, round after round (e.g. robots parked in a
                    // dead end): give those frontiers up so the run ends.
                    self.stuck_rounds = 0;
                    self.list_candidates(pose.cell);
                    self.abandoned.extend_from_slice(&self.frontiers);
                    self.abandoned.sort();
                    self.abandoned.dedup();
                    self.done = true;
                } else {
                    // Frontiers may lie behind a robot we are avoiding: look
                    // again once the avoidance has lapsed.
                    self.stuck_rounds += 1;
                    let w = self.avoid_until.saturating_sub(now).max(1);
                    self.wait(w, out);
                }
            }
            Some(t) if t == pose.cell => {
                // Standing on a frontier the sensor did not clear (a bump
                // sensor): probe an unknown neighbour by stepping into it.
                // A neighbour where a robot was just found standing is
                // tried last: the other unknown sides may be free.
                let plan = planning(&self.cspace, &self.map);
                let dims = plan.dims();
                let unknown = |n: Cell| plan.get(n) == CellState::Unknown;
                let avoided = self.costs.avoided();
                if let Some((h, _)) = dims
                    .neighbours4(t)
                    .find(|&(_, n)| unknown(n) && !avoided.contains(&n))
                    .or_else(|| dims.neighbours4(t).find(|&(_, n)| unknown(n)))
                {
                    self.legs.push_back(Leg {
                        heading: h,
                        cells: 1,
                    });
                }
                self.done = false;
            }
            Some(t) if route_to == Some(t) => self.done = false,
            Some(t) => {
                if let Some(path) = self
                    .costs
                    .path(planning(&self.cspace, &self.map), pose.cell, t)
                {
                    self.legs.extend(condense(&path).unwrap_or_default());
                }
                self.done = false;
            }
        }
        self.ensure_redecide_timer(out);
        self.ensure_isolation_timer(now, out);
        self.maybe_broadcast(now, out);
    }

    /// Calls the strategy with this robot's view: the only place a
    /// [`DecisionContext`] is built, so every strategy call sees the same
    /// things.
    pub(super) fn with_strategy<R>(
        &mut self,
        now: Tick,
        here: Cell,
        f: impl FnOnce(&mut dyn Strategy, &mut DecisionContext<'_>) -> R,
    ) -> R {
        let mut ctx = DecisionContext {
            me: self.id,
            tick: now,
            position: here,
            map: planning(&self.cspace, &self.map),
            frontiers: if self.frontiers_elided {
                &[]
            } else {
                &self.frontiers
            },
            all_frontiers: self.every_frontier_a_candidate(),
            peers: &self.peers,
            costs: &mut self.costs,
            rng: &mut self.rng,
            current_target: self.target,
            sensor_radius: self.cfg.sensor_radius,
            outbox: &mut self.strategy_out,
        };
        f(self.strategy.as_mut(), &mut ctx)
    }

    /// The candidate targets strategies see: frontier cells (minus those
    /// given up), or one cell per segment, the one nearest this robot, or
    /// the unknown cells next to the frontier.
    pub(super) fn refresh_candidates(&mut self, here: Cell) {
        if self.every_frontier_a_candidate() && !self.strategy.reads_frontier_list() {
            // Every frontier cell, for a strategy that only tests cells
            // against the map's frontier bits: the list can wait.
            self.candidates = planning(&self.cspace, &self.map).frontier_count();
            self.frontiers_elided = true;
            return;
        }
        self.list_candidates(here);
    }

    /// Targets are frontier cells and none was given up.
    fn every_frontier_a_candidate(&self) -> bool {
        self.cfg.targets == Targets::Cells && self.abandoned.is_empty()
    }

    /// [`refresh_candidates`](Self::refresh_candidates), the list always
    /// brought up to date.
    pub(super) fn list_candidates(&mut self, here: Cell) {
        self.frontiers_elided = false;
        self.refresh_list(here);
        self.candidates = self.frontiers.len();
    }

    fn refresh_list(&mut self, here: Cell) {
        match self.cfg.targets {
            Targets::Cells => {
                // Kept up to date from the cells whose frontier state
                // changed (LocalMap::update_frontier_list) rather than listed
                // again at every decision: a robot re-deciding every other
                // tick among thousands of frontier cells spent most of a run
                // listing them.
                let abandoned = &self.abandoned;
                if abandoned.len() != self.listed_abandoned {
                    self.frontiers
                        .retain(|f| abandoned.binary_search(f).is_err());
                    self.listed_abandoned = abandoned.len();
                }
                planning_mut(&mut self.cspace, &mut self.map).update_frontier_list(
                    &mut self.frontiers,
                    &mut self.scratch_cells,
                    |c| abandoned.binary_search(&c).is_err(),
                );
            }
            Targets::Segments => {
                self.frontiers.clear();
                let plan = planning(&self.cspace, &self.map);
                let segments = plan.frontier_segments();
                let field = self.costs.field(plan, here);
                for seg in segments {
                    let best = seg.cells.iter().min_by_key(|c| (field.cost(**c), c.y, c.x));
                    self.frontiers.extend(best);
                }
                self.frontiers.sort_by_key(|c| (c.y, c.x));
                if !self.abandoned.is_empty() {
                    let abandoned = &self.abandoned;
                    self.frontiers
                        .retain(|f| abandoned.binary_search(f).is_err());
                }
            }
            Targets::Unknown => {
                // Every unknown cell next to a known free one is next to a
                // frontier cell: list the frontier's unknown neighbours.
                planning(&self.cspace, &self.map).frontier_cells_into(&mut self.scratch_cells);
                self.frontiers.clear();
                let map = planning(&self.cspace, &self.map);
                let dims = map.dims();
                for &f in &self.scratch_cells {
                    self.frontiers.extend(
                        dims.neighbours4(f)
                            .map(|(_, n)| n)
                            .filter(|&n| map.get(n) == CellState::Unknown),
                    );
                }
                self.frontiers.sort_by_key(|c| (c.y, c.x));
                self.frontiers.dedup();
                if !self.abandoned.is_empty() {
                    let abandoned = &self.abandoned;
                    self.frontiers
                        .retain(|f| abandoned.binary_search(f).is_err());
                }
            }
        }
    }

    /// Is `t` still a target worth heading for: a frontier cell, or with
    /// `targets: unknown` a cell nobody has seen yet.
    pub(super) fn still_a_target(&self, t: Cell) -> bool {
        match self.cfg.targets {
            Targets::Unknown => planning(&self.cspace, &self.map).get(t) == CellState::Unknown,
            Targets::Cells | Targets::Segments => planning(&self.cspace, &self.map).is_frontier(t),
        }
    }

    /// Asks for a timer at the strategy's next wakeup, if it is earlier
    /// than the one already asked for.
    pub(super) fn schedule_strategy_wakeup(&mut self, now: Tick, out: &mut Outbox) {
        if let Some(t) = self.strategy.next_wakeup()
            && self.strategy_timer.is_none_or(|p| t < p || p <= now)
        {
            let t = t.max(now + 1);
            self.strategy_timer = Some(t);
            out.timers.push((t - now, token(TIMER_STRATEGY, t)));
        }
    }

    /// Hands the strategy messages of a broadcast to the strategy.
    pub(super) fn strategy_messages(&mut self, now: Tick, msg: &Message, out: &mut Outbox) -> bool {
        let Some(pose) = self.pose else { return false };
        if msg.strategy.is_empty() {
            return false;
        }
        self.refresh_candidates(pose.cell);
        let mut changed = false;
        for sm in &msg.strategy {
            changed |= self.with_strategy(now, pose.cell, |strategy, ctx| {
                strategy.on_message(ctx, msg.from, sm)
            });
        }
        self.schedule_strategy_wakeup(now, out);
        self.maybe_broadcast(now, out);
        changed
    }

    pub(super) fn ensure_redecide_timer(&mut self, out: &mut Outbox) {
        if let Redecide::Every(k) = self.cfg.redecide
            && !self.redecide_timer
            && !self.done
        {
            self.redecide_timer = true;
            out.timers.push((k.max(1), token(TIMER_REDECIDE, 0)));
        }
    }

    /// During a move: would the strategy now pick another target? If so,
    /// stop the body; the decision is taken again once it has stopped.
    pub(super) fn reconsider_while_moving(
        &mut self,
        now: Tick,
        every_step: bool,
        out: &mut Outbox,
    ) {
        if self.pending != Some(Pending::Move) || self.stopping || self.rejoining.is_some() {
            return;
        }
        let gone = self.target.is_some_and(|t| !self.still_a_target(t));
        let change = if gone {
            true
        } else if every_step {
            let before = self.target;
            let legs = std::mem::take(&mut self.legs);
            self.decide_unless_kept(now, "reconsider", before, out);
            let changed = self.target != before;
            if !changed {
                self.legs = legs;
            }
            changed
        } else {
            false
        };
        if change {
            self.send(Order::Stop, out);
        }
    }

    pub(super) fn on_observation(&mut self, now: Tick, obs: &Observation, out: &mut Outbox) {
        if let Some(p) = &mut self.pose {
            p.cell = obs.pose.cell;
        }
        let mut learnt = false;
        for &(c, s) in &obs.cells {
            learnt |= self.map.observe(c, s);
        }
        self.sync_cspace();
        self.maybe_broadcast(now, out);
        if learnt || self.cfg.redecide == Redecide::EveryStep {
            let every = self.cfg.redecide == Redecide::EveryStep;
            if self.cfg.redecide != Redecide::OnArrival {
                self.reconsider_while_moving(now, every, out);
            }
        }
    }
}
