//! The tests of the servers and pages: `essaim serve` over TCP with pilot
//! processes, `essaim ui` without a browser, and the replay page and the
//! editor in headless Chromium. A binary of their own because some of them
//! measure wall-clock shares and latencies, which the CPU-bound tests of
//! `tests/integration` would disturb if they ran alongside.

#[path = "../common/mod.rs"]
mod common;

mod browser;
mod serve;
mod ui;
