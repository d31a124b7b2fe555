//! The integration tests, one binary with a module per topic (as cargo and
//! ripgrep do): one link step instead of one per file, and one process
//! whose tests share the machine's cores.
//!
//! Each module opens with what it checks. Shared helpers are in
//! `tests/common/`.

#[path = "../common/mod.rs"]
mod common;

mod actions;
mod cli;
mod commanded;
mod costs;
mod crdt;
mod decisions;
mod determinism;
mod errors;
mod fields;
mod figures;
mod imports;
mod isolation;
mod keep_nearest;
mod layout;
mod movingai;
mod noise;
mod occupancy;
mod odometry;
mod outcomes;
mod outputs;
mod pool;
mod radio;
mod random_scenarios;
mod registry;
mod results;
mod scenarios;
mod schedule;
mod sensors;
mod stepping;
mod sweep;
mod team_waves;
mod wide;
