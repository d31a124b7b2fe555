//! The true world: the ground-truth grid, where the robots really are, their
//! bodies (orders → acknowledgements) and the sensor models (`sensor.rs`).
//!
//! Owned and mutated by the [`crate::engine`] only. Pilots and strategies
//! never see a [`World`] or a [`Grid`]: they learn about it through
//! [`Observation`]s and [`Ack`]s.

/// The body's timing is part of the pilot ↔ body vocabulary; re-exported
/// here, where scenarios and tests have always found it.
pub use crate::body::BodyTiming;
use crate::body::{Ack, Leg, Observation, Order, StopReason};
use crate::geom::{Cell, Dims, Heading, Movement, Pose, line_of_sight};

mod changes;
pub mod channel;
mod footprint;
mod noise;
mod odometry;
pub mod registry;
mod sensing;
mod sensor;
pub use channel::{
    Blackout, Channel, LineOfSight, Loss, Overflow, Radio, Reception, Transmission, UnitDisk,
};
pub use noise::SensorNoise;
pub use odometry::to_believed_frame;
pub use registry::{RegisteredSensor, SensorFactory, register_sensor};
pub use sensor::{
    BumpSensor, LineOfSightSensor, RaySensor, SenseContext, SenseEvent, Sensor, SquareSensor,
};

/// The ground-truth grid: each cell free or obstacle.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid {
    dims: Dims,
    obstacle: Vec<u64>,
}

impl Grid {
    /// A grid from one flag per cell in reading order (`true` = obstacle).
    pub fn from_cells(dims: Dims, obstacles: &[bool]) -> Self {
        assert_eq!(obstacles.len(), dims.len());
        let mut obstacle = vec![0u64; dims.len().div_ceil(64)];
        for (i, &o) in obstacles.iter().enumerate() {
            if o {
                obstacle[i / 64] |= 1 << (i % 64);
            }
        }
        Grid { dims, obstacle }
    }

    /// The grid's width and height.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// Whether `c` is an obstacle (`c` must lie inside).
    #[inline]
    pub fn is_obstacle(&self, c: Cell) -> bool {
        let i = self.dims.index(c);
        self.obstacle[i / 64] & (1 << (i % 64)) != 0
    }

    /// Inside the grid and free.
    pub fn is_free(&self, c: Cell) -> bool {
        self.dims.contains(c) && !self.is_obstacle(c)
    }

    /// Free cells.
    pub fn free_count(&self) -> usize {
        self.dims.len()
            - self
                .obstacle
                .iter()
                .map(|w| w.count_ones() as usize)
                .sum::<usize>()
    }

    /// The free cells 4-connected to any of `starts`, as a flag per cell,
    /// with their count.
    pub fn reachable_from(&self, starts: &[Cell]) -> (Vec<bool>, usize) {
        let mut seen = vec![false; self.dims.len()];
        let mut queue: Vec<Cell> = Vec::new();
        for &s in starts {
            if self.is_free(s) && !seen[self.dims.index(s)] {
                seen[self.dims.index(s)] = true;
                queue.push(s);
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let c = queue[head];
            head += 1;
            for (_, n) in self.dims.neighbours4(c) {
                let j = self.dims.index(n);
                if !seen[j] && !self.is_obstacle(n) {
                    seen[j] = true;
                    queue.push(n);
                }
            }
        }
        (seen, queue.len())
    }

    /// Free cells in BFS order from `start` (4-connected, N, E, S, W), up to
    /// `limit` of them: how a scenario places a robot count around a cell.
    pub fn bfs_order(&self, start: Cell, limit: usize) -> Vec<Cell> {
        let mut seen = vec![false; self.dims.len()];
        let mut out = Vec::new();
        if !self.is_free(start) {
            return out;
        }
        seen[self.dims.index(start)] = true;
        out.push(start);
        let mut head = 0;
        while head < out.len() && out.len() < limit {
            let c = out[head];
            head += 1;
            for (_, n) in self.dims.neighbours4(c) {
                let j = self.dims.index(n);
                if !seen[j] && !self.is_obstacle(n) && out.len() < limit {
                    seen[j] = true;
                    out.push(n);
                }
            }
        }
        out
    }

    /// Do the centres of `a` and `b` see each other? (symmetric)
    pub fn line_of_sight(&self, a: Cell, b: Cell) -> bool {
        line_of_sight(a, b, |c| self.is_obstacle(c))
    }

    /// The grid as text: `#` obstacle, `.` free.
    pub fn to_ascii(&self) -> Vec<String> {
        (0..self.dims.height)
            .map(|y| {
                (0..self.dims.width)
                    .map(|x| {
                        if self.is_obstacle(Cell::new(x, y)) {
                            '#'
                        } else {
                            '.'
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

/// An order in progress.
#[derive(Clone, Debug)]
enum Task {
    /// A move: cells asked and done so far.
    Move {
        asked: u32,
        done: u32,
    },
    Turn {
        heading: Heading,
    },
    /// A join: legs left (the first one in progress), cells done.
    Join {
        legs: Vec<Leg>,
        leg_done: u32,
        done: u32,
    },
}

#[derive(Clone, Debug)]
struct Body {
    pose: Pose,
    task: Option<Task>,
    /// The cell a step in progress is going to (reserved).
    entering: Option<Cell>,
    stop_requested: bool,
    busy_ticks: u64,
    distance: u64,
}

/// What a body produced at one instant, for the engine to deliver.
#[derive(Debug, Default)]
pub struct BodyOutput {
    /// Acknowledgements, in order.
    pub acks: Vec<Ack>,
    /// What the sensor read, if the body sensed.
    pub observation: Option<Observation>,
    /// Call [`World::wake`] for this robot after this many ticks.
    pub wake_in: Option<u64>,
}

const NOBODY: u32 = u32::MAX;

/// The ground truth of a run: the grid, the bodies and the sensor.
pub struct World {
    grid: Grid,
    bodies: Vec<Body>,
    /// Robot standing on (or entering) each cell, `NOBODY` if none. Kept
    /// only while robots block each other.
    occupant: Vec<u32>,
    /// Does a robot stop another's step? (`traffic.robots_block`)
    robots_block: bool,
    sensor: Box<dyn Sensor>,
    /// Misreadings, with one stream per robot (`None`: a perfect sensor).
    noise: Option<(SensorNoise, Vec<rand_chacha::ChaCha8Rng>)>,
    /// Where the bodies believe they are (`None`: exactly where they are).
    odometry: Option<odometry::Odometry>,
    timing: BodyTiming,
    movement: Movement,
    /// Observation buffers handed back ([`World::recycle`]): a body senses
    /// every step, and a fresh list each time would make allocation a hot
    /// path of large swarms (`cargo bench --bench scale`).
    spare_cells: Vec<Vec<(Cell, crate::map::CellState)>>,
    /// Emptied acknowledgement lists, likewise (an order or a wake that
    /// acknowledges allocated one).
    spare_acks: Vec<Vec<Ack>>,
    /// Every robot's id and true cell, in id order, kept as they move: the
    /// radio lists them for each broadcast.
    cells: Vec<(u32, Cell)>,
    /// The tick now, told by the engine, for sensors.
    tick: crate::ids::Tick,
    /// Each robot's stream for its sensor ([`SenseContext::rng`]).
    sensor_streams: Vec<rand_chacha::ChaCha8Rng>,
}

impl World {
    /// A world with robots at `starts` (validated by the scenario: free,
    /// distinct, inside the grid).
    pub fn new(grid: Grid, starts: &[Pose], sensor: Box<dyn Sensor>, timing: BodyTiming) -> Self {
        World::with_movement(grid, starts, sensor, timing, Movement::Four)
    }

    /// A world whose bodies move 4- or 8-connected.
    pub fn with_movement(
        grid: Grid,
        starts: &[Pose],
        sensor: Box<dyn Sensor>,
        timing: BodyTiming,
        movement: Movement,
    ) -> Self {
        let mut occupant = vec![NOBODY; grid.dims().len()];
        let half = timing.half();
        for (r, p) in starts.iter().enumerate() {
            match grid.footprint(p.cell, half) {
                Some(cover) if half > 0 => {
                    for c in cover {
                        occupant[grid.dims().index(c)] = r as u32;
                    }
                }
                _ => occupant[grid.dims().index(p.cell)] = r as u32,
            }
        }
        let bodies = starts
            .iter()
            .map(|&pose| Body {
                pose,
                task: None,
                entering: None,
                stop_requested: false,
                busy_ticks: 0,
                distance: 0,
            })
            .collect();
        World {
            grid,
            bodies,
            occupant,
            robots_block: true,
            sensor,
            noise: None,
            odometry: None,
            timing,
            movement,
            spare_cells: Vec::new(),
            spare_acks: Vec::new(),
            cells: starts
                .iter()
                .enumerate()
                .map(|(r, p)| (r as u32, p.cell))
                .collect(),
            tick: 0,
            // Until the run sets its own (`set_sensor_streams`).
            sensor_streams: (0..starts.len())
                .map(|r| {
                    use rand::SeedableRng;
                    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
                    rng.set_stream(r as u64);
                    rng
                })
                .collect(),
        }
    }

    /// Whether robots stop each other's steps (the default) or may share a
    /// cell, as in the study's simulator, where robots are drawn over each
    /// other. Sensors never see robots either way; with sharing, a body
    /// never answers [`StopReason::Robot`], so no pilot waits for, yields
    /// to or plans around another robot. Set before the first order.
    pub fn set_robots_block(&mut self, on: bool) {
        self.robots_block = on;
        if !on {
            self.occupant = Vec::new();
        }
    }

    /// See [`World::set_robots_block`].
    pub fn robots_block(&self) -> bool {
        self.robots_block
    }

    fn set_occupant(&mut self, c: Cell, r: u32) {
        if self.robots_block {
            let i = self.grid.dims().index(c);
            self.occupant[i] = r;
        }
    }

    /// The true grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Robots in the world.
    pub fn robot_count(&self) -> usize {
        self.bodies.len()
    }

    /// Where robot `r` really is.
    pub fn pose(&self, r: usize) -> Pose {
        self.bodies[r].pose
    }

    /// Every robot's id and true cell, in id order.
    pub fn robot_cells(&self) -> &[(u32, Cell)] {
        &self.cells
    }

    /// Cells robot `r`'s body has travelled.
    pub fn distance(&self, r: usize) -> u64 {
        self.bodies[r].distance
    }

    /// Ticks robot `r`'s body spent carrying out orders.
    pub fn busy_ticks(&self, r: usize) -> u64 {
        self.bodies[r].busy_ticks
    }

    /// Whether robot `r`'s body is carrying out an order.
    pub fn is_busy(&self, r: usize) -> bool {
        self.bodies[r].task.is_some()
    }

    /// The sensor model's name.
    pub fn sensor_name(&self) -> &'static str {
        self.sensor.name()
    }

    /// Makes the sensor misread as `noise` says, robot `r` drawing from
    /// `streams[r]` (one per robot, so that one robot's readings never
    /// shift another's).
    pub fn set_sensor_noise(&mut self, noise: SensorNoise, streams: Vec<rand_chacha::ChaCha8Rng>) {
        self.noise = (!noise.is_off()).then_some((noise, streams));
    }

    /// Makes the bodies' odometry drift as `timing.slip` and
    /// `timing.heading_error` say, robot `r` drawing from `streams[r]`.
    /// Without either, a body knows where it is.
    pub fn set_odometry_drift(&mut self, streams: Vec<rand_chacha::ChaCha8Rng>) {
        let (slip, heading_error) = (self.timing.slip, self.timing.heading_error);
        self.odometry = (slip > 0.0 || heading_error > 0.0).then(|| {
            let starts: Vec<Pose> = self.bodies.iter().map(|b| b.pose).collect();
            odometry::Odometry::new(slip, heading_error, self.movement, &starts, streams)
        });
    }

    /// Can a body's belief about its pose drift from the truth?
    pub fn has_odometry_drift(&self) -> bool {
        self.odometry.is_some()
    }

    /// Where robot `r` believes it is (the frame of its acknowledgements
    /// and observations).
    pub fn believed_pose(&self, r: usize) -> Pose {
        match &self.odometry {
            Some(o) => o.believed(r),
            None => self.bodies[r].pose,
        }
    }

    /// Cells between where robot `r` believes it is and where it is.
    pub fn pose_error(&self, r: usize) -> u32 {
        self.odometry
            .as_ref()
            .map_or(0, |o| o.error(r, self.bodies[r].pose.cell))
    }

    /// The believed heading of robot `r`.
    fn believed_heading(&self, r: usize) -> Heading {
        match &self.odometry {
            Some(o) => o.believed(r).heading,
            None => self.bodies[r].pose.heading,
        }
    }

    /// A turn to the believed heading `to` is over: the true heading is
    /// `to` turned by the odometry's bias (after this turn's error, if any).
    fn finish_turn(&mut self, r: usize, to: Heading) {
        let bias = match &mut self.odometry {
            Some(o) if self.bodies[r].pose.heading != to.rotated(o.bias(r)) => o.turned(r, to),
            Some(o) => o.bias(r),
            None => 0,
        };
        self.bodies[r].pose.heading = to.rotated(bias);
    }

    /// Does the sensor misread (a perfect sensor's maps are never wrong)?
    pub fn has_sensor_noise(&self) -> bool {
        self.noise.is_some()
    }

    /// Hands an observation's buffer back for a later one, once it has
    /// been read.
    pub fn recycle(&mut self, obs: Observation) {
        // Every robot may have one in flight (queued between its wake and
        // its pilot's turn): fewer spares than robots and each tick
        // allocated and grew new buffers again.
        if self.spare_cells.len() < self.bodies.len() + 16 {
            self.spare_cells.push(obs.cells);
        }
    }

    /// Hands an output's emptied acknowledgement list back.
    pub fn recycle_acks(&mut self, mut acks: Vec<Ack>) {
        if self.spare_acks.len() < 16 {
            acks.clear();
            self.spare_acks.push(acks);
        }
    }

    fn output(&mut self) -> BodyOutput {
        BodyOutput {
            acks: self.spare_acks.pop().unwrap_or_default(),
            ..BodyOutput::default()
        }
    }

    /// Robot `r` receives `order`.
    pub fn order(&mut self, r: usize, order: Order) -> BodyOutput {
        let mut out = self.output();
        if let Order::Stop = order {
            if self.bodies[r].task.is_some() {
                // Whatever is in progress (a cell step or a turn) completes
                // first; the body stops at the next wake.
                self.bodies[r].stop_requested = true;
            } else {
                out.acks.push(Ack::Stopped);
            }
            return out;
        }
        if self.bodies[r].task.is_some() {
            out.acks.push(Ack::Refused);
            return out;
        }
        match order {
            Order::Init => {
                let pose = self.believed_pose(r);
                out.acks.push(Ack::Init { pose });
                out.observation = Some(self.observe(r, SenseEvent::Start(pose)));
            }
            Order::Turn { heading } => {
                if heading.is_diagonal() && self.movement == Movement::Four {
                    out.acks.push(Ack::Refused);
                    return out;
                }
                let t = self
                    .timing
                    .turn(self.believed_heading(r).eighth_turns(heading));
                if t == 0 {
                    self.finish_turn(r, heading);
                    out.acks.push(Ack::Turned { heading });
                } else {
                    self.bodies[r].task = Some(Task::Turn { heading });
                    out.wake_in = Some(t);
                    self.bodies[r].busy_ticks += t;
                }
            }
            Order::Move { cells } => {
                self.bodies[r].task = Some(Task::Move {
                    asked: cells,
                    done: 0,
                });
                self.start_step(r, &mut out);
            }
            Order::Join { target, legs } => {
                if !self.join_is_consistent(r, target, &legs) {
                    out.acks.push(Ack::Refused);
                    return out;
                }
                self.bodies[r].task = Some(Task::Join {
                    legs,
                    leg_done: 0,
                    done: 0,
                });
                self.start_step(r, &mut out);
            }
            // Stop is answered above, busy or not.
            Order::Stop => {}
        }
        out
    }

    /// The legs of a join must lead from the robot's cell to `target`.
    fn join_is_consistent(&self, r: usize, target: Cell, legs: &[Leg]) -> bool {
        let at = self.believed_pose(r).cell;
        let mut c = (at.x as i64, at.y as i64);
        for l in legs {
            let (dx, dy) = l.heading.delta();
            c.0 += dx as i64 * l.cells as i64;
            c.1 += dy as i64 * l.cells as i64;
        }
        c == (target.x as i64, target.y as i64)
    }

    /// Robot `r` fails: whatever it was doing stops; it stays where it
    /// stands (a step in progress is abandoned, its cell freed), an
    /// obstacle to the others.
    pub fn crash(&mut self, r: usize) {
        if let Some(c) = self.bodies[r].entering.take() {
            if self.timing.half() > 0 {
                let here = self.bodies[r].pose.cell;
                self.set_gain(here, c, NOBODY);
            } else {
                self.set_occupant(c, NOBODY);
            }
        }
        self.bodies[r].task = None;
        self.bodies[r].stop_requested = false;
    }

    /// A timer set by a [`BodyOutput::wake_in`] fired for robot `r`.
    pub fn wake(&mut self, r: usize) -> BodyOutput {
        let mut out = self.output();
        if let Some(Task::Turn { heading }) = self.bodies[r].task {
            self.finish_turn(r, heading);
            self.bodies[r].task = None;
            if self.sensor.directional() {
                let pose = self.bodies[r].pose;
                out.observation = Some(self.observe(r, SenseEvent::Turned(pose)));
            }
            out.acks.push(Ack::Turned { heading });
            if std::mem::take(&mut self.bodies[r].stop_requested) {
                out.acks.push(Ack::Stopped);
            }
            return out;
        }
        let believed = self.believed_heading(r);
        if let Some(Task::Join { legs, leg_done, .. }) = &self.bodies[r].task
            && self.bodies[r].entering.is_none()
            && legs
                .first()
                .is_some_and(|l| *leg_done == 0 && l.heading != believed)
        {
            // The turn at the start of a join leg is over.
            let h = legs[0].heading;
            self.finish_turn(r, h);
            if self.bodies[r].stop_requested {
                self.finish(r, StopReason::Interrupted, &mut out);
                out.acks.push(Ack::Stopped);
            } else {
                self.start_step(r, &mut out);
            }
            return out;
        }
        // A cell step is over: the body stands on the cell it was entering.
        let Some(next) = self.bodies[r].entering.take() else {
            return out;
        };
        // Slipping, the body stays; its odometry counts the step all the same.
        let slipped = match &mut self.odometry {
            Some(o) => {
                let slipped = o.slips(r);
                o.stepped(r, self.grid.dims());
                slipped
            }
            None => false,
        };
        let b = &mut self.bodies[r];
        // The cell given up: the one left, or the one it failed to enter.
        let freed = if slipped {
            next
        } else {
            let old = b.pose.cell;
            b.pose.cell = next;
            self.cells[r].1 = next;
            b.distance += 1;
            old
        };
        match &mut b.task {
            Some(Task::Move { done, .. }) => *done += 1,
            Some(Task::Join { leg_done, done, .. }) => {
                *leg_done += 1;
                *done += 1;
            }
            _ => {}
        }
        let pose = b.pose;
        if self.timing.half() > 0 {
            // What the body no longer covers: behind it, or (slipped) the
            // cells it failed to enter.
            let kept = pose.cell;
            self.set_gain(kept, freed, NOBODY);
        } else {
            self.set_occupant(freed, NOBODY);
        }
        out.observation = Some(self.observe(r, SenseEvent::Arrived(pose)));
        if self.bodies[r].stop_requested {
            self.finish(r, StopReason::Interrupted, &mut out);
            out.acks.push(Ack::Stopped);
        } else {
            self.start_step(r, &mut out);
        }
        out
    }

    /// Starts the next cell step of the task in progress, or finishes it.
    fn start_step(&mut self, r: usize, out: &mut BodyOutput) {
        // Legs are in the frame the body believes in.
        let believed = self.believed_heading(r);
        let turn_to = {
            let b = &mut self.bodies[r];
            match &mut b.task {
                Some(Task::Move { asked, done }) => {
                    if done >= asked {
                        self.finish(r, StopReason::Done, out);
                        return;
                    }
                    None
                }
                Some(Task::Join { legs, leg_done, .. }) => {
                    while legs.first().is_some_and(|l| *leg_done >= l.cells) {
                        legs.remove(0);
                        *leg_done = 0;
                    }
                    let Some(leg) = legs.first() else {
                        self.finish(r, StopReason::Done, out);
                        return;
                    };
                    if leg.heading != believed && *leg_done == 0 {
                        let t = self.timing.turn(believed.eighth_turns(leg.heading));
                        b.busy_ticks += t;
                        if t > 0 {
                            out.wake_in = Some(t);
                            return;
                        }
                        Some(leg.heading)
                    } else {
                        None
                    }
                }
                _ => return,
            }
        };
        if let Some(h) = turn_to {
            self.finish_turn(r, h);
        }
        let heading = self.bodies[r].pose.heading;
        let here = self.bodies[r].pose.cell;
        let dims = self.grid.dims();
        let ahead = here.step(heading, dims);
        let check = |c: Cell| {
            if self.grid.is_obstacle(c) {
                Some(StopReason::Obstacle)
            } else if self.robots_block && self.occupant[dims.index(c)] != NOBODY {
                Some(StopReason::Robot)
            } else {
                None
            }
        };
        // The cell that stops the step, if any: the one ahead, or for a
        // diagonal step one of the two beside it (no corner cutting, no
        // squeezing between two robots).
        let wide = self.timing.half() > 0;
        let (blocked, into) = match ahead {
            None => (Some(StopReason::Obstacle), None),
            // A wide body: every cell it would newly cover must be free of
            // walls and of other robots; the map's edge stops it too.
            Some(c) if wide => match self.grid.footprint(c, self.timing.half()) {
                None => (Some(StopReason::Obstacle), None),
                Some(_) => {
                    let by_robot = |x: Cell| {
                        self.robots_block && {
                            let o = self.occupant[dims.index(x)];
                            o != NOBODY && o != r as u32
                        }
                    };
                    self.footprint_gain(here, c)
                        .into_iter()
                        .find_map(|x| {
                            if self.grid.is_obstacle(x) {
                                Some((Some(StopReason::Obstacle), Some(x)))
                            } else if by_robot(x) {
                                Some((Some(StopReason::Robot), Some(x)))
                            } else {
                                None
                            }
                        })
                        .unwrap_or((None, Some(c)))
                }
            },
            Some(c) => {
                let (dx, dy) = heading.delta();
                let sides = if heading.is_diagonal() {
                    let a = Cell::new((here.x as i64 + dx as i64) as u32, here.y);
                    let b = Cell::new(here.x, (here.y as i64 + dy as i64) as u32);
                    vec![a, b]
                } else {
                    Vec::new()
                };
                std::iter::once(c)
                    .chain(sides)
                    .find_map(|x| check(x).map(|why| (Some(why), Some(x))))
                    .unwrap_or((None, Some(c)))
            }
        };
        if let Some(by) = blocked {
            let pose = self.bodies[r].pose;
            let obs = self.observe(r, SenseEvent::Bumped { pose, into, by });
            if !obs.cells.is_empty() {
                match &mut out.observation {
                    Some(o) => o.cells.extend(obs.cells),
                    None => out.observation = Some(obs),
                }
            }
            self.finish(r, by, out);
            return;
        }
        let Some(next) = ahead else { return };
        let ticks = if heading.is_diagonal() {
            self.timing.diagonal()
        } else {
            self.timing.move_ticks
        };
        if wide {
            self.set_gain(here, next, r as u32);
        } else {
            self.set_occupant(next, r as u32);
        }
        self.bodies[r].entering = Some(next);
        self.bodies[r].busy_ticks += ticks;
        out.wake_in = Some(ticks);
    }

    fn finish(&mut self, r: usize, stop: StopReason, out: &mut BodyOutput) {
        let b = &mut self.bodies[r];
        b.stop_requested = false;
        match b.task.take() {
            Some(Task::Move { asked, done }) => out.acks.push(Ack::Moved { asked, done, stop }),
            Some(Task::Join { done, .. }) => out.acks.push(Ack::Joined {
                at: b.pose.cell,
                done,
                stop,
            }),
            Some(Task::Turn { heading }) => out.acks.push(Ack::Turned { heading }),
            None => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::CellState;

    fn grid(rows: &[&str]) -> Grid {
        let dims = Dims::new(rows[0].len() as u32, rows.len() as u32);
        let cells: Vec<bool> = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| c == '#'))
            .collect();
        Grid::from_cells(dims, &cells)
    }

    fn pose(x: u32, y: u32, h: Heading) -> Pose {
        Pose {
            cell: Cell::new(x, y),
            heading: h,
        }
    }

    /// Runs the body until it goes quiet, returning every ack.
    fn drive(w: &mut World, r: usize, order: Order) -> Vec<Ack> {
        let mut out = w.order(r, order);
        let mut acks = std::mem::take(&mut out.acks);
        while out.wake_in.is_some() {
            out = w.wake(r);
            acks.append(&mut out.acks);
        }
        acks
    }

    #[test]
    fn a_wall_read_free_is_known_once_bumped_into() {
        // A range sensor that reads every wall free: the robot walks into
        // one, and its bumper tells it what the sensor did not (without
        // that, a pilot plans into the same wall again and again).
        let g = grid(&["..#"]);
        let mut w = World::new(
            g,
            &[pose(0, 0, Heading::E)],
            Box::new(LineOfSightSensor::new(2.0)),
            BodyTiming::default(),
        );
        let noise = SensorNoise {
            false_free: 1.0,
            ..SensorNoise::default()
        };
        w.set_sensor_noise(noise, vec![rand::SeedableRng::seed_from_u64(1)]);
        let mut out = w.order(0, Order::Init);
        let seen = out.observation.take().unwrap().cells;
        assert!(
            seen.contains(&(Cell::new(2, 0), CellState::Free)),
            "{seen:?}"
        );
        // Every observation on the way, the last one being the bump's.
        let mut observed = Vec::new();
        out = w.order(0, Order::Move { cells: 3 });
        loop {
            observed.extend(out.observation.take());
            if out.wake_in.is_none() {
                break;
            }
            out = w.wake(0);
        }
        let bumped = observed
            .iter()
            .find(|o| o.cells.contains(&(Cell::new(2, 0), CellState::Obstacle)))
            .map(|o| o.pose.cell);
        assert_eq!(bumped, Some(Cell::new(1, 0)), "the bump told the truth");
    }

    #[test]
    fn move_stops_before_an_obstacle_and_says_how_far() {
        let g = grid(&["......#."]);
        let mut w = World::new(
            g,
            &[pose(0, 0, Heading::E)],
            Box::new(BumpSensor),
            BodyTiming::default(),
        );
        let acks = drive(&mut w, 0, Order::Move { cells: 10 });
        assert_eq!(
            acks,
            vec![Ack::Moved {
                asked: 10,
                done: 5,
                stop: StopReason::Obstacle
            }]
        );
        assert_eq!(w.pose(0).cell, Cell::new(5, 0));
        assert_eq!(w.distance(0), 5);
    }

    #[test]
    fn robots_are_obstacles_to_each_other() {
        let g = grid(&["....."]);
        let mut w = World::new(
            g,
            &[pose(0, 0, Heading::E), pose(3, 0, Heading::W)],
            Box::new(BumpSensor),
            BodyTiming::default(),
        );
        let acks = drive(&mut w, 0, Order::Move { cells: 4 });
        assert_eq!(
            acks,
            vec![Ack::Moved {
                asked: 4,
                done: 2,
                stop: StopReason::Robot
            }]
        );
    }

    #[test]
    fn robots_that_do_not_block_walk_through_each_other() {
        let g = grid(&["....."]);
        let mut w = World::new(
            g,
            &[pose(0, 0, Heading::E), pose(3, 0, Heading::W)],
            Box::new(BumpSensor),
            BodyTiming::default(),
        );
        w.set_robots_block(false);
        let acks = drive(&mut w, 0, Order::Move { cells: 4 });
        assert_eq!(
            acks,
            vec![Ack::Moved {
                asked: 4,
                done: 4,
                stop: StopReason::Done
            }]
        );
        // Robot 0 went past robot 1; robot 1 now walks back over robot 0's
        // way to the map's edge: an edge or a wall still stops a step.
        let acks = drive(&mut w, 1, Order::Move { cells: 4 });
        assert_eq!(
            acks,
            vec![Ack::Moved {
                asked: 4,
                done: 3,
                stop: StopReason::Obstacle
            }]
        );
        assert_eq!(w.pose(1).cell, Cell::new(0, 0));
    }

    #[test]
    fn join_turns_between_legs_and_refuses_a_wrong_target() {
        let g = grid(&["...", "...", "..."]);
        let mut w = World::new(
            g,
            &[pose(0, 0, Heading::E)],
            Box::new(BumpSensor),
            BodyTiming::default(),
        );
        let legs = vec![
            Leg {
                heading: Heading::E,
                cells: 2,
            },
            Leg {
                heading: Heading::S,
                cells: 2,
            },
        ];
        assert_eq!(
            drive(
                &mut w,
                0,
                Order::Join {
                    target: Cell::new(1, 1),
                    legs: legs.clone()
                }
            ),
            vec![Ack::Refused]
        );
        let acks = drive(
            &mut w,
            0,
            Order::Join {
                target: Cell::new(2, 2),
                legs,
            },
        );
        assert_eq!(
            acks,
            vec![Ack::Joined {
                at: Cell::new(2, 2),
                done: 4,
                stop: StopReason::Done
            }]
        );
        assert_eq!(w.pose(0), pose(2, 2, Heading::S));
        assert_eq!(w.busy_ticks(0), 5, "4 steps and one quarter turn");
    }

    #[test]
    fn stop_interrupts_after_the_step_in_progress() {
        let g = grid(&["......"]);
        let mut w = World::new(
            g,
            &[pose(0, 0, Heading::E)],
            Box::new(BumpSensor),
            BodyTiming::default(),
        );
        let out = w.order(0, Order::Move { cells: 5 });
        assert_eq!(out.wake_in, Some(1));
        assert!(w.order(0, Order::Stop).acks.is_empty());
        let out = w.wake(0);
        assert_eq!(
            out.acks,
            vec![
                Ack::Moved {
                    asked: 5,
                    done: 1,
                    stop: StopReason::Interrupted
                },
                Ack::Stopped
            ]
        );
    }

    #[test]
    fn diagonal_steps_need_both_side_cells_and_take_longer() {
        let g = grid(&["...", ".#.", "..."]);
        let eight = |p| {
            World::with_movement(
                g.clone(),
                &[p],
                Box::new(BumpSensor),
                BodyTiming::default(),
                Movement::Eight,
            )
        };
        // (0, 0) -> (1, 1) is into the wall itself.
        let mut w = eight(pose(0, 2, Heading::NE));
        assert_eq!(
            drive(&mut w, 0, Order::Move { cells: 1 }),
            vec![Ack::Moved {
                asked: 1,
                done: 0,
                stop: StopReason::Obstacle
            }]
        );
        // (0, 1) -> (1, 0) would cut the wall's corner: refused by the body.
        let mut w = eight(pose(0, 1, Heading::NE));
        assert_eq!(
            drive(&mut w, 0, Order::Move { cells: 1 }),
            vec![Ack::Moved {
                asked: 1,
                done: 0,
                stop: StopReason::Obstacle
            }]
        );
        // Along the open top-right: (1, 0) -> (2, 1) cuts (1, 1)? No: the
        // cells beside that step are (2, 0) and (1, 1): (1, 1) is the wall.
        let mut w = eight(pose(1, 0, Heading::SE));
        assert_eq!(
            drive(&mut w, 0, Order::Move { cells: 1 }),
            vec![Ack::Moved {
                asked: 1,
                done: 0,
                stop: StopReason::Obstacle
            }]
        );
        // An open diagonal: two ticks by default (ceil of sqrt 2).
        let g2 = grid(&["..", ".."]);
        let mut w = World::with_movement(
            g2,
            &[pose(0, 1, Heading::NE)],
            Box::new(BumpSensor),
            BodyTiming::default(),
            Movement::Eight,
        );
        assert_eq!(
            drive(&mut w, 0, Order::Move { cells: 1 }),
            vec![Ack::Moved {
                asked: 1,
                done: 1,
                stop: StopReason::Done
            }]
        );
        assert_eq!(w.pose(0).cell, Cell::new(1, 0));
        assert_eq!(w.busy_ticks(0), 2);
        // A 4-connected body refuses to face a diagonal.
        let mut w = World::new(
            grid(&[".."]),
            &[pose(0, 0, Heading::E)],
            Box::new(BumpSensor),
            BodyTiming::default(),
        );
        assert_eq!(
            drive(
                &mut w,
                0,
                Order::Turn {
                    heading: Heading::NE
                }
            ),
            vec![Ack::Refused]
        );
        assert_eq!(
            BodyTiming {
                move_ticks: 5,
                ..Default::default()
            }
            .diagonal(),
            8
        );
    }

    #[test]
    fn los_sensor_sees_walls_but_not_behind_them() {
        let g = grid(&[".....", "..#..", "....."]);
        let s = LineOfSightSensor::new(2.0);
        let mut out = Vec::new();
        s.sense(&g, SenseEvent::Start(pose(2, 0, Heading::N)), &mut out);
        assert!(out.contains(&(Cell::new(2, 1), CellState::Obstacle)));
        assert!(
            !out.iter().any(|(c, _)| *c == Cell::new(2, 2)),
            "hidden behind the wall"
        );
        assert!(out.contains(&(Cell::new(0, 0), CellState::Free)));
    }
}
