//! The served run as a whole: the wall clock turned into ticks, the trace,
//! coverage bookkeeping as bodies move, the status line, waiting for the
//! end, and the outcome in the simulator's terms. It may not speak the
//! pilots' protocol.

use super::{Core, ServeReport, Server, Shared, TraceLine};
use crate::body::{Ack, StopReason};
use crate::engine::Finished;
use crate::geom::Pose;
use crate::map::{CellState, LocalMap};
use crate::metrics::{EndReason, Outcome, RobotOutcome, RunMeasures};
use crate::world::BodyOutput;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

impl Core {
    pub(super) fn tick(&self) -> u64 {
        self.start.elapsed().as_millis() as u64 / self.cfg.tick_ms.max(1)
    }

    pub(super) fn log(&self, s: &mut Shared, event: &str, robot: Option<usize>, text: &str) {
        let line = TraceLine {
            wall_ms: self.start.elapsed().as_millis() as u64,
            tick: self.tick(),
            event,
            robot,
            text,
        };
        use std::hash::Hasher;
        s.hasher.write(event.as_bytes());
        s.hasher.write(text.as_bytes());
        let closing = matches!(event, "radio-counts" | "end");
        if s.trace.is_none() || (s.trace_full && !closing) {
            return;
        }
        let mut bytes = serde_json::to_vec(&line).unwrap_or_default();
        bytes.push(b'\n');
        if !closing && s.trace_bytes + bytes.len() as u64 > self.cfg.trace_limit {
            s.trace_full = true;
            let full = TraceLine {
                event: "trace-full",
                text: &format!(
                    "the trace reached {} bytes: no more lines but the closing counts",
                    self.cfg.trace_limit
                ),
                ..line
            };
            bytes = serde_json::to_vec(&full).unwrap_or_default();
            bytes.push(b'\n');
        }
        s.trace_bytes += bytes.len() as u64;
        if let Some(t) = &mut s.trace {
            let _ = t.write_all(&bytes);
        }
    }

    pub(super) fn record(&self, s: &mut Shared, r: usize, out: &BodyOutput) {
        if let Some(obs) = &out.observation {
            let tick = self.tick();
            for &(c, _) in &obs.cells {
                let i = self.dims.index(c);
                if !s.known[i] {
                    s.known[i] = true;
                    if s.reachable[i] {
                        s.known_reachable += 1;
                        if s.known_reachable == s.reachable_total && s.makespan.is_none() {
                            s.makespan = Some(tick);
                        }
                    }
                }
            }
        }
        for a in &out.acks {
            if let Ack::Moved {
                stop: StopReason::Robot,
                ..
            }
            | Ack::Joined {
                stop: StopReason::Robot,
                ..
            } = a
            {
                s.robot_stops[r] += 1;
                let at = s.world.pose(r);
                self.log(
                    s,
                    "blocked",
                    Some(r),
                    &format!(
                        "a robot stopped the step from {} heading {:?}",
                        at.cell, at.heading
                    ),
                );
            }
        }
        let here = s.world.pose(r).cell;
        if s.paths[r].last() != here {
            s.paths[r].push(here);
        }
    }
}

impl Server {
    /// A one-line status: connections, orders, explored fraction.
    pub fn status(&self) -> String {
        let s = self.core.shared.lock().expect("no panic holds the lock");
        let connected = s.connected.iter().filter(|&&c| c).count();
        let explored = if s.reachable_total == 0 {
            1.0
        } else {
            s.known_reachable as f64 / s.reachable_total as f64
        };
        format!(
            "tick {:>7}  robots connected {}/{}  orders served {}  radio lines {}  explored {:.1}%",
            self.core.tick(),
            connected,
            s.connected.len(),
            s.orders,
            s.radio.iter().map(|c| c.sent).sum::<u64>(),
            100.0 * explored
        )
    }

    /// The explored fraction so far.
    pub fn explored_fraction(&self) -> f64 {
        let s = self.core.shared.lock().expect("no panic holds the lock");
        if s.reachable_total == 0 {
            1.0
        } else {
            s.known_reachable as f64 / s.reachable_total as f64
        }
    }

    /// Blocks until `stop` is set, or (with `idle_exit`) until no order
    /// came that long after the first order, printing the status.
    pub fn wait(&self, stop: &AtomicBool) {
        use std::io::IsTerminal;
        let tty = self.core.cfg.status && std::io::stderr().is_terminal();
        loop {
            std::thread::sleep(Duration::from_millis(100));
            if tty {
                eprint!("\r{}", self.status());
            }
            if stop.load(Ordering::SeqCst) {
                break;
            }
            if let Some(idle) = self.core.cfg.idle_exit {
                let last = self
                    .core
                    .shared
                    .lock()
                    .expect("no panic holds the lock")
                    .last_activity;
                if last.is_some_and(|t| t.elapsed() >= idle) {
                    break;
                }
            }
        }
        if tty {
            eprintln!();
        }
    }

    /// Stops everything and reports, like `essaim run`.
    pub fn finish(mut self) -> ServeReport {
        self.core.stop.store(true, Ordering::SeqCst);
        for c in &mut self.children {
            let _ = c.kill();
            let _ = c.wait();
        }
        for cur in &self.core.current {
            if let Ok(mut g) = cur.lock()
                && let Some(s) = g.take()
            {
                let _ = s.shutdown(std::net::Shutdown::Both);
            }
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        let tick = self.core.tick();
        let mut s = self.core.shared.lock().expect("no panic holds the lock");
        for k in 0..s.radio.len() {
            let c = s.radio[k];
            let text = format!(
                "radio lines: {} sent; copies {} delivered, {} lost, {} out of range, {} not read, {} undelivered",
                c.sent, c.delivered, c.lost, c.out_of_range, c.not_read, c.undelivered
            );
            self.core.log(&mut s, "radio-counts", Some(k), &text);
        }
        self.core.log(&mut s, "end", None, "server stopped");
        if let Some(t) = &mut s.trace {
            let _ = t.flush();
        }
        let n = s.world.robot_count();
        let per_robot: Vec<RobotOutcome> = (0..n)
            .map(|r| RobotOutcome {
                id: r as u32,
                distance: s.world.distance(r),
                idle_ticks: tick.saturating_sub(s.world.busy_ticks(r)),
                decisions: 0,
                target_changes: 0,
                oscillations: 0,
                messages_received: s.received[r],
                yields: 0,
                // External pilots keep their maps to themselves.
                map_false_free: 0,
                map_false_obstacle: 0,
                map_conflicts: 0,
                pose_error: 0,
            })
            .collect();
        let explored = if s.reachable_total == 0 {
            1.0
        } else {
            s.known_reachable as f64 / s.reachable_total as f64
        };
        use std::hash::Hasher;
        let measures = RunMeasures {
            scenario: self.scenario.name.clone(),
            strategy: "external pilots".into(),
            seed: self.scenario.seed,
            reason: if explored == 1.0 {
                EndReason::Complete
            } else {
                EndReason::Stalled
            },
            makespan_ticks: s.makespan,
            finished_ticks: tick,
            explored_fraction: explored,
            reachable_cells: s.reachable_total,
            unreachable_cells: (s.world.grid().free_count() as u64)
                .saturating_sub(s.reachable_total),
            messages_sent: s.radio.iter().map(|c| c.sent).sum(),
            messages_relayed: 0,
            messages_delivered: s.radio.iter().map(|c| c.delivered).sum(),
            bytes_sent: s.radio_bytes,
            messages_dropped: s
                .radio
                .iter()
                .map(|c| c.lost + c.not_read + c.undelivered)
                .sum(),
            duplicates_received: 0,
            // External pilots keep their maps to themselves.
            final_divergence: 0.0,
            mean_divergence: 0.0,
            overlap_cells: 0,
            map_wrong: [0; 3],
            pose_error_max: 0,
            events: s.orders,
            trace_hash: format!("{:016x}", s.hasher.finish()),
        };
        let outcome = Outcome::new(measures, per_robot);
        let dims = self.core.dims;
        let grid = s.world.grid().clone();
        let union = LocalMap::with_prior(
            dims,
            (0..dims.len()).filter(|&i| s.known[i]).map(|i| {
                let c = dims.cell(i);
                (
                    c,
                    if grid.is_obstacle(c) {
                        CellState::Obstacle
                    } else {
                        CellState::Free
                    },
                )
            }),
        );
        let poses: Vec<Pose> = (0..n).map(|r| s.world.pose(r)).collect();
        let finished = Finished {
            outcome: outcome.clone(),
            maps: vec![union],
            poses,
            paths: s.paths.clone(),
            coverage: None,
        };
        ServeReport {
            outcome,
            finished,
            junk: s.junk,
            refused: s.refused,
            trace_full: s.trace_full,
            radio: s.radio.clone(),
            robot_stops: s.robot_stops.clone(),
        }
    }
}
