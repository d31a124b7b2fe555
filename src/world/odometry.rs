//! Odometry drift (`body: (slip: p, heading_error: q)`): where each body
//! believes it is, against where it is. The world moves a body by the
//! truth; its acknowledgements and what it reports seeing are in the
//! frame of its belief, as a real robot that integrates its own wheel
//! counts would report them. Owned by the [`World`](super::World); it may
//! not reach the pilots.
//!
//! The sensor is taken to read in the world's axes (a compass on the
//! body): a wrong belief about the heading shows as cells seen at the
//! wrong place, shifted with the believed position, not turned.

use crate::body::Observation;
use crate::geom::{Cell, Dims, Movement, Pose};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// What each body believes, and the draws that make it wrong.
pub(super) struct Odometry {
    slip: f64,
    heading_error: f64,
    /// A heading error is a quarter turn with 4-connected movement (a
    /// diagonal heading cannot be driven), an eighth with 8.
    error_eighths: i32,
    /// Per robot: the believed pose, and how far the true heading is
    /// turned from the believed one (eighths, clockwise).
    believed: Vec<Pose>,
    bias: Vec<i32>,
    rng: Vec<ChaCha8Rng>,
}

impl Odometry {
    pub(super) fn new(
        slip: f64,
        heading_error: f64,
        movement: Movement,
        starts: &[Pose],
        rng: Vec<ChaCha8Rng>,
    ) -> Self {
        Odometry {
            slip,
            heading_error,
            error_eighths: if movement == Movement::Eight { 1 } else { 2 },
            believed: starts.to_vec(),
            bias: vec![0; starts.len()],
            rng,
        }
    }

    pub(super) fn believed(&self, r: usize) -> Pose {
        self.believed[r]
    }

    /// How far the true heading is turned from the believed one.
    pub(super) fn bias(&self, r: usize) -> i32 {
        self.bias[r]
    }

    /// Does this cell step slip? One draw per step, from the robot's own
    /// stream, only when slip is possible.
    pub(super) fn slips(&mut self, r: usize) -> bool {
        self.slip > 0.0 && self.rng[r].random::<f64>() < self.slip
    }

    /// A turn to the believed heading `to` is over: the belief is `to`,
    /// and with probability `heading_error` the truth ends up a step off
    /// either way. Returns the new bias.
    pub(super) fn turned(&mut self, r: usize, to: crate::geom::Heading) -> i32 {
        self.believed[r].heading = to;
        if self.heading_error > 0.0 && self.rng[r].random::<f64>() < self.heading_error {
            let way = if self.rng[r].random::<bool>() { 1 } else { -1 };
            self.bias[r] += way * self.error_eighths;
        }
        self.bias[r]
    }

    /// The body believes it made one cell step along its believed heading
    /// (it stays where it believes it is at the map's edge).
    pub(super) fn stepped(&mut self, r: usize, dims: Dims) {
        let b = &mut self.believed[r];
        if let Some(n) = b.cell.step(b.heading, dims) {
            b.cell = n;
        }
    }

    /// Cells between the believed and the true cell (Manhattan).
    pub(super) fn error(&self, r: usize, truth: Cell) -> u32 {
        self.believed[r].cell.manhattan(truth)
    }
}

/// What a body reports seeing, moved from where it truly was (`obs.pose`)
/// to where it believes it was (`believed`): every cell shifted by the
/// same offset, those that fall off the map dropped.
pub fn to_believed_frame(obs: &mut Observation, believed: Pose, dims: Dims) {
    let dx = believed.cell.x as i64 - obs.pose.cell.x as i64;
    let dy = believed.cell.y as i64 - obs.pose.cell.y as i64;
    obs.pose = believed;
    if dx == 0 && dy == 0 {
        return;
    }
    obs.cells.retain_mut(|(c, _)| {
        let (x, y) = (c.x as i64 + dx, c.y as i64 + dy);
        let inside = x >= 0 && y >= 0 && x < dims.width as i64 && y < dims.height as i64;
        if inside {
            *c = Cell::new(x as u32, y as u32);
        }
        inside
    });
}
