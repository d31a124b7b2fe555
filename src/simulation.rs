//! One run of a scenario: [`Simulation`] builds the world, the pilots and
//! the radio a scenario describes, with any strategy, protocol, channel or
//! sensor of the caller's in place of the scenario's, and hands them to the
//! engine.
//!
//! Owns the assembly of a run; never decides anything itself and never
//! reads a run's state while it goes (probes and traces do that).

use crate::cost;
use crate::engine::Finished;
use crate::engine::{self, Engine, RunLabels, robot_stream};
use crate::ids::{RobotId, Tick};
use crate::map::{self, LocalMap};
use crate::net;
use crate::pilot::{Controller, Explorer};
use crate::scenario::{self, Scenario};
use crate::strategy::{self, Strategy};
use crate::trace::TraceSink;
use crate::world::{Sensor, World};

type Factory = Box<dyn Fn(RobotId) -> Box<dyn Strategy>>;
type ProtocolFactory = Box<dyn Fn(RobotId, u32) -> Box<dyn net::Protocol>>;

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
    scenario: &'a Scenario,
    strategy_name: String,
    factory: Factory,
    sink: Option<Box<dyn TraceSink + 'a>>,
    probes: Vec<Box<dyn engine::Probe + 'a>>,
    protocol: Option<ProtocolFactory>,
    channel: Option<Box<dyn crate::world::Channel>>,
    sensor: Option<Box<dyn Sensor>>,
    stop: Option<&'a std::sync::atomic::AtomicBool>,
    progress: Option<(Tick, engine::ProgressFn<'a>)>,
}

impl<'a> Simulation<'a> {
    /// A run of `scenario` with the strategy it names.
    pub fn new(scenario: &'a Scenario) -> Result<Self, strategy::UnknownStrategy> {
        let f = strategy::by_name(&scenario.strategy)?;
        Ok(Simulation {
            scenario,
            strategy_name: scenario.strategy.clone(),
            factory: Box::new(move |_| f()),
            sink: None,
            probes: Vec::new(),
            protocol: None,
            channel: None,
            sensor: None,
            stop: None,
            progress: None,
        })
    }

    /// Uses a strategy of your own: `make` builds one for each robot.
    pub fn with_strategy(
        mut self,
        name: impl Into<String>,
        make: impl Fn(RobotId) -> Box<dyn Strategy> + 'static,
    ) -> Self {
        self.strategy_name = name.into();
        self.factory = Box::new(make);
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
        self.protocol = Some(Box::new(make));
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

    /// Runs to the end.
    pub fn run(mut self) -> Finished {
        let s = self.scenario;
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
        let protocol = |r: RobotId| match &self.protocol {
            Some(make) => make(r, team),
            None => s.comm.protocol.build(r, team),
        };
        // One pool of field buffers for the whole swarm: the engine runs
        // one robot at a time, so a decision's fields can be lent and taken
        // back instead of kept per robot.
        let pool = cost::FieldPool::new();
        let pilots: Vec<Box<dyn Controller>> = (0..s.starts.len() as RobotId)
            .map(|r| {
                Box::new(
                    Explorer::new(
                        r,
                        with_mapping(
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
                        ),
                        (self.factory)(r),
                        protocol(r),
                        costs,
                        robot_stream(s.seed, r),
                        cfg,
                    )
                    .with_field_pool(pool.clone()),
                ) as Box<dyn Controller>
            })
            .collect();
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
            .with_central(s.comm.model == scenario::CommModel::Central);
        for f in &s.faults {
            match *f {
                scenario::Fault::Crash { robot, at } => engine = engine.with_crash(robot, at),
                scenario::Fault::AckLoss(p) => engine = engine.with_ack_loss(p),
            }
        }
        if let Some(sink) = self.sink {
            engine = engine.with_trace(sink);
        }
        for p in self.probes {
            engine = engine.with_probe(p);
        }
        if let Some(flag) = self.stop {
            engine = engine.with_stop(flag);
        }
        if let Some((every, report)) = self.progress {
            engine = engine.with_progress(every, report);
        }
        engine.run()
    }
}

/// A robot's map under the scenario's mapping.
fn with_mapping(m: LocalMap, mapping: map::Mapping) -> LocalMap {
    match mapping.occupancy() {
        Some(o) => m.with_occupancy(o),
        None => m,
    }
}
