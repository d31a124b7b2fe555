//! The discrete-event engine: virtual time, the event queue, the RNG
//! streams, and the only code that mutates the true world.
//!
//! Owns the run loop. It pops the next event, hands it to the body, the
//! channel or the pilot it is for, and schedules what comes back. It decides
//! nothing for a robot.
//!
//! ```text
//!   pilot ──Order──▶ body (world) ──Ack, Observation──▶ pilot
//!     │                                                  ▲
//!     └──Message──▶ channel ──Delivery (after latency)───┘ (other pilots)
//! ```
//!
//! Determinism: the queue is ordered by (tick, insertion number), so events
//! of one tick run first-in first-out (or, with [`Schedule::Sequential`],
//! robot by robot, each robot's first-in first-out; [`Schedule::Rounds`]
//! then calls the robots that asked once more, to speak, then to act;
//! [`Schedule::Turns`] also calls each at its own turn, to plan its step
//! and, once the step is over, to speak);
//! every random draw comes from a
//! `ChaCha8Rng` stream derived from the scenario seed (one per robot, one
//! for the channel: [`robot_stream`], [`channel_stream`]), so adding a robot
//! or a metric shifts no other robot's draws. A tick's run of receptions
//! may be handed to the pilots robot by robot (`by_receiver.rs`), their
//! answers applied in queue order: the same run.

mod actions;
mod by_receiver;
mod event;
mod finish;
mod probe;
mod queue;
mod radio;
mod views;
pub use views::{LastDecision, RadioCounters};

use crate::geom::Pose;
use crate::ids::{RobotId, Tick};
use crate::map::LocalMap;
use crate::metrics::{Coverage, EndReason, Outcome};
use crate::pilot::{Controller, Input, Outbox, Phase, PhaseRequest};
use crate::trace::{StableHasher, TraceEvent, TraceSink, hash_event};
use crate::world::World;
use crate::world::{Channel, Reception};
pub use actions::{Action, ActionError};
use event::Event;
pub use event::Schedule;
pub use probe::{Probe, Progress, ProgressFn, Snapshot};
use queue::EventQueue;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const STREAM_ROBOT: u64 = 1 << 32;
const STREAM_CHANNEL: u64 = 2 << 32;
const STREAM_FAULTS: u64 = 3 << 32;
const STREAM_NOISE: u64 = 4 << 32;
const STREAM_ODOMETRY: u64 = 5 << 32;
const STREAM_SENSOR: u64 = 6 << 32;

/// Robot `r`'s random stream for a run seeded with `seed`.
pub fn robot_stream(seed: u64, r: RobotId) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM_ROBOT | r as u64);
    rng
}

/// Robot `r`'s random stream in its `life`-th life (0: from the start of
/// the run; a revival starts another, so that it does not draw again what
/// its first life drew).
pub fn robot_stream_of_life(seed: u64, r: RobotId, life: u32) -> ChaCha8Rng {
    let mut rng = robot_stream(seed, r);
    if life > 0 {
        rng.set_stream(STREAM_ROBOT | r as u64 | (life as u64) << 40);
    }
    rng
}

/// The fault injector's random stream for a run seeded with `seed`.
pub fn fault_stream(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM_FAULTS);
    rng
}

/// Robot `r`'s sensor-noise stream (the world's, not the pilot's) for a
/// run seeded with `seed`.
pub fn noise_stream(seed: u64, r: RobotId) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM_NOISE | r as u64);
    rng
}

/// Robot `r`'s odometry-drift stream (the world's: slips and heading
/// errors) for a run seeded with `seed`.
pub fn odometry_stream(seed: u64, r: RobotId) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM_ODOMETRY | r as u64);
    rng
}

/// Robot `r`'s stream for its sensor ([`SenseContext`](crate::world::SenseContext))
/// in a run seeded with `seed`.
pub fn sensor_stream(seed: u64, r: RobotId) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM_SENSOR | r as u64);
    rng
}

/// The channel's random stream for a run seeded with `seed`.
pub fn channel_stream(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM_CHANNEL);
    rng
}

/// Labels copied into the outcome.
#[derive(Clone, Debug)]
pub struct RunLabels {
    /// The scenario's name.
    pub scenario: String,
    /// The strategy's name, as registered or given to `with_strategy`.
    pub strategy: String,
    /// The scenario's seed.
    pub seed: u64,
}

/// A run's end state, for reports and pictures.
pub struct Finished {
    /// What the run measured.
    pub outcome: Outcome,
    /// Each robot's final local map.
    pub maps: Vec<LocalMap>,
    /// Where the robots really stand at the end.
    pub poses: Vec<Pose>,
    /// Every cell each robot stood on, in order (its trajectory).
    pub paths: Vec<crate::trail::Trail>,
    /// Which cells the swarm saw, when first, and which were reachable
    /// (`None` for runs of external pilots, `essaim serve`).
    pub coverage: Option<Coverage>,
}

impl Finished {
    /// The join of every robot's map: what the swarm knows together.
    pub fn union_map(&self) -> LocalMap {
        let mut u = self.maps[0].clone();
        for m in &self.maps[1..] {
            u.merge(m);
        }
        u
    }
}

/// A run in progress: the world, one controller per robot, the channel.
pub(crate) struct Engine<'a> {
    world: World,
    pilots: Vec<Box<dyn Controller>>,
    channel: Box<dyn Channel>,
    channel_rng: ChaCha8Rng,
    queue: EventQueue<Event>,
    /// An event popped past the tick a stepped run was advanced to.
    held: Option<(Tick, Event)>,
    /// Crashes still in the queue: when nothing else is, and every robot
    /// has stopped, the run is over (a crash after the end changes nothing).
    crashes_pending: usize,
    now: Tick,
    max_ticks: Tick,
    coverage: Coverage,
    hasher: StableHasher,
    events: u64,
    sink: Option<Box<dyn TraceSink + 'a>>,
    probes: Vec<Box<dyn Probe + 'a>>,
    progress: Option<probe::ProgressHook<'a>>,
    next_sample: Vec<Tick>,
    last_sample: Vec<Option<Tick>>,
    settle_ticks: Tick,
    quiet_since: Option<Tick>,
    crashed: Vec<bool>,
    ack_loss: f64,
    fault_rng: ChaCha8Rng,
    paths: Vec<crate::trail::Trail>,
    labels: RunLabels,
    messages_sent: u64,
    messages_relayed: u64,
    relay_hops: u8,
    schedule: Schedule,
    /// The centralised baseline: broadcasts reach everyone at once.
    central: bool,
    /// Per robot, the (origin, sequence number) of every message it has
    /// heard or sent, when the relay is on.
    relay_seen: Vec<radio::Heard>,
    /// The tick's deltas numbered, for the receivers' joins.
    delta_groups: crate::map::DeltaGroups,
    messages_delivered: u64,
    bytes_sent: u64,
    messages_dropped: u64,
    last_activity: Vec<Tick>,
    /// Divergence summed over the ticks before the swarm knew the whole
    /// area, and how many ticks that was.
    divergence_area: f64,
    divergence_ticks: u64,
    outbox: Outbox,
    /// One broadcast's receivers queued as one event (radio.rs).
    batches: radio::Batches,
    /// Runs of receptions taken receiver by receiver (by_receiver.rs),
    /// when the run allows it.
    runs: by_receiver::Runs,
    /// Asked for ([`with_by_receiver`](Self::with_by_receiver)), and
    /// allowed by the run and its pilots now.
    by_receiver: (bool, bool),
    scratch_rx: Vec<Reception>,
    scratch_others: Vec<(RobotId, crate::geom::Cell)>,
    /// Under [`Schedule::Turns`]: the robot whose turn it is, while its
    /// body has not used the tick its turn gives it.
    turn_credit: Option<usize>,
    /// The largest distance between a body's believed and true cell seen
    /// at any step of the run.
    pose_error_max: u32,
    /// Set from outside (another thread) to end the run at the next tick.
    stop: Option<&'a std::sync::atomic::AtomicBool>,
    /// Actions taken between steps, for tick `actions_at` (actions.rs).
    actions: Vec<Action>,
    actions_at: Tick,
    /// Robots in a blackout begun by an action: they hear nothing.
    deaf: Vec<bool>,
    /// Makes robot r's controller again, with the map it had (a revival).
    revive: Option<MakePilot<'a>>,
    /// Counters of the controllers a revival replaced, per robot.
    carried: Vec<crate::pilot::PilotCounters>,
    /// Each robot's last decision note (views.rs).
    last_decision: Vec<Option<LastDecision>>,
}

/// Makes robot `r`'s controller around the map it is given.
pub(crate) type MakePilot<'a> = Box<dyn FnMut(usize, LocalMap) -> Box<dyn Controller> + 'a>;

/// A single tick may hold at most this many events per robot: beyond, the
/// controllers are looping without time passing and the run is stalled.
const MAX_EVENTS_PER_TICK_PER_ROBOT: u64 = 100_000;

impl<'a> Engine<'a> {
    /// An engine over `world` with `pilots[r]` driving robot `r`.
    pub(crate) fn new(
        world: World,
        pilots: Vec<Box<dyn Controller>>,
        channel: Box<dyn Channel>,
        seed: u64,
        max_ticks: Tick,
        labels: RunLabels,
    ) -> Self {
        assert_eq!(
            world.robot_count(),
            pilots.len(),
            "one controller per robot"
        );
        let starts: Vec<_> = (0..world.robot_count())
            .map(|r| world.pose(r).cell)
            .collect();
        let (reachable, total) = world.grid().reachable_from(&starts);
        let coverage = Coverage::new(world.grid().dims(), reachable, total, pilots.len());
        let n = pilots.len();
        let world_cells: Vec<_> = (0..n).map(|r| world.pose(r).cell).collect();
        Engine {
            world,
            pilots,
            channel,
            channel_rng: channel_stream(seed),
            queue: EventQueue::default(),
            held: None,
            crashes_pending: 0,
            now: 0,
            max_ticks,
            coverage,
            hasher: StableHasher::default(),
            events: 0,
            sink: None,
            probes: Vec::new(),
            progress: None,
            next_sample: Vec::new(),
            last_sample: Vec::new(),
            settle_ticks: 0,
            quiet_since: None,
            crashed: vec![false; n],
            ack_loss: 0.0,
            fault_rng: fault_stream(seed),
            paths: (0..n)
                .map(|r| crate::trail::Trail::new(world_cells[r]))
                .collect(),
            labels,
            messages_sent: 0,
            messages_relayed: 0,
            relay_hops: 0,
            schedule: Schedule::Simultaneous,
            central: false,
            relay_seen: Vec::new(),
            delta_groups: Default::default(),
            messages_delivered: 0,
            bytes_sent: 0,
            messages_dropped: 0,
            last_activity: vec![0; n],
            divergence_area: 0.0,
            divergence_ticks: 0,
            outbox: Outbox::default(),
            batches: radio::Batches::default(),
            runs: Default::default(),
            by_receiver: (true, false),
            scratch_rx: Vec::new(),
            scratch_others: Vec::new(),
            turn_credit: None,
            pose_error_max: 0,
            stop: None,
            actions: Vec::new(),
            actions_at: 0,
            deaf: vec![false; n],
            revive: None,
            carried: vec![Default::default(); n],
            last_decision: vec![None; n],
        }
    }

    /// Records that every robot knew these cells (flat indices) before the
    /// run: they count as explored from tick 0.
    pub(crate) fn with_prior(mut self, cells: &[usize]) -> Self {
        for &i in cells {
            self.coverage.prior(i);
        }
        self
    }

    /// Every body acknowledgement is lost with probability `p`.
    pub(crate) fn with_ack_loss(mut self, p: f64) -> Self {
        self.ack_loss = p;
        self
    }

    /// Robot `r` crashes at tick `at`.
    pub(crate) fn with_crash(mut self, r: usize, at: Tick) -> Self {
        self.queue.push(at, Event::Crash(r));
        self.crashes_pending += 1;
        self
    }

    /// Every robot has stopped and no body is still carrying out an order.
    fn quiet(&self) -> bool {
        self.all_done() && (0..self.world.robot_count()).all(|r| !self.world.is_busy(r))
    }

    fn all_done(&self) -> bool {
        self.pilots
            .iter()
            .enumerate()
            .all(|(r, p)| self.crashed[r] || p.is_done())
    }

    /// Keeps the radio running `ticks` after every robot has stopped, then
    /// ends the run (0: run until nothing is scheduled).
    pub(crate) fn with_settle(mut self, ticks: Tick) -> Self {
        self.settle_ticks = ticks;
        self
    }

    /// Multi-hop relay: each robot broadcasts again, once, every message
    /// it hears for the first time, up to `hops` times along a path (0:
    /// off). Copies are recognised by (origin, sequence number).
    pub(crate) fn with_relay(mut self, hops: u8) -> Self {
        self.relay_hops = hops;
        self.relay_seen = (0..self.pilots.len())
            .map(|_| radio::Heard::default())
            .collect();
        self
    }

    /// How the events of one tick are ordered (default: simultaneous).
    pub(crate) fn with_schedule(mut self, schedule: Schedule) -> Self {
        self.schedule = schedule;
        self
    }

    /// Whether a tick's runs of receptions may be handed over robot by
    /// robot where the pilots allow it (by_receiver.rs; default on).
    pub(crate) fn with_by_receiver(mut self, on: bool) -> Self {
        self.by_receiver.0 = on;
        self
    }

    /// The centralised baseline (study 3): every broadcast reaches every
    /// other robot, whatever the distance, lossless, before any other
    /// event of the tick, so that each robot decides on the union of what
    /// the swarm knows. The radio model is not used.
    pub(crate) fn with_central(mut self, on: bool) -> Self {
        self.central = on;
        self
    }

    /// Adds a probe that samples the run every `probe.every()` ticks.
    pub(crate) fn with_probe(mut self, probe: Box<dyn Probe + 'a>) -> Self {
        self.probes.push(probe);
        self.next_sample.push(0);
        self.last_sample.push(None);
        self
    }

    /// Ends the run, [`EndReason::Stopped`], at the first tick that begins
    /// after `flag` is set (read once a tick, so a run that is not stopped
    /// is the same run).
    pub(crate) fn with_stop(mut self, flag: &'a std::sync::atomic::AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// How a revived robot's controller is made ([`Action::Revive`]).
    pub(crate) fn with_revive(mut self, make: MakePilot<'a>) -> Self {
        self.revive = Some(make);
        self
    }

    /// Sends every trace event to `sink` as well as into the hash.
    pub(crate) fn with_trace(mut self, sink: Box<dyn TraceSink + 'a>) -> Self {
        self.sink = Some(sink);
        self
    }

    fn schedule(&mut self, delay: Tick, event: Event) {
        self.queue.push(self.now.saturating_add(delay), event);
    }

    fn trace(&mut self, e: TraceEvent) {
        hash_event(&mut self.hasher, &e);
        self.events += 1;
        if let Some(s) = &mut self.sink {
            s.record(&e);
        }
    }

    /// Runs to the end and reports.
    pub(crate) fn run(mut self) -> Finished {
        self.begin();
        let reason = self.advance(None).expect("a run without a last tick ends");
        self.end(reason)
    }

    /// Queues every robot's start: the run's first events.
    pub(crate) fn begin(&mut self) {
        for r in 0..self.pilots.len() {
            self.schedule(0, Event::Start(r));
        }
        self.batches.cap = MAX_EVENTS_PER_TICK_PER_ROBOT * self.pilots.len().max(1) as u64;
        self.by_receiver.1 = self.by_receiver_allowed();
    }

    /// Runs every event up to tick `until` (to the end when `None`):
    /// `Some(reason)` once the run is over, `None` when the next event is
    /// later. That event is held back, not queued again, so a run advanced
    /// in steps takes its events in the order one [`run`](Self::run) does.
    pub(crate) fn advance(&mut self, until: Option<Tick>) -> Option<EndReason> {
        self.queue_actions();
        let reason = loop {
            // Actions come first of their tick, before an event the last
            // step held back (which is of a later tick, or of that tick).
            let next = match self.held.take() {
                Some(e) if self.queue.has_urgent() => {
                    self.held = Some(e);
                    self.queue.pop()
                }
                Some(e) => Some(e),
                None => match self.schedule {
                    Schedule::Simultaneous => self.queue.pop(),
                    Schedule::Sequential | Schedule::Rounds | Schedule::Turns => {
                        self.queue.pop_lowest(Event::turn)
                    }
                },
            };
            if let (Some((tick, _)), Some(t)) = (&next, until)
                && *tick > t
            {
                self.held = next;
                return None;
            }
            let Some((tick, event)) = next else {
                break if self.all_done() {
                    EndReason::Complete
                } else {
                    EndReason::Stalled
                };
            };
            if let Event::Crash(_) = event {
                self.crashes_pending -= 1;
                if tick > self.now && self.queue.len() == self.crashes_pending && self.quiet() {
                    // Only crashes were left, after everyone had stopped:
                    // the run ended here, as it would have without them.
                    break EndReason::Complete;
                }
            }
            if tick > self.max_ticks && self.quiet() {
                // Everyone had stopped before the limit; what is left (a
                // far timer, a crash after the end) would have happened
                // after the run: it changes neither the outcome nor the
                // trace.
                break EndReason::Complete;
            }
            if tick > self.max_ticks {
                self.accumulate_divergence(self.max_ticks + 1);
                self.sample_until(self.max_ticks);
                self.now = self.max_ticks;
                break EndReason::MaxTicks;
            }
            if tick > self.now
                && self
                    .stop
                    .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
            {
                self.accumulate_divergence(self.now + 1);
                break EndReason::Stopped;
            }
            // Time moves on: the state at every sampled tick before this
            // event is the state now.
            if tick > self.now {
                self.accumulate_divergence(tick);
                if self.settle_ticks > 0 {
                    let quiet = self.quiet();
                    if !quiet {
                        self.quiet_since = None;
                    } else if self.quiet_since.is_none() {
                        self.quiet_since = Some(self.now);
                    }
                    if let Some(t0) = self.quiet_since
                        && tick > t0 + self.settle_ticks
                    {
                        let end = (t0 + self.settle_ticks).max(self.now);
                        self.sample_until(end);
                        self.now = end;
                        break EndReason::Complete;
                    }
                }
                self.sample_until(tick - 1);
                self.report_progress();
            }
            if tick != self.now {
                self.batches.events_this_tick = 0;
            }
            self.batches.events_this_tick += 1;
            if self.batches.events_this_tick > self.batches.cap {
                break EndReason::Stalled;
            }
            self.now = tick;
            self.dispatch(event);
            if self.batches.over_cap {
                // A batch of deliveries ran past the cap at one of them.
                break EndReason::Stalled;
            }
        };
        Some(reason)
    }

    /// Closes a run that [`advance`](Self::advance) ended with `reason`
    /// and reports.
    pub(crate) fn end(mut self, reason: EndReason) -> Finished {
        // "Complete" only when the union knows every reachable cell; what
        // the robots did not learn gets its own reason.
        let reason = match reason {
            EndReason::Complete if self.coverage.explored_fraction() < 1.0 => {
                if self.crashed.iter().all(|&c| c) {
                    EndReason::AllCrashed
                } else {
                    EndReason::Unreachable
                }
            }
            r => r,
        };
        let end = self.now;
        self.sample_until(end);
        self.final_sample(end);
        self.trace(TraceEvent::End { tick: end, reason });
        self.finish(reason)
    }

    /// Mean over robots of the fraction of the swarm's known cells that the
    /// robot does not know. Crashed robots' maps are frozen; divergence is
    /// over the others.
    fn divergence(&self) -> f64 {
        let union = self.coverage.known_total().max(1) as f64;
        let (mut sum, mut n) = (0.0, 0usize);
        for (r, p) in self.pilots.iter().enumerate() {
            if !self.crashed[r] {
                sum += 1.0 - (p.map().known_count() as f64 / union).min(1.0);
                n += 1;
            }
        }
        sum / n.max(1) as f64
    }

    /// Adds the divergence of ticks `now..until` to the running mean, while
    /// the swarm does not know the whole area yet.
    fn accumulate_divergence(&mut self, until: Tick) {
        if self.coverage.makespan.is_none() && until > self.now {
            let ticks = until - self.now;
            self.divergence_area += self.divergence() * ticks as f64;
            self.divergence_ticks += ticks;
        }
    }

    fn dispatch(&mut self, event: Event) {
        if self.by_receiver.1 && matches!(event, Event::Deliveries(..) | Event::Timer(..)) {
            self.world.set_tick(self.now);
            return self.deliver_run(event);
        }
        self.dispatch_one(event);
    }

    /// Runs one event.
    fn dispatch_one(&mut self, event: Event) {
        let now = self.now;
        self.world.set_tick(now);
        if let Event::Deliveries(batch, msg, hops_left) = event {
            self.deliver_batch(batch, &msg, hops_left);
            return;
        }
        if let Event::Act(a) = event {
            self.act(a);
            return;
        }
        let robot = match &event {
            Event::Start(r)
            | Event::Wake(r)
            | Event::Observe(r, ..)
            | Event::Ack(r, _)
            | Event::Deliver(r, _, _)
            | Event::Timer(r, _)
            | Event::RoundEnd(r, _) => *r,
            Event::Crash(r) => *r,
            Event::Deliveries(..) | Event::Act(_) => unreachable!("handled above"),
        };
        // A turn lasts while the robot's own events of it run.
        match event {
            Event::RoundEnd(r, Phase::TurnPlan) => self.turn_credit = Some(r),
            Event::RoundEnd(_, Phase::RoundSpeak | Phase::RoundAct) => self.turn_credit = None,
            _ if self.turn_credit != Some(robot) => self.turn_credit = None,
            _ => {}
        }
        if self.crashed[robot] {
            return; // a crashed robot neither moves, hears nor answers
        }
        match event {
            Event::Crash(r) => {
                self.crashed[r] = true;
                self.world.crash(r);
                self.trace(TraceEvent::Note {
                    tick: now,
                    robot: r as RobotId,
                    note: crate::pilot::Note::Crashed,
                });
            }
            Event::Start(r) => self.deliver_to_pilot(r, Input::Start),
            Event::Wake(r) => {
                let out = self.world.wake(r);
                let err = self.world.pose_error(r);
                self.pose_error_max = self.pose_error_max.max(err);
                let here = self.world.pose(r).cell;
                if self.paths[r].last() != here {
                    self.paths[r].push_at(here, now);
                }
                self.body_output(r, out);
            }
            Event::Observe(r, mut obs, believed) => {
                let dims = self.world.grid().dims();
                let mut fresh = 0u32;
                for &(c, _) in &obs.cells {
                    fresh += self.coverage.observe(r, dims.index(c), now) as u32;
                }
                if let Some(b) = believed {
                    crate::world::to_believed_frame(&mut obs, b, dims);
                }
                self.trace(TraceEvent::Observe {
                    tick: now,
                    robot: r as RobotId,
                    cells: obs.cells.len() as u32,
                    new_to_swarm: fresh,
                });
                self.deliver_to_pilot(r, Input::Observation(&obs));
                self.world.recycle(obs);
            }
            Event::Ack(r, ack) => {
                if self.ack_loss > 0.0 {
                    use rand::RngExt;
                    let u: f64 = self.fault_rng.random();
                    if u < self.ack_loss {
                        self.trace(TraceEvent::AckLost {
                            tick: now,
                            robot: r as RobotId,
                        });
                        return;
                    }
                }
                self.last_activity[r] = now;
                self.trace(TraceEvent::Ack {
                    tick: now,
                    robot: r as RobotId,
                    ack: ack.clone(),
                });
                self.deliver_to_pilot(r, Input::Ack(&ack));
            }
            Event::Deliver(r, msg, hops_left) => self.deliver(r, &msg, hops_left),
            Event::Deliveries(..) | Event::Act(_) => {}
            Event::Timer(r, token) => self.deliver_to_pilot(r, Input::Timer(token)),
            Event::RoundEnd(r, phase) => self.deliver_to_pilot(r, Input::Phase(phase)),
        }
    }

    /// Queues what a body produced: the observation first, so that a pilot
    /// has updated its map when it reads the acknowledgement.
    fn body_output(&mut self, r: usize, mut out: crate::world::BodyOutput) {
        if let Some(obs) = out.observation.take() {
            let believed = self
                .world
                .has_odometry_drift()
                .then(|| self.world.believed_pose(r));
            self.schedule(0, Event::Observe(r, obs, believed));
        }
        for ack in out.acks.drain(..) {
            self.schedule(0, Event::Ack(r, ack));
        }
        self.world.recycle_acks(std::mem::take(&mut out.acks));
        if let Some(d) = out.wake_in {
            // Turn by turn, a robot's body has one tick in its turn: the
            // first action of one tick ordered then is over within the turn
            // (the robots after it see where it went), the next ones end in
            // its later turns.
            let d = if d > 0 && self.turn_credit.take_if(|&mut c| c == r).is_some() {
                d - 1
            } else {
                d
            };
            self.schedule(d, Event::Wake(r));
        }
    }

    fn deliver_to_pilot(&mut self, r: usize, input: Input<'_>) {
        let mut out = std::mem::take(&mut self.outbox);
        out.clear();
        self.pilots[r].handle(self.now, input, &mut out);
        self.apply(r, &mut out);
        self.outbox = out;
    }

    fn apply(&mut self, r: usize, out: &mut Outbox) {
        let now = self.now;
        for note in out.notes.drain(..) {
            if let crate::pilot::Note::Decision { target, cost, .. } = &note {
                self.last_decision[r] = Some(LastDecision {
                    tick: now,
                    target: *target,
                    cost: *cost,
                });
            }
            self.trace(TraceEvent::Note {
                tick: now,
                robot: r as RobotId,
                note,
            });
        }
        for order in out.orders.drain(..) {
            self.trace(TraceEvent::Order {
                tick: now,
                robot: r as RobotId,
                order: order.clone(),
            });
            let body = self.world.order(r, order);
            self.body_output(r, body);
        }
        for msg in out.broadcasts.drain(..) {
            self.broadcast(r, msg);
        }
        for (delay, token) in out.timers.drain(..) {
            self.schedule(delay, Event::Timer(r, token));
        }
        // In this order whatever the pilot's: the queue's order of a
        // tick's events is part of the run.
        if out.phases.take(PhaseRequest::RoundEnd) {
            self.schedule(0, Event::RoundEnd(r, Phase::RoundSpeak));
            self.schedule(0, Event::RoundEnd(r, Phase::RoundAct));
        }
        if out.phases.take(PhaseRequest::NextTurn) {
            self.schedule(1, Event::RoundEnd(r, Phase::TurnPlan));
        }
        if out.phases.take(PhaseRequest::TurnSpeak) {
            self.schedule(0, Event::RoundEnd(r, Phase::TurnSpeak));
        }
    }
}
