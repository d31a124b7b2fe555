//! What a body learns at an event: the sensor's reading (told the robot
//! and the tick, with the robot's own stream), the wall a bumper felt, the
//! misreadings of a noisy sensor and the cells a wide body stands on.
//! Owns the assembly of an observation; the sensor models are in
//! `sensor.rs`, the bodies' motion in the parent.

use super::{Observation, SenseContext, SenseEvent, World};

impl World {
    /// Each robot's stream for its sensor, one per robot in id order (the
    /// run's: [`engine::sensor_stream`](crate::engine::sensor_stream) of
    /// the scenario seed).
    pub fn set_sensor_streams(&mut self, streams: Vec<rand_chacha::ChaCha8Rng>) {
        debug_assert_eq!(streams.len(), self.bodies.len());
        self.sensor_streams = streams;
    }

    /// The tick now, for the sensor's [`SenseContext`].
    pub fn set_tick(&mut self, tick: crate::ids::Tick) {
        self.tick = tick;
    }

    pub(super) fn observe(&mut self, r: usize, event: SenseEvent) -> Observation {
        let pose = event.pose();
        let mut cells = self.spare_cells.pop().unwrap_or_default();
        cells.clear();
        let at = SenseContext {
            robot: r as crate::ids::RobotId,
            tick: self.tick,
            rng: &mut self.sensor_streams[r],
        };
        self.sensor.sense_in(&self.grid, event, at, &mut cells);
        // Every body has a bumper: the wall it ran into is known to be one,
        // whatever its range sensor said of it (with a perfect range
        // sensor a robot never runs into a wall it has not seen).
        if let SenseEvent::Bumped {
            into: Some(c),
            by: crate::body::StopReason::Obstacle,
            ..
        } = event
            && !cells.iter().any(|&(x, _)| x == c)
        {
            cells.push((c, crate::map::CellState::Obstacle));
        }
        // A range reading may be wrong; where the body stands, and what it
        // bumped into, it knows.
        if let (Some((noise, streams)), Some(at)) = (&mut self.noise, event.standing()) {
            let rng = &mut streams[r];
            for (c, s) in cells.iter_mut() {
                if *c != at.cell {
                    let (dx, dy) = (c.x.abs_diff(at.cell.x), c.y.abs_diff(at.cell.y));
                    let d = f64::from(dx * dx + dy * dy).sqrt();
                    *s = noise.read(*s, d, rng);
                }
            }
        }
        // A wide body stands on all of its cells: they are free.
        let half = self.timing.half();
        if half > 0
            && let Some(cover) = self.grid.footprint(pose.cell, half)
        {
            for c in cover {
                match cells.iter_mut().find(|(x, _)| *x == c) {
                    Some(e) => e.1 = crate::map::CellState::Free,
                    None => cells.push((c, crate::map::CellState::Free)),
                }
            }
        }
        Observation { pose, cells }
    }
}
