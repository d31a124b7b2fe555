//! Sensor models: which true cells a body learns when it starts, arrives or
//! bumps. Each model is a [`Sensor`]; a researcher adds one by
//! implementing the trait, without touching the engine. Sensors read the
//! true [`Grid`] (they are part of the world) and never see robots.

use super::Grid;
use crate::body::StopReason;
use crate::geom::{Cell, Pose};
use crate::ids::{RobotId, Tick};
use crate::map::CellState;

/// What just happened to a body, for a sensor to react to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SenseEvent {
    /// The body has just been initialised at `pose`.
    Start(Pose),
    /// The body has just arrived on `pose.cell`.
    Arrived(Pose),
    /// The body has just turned in place to `pose.heading` (only for a
    /// [`directional`](Sensor::directional) sensor).
    Turned(Pose),
    /// The body tried to step into `into` and could not.
    Bumped {
        /// Where the body stands.
        pose: Pose,
        /// The cell it could not enter (none past the map's edge).
        into: Option<Cell>,
        /// What stopped it.
        by: StopReason,
    },
}

impl SenseEvent {
    /// Where the body stands when it has just started, arrived or turned
    /// (a range sensor looks around then); `None` for a bump.
    pub fn standing(&self) -> Option<Pose> {
        match *self {
            SenseEvent::Start(p) | SenseEvent::Arrived(p) | SenseEvent::Turned(p) => Some(p),
            SenseEvent::Bumped { .. } => None,
        }
    }

    /// The body's pose, whatever happened.
    pub fn pose(&self) -> Pose {
        match *self {
            SenseEvent::Start(p) | SenseEvent::Arrived(p) | SenseEvent::Turned(p) => p,
            SenseEvent::Bumped { pose, .. } => pose,
        }
    }
}

/// Who senses and when, with a random stream of the robot's own for the
/// sensor (drawn from the scenario seed; untouched by the built-in
/// sensors, so a sensor that draws changes no other stream).
pub struct SenseContext<'a> {
    /// The robot whose body senses.
    pub robot: RobotId,
    /// Now.
    pub tick: Tick,
    /// The sensor's stream for this robot.
    pub rng: &'a mut rand_chacha::ChaCha8Rng,
}

/// A sensor model: which true cell states a body learns on an event.
/// Implement it to add a sensor without touching the engine.
pub trait Sensor: Send {
    /// A short name, for reports.
    fn name(&self) -> &'static str;
    /// Appends the cells observed on `event` to `out`.
    fn sense(&self, grid: &Grid, event: SenseEvent, out: &mut Vec<(Cell, CellState)>);
    /// [`sense`](Self::sense), told which robot senses, when, and given the
    /// robot's own stream for the sensor; what the world calls. The
    /// default ignores them and calls `sense`.
    fn sense_in(
        &self,
        grid: &Grid,
        event: SenseEvent,
        at: SenseContext<'_>,
        out: &mut Vec<(Cell, CellState)>,
    ) {
        let _ = at;
        self.sense(grid, event, out);
    }
    /// Whether it sees only where the body faces, so that a turn in place
    /// shows something new: the body senses again when a turn order ends
    /// ([`SenseEvent::Turned`]; the turn that opens a `Join` leg is
    /// followed by the leg's first step, which senses on arrival).
    /// Default: no (every built-in sensor sees all around).
    fn directional(&self) -> bool {
        false
    }
}

fn true_state(grid: &Grid, c: Cell) -> CellState {
    if grid.is_obstacle(c) {
        CellState::Obstacle
    } else {
        CellState::Free
    }
}

/// Sees every cell within `radius` (Euclidean, between cell centres) whose
/// centre is in line of sight, obstacles included.
#[derive(Clone, Debug)]
pub struct LineOfSightSensor {
    radius: f64,
    /// Offsets inside the disc, nearest first (computed once).
    offsets: Vec<(i32, i32)>,
}

impl LineOfSightSensor {
    /// Every cell within `radius` (between centres) in line of sight.
    pub fn new(radius: f64) -> Self {
        let r = radius.max(0.0).floor() as i32;
        let r2 = radius * radius;
        let mut offsets = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                if ((dx * dx + dy * dy) as f64) <= r2 {
                    offsets.push((dx, dy));
                }
            }
        }
        offsets.sort_by_key(|&(dx, dy)| (dx * dx + dy * dy, dy, dx));
        LineOfSightSensor { radius, offsets }
    }
    /// Its radius, in cells.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl Sensor for LineOfSightSensor {
    fn name(&self) -> &'static str {
        "line_of_sight"
    }
    fn sense(&self, grid: &Grid, event: SenseEvent, out: &mut Vec<(Cell, CellState)>) {
        let Some(pose) = event.standing() else {
            return; // a bump: nothing new from where it stands
        };
        sense_offsets(grid, pose.cell, &self.offsets, out);
    }
}

/// The cells at `offsets` from `at`, inside the map and in line of sight,
/// in the offsets' order.
fn sense_offsets(grid: &Grid, at: Cell, offsets: &[(i32, i32)], out: &mut Vec<(Cell, CellState)>) {
    let (w, h) = (grid.dims().width as i64, grid.dims().height as i64);
    for &(dx, dy) in offsets {
        let (x, y) = (at.x as i64 + dx as i64, at.y as i64 + dy as i64);
        if x < 0 || y < 0 || x >= w || y >= h {
            continue;
        }
        let c = Cell::new(x as u32, y as u32);
        if grid.line_of_sight(at, c) {
            out.push((c, true_state(grid, c)));
        }
    }
}

/// The study's robot: no range sensor. It learns the cells it stands on and
/// the obstacle it bumps into, nothing else.
#[derive(Clone, Copy, Debug, Default)]
pub struct BumpSensor;

impl Sensor for BumpSensor {
    fn name(&self) -> &'static str {
        "bump"
    }
    fn sense(&self, grid: &Grid, event: SenseEvent, out: &mut Vec<(Cell, CellState)>) {
        match event {
            SenseEvent::Start(p) | SenseEvent::Arrived(p) | SenseEvent::Turned(p) => {
                out.push((p.cell, CellState::Free))
            }
            SenseEvent::Bumped {
                into: Some(c),
                by: StopReason::Obstacle,
                ..
            } => out.push((c, true_state(grid, c))),
            SenseEvent::Bumped { .. } => {}
        }
    }
}

/// Straight rays from the robot's cell, as grid simulators see (the peer
/// multiagent-exploration's "view": 8 rays of 2 cells). Each ray sees the
/// cells along it up to `range` steps and stops at the first obstacle,
/// which it sees. The robot's own cell is seen too.
///
/// A diagonal ray between two obstacles that touch at a corner: with
/// `corners: false` (the peer's) it passes between them; with `true` it
/// stops there, as [`LineOfSightSensor`] does.
///
/// ```
/// use essaim::geom::{Cell, Dims, Heading, Pose};
/// use essaim::world::{Grid, RaySensor, SenseEvent, Sensor};
///
/// let open = Grid::from_cells(Dims::new(9, 9), &[false; 81]);
/// let star = RaySensor::new(8, 2, false);
/// let mut seen = Vec::new();
/// let pose = Pose { cell: Cell::new(4, 4), heading: Heading::E };
/// star.sense(&open, SenseEvent::Start(pose), &mut seen);
/// assert_eq!(seen.len(), 17); // its cell and 8 rays of 2
/// ```
#[derive(Clone, Copy, Debug)]
pub struct RaySensor {
    count: u8,
    range: u32,
    corners: bool,
}

impl RaySensor {
    /// `count` is 4 (the axes) or 8 (axes and diagonals; any other count is
    /// read as 8: the scenario refuses it first).
    pub fn new(count: u8, range: u32, corners: bool) -> Self {
        RaySensor {
            count,
            range,
            corners,
        }
    }
}

/// Ray directions: the axes first (E, S, W, N), then the diagonals.
const RAYS: [(i32, i32); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
];

impl Sensor for RaySensor {
    fn name(&self) -> &'static str {
        "rays"
    }
    fn sense(&self, grid: &Grid, event: SenseEvent, out: &mut Vec<(Cell, CellState)>) {
        let Some(pose) = event.standing() else {
            return; // a bump: nothing new from where it stands
        };
        let dims = grid.dims();
        let inside = |x: i64, y: i64| {
            (x >= 0 && y >= 0 && x < dims.width as i64 && y < dims.height as i64)
                .then(|| Cell::new(x as u32, y as u32))
        };
        out.push((pose.cell, true_state(grid, pose.cell)));
        let rays = if self.count == 4 { 4 } else { 8 };
        for &(dx, dy) in &RAYS[..rays] {
            let (mut x, mut y) = (pose.cell.x as i64, pose.cell.y as i64);
            for _ in 0..self.range {
                if self.corners && dx != 0 && dy != 0 {
                    let side = |x, y| inside(x, y).is_none_or(|c| grid.is_obstacle(c));
                    if side(x + dx as i64, y) && side(x, y + dy as i64) {
                        break;
                    }
                }
                x += dx as i64;
                y += dy as i64;
                let Some(c) = inside(x, y) else { break };
                let st = true_state(grid, c);
                out.push((c, st));
                if st == CellState::Obstacle {
                    break;
                }
            }
        }
    }
}

/// Every cell of the square of side `2·half + 1` around the robot whose
/// centre is in line of sight (Explore-Bench's window), nearest first.
#[derive(Clone, Debug)]
pub struct SquareSensor {
    offsets: Vec<(i32, i32)>,
}

impl SquareSensor {
    /// The (2·half + 1)² square around the robot, in line of sight.
    pub fn new(half: u32) -> Self {
        let h = half as i32;
        let mut offsets: Vec<(i32, i32)> = (-h..=h)
            .flat_map(|dy| (-h..=h).map(move |dx| (dx, dy)))
            .collect();
        offsets.sort_by_key(|&(dx, dy)| (dx * dx + dy * dy, dy, dx));
        SquareSensor { offsets }
    }
}

impl Sensor for SquareSensor {
    fn name(&self) -> &'static str {
        "square"
    }
    fn sense(&self, grid: &Grid, event: SenseEvent, out: &mut Vec<(Cell, CellState)>) {
        let Some(pose) = event.standing() else {
            return; // a bump: nothing new from where it stands
        };
        sense_offsets(grid, pose.cell, &self.offsets, out);
    }
}
