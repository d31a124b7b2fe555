//! # essaim: reproducible multi-robot exploration
//!
//! A swarm of robots maps an unknown grid with no central computer. Each
//! robot runs its own controller (a *pilot*, the study's PIL), keeps its own
//! map (a state-based CRDT) and talks to the others over a short-range radio
//! (NET). Its body (ROB) takes `move`, `turn` and `join` orders and answers
//! with what really happened. The whole swarm runs in one thread, stepped by
//! a seeded discrete-event queue, so a run is a pure function of its
//! scenario and seed, and its `trace_hash` proves it.
//!
//! ## Run a scenario
//!
//! ```
//! use essaim::{Scenario, Simulation};
//!
//! let scenario = Scenario::from_file("scenarios/corridor.ron")?;
//! let run = Simulation::new(&scenario)?.run();
//! assert!(run.outcome.completed);
//! assert_eq!(run.outcome.explored_fraction, 1.0);
//! // Same scenario, same seed: the same run, event for event.
//! let again = Simulation::new(&scenario)?.run();
//! assert_eq!(run.outcome.trace_hash, again.outcome.trace_hash);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Where things live
//!
//! | module | owns |
//! |---|---|
//! | [`engine`] | event queue, run loop, RNG streams, the true world's mutation |
//! | [`Simulation`] | one run of a scenario, assembled from its world, pilots and radio |
//! | [`ids`], [`geom`] | the shared vocabulary: ticks, robot numbers, cells, headings, poses |
//! | [`world`] | ground-truth grid, robot bodies, sensor models, the radio channel's physics ([`world::channel`]) |
//! | [`body`] | orders, acknowledgements, observations, legs, body timing (the PIL ↔ ROB vocabulary) |
//! | [`map`] | the cell lattice, bit-packed local map (CRDT), deltas, frontiers |
//! | [`pilot`] | per-robot controllers, a file per concern: decisions, orders and acks, traffic, isolation, peers, broadcasts |
//! | [`cost`] | distance fields, A*, the naive per-pair reference, the cost oracle (a file each) |
//! | [`strategy`] | the [`Strategy`](strategy::Strategy) trait and the name registry |
//! | [`net`] | messages and dissemination protocols (what runs inside a pilot) |
//! | [`scenario`] | RON schema, map importers, validation errors |
//! | [`serve`] | the robots behind TCP for external pilots: sessions, the pilots' radio relay, the run |
//! | [`viewer`], [`ui`] | the HTML replay of a run; the scenario editor served to a browser (`essaim ui`) |
//! | [`metrics`], [`trace`] | outcome, coverage bookkeeping, event log and hash |
//! | [`report`], [`picture`], [`experiment`], [`sweep`] | tables, CSV, pictures and plots; compare and sweep runs |
//!
//! The `essaim` binary (`src/main.rs`, one file per command under
//! `src/cli/commands/`) is a thin layer over these: it parses, calls and
//! prints. `ARCHITECTURE.md` has the layers and the rules between them,
//! and `essaim::prelude` the names most programs need.
//!
//! A pilot is handed only its own acknowledgements, observations, received
//! messages and timers (see [`pilot::Input`]), so a strategy cannot read the
//! true world or another robot's state: the types do not reach them.
//!
//! ## Plug in your own
//!
//! Strategies ([`Simulation::with_strategy`] for one run, or
//! [`strategy::register`] by name for every entry point), dissemination protocols
//! ([`Simulation::with_protocol`]), channel models
//! ([`Simulation::with_channel`]) and sensors ([`Simulation::with_sensor`])
//! are traits; the engine does not change. `examples/custom_strategy.rs`
//! and `examples/custom_protocol.rs` are complete ones.

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![warn(clippy::self_named_module_files)]

pub mod action;
pub mod body;
#[cfg(feature = "cli")]
pub mod cli;
pub mod cost;
pub mod engine;
pub mod experiment;
pub mod geom;
pub mod ids;
pub mod map;
pub mod metrics;
pub mod names;
pub mod net;
#[cfg(feature = "pictures")]
pub mod picture;
pub mod pilot;
pub mod report;
pub mod scenario;
#[cfg(feature = "servers")]
pub mod serve;
mod simulation;
pub mod strategy;
pub mod sweep;
pub mod trace;
pub mod trail;
#[cfg(feature = "servers")]
pub mod ui;
pub mod viewer;
pub mod world;

pub use engine::Finished;
// The crates whose types the public API shows: a strategy's random stream
// (`rand_chacha::ChaCha8Rng` and `rand`'s traits to draw from it) and cost
// matrices (`nalgebra::DMatrix`), at the versions essaim was built with.
pub use metrics::Outcome;
pub use nalgebra;
pub use rand;
pub use rand_chacha;
pub use scenario::{Scenario, ScenarioError};
pub use simulation::Simulation;

/// The README's and the guide's Rust examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
#[doc = include_str!("../docs/guide/rust.md")]
pub struct ReadmeDoctests;

/// The names most programs that run essaim need, in one `use`:
/// `use essaim::prelude::*;`.
pub mod prelude {
    pub use crate::Finished;
    pub use crate::ids::{RobotId, Tick};
    pub use crate::metrics::{EndReason, Outcome};
    pub use crate::net::Protocol;
    pub use crate::scenario::{RobotsSpec, Scenario, ScenarioError};
    pub use crate::simulation::Simulation;
    pub use crate::strategy::{Decision, DecisionContext, Strategy};
    pub use crate::world::Sensor;
}
