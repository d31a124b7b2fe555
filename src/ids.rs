//! The vocabulary every layer shares: virtual time and robot numbers.
//!
//! Owns these two names only, so that the world, the radio, the pilots and
//! the engine can all speak of ticks and robots without importing each
//! other. Depends on nothing.

/// Virtual time, in ticks. The engine's queue is keyed by (tick, insertion
/// number); no floats reach a key.
pub type Tick = u64;

/// A robot's number in a run, from 0: robot 0 is the first of the
/// scenario's `robots`.
pub type RobotId = u32;
