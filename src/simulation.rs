//! One run of a scenario: [`Simulation`] builds the world, the pilots and
//! the radio a scenario describes, with any strategy, protocol, channel or
//! sensor of the caller's in place of the scenario's, and hands them to the
//! engine.
//!
//! Owns the assembly of a run and its step loop; never decides anything
//! itself. Between steps it hands out read-only views of the run (a
//! robot's map, a body's pose, the swarm's coverage); nothing it shows
//! reaches a robot.

use crate::cost;
use crate::engine::Finished;
use crate::engine::{self, Engine, RunLabels};
use crate::ids::{RobotId, Tick};
use crate::map::{self, LocalMap};
use crate::net;
use crate::pilot::{Controller, Explorer};
use crate::scenario::{self, Scenario};
use crate::strategy::{self, Strategy};
use crate::trace::TraceSink;
use crate::world::{Sensor, World};

// Shared, not boxed: the engine keeps a copy to make a revived robot's
// controller again.
type Factory = std::rc::Rc<dyn Fn(RobotId) -> Box<dyn Strategy>>;
type ProtocolFactory = std::rc::Rc<dyn Fn(RobotId, u32) -> Box<dyn net::Protocol>>;

/// One run of a scenario, configured before it starts.
///
/// ```
/// # use essaim::{Scenario, Simulation};
/// # let scenario = Scenario::from_ron(r#"Scenario(map: Inline(["....", "...."]), robots: At([(0, 0)]))"#, "doc", ".".as_ref()).unwrap();
/// let mut trace = Vec::new();
/// let run = Simulation::new(&scenario)?.with_trace(&mut trace).run();
/// assert_eq!(trace.len() as u64, run.outcome.events);
/// # Ok::<(), essaim::strategy::UnknownStrategy>(())
/// ```
pub struct Simulation<'a> {
    /// Borrowed ([`new`](Self::new)) or owned ([`owning`](Self::owning)).
    scenario: std::borrow::Cow<'a, Scenario>,
    strategy_name: String,
    factory: Factory,
    sink: Option<Box<dyn TraceSink + 'a>>,
    probes: Vec<Box<dyn engine::Probe + 'a>>,
    protocol: Option<ProtocolFactory>,
    channel: Option<Box<dyn crate::world::Channel>>,
    sensor: Option<Box<dyn Sensor>>,
    stop: Option<&'a std::sync::atomic::AtomicBool>,
    progress: Option<(Tick, engine::ProgressFn<'a>)>,
    /// The run, once stepped: built at the first step.
    stepped: Option<Stepped<'a>>,
    /// Robots driven from outside, one move at a time, instead of by a
    /// strategy ([`with_commands`](Self::with_commands)).
    commands: Option<crate::pilot::Commands>,
    /// Receptions may be handed over robot by robot (the default).
    by_receiver: bool,
}

/// A run being stepped: the engine, the last tick run through, and how it
/// ended if it has.
struct Stepped<'a> {
    engine: Engine<'a>,
    at: Option<Tick>,
    ended: Option<crate::metrics::EndReason>,
}

impl<'a> Simulation<'a> {
    /// A run of `scenario` with the strategy it names.
    pub fn new(scenario: &'a Scenario) -> Result<Self, strategy::UnknownStrategy> {
        Simulation::of(std::borrow::Cow::Borrowed(scenario))
    }

    fn of(scenario: std::borrow::Cow<'a, Scenario>) -> Result<Self, strategy::UnknownStrategy> {
        let f = strategy::by_name(&scenario.strategy)?;
        Ok(Simulation {
            strategy_name: scenario.strategy.clone(),
            scenario,
            factory: std::rc::Rc::new(move |_| f()),
            sink: None,
            probes: Vec::new(),
            protocol: None,
            channel: None,
            sensor: None,
            stop: None,
            progress: None,
            by_receiver: true,
            stepped: None,
            commands: None,
        })
    }

    /// A run that owns its scenario, for a caller that cannot keep the
    /// scenario alive beside the run (a binding to another language). The
    /// builders that borrow (`with_trace` of a borrowed sink, `with_stop`,
    /// probes) need `'a` data; owned ones work as with [`new`](Self::new).
    pub fn owning(scenario: Scenario) -> Result<Simulation<'static>, strategy::UnknownStrategy> {
        Simulation::of(std::borrow::Cow::Owned(scenario))
    }

    /// The scenario this run is of.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Every robot is driven from outside, one move at a time
    /// ([`Commanded`](crate::pilot::Commanded)): it keeps and shares its
    /// own map as a strategy's robot does, and carries out the moves
    /// `commands` gives it between steps. The run's strategy is then
    /// named `commanded`; the run goes on until `max_ticks` or until the
    /// driver stops stepping it.
    ///
    /// ```
    /// use essaim::geom::Heading;
    /// use essaim::pilot::{Commands, Move};
    /// # use essaim::{Scenario, Simulation};
    /// let scenario = Scenario::from_file("scenarios/corridor.ron").unwrap();
    /// let commands = Commands::new(scenario.starts.len());
    /// let mut sim = Simulation::new(&scenario)?.with_commands(&commands);
    /// sim.step(); // tick 0: the bodies start
    /// commands.give(3, Move::Go(Heading::E)); // the rightmost robot
    /// commands.give(0, Move::Go(Heading::E)); // robot 1 stands in its way
    /// while !commands.all_over() {
    ///     sim.step();
    /// }
    /// assert_eq!((commands.moved(3), commands.moved(0)), (1, 0));
    /// assert_eq!(sim.pose(3).unwrap().cell, essaim::geom::Cell::new(12, 1));
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn with_commands(mut self, commands: &crate::pilot::Commands) -> Self {
        self.commands = Some(commands.clone());
        self.strategy_name = "commanded".into();
        self
    }

    /// Uses a strategy of your own: `make` builds one for each robot.
    pub fn with_strategy(
        mut self,
        name: impl Into<String>,
        make: impl Fn(RobotId) -> Box<dyn Strategy> + 'static,
    ) -> Self {
        self.strategy_name = name.into();
        self.factory = std::rc::Rc::new(make);
        self
    }

    /// Uses a dissemination protocol of your own instead of the scenario's
    /// `comm.protocol`: `make(robot, team_size)` builds one for each robot.
    /// A protocol with a [`heartbeat`](net::Protocol::heartbeat) never falls
    /// silent: give the scenario a `comm.settle_ticks` so that runs end.
    ///
    /// ```
    /// # use essaim::{Scenario, Simulation};
    /// # let scenario = Scenario::from_ron(r#"Scenario(map: Inline(["....", "...."]), robots: At([(0, 0), (3, 1)]))"#, "doc", ".".as_ref()).unwrap();
    /// use essaim::net::{DeltaBroadcast, Protocol};
    /// // Robots that forward nothing they heard: only their own cells.
    /// let run = Simulation::new(&scenario)?
    ///     .with_protocol(|_, _| Box::new(DeltaBroadcast::own_only()) as Box<dyn Protocol>)
    ///     .run();
    /// assert!(run.outcome.completed);
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn with_protocol(
        mut self,
        make: impl Fn(RobotId, u32) -> Box<dyn net::Protocol> + 'static,
    ) -> Self {
        self.protocol = Some(std::rc::Rc::new(make));
        self
    }

    /// Uses a channel model of your own instead of the scenario's `comm`
    /// radio (the relay, `comm.relay_hops`, still applies on top).
    pub fn with_channel(mut self, channel: Box<dyn crate::world::Channel>) -> Self {
        self.channel = Some(channel);
        self
    }

    /// Uses a sensor of your own instead of the scenario's `sensor`.
    pub fn with_sensor(mut self, sensor: Box<dyn Sensor>) -> Self {
        self.sensor = Some(sensor);
        self
    }

    /// Sends every event of the run to `sink` (a `Vec<TraceEvent>`, or a
    /// [`trace::JsonLines`](crate::trace::JsonLines) writer).
    pub fn with_trace(mut self, sink: impl TraceSink + 'a) -> Self {
        self.sink = Some(Box::new(sink));
        self
    }

    /// Samples the run with `probe` (e.g. a [`report::TimeSeries`](crate::report::TimeSeries) or a
    /// [`picture::Animation`](crate::picture::Animation)).
    pub fn with_probe(mut self, probe: impl engine::Probe + 'a) -> Self {
        self.probes.push(Box::new(probe));
        self
    }

    /// Lets another thread stop the run: once `flag` is set, the run ends
    /// at the next tick with [`EndReason::Stopped`](crate::metrics::EndReason)
    /// and everything measured until then.
    ///
    /// ```
    /// # use essaim::{Scenario, Simulation};
    /// # let scenario = Scenario::from_ron(r#"Scenario(map: Inline(["....", "...."]), robots: At([(0, 0)]))"#, "doc", ".".as_ref()).unwrap();
    /// use std::sync::atomic::AtomicBool;
    /// let stop = AtomicBool::new(true);
    /// let run = Simulation::new(&scenario)?.with_stop(&stop).run();
    /// assert_eq!(run.outcome.reason.to_string(), "stopped");
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn with_stop(mut self, flag: &'a std::sync::atomic::AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Calls `report` every `every` ticks with how far the run has come
    /// (tick, explored fraction, events), for a progress line on long runs.
    /// It is cheap (no copy of the robots' state) and changes nothing in
    /// the run.
    ///
    /// ```
    /// # use essaim::{Scenario, Simulation};
    /// # let scenario = Scenario::from_ron(r#"Scenario(map: Inline(["........", "........"]), robots: At([(0, 0)]))"#, "doc", ".".as_ref()).unwrap();
    /// let mut last = 0.0;
    /// let run = Simulation::new(&scenario)?
    ///     .with_progress(2, |p| last = p.explored)
    ///     .run();
    /// assert!(last > 0.0 && run.outcome.completed);
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn with_progress(
        mut self,
        every: Tick,
        report: impl FnMut(&engine::Progress) + 'a,
    ) -> Self {
        self.progress = Some((every, Box::new(report)));
        self
    }

    /// Hands every reception to its robot in the order the radio queued
    /// them, message by message. By default the engine hands a tick's run
    /// of receptions over robot by robot where its controllers allow it
    /// ([`Controller::answers_alone`](crate::pilot::Controller::answers_alone)),
    /// and applies their answers in queue order: the same run, with less
    /// walking between robots' state on large swarms. This switch exists
    /// to check that claim (the run's trace hash is the same either way).
    ///
    /// ```
    /// # use essaim::{Scenario, Simulation};
    /// let scenario = Scenario::from_file("scenarios/rooms.ron").unwrap();
    /// let grouped = Simulation::new(&scenario)?.run().outcome;
    /// let queued = Simulation::new(&scenario)?.with_receptions_in_queue_order().run().outcome;
    /// assert_eq!(grouped.trace_hash, queued.trace_hash);
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn with_receptions_in_queue_order(mut self) -> Self {
        self.by_receiver = false;
        self
    }

    /// Runs to the end (from where the steps left it, if it was stepped).
    pub fn run(mut self) -> Finished {
        match self.stepped.take() {
            None => self.build().run(),
            Some(mut st) => {
                let reason = match st.ended {
                    Some(r) => r,
                    None => st
                        .engine
                        .advance(None)
                        .expect("a run without a last tick ends"),
                };
                st.engine.end(reason)
            }
        }
    }

    /// Runs one tick: every event of the tick after the last one run
    /// (tick 0 at the first call). Builders (`with_*`) given after the
    /// first step have no effect. A run stepped to its end, or stepped and
    /// then [`run`](Self::run), is the same run as `run()` alone: the same
    /// events in the same order, the same trace and outcome.
    ///
    /// ```
    /// # use essaim::{Scenario, Simulation};
    /// # let scenario = Scenario::from_ron(r#"Scenario(map: Inline(["........", "........"]), robots: At([(0, 0)]))"#, "doc", ".".as_ref()).unwrap();
    /// let mut sim = Simulation::new(&scenario)?;
    /// while !sim.is_done() {
    ///     sim.step();
    ///     let seen = sim.explored_fraction();
    ///     assert!((0.0..=1.0).contains(&seen));
    /// }
    /// let stepped = sim.run().outcome;
    /// assert_eq!(stepped, Simulation::new(&scenario)?.run().outcome);
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn step(&mut self) {
        let next = self.tick().map_or(0, |t| t + 1);
        self.run_until(next);
    }

    /// Runs every event up to and including tick `tick` (nothing if the
    /// run is already there or over).
    pub fn run_until(&mut self, tick: Tick) {
        let st = self.stepped();
        if st.ended.is_some() || st.at.is_some_and(|t| t >= tick) {
            return;
        }
        st.ended = st.engine.advance(Some(tick));
        st.at = Some(tick);
    }

    /// Acts on the run between two steps: crash or revive a robot, start
    /// or end its blackout, close or open a cell of the true world (see
    /// [`Action`](engine::Action)). The action takes effect first of the
    /// next tick (tick 0 before the first step), before anything else
    /// happens then, and is traced there; actions taken between the same
    /// two steps take effect in the order taken. The same script of
    /// actions gives the same run. Refused, with the run unchanged, when it
    /// does not fit the run as it stands (a robot crashed twice, a cell
    /// closed under a robot) or once the run is over.
    ///
    /// ```
    /// use essaim::engine::Action;
    /// use essaim::geom::Cell;
    /// # use essaim::{Scenario, Simulation};
    /// let scenario = Scenario::from_file("scenarios/rooms.ron").unwrap();
    /// let mut sim = Simulation::new(&scenario)?;
    /// sim.run_until(100);
    /// sim.act(Action::Close(Cell::new(16, 5))).unwrap(); // the door east of the first room
    /// sim.act(Action::Crash(3)).unwrap();
    /// assert!(sim.act(Action::Crash(3)).is_err()); // crashed already
    /// let run = sim.run();
    /// assert_eq!(run.outcome.robots, 4);
    /// # Ok::<(), essaim::strategy::UnknownStrategy>(())
    /// ```
    pub fn act(&mut self, action: engine::Action) -> Result<(), engine::ActionError> {
        let st = self.stepped();
        if st.ended.is_some() {
            return Err(engine::ActionError::NotRunning("the run is over"));
        }
        let next = st.at.map_or(0, |t| t + 1);
        st.engine.take_action(action, next)
    }

    /// Whether the run is over (it ended at or before the last tick run).
    pub fn is_done(&self) -> bool {
        self.stepped.as_ref().is_some_and(|s| s.ended.is_some())
    }

    /// The last tick run through by [`step`](Self::step) or
    /// [`run_until`](Self::run_until); `None` before the first.
    pub fn tick(&self) -> Option<Tick> {
        self.stepped.as_ref().and_then(|s| s.at)
    }

    /// Robot `r`'s own map as it stands between steps (`None` for no such
    /// robot, or before the first step).
    pub fn robot_map(&self, r: usize) -> Option<&LocalMap> {
        self.stepped.as_ref()?.engine.robot_map(r)
    }

    /// Where robot `r`'s body really stands between steps.
    pub fn pose(&self, r: usize) -> Option<crate::geom::Pose> {
        self.stepped.as_ref()?.engine.pose(r)
    }

    /// Robot `r`'s latest strategy call between steps (`None` before its
    /// first, or for no such robot).
    pub fn last_decision(&self, r: usize) -> Option<engine::LastDecision> {
        self.stepped.as_ref()?.engine.last_decision(r)
    }

    /// Whether robot `r` has crashed (a scenario fault or
    /// [`Action::Crash`](engine::Action::Crash)) and not been revived.
    pub fn has_crashed(&self, r: usize) -> bool {
        self.stepped
            .as_ref()
            .is_some_and(|s| s.engine.has_crashed(r))
    }

    /// Cells (free or obstacle) some robot knows (0 before the first
    /// step): what a reward for exploring counts.
    pub fn known_cells(&self) -> u64 {
        self.stepped.as_ref().map_or(0, |s| s.engine.known_cells())
    }

    /// The radio's counts so far (all 0 before the first step).
    pub fn radio(&self) -> engine::RadioCounters {
        self.stepped
            .as_ref()
            .map_or_else(Default::default, |s| s.engine.radio_counters())
    }

    /// The fraction of the reachable free cells the swarm knows together
    /// (0 before the first step).
    pub fn explored_fraction(&self) -> f64 {
        self.stepped
            .as_ref()
            .map_or(0.0, |s| s.engine.explored_fraction())
    }

    fn stepped(&mut self) -> &mut Stepped<'a> {
        if self.stepped.is_none() {
            let mut engine = self.build();
            engine.begin();
            self.stepped = Some(Stepped {
                engine,
                at: None,
                ended: None,
            });
        }
        self.stepped.as_mut().expect("built above")
    }

    /// The engine of this run, with everything the builders gave it.
    fn build(&mut self) -> Engine<'a> {
        let s: &Scenario = &self.scenario;
        let sensor: Box<dyn Sensor> = match (self.sensor.take(), s.sensor.model) {
            (Some(custom), _) => custom,
            (None, _) => s.sensor.build(),
        };
        let mut world = World::with_movement(s.grid.clone(), &s.starts, sensor, s.body, s.movement);
        world.set_robots_block(s.traffic.robots_block);
        if !s.sensor.noise.is_off() {
            let streams = (0..s.starts.len())
                .map(|r| engine::noise_stream(s.seed, r as RobotId))
                .collect();
            world.set_sensor_noise(s.sensor.noise, streams);
        }
        world.set_sensor_streams(
            (0..s.starts.len())
                .map(|r| engine::sensor_stream(s.seed, r as RobotId))
                .collect(),
        );
        if s.body.slip > 0.0 || s.body.heading_error > 0.0 {
            let streams = (0..s.starts.len())
                .map(|r| engine::odometry_stream(s.seed, r as RobotId))
                .collect();
            world.set_odometry_drift(streams);
        }
        let costs = cost::CostModel {
            movement: s.movement,
            unknown_step: s.planner.unknown_cost,
            ties: s.planner.path_ties,
            ..s.costs
        };
        let cfg = s.pilot_config();
        let prior = s.prior_cells();
        let team = s.starts.len() as u32;
        // One pool of field buffers for the whole swarm: the engine runs
        // one robot at a time, so a decision's fields can be lent and taken
        // back instead of kept per robot.
        let pool = cost::FieldPool::new();
        let (factory, protocols) = (self.factory.clone(), self.protocol.clone());
        let (seed, built_in) = (s.seed, s.comm.protocol);
        // Robot r's controller around `map`; its `life`-th (a revival
        // draws from a stream of its own).
        let commands = self.commands.clone();
        let make = move |r: usize, map: LocalMap, life: u32| -> Box<dyn Controller> {
            let r = r as RobotId;
            let protocol = match &protocols {
                Some(make) => make(r, team),
                None => built_in.build(r, team),
            };
            if let Some(c) = &commands {
                let period = cfg.broadcast_period;
                return Box::new(crate::pilot::Commanded::new(
                    r,
                    map,
                    protocol,
                    period,
                    c.clone(),
                ));
            }
            Box::new(
                Explorer::new(
                    r,
                    map,
                    factory(r),
                    protocol,
                    costs,
                    engine::robot_stream_of_life(seed, r, life),
                    cfg,
                )
                .with_field_pool(pool.clone()),
            )
        };
        let pilots: Vec<Box<dyn Controller>> = (0..s.starts.len())
            .map(|r| {
                let map = with_mapping(
                    LocalMap::with_prior(
                        s.grid.dims(),
                        prior.iter().map(|&i| {
                            let c = s.grid.dims().cell(i);
                            let st = if s.grid.is_obstacle(c) {
                                map::CellState::Obstacle
                            } else {
                                map::CellState::Free
                            };
                            (c, st)
                        }),
                    ),
                    s.mapping,
                );
                make(r, map, 0)
            })
            .collect();
        let mut lives = vec![0u32; pilots.len()];
        let revive: engine::MakePilot<'a> = Box::new(move |r, map| {
            lives[r] += 1;
            make(r, map, lives[r])
        });
        let channel: Box<dyn crate::world::Channel> = match self.channel.take() {
            Some(c) => c,
            None => Box::new(s.comm.radio()),
        };
        let labels = RunLabels {
            scenario: s.name.clone(),
            strategy: self.strategy_name.clone(),
            seed: s.seed,
        };
        let mut engine = Engine::new(world, pilots, channel, s.seed, s.max_ticks, labels)
            .with_prior(&prior)
            .with_settle(s.comm.settle_ticks)
            .with_relay(s.comm.relay_hops)
            .with_schedule(s.schedule)
            .with_central(s.comm.model == scenario::CommModel::Central)
            .with_by_receiver(self.by_receiver)
            .with_revive(revive);
        for f in &s.faults {
            match *f {
                scenario::Fault::Crash { robot, at } => engine = engine.with_crash(robot, at),
                scenario::Fault::AckLoss(p) => engine = engine.with_ack_loss(p),
            }
        }
        if let Some(sink) = self.sink.take() {
            engine = engine.with_trace(sink);
        }
        for p in std::mem::take(&mut self.probes) {
            engine = engine.with_probe(p);
        }
        if let Some(flag) = self.stop {
            engine = engine.with_stop(flag);
        }
        if let Some((every, report)) = self.progress.take() {
            engine = engine.with_progress(every, report);
        }
        engine
    }
}

/// A robot's map under the scenario's mapping.
fn with_mapping(m: LocalMap, mapping: map::Mapping) -> LocalMap {
    match mapping.occupancy() {
        Some(o) => m.with_occupancy(o),
        None => m,
    }
}
