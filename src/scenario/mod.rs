//! Scenario files: the RON schema, the map importers (ASCII and Moving AI),
//! robot placement and validation, with errors that say where and why.
//!
//! Owns turning text into a checked [`Scenario`]. Runs nothing.
//!
//! ```ron
//! Scenario(
//!     name: "corridor",
//!     map: Inline([
//!         "##########",
//!         "#........#",
//!         "##########",
//!     ]),
//!     robots: At([(2, 1), (3, 1)]),
//!     strategy: "nearest",
//!     seed: 7,
//! )
//! ```
//!
//! Every field but `map` and `robots` has a default; see [`ScenarioFile`].

use crate::cost::CostModel;
pub use crate::engine::Schedule;
use crate::geom::{Cell, Heading, Movement, Pose};
use crate::net::ProtocolSpec;
use crate::pilot::{Isolation, Redecide};
use crate::strategy::{self, Targets};
use crate::world::channel::{Blackout, LineOfSight, Loss, Overflow, Radio};
use crate::world::{BodyTiming, Grid};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod builtin;
mod error;
pub use builtin::{BUILTIN, builtin};
pub use error::ScenarioError;
mod check;
mod field;
mod footprint;
pub use field::SECTIONS;
pub use footprint::{Footprint, available_memory};
pub mod generate;
pub mod maps;
mod read;
pub use read::MAX_FILE_BYTES;
pub(crate) use read::{check_file, read};
mod write;

pub use maps::{ImportOptions, UnknownPixels, load_map_file, parse_ascii, parse_movingai};

/// Where a scenario's map comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MapSpec {
    /// Rows of `#` (obstacle) and `.` (free), top row first.
    Inline(Vec<String>),
    /// A map file, relative to the scenario file: ASCII `.txt` (as `Inline`)
    /// or Moving AI `.map`.
    File(String),
}

/// Where the robots start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum RobotsSpec {
    /// One robot per listed cell, `(x, y)`, robot 0 first.
    At(Vec<(u32, u32)>),
    /// `count` robots on the free cells nearest `start`, in BFS order
    /// (4-connected, neighbours visited N, E, S, W).
    Around {
        /// Robots.
        count: usize,
        /// `(x, y)`: robot 0's cell, where the search starts.
        start: (u32, u32),
    },
}

/// The sensor model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SensorModel {
    /// Every cell within `radius` in line of sight.
    #[default]
    LineOfSight,
    /// The study's robots: only cells stood on and obstacles bumped into.
    Bump,
    /// `count` straight rays (4: the axes, 8: with the diagonals) of
    /// `range` cells, each stopping at the first obstacle (which it sees):
    /// the peer multiagent-exploration's view is `rays(count: 8, range: 2)`.
    /// `corners: true` stops a diagonal ray between two obstacles that
    /// touch at a corner (default `false`: it passes, as the peer's does).
    Rays {
        /// 4 or 8 rays.
        count: u8,
        /// Cells each ray reaches.
        range: u32,
        /// Whether a diagonal ray stops between two obstacles touching at
        /// a corner.
        #[serde(default)]
        corners: bool,
    },
    /// The `(2·half + 1)²` square around the robot, cells in line of sight
    /// (Explore-Bench's window: `square(half: 17)` is its 35-cell side).
    Square {
        /// Half the side, the robot's cell not counted.
        half: u32,
    },
    /// A sensor the program registered
    /// ([`register_sensor`](crate::world::register_sensor)), by name:
    /// `registered("name")`; it sees as far as `radius` says to
    /// strategies.
    Registered(crate::world::RegisteredSensor),
}

/// A scenario's `sensor`: the model, its radius and its noise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// Which cells a reading covers.
    pub model: SensorModel,
    /// Cells, Euclidean between cell centres (default 2).
    pub radius: f64,
    /// Misreadings (default none: the perfect sensor).
    pub noise: crate::world::SensorNoise,
}

impl SensorSpec {
    /// The sensor this spec describes.
    pub fn build(&self) -> Box<dyn crate::world::Sensor> {
        use crate::world::{BumpSensor, LineOfSightSensor, RaySensor, SquareSensor};
        match self.model {
            SensorModel::LineOfSight => Box::new(LineOfSightSensor::new(self.radius)),
            SensorModel::Bump => Box::new(BumpSensor),
            SensorModel::Rays {
                count,
                range,
                corners,
            } => Box::new(RaySensor::new(count, range, corners)),
            SensorModel::Square { half } => Box::new(SquareSensor::new(half)),
            SensorModel::Registered(r) => r.build(self),
        }
    }

    /// How far the sensor sees, in cells (Euclidean): what strategies that
    /// weigh a frontier by what a robot would see there are told.
    pub fn reach(&self) -> f64 {
        match self.model {
            SensorModel::LineOfSight | SensorModel::Bump | SensorModel::Registered(_) => {
                self.radius
            }
            SensorModel::Rays { range, .. } => f64::from(range),
            SensorModel::Square { half } => f64::from(half) * std::f64::consts::SQRT_2,
        }
    }
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            model: SensorModel::LineOfSight,
            radius: 2.0,
            noise: crate::world::SensorNoise::default(),
        }
    }
}

/// A scenario's `comm`: the channel, the protocol and the relay.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CommSpec {
    /// `radio` (default): the model below; `central`: the centralised
    /// baseline, every broadcast heard by every robot at once (see
    /// [`CommModel`]).
    pub model: CommModel,
    /// Cells, Euclidean (default 10).
    pub range: f64,
    /// Ticks from broadcast to reception (default 1).
    pub latency: u64,
    /// Extra latency drawn in `0..=jitter` ticks per reception (default 0).
    pub jitter: u64,
    /// Minimum ticks between two broadcasts of one robot (default 1).
    pub period: u64,
    /// Walls and the radio: `ignore` (default), `block`, `attenuate(p)`.
    pub line_of_sight: LineOfSight,
    /// `none` (default), `constant(p)`, `ramp(r0)`,
    /// `gilbert_elliott(good_to_bad: .., bad_to_good: .., loss_good: .., loss_bad: ..)`.
    pub loss: Loss,
    /// Bytes a robot may send per tick (default: no limit).
    pub bandwidth: Option<u64>,
    /// Beyond the bandwidth: `queue` (default) or `drop`.
    pub overflow: Overflow,
    /// Robots or areas that hear nothing for a while.
    pub blackouts: Vec<Blackout>,
    /// What robots put in their messages: `delta` (default), `full(period:
    /// k)`, `buffer(k: n)`, `radius(radius: r)`, `nack(period: k, history:
    /// x, timeout: t)`, `ack(period: k, timeout: t)`, `anti_entropy(period:
    /// k)`.
    pub protocol: ProtocolSpec,
    /// Ticks the radio keeps running once every robot has stopped (needed by
    /// the periodic protocols, which never fall silent; default 0).
    pub settle_ticks: u64,
    /// Multi-hop relay (flooding): a robot that hears a message for the
    /// first time (by origin and sequence number) broadcasts it again, up
    /// to this many times along a path (default 0: off).
    pub relay_hops: u8,
}

impl Default for CommSpec {
    fn default() -> Self {
        CommSpec {
            model: CommModel::Radio,
            range: 10.0,
            latency: 1,
            jitter: 0,
            period: 1,
            line_of_sight: LineOfSight::Ignore,
            loss: Loss::None,
            bandwidth: None,
            overflow: Overflow::Queue,
            blackouts: Vec::new(),
            protocol: ProtocolSpec::Delta,
            settle_ticks: 0,
            relay_hops: 0,
        }
    }
}

impl CommSpec {
    /// Switches to `protocol`; a periodic one with no `settle_ticks` set
    /// gets [`ProtocolSpec::DEFAULT_SETTLE_TICKS`], so that a run can end.
    pub fn set_protocol(&mut self, protocol: ProtocolSpec) {
        self.protocol = protocol;
        if protocol.periodic() && self.settle_ticks == 0 {
            self.settle_ticks = ProtocolSpec::DEFAULT_SETTLE_TICKS;
        }
    }

    /// The channel these settings describe.
    pub fn radio(&self) -> Radio {
        let mut r = Radio::new(self.range, self.latency);
        r.jitter = self.jitter;
        r.line_of_sight = self.line_of_sight;
        r.loss = self.loss;
        r.bandwidth = self.bandwidth;
        r.overflow = self.overflow;
        r.blackouts = self.blackouts.clone();
        r
    }

    fn check(&self) -> Result<(), String> {
        let p = |v: f64, what: &str| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(format!(
                    "comm.{what} is {v}; expected a probability in 0..1"
                ))
            }
        };
        match self.loss {
            Loss::None => {}
            Loss::Constant(q) => p(q, "loss")?,
            Loss::Ramp(r0) => {
                if !(r0 >= 0.0 && r0 <= self.range) {
                    return Err(format!(
                        "comm.loss: ramp({r0}) needs 0 <= r0 <= range ({})",
                        self.range
                    ));
                }
            }
            Loss::GilbertElliott {
                good_to_bad,
                bad_to_good,
                loss_good,
                loss_bad,
            } => {
                p(good_to_bad, "loss.good_to_bad")?;
                p(bad_to_good, "loss.bad_to_good")?;
                p(loss_good, "loss.loss_good")?;
                p(loss_bad, "loss.loss_bad")?;
            }
        }
        if let LineOfSight::Attenuate(a) = self.line_of_sight {
            p(a, "line_of_sight attenuation")?;
        }
        if self.protocol.periodic() && self.settle_ticks == 0 {
            return Err(format!(
                "comm.protocol `{}` broadcasts periodically, so a run only ends after comm.settle_ticks; set it to at least 1 (e.g. settle_ticks: 200, or --settle-ticks 200)",
                self.protocol.name()
            ));
        }
        if self.bandwidth == Some(0) {
            return Err(
                "comm.bandwidth is 0; expected bytes per tick, at least 1 (or None)".into(),
            );
        }
        Ok(())
    }
}

/// How robots get out of each other's way (see [`crate::pilot::Explorer`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrafficSpec {
    /// Ticks a blocked robot waits before trying again, plus a random
    /// extra of up to as much (default 2).
    pub blocked_wait: u64,
    /// Tries before it plans around the blocked cell (default 3).
    pub blocked_retries: u32,
    /// Ticks it plans around that cell (default 20).
    pub avoid_ticks: u64,
    /// How long a peer's announced cell counts as occupied (default 5).
    pub peer_fresh_ticks: u64,
    /// Ticks past an order's expected duration before a pilot gives up on
    /// its answer and asks its body where it is (default 10).
    pub ack_timeout: u64,
    /// Do robots stop each other (default `true`)? With `false` robots may
    /// share a cell, as in the study's simulator: no body is ever stopped by
    /// another, so no pilot waits, yields or plans around a robot, and
    /// robots may start on the same cell. Sensors never see robots.
    pub robots_block: bool,
}

impl Default for TrafficSpec {
    fn default() -> Self {
        let p = crate::pilot::PilotConfig::default();
        TrafficSpec {
            blocked_wait: p.blocked_wait,
            blocked_retries: p.blocked_retries,
            avoid_ticks: p.avoid_ticks,
            peer_fresh_ticks: p.peer_fresh_ticks,
            ack_timeout: p.ack_timeout,
            robots_block: true,
        }
    }
}

/// How robots share what they learn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CommModel {
    /// The radio of `comm` (range, latency, loss, ...).
    #[default]
    Radio,
    /// The centralised baseline the study names and rejects (section 3):
    /// every broadcast reaches every other robot at once, lossless and
    /// whatever the distance, before anything else happens in the tick, so
    /// each robot decides over the union of what the swarm knows. The
    /// radio fields are ignored; the protocol still chooses what is sent
    /// (the default `delta` sends every new cell). The reference every
    /// decentralised result can be read against.
    Central,
}

/// How pilots plan paths (every strategy's costs and the bodies' routes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerSpec {
    /// Plan around the cells where other robots said they stand (heard
    /// within `traffic.peer_fresh_ticks`), as grid planners that treat
    /// agents as obstacles do (default `false`: plan through them, and wait,
    /// yield or plan around only when actually blocked).
    pub robots_as_obstacles: bool,
    /// Optimistic planning: `Some(k)` lets paths cross unknown cells at `k`
    /// per step (in `costs.step` units, 1 to 100), as ROS planners'
    /// `allow_unknown`; a plan that meets an obstacle is corrected when the
    /// body stops before it. Default `None`: known free cells only.
    pub unknown_cost: Option<u32>,
    /// The most cells one move order covers: `Some(1)` has the pilot look
    /// at what it saw after every cell before going on, as grid simulators
    /// that move each agent one step per round do. Default `None`: a whole
    /// straight leg per order, so that the body is already entering the
    /// next cell when news of a vanished target reaches the pilot (the stop
    /// takes effect one cell later, as on a moving robot).
    pub max_move: Option<u32>,
    /// Which of several equally cheap paths a robot walks: `headings`
    /// (default) or `row_major`, the path of a Dijkstra search that orders
    /// equal costs by (row, column), as the peer multiagent-exploration's
    /// (see [`PathTies`](crate::cost::PathTies)).
    pub path_ties: crate::cost::PathTies,
}

/// Largest line-of-sight sensor radius, in cells.
pub const MAX_SENSOR_RADIUS: f64 = 256.0;

/// Dearest price `costs.step` and `costs.frontier_step` may take.
pub const MAX_STEP_PRICE: u32 = 100;

/// Largest map, in cells: messages carry cell indices in 30 bits.
pub const MAX_CELLS: usize = 1 << 30;

fn default_strategy() -> String {
    "nearest".into()
}
fn default_seed() -> u64 {
    1
}
fn default_max_ticks() -> u64 {
    100_000
}

/// A scenario file as written. Defaults: sensor line of sight radius 2;
/// comm range 10, latency 1, period 1; strategy `nearest`; redecide
/// `target_gone`; targets `cells`; unit step costs; move and quarter-turn 1 tick each;
/// seed 1; max_ticks 100000.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Scenario", deny_unknown_fields)]
pub struct ScenarioFile {
    /// Defaults to the file's stem.
    #[serde(default)]
    pub name: String,
    /// The map: inline rows or a file.
    pub map: MapSpec,
    /// Where the robots start.
    pub robots: RobotsSpec,
    /// What a robot sees.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// The radio.
    #[serde(default)]
    pub comm: CommSpec,
    /// A registered strategy's name (default `nearest`).
    #[serde(default = "default_strategy")]
    pub strategy: String,
    /// When a robot runs its strategy again (default `target_gone`).
    #[serde(default)]
    pub redecide: Redecide,
    /// What strategies choose among (default `cells`).
    #[serde(default)]
    pub targets: Targets,
    /// 4- or 8-connected movement for robots and costs.
    #[serde(default)]
    pub movement: Movement,
    /// Step prices (default unit steps).
    #[serde(default)]
    pub costs: CostModel,
    /// Bodies' timing, drift and size.
    #[serde(default)]
    pub body: BodyTiming,
    /// How robots get out of each other's way.
    #[serde(default)]
    pub traffic: TrafficSpec,
    /// The order of the events of one tick: `simultaneous` (default),
    /// `sequential` (robot by robot in id order), `rounds` (decisions once
    /// every robot has moved) or `turns` (each robot plans, steps and
    /// speaks in its own turn): see [`Schedule`].
    #[serde(default)]
    pub schedule: Schedule,
    /// How pilots plan, e.g. `(robots_as_obstacles: true)`. Default: through
    /// known free cells, robots ignored until they block.
    #[serde(default)]
    pub planner: PlannerSpec,
    /// Heading back to the others when cut off, e.g. `(ticks: 40, backoff:
    /// 2)`. Default: off.
    #[serde(default)]
    pub isolation: Isolation,
    /// The root of every random draw (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The cut-off (default 100 000).
    #[serde(default = "default_max_ticks")]
    pub max_ticks: u64,
    /// Rectangles `(x0, y0, x1, y1)`, corners included, whose true cells
    /// every robot knows from the start (a floor plan). Default: none.
    #[serde(default)]
    pub known: Vec<(u32, u32, u32, u32)>,
    /// How an image map (ROS `.yaml`, `.png`) becomes cells.
    #[serde(default)]
    pub map_import: ImportOptions,
    /// Failures to inject, e.g. `[Crash(robot: 1, at: 50)]`.
    #[serde(default)]
    pub faults: Vec<Fault>,
    /// How robots' maps count observations: `ternary` (default: each cell
    /// the join of its observations) or `occupancy(margin: 1, cap: 15)`
    /// (evidence counts, thresholded; see [`crate::map::Mapping`]).
    #[serde(default)]
    pub mapping: crate::map::Mapping,
}

/// A failure injected into a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Fault {
    /// Robot `robot` stops for good at tick `at`: it neither moves, senses,
    /// sends nor hears, and stays where it stands as an obstacle.
    Crash {
        /// The robot.
        robot: usize,
        /// The tick.
        at: u64,
    },
    /// Every acknowledgement from a body to its pilot is lost with
    /// probability `p` (drawn from the run's fault stream).
    AckLoss(f64),
}

/// A checked scenario, ready to run.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name, as results report it.
    pub name: String,
    /// Where it was read from (for messages), e.g. `scenarios/maze.ron`.
    pub origin: String,
    /// The true world.
    pub grid: Grid,
    /// How the robots were placed.
    pub robots: RobotsSpec,
    /// Start poses, robot 0 first (all facing east).
    pub starts: Vec<Pose>,
    /// See [`ScenarioFile::sensor`].
    pub sensor: SensorSpec,
    /// See [`ScenarioFile::comm`].
    pub comm: CommSpec,
    /// See [`ScenarioFile::strategy`].
    pub strategy: String,
    /// See [`ScenarioFile::redecide`].
    pub redecide: Redecide,
    /// See [`ScenarioFile::targets`].
    pub targets: Targets,
    /// See [`ScenarioFile::movement`].
    pub movement: Movement,
    /// See [`ScenarioFile::costs`].
    pub costs: CostModel,
    /// See [`ScenarioFile::body`].
    pub body: BodyTiming,
    /// See [`ScenarioFile::traffic`].
    pub traffic: TrafficSpec,
    /// See [`ScenarioFile::schedule`].
    pub schedule: Schedule,
    /// See [`ScenarioFile::planner`].
    pub planner: PlannerSpec,
    /// See [`ScenarioFile::isolation`].
    pub isolation: Isolation,
    /// See [`ScenarioFile::seed`].
    pub seed: u64,
    /// See [`ScenarioFile::max_ticks`].
    pub max_ticks: u64,
    /// Prior knowledge: rectangles every robot knows from the start.
    pub known: Vec<(u32, u32, u32, u32)>,
    /// See [`ScenarioFile::faults`].
    pub faults: Vec<Fault>,
    /// See [`ScenarioFile::mapping`].
    pub mapping: crate::map::Mapping,
}

impl Scenario {
    /// Reads and checks a `.ron` scenario file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = read(path)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scenario::from_ron(&text, &path.display().to_string(), &base)
    }

    /// Parses and checks scenario text. `origin` names it in errors; map
    /// files are looked up relative to `base`.
    pub fn from_ron(text: &str, origin: &str, base: &Path) -> Result<Scenario, ScenarioError> {
        let file = ScenarioFile::parse(text, origin)?;
        Scenario::from_parts(file, origin, base)
    }

    /// Checks a parsed scenario.
    pub fn from_parts(
        file: ScenarioFile,
        origin: &str,
        base: &Path,
    ) -> Result<Scenario, ScenarioError> {
        let grid = file.load_grid(origin, base)?;
        let name = if file.name.is_empty() {
            check::name_from_file(
                &Path::new(origin)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| origin.to_string()),
            )
        } else {
            file.name.clone()
        };
        Scenario::with_grid(file, grid, name, origin)
    }

    /// The checked scenario of `file`'s settings on `grid` (whatever its
    /// map spec says): the one place a file's fields become a scenario's.
    fn with_grid(
        file: ScenarioFile,
        grid: Grid,
        name: String,
        origin: &str,
    ) -> Result<Scenario, ScenarioError> {
        let mut s = Scenario {
            name,
            origin: origin.to_string(),
            grid,
            robots: file.robots,
            starts: Vec::new(),
            sensor: file.sensor,
            comm: file.comm,
            strategy: file.strategy,
            redecide: file.redecide,
            targets: file.targets,
            movement: file.movement,
            costs: file.costs,
            body: file.body,
            traffic: file.traffic,
            schedule: file.schedule,
            planner: file.planner,
            isolation: file.isolation,
            seed: file.seed,
            max_ticks: file.max_ticks,
            known: file.known,
            faults: file.faults,
            mapping: file.mapping,
        };
        s.check()?;
        Ok(s)
    }

    /// A scenario around a bare map file (`.map` or `.txt`): defaults for
    /// everything, `count` robots placed around `start` (default: the first
    /// free cell in reading order).
    pub fn from_map_file(
        path: impl AsRef<Path>,
        count: usize,
        start: Option<Cell>,
    ) -> Result<Scenario, ScenarioError> {
        Scenario::from_map_file_with(path, count, start, ImportOptions::default())
    }

    /// As [`from_map_file`](Self::from_map_file), with options for image
    /// maps (`cell_size` downsampling, PNG threshold, ROS unknown pixels).
    pub fn from_map_file_with(
        path: impl AsRef<Path>,
        count: usize,
        start: Option<Cell>,
        opts: ImportOptions,
    ) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let grid = maps::load_map_file_with(path, opts)?;
        let name = check::name_from_file(
            &path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
        Scenario::from_grid(grid, &name, &path.display().to_string(), count, start)
    }

    /// A scenario on a grid made in code (e.g. by [`generate`]): defaults
    /// for everything, `count` robots placed around `start` (default: the
    /// first free cell in reading order). `origin` names it in errors.
    ///
    /// ```
    /// use essaim::scenario::generate::{Kind, MapSpec, generate};
    /// use essaim::{Scenario, Simulation};
    /// let grid = generate(&MapSpec { kind: Kind::Maze, width: 15, height: 9, ..MapSpec::default() })?;
    /// let s = Scenario::from_grid(grid, "maze", "generated", 2, None)?;
    /// assert!(Simulation::new(&s)?.run().outcome.completed);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_grid(
        grid: Grid,
        name: &str,
        origin: &str,
        count: usize,
        start: Option<Cell>,
    ) -> Result<Scenario, ScenarioError> {
        let start = match start {
            Some(c) => c,
            None => first_free(&grid).ok_or_else(|| ScenarioError::Invalid {
                path: origin.to_string(),
                message: "the map has no free cell".into(),
            })?,
        };
        // Every setting at its default: the file `ScenarioFile::new` makes
        // (its map spec unused: the grid is given).
        let file = ScenarioFile::new(
            MapSpec::Inline(Vec::new()),
            RobotsSpec::Around {
                count,
                start: (start.x, start.y),
            },
        );
        Scenario::with_grid(file, grid, name.to_string(), origin)
    }

    /// Replaces the robots and places them again (for `--robots`/`--start`).
    pub fn set_robots(&mut self, robots: RobotsSpec) -> Result<(), ScenarioError> {
        self.robots = robots;
        self.check()
    }

    /// What each robot's pilot is told of the scenario: its re-decision
    /// policy, targets, sensor reach, timing, traffic rules, isolation and
    /// planner settings.
    pub fn pilot_config(&self) -> crate::pilot::PilotConfig {
        crate::pilot::PilotConfig {
            redecide: self.redecide,
            targets: self.targets,
            sensor_radius: self.sensor.reach(),
            broadcast_period: self.comm.period,
            blocked_wait: self.traffic.blocked_wait,
            blocked_retries: self.traffic.blocked_retries,
            avoid_ticks: self.traffic.avoid_ticks,
            peer_fresh_ticks: self.traffic.peer_fresh_ticks,
            body: self.body,
            ack_timeout: self.traffic.ack_timeout,
            isolation: self.isolation,
            robots_as_obstacles: self.planner.robots_as_obstacles,
            max_move: self.planner.max_move,
            round_decisions: matches!(self.schedule, Schedule::Rounds | Schedule::Turns),
            turns: self.schedule == Schedule::Turns,
        }
    }

    /// Checks the scenario again after a change to its public fields.
    pub fn recheck(&mut self) -> Result<(), ScenarioError> {
        self.check()
    }

    /// Replaces the strategy, checking the name.
    pub fn set_strategy(&mut self, name: &str) -> Result<(), ScenarioError> {
        strategy::by_name(name).map_err(|source| ScenarioError::Strategy {
            path: self.origin.clone(),
            source,
        })?;
        self.strategy = name.to_string();
        Ok(())
    }

    fn invalid(&self, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            path: self.origin.clone(),
            message: message.into(),
        }
    }

    /// The flat indices of the cells every robot knows from the start.
    pub fn prior_cells(&self) -> Vec<usize> {
        let dims = self.grid.dims();
        let mut v: Vec<usize> = Vec::new();
        for &(x0, y0, x1, y1) in &self.known {
            for y in y0..=y1.min(dims.height.saturating_sub(1)) {
                for x in x0..=x1.min(dims.width.saturating_sub(1)) {
                    v.push(dims.index(Cell::new(x, y)));
                }
            }
        }
        v.sort_unstable();
        v.dedup();
        v
    }
}

/// The default start on a bare map: the first cell, in reading order, of
/// the largest 4-connected free area (so that robots do not start in a
/// speck of free pixels outside a building).
fn first_free(grid: &Grid) -> Option<Cell> {
    let d = grid.dims();
    let mut label = vec![u32::MAX; d.len()];
    let mut best: Option<(usize, Cell)> = None;
    let mut queue = Vec::new();
    for i in 0..d.len() {
        let c = d.cell(i);
        if grid.is_obstacle(c) || label[i] != u32::MAX {
            continue;
        }
        label[i] = i as u32;
        queue.clear();
        queue.push(c);
        let mut head = 0;
        while head < queue.len() {
            let a = queue[head];
            head += 1;
            for (_, n) in d.neighbours4(a) {
                let j = d.index(n);
                if label[j] == u32::MAX && !grid.is_obstacle(n) {
                    label[j] = i as u32;
                    queue.push(n);
                }
            }
        }
        if best.is_none_or(|(size, _)| queue.len() > size) {
            best = Some((queue.len(), c));
        }
    }
    best.map(|b| b.1)
}
