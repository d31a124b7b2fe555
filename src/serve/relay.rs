//! The pilots' processes and the radio relay between them: each line a
//! pilot writes on its standard output goes through the scenario's radio
//! model (from the true positions at send time) and, after the latency, to
//! the standard input of every pilot that hears it. It may not touch a
//! pilot's TCP session.
//!
//! ```text
//!  pilot k stdout ─▶ reader k ─(radio model)─▶ latency heap ─▶ queue j (bounded) ─▶ writer j ─▶ pilot j stdin
//! ```
//!
//! One writer thread per receiving pilot, behind a bounded queue: a pilot
//! that stops reading blocks only its own writer, and the lines it does not
//! take are counted (`not_read`), never waited for. A writer holds lines
//! until its robot has answered `init`, so that a pilot started with the
//! others never takes a radio line for its own start-up answers.

use super::{ServeError, Server, protocol};
use crate::geom::Cell;
use crate::ids::RobotId;
use crate::world::{Channel, Reception, Transmission};
use std::collections::BinaryHeap;
use std::io::{BufRead, BufReader, Write};
use std::process::{ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

/// A radio line waiting for its latency.
#[derive(PartialEq, Eq)]
struct Pending {
    due: Instant,
    seq: u64,
    from: usize,
    to: usize,
    line: String,
}

/// Lines queued for one pilot (at about 100 bytes a line, 64 KiB, what a
/// pipe itself holds): beyond that the pilot is not reading.
const QUEUE_LINES: usize = 640;

impl Ord for Pending {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (o.due, o.seq).cmp(&(self.due, self.seq))
    }
}

impl PartialOrd for Pending {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Server {
    pub(super) fn start_pilots(&mut self, template: &str) -> Result<(), ServeError> {
        let n = self.scenario.starts.len();
        let mut stdins: Vec<Option<ChildStdin>> = Vec::new();
        let mut stdouts = Vec::new();
        for k in 0..n {
            let (x, y) = protocol::to_pilot(self.scenario.starts[k].cell, self.core.dims);
            let line = template
                .replace("{id}", &k.to_string())
                .replace("{n}", &n.to_string())
                .replace("{count}", &n.to_string())
                .replace("{x}", &x.to_string())
                .replace("{y}", &y.to_string())
                .replace("{host}", &self.addrs[k].ip().to_string())
                .replace("{port}", &self.addrs[k].port().to_string());
            let mut words = line.split_whitespace();
            let prog = words
                .next()
                .ok_or_else(|| ServeError::Invalid("--pilot is empty".into()))?;
            let mut child = Command::new(prog)
                .args(words)
                .env("QT_QPA_PLATFORM", "offscreen")
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::inherit())
                .spawn()
                .map_err(|source| ServeError::Pilot {
                    robot: k,
                    command: line.clone(),
                    source,
                })?;
            stdins.push(child.stdin.take());
            stdouts.push(child.stdout.take());
            self.children.push(child);
        }
        // The relay: lines wait for the radio latency, then go to the
        // receivers in range of the sender (true positions at send time).
        let (tx, rx) = mpsc::channel::<Pending>();
        // One writer per pilot, behind a bounded queue.
        let mut queues = Vec::new();
        for (k, stdin) in stdins.into_iter().enumerate() {
            let (qtx, qrx) = mpsc::sync_channel::<(usize, String)>(QUEUE_LINES);
            queues.push(qtx);
            let core = Arc::clone(&self.core);
            self.threads
                .push(std::thread::spawn(move || writer(core, k, stdin, qrx)));
        }
        let core = Arc::clone(&self.core);
        self.threads.push(std::thread::spawn(move || {
            let mut heap: BinaryHeap<Pending> = BinaryHeap::new();
            while !core.stop.load(Ordering::SeqCst) {
                let wait = heap.peek().map_or(Duration::from_millis(50), |p| {
                    p.due.saturating_duration_since(Instant::now())
                });
                match rx.recv_timeout(wait.min(Duration::from_millis(50))) {
                    Ok(p) => heap.push(p),
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        if heap.is_empty() {
                            break;
                        }
                    }
                }
                while heap.peek().is_some_and(|p| p.due <= Instant::now()) {
                    let p = heap.pop().expect("peeked");
                    // Under the lock, with the stop read there: a writer
                    // counts what is left in its queue under the same lock
                    // once it stops, so a copy is in the queue then or
                    // counted here, never neither.
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    if core.stop.load(Ordering::SeqCst) {
                        s.radio[p.from].undelivered += 1;
                    } else if queues[p.to].try_send((p.from, p.line)).is_err() {
                        // Never waits: a full queue is a pilot not reading.
                        s.radio[p.from].not_read += 1;
                    }
                }
            }
            // Stopped: what is still on its way is undelivered.
            let mut s = core.shared.lock().expect("no panic holds the lock");
            for p in heap.into_iter().chain(rx.try_iter()) {
                s.radio[p.from].undelivered += 1;
            }
        }));
        // The scenario's whole radio model (range, line of sight, loss,
        // jitter, bandwidth, blackouts), drawing from the channel stream of
        // the scenario's seed; a served run is still not deterministic,
        // since lines arrive when the pilots' processes write them.
        let radio = Arc::new(Mutex::new((
            self.scenario.comm.radio(),
            crate::engine::channel_stream(self.scenario.seed),
        )));
        let seq = Arc::new(AtomicU64::new(0));
        for (k, out) in stdouts.into_iter().enumerate() {
            let Some(out) = out else { continue };
            let core = Arc::clone(&self.core);
            let tx = tx.clone();
            let seq = Arc::clone(&seq);
            let radio = Arc::clone(&radio);
            self.threads.push(std::thread::spawn(move || {
                let reader = BufReader::new(out);
                for line in reader.lines() {
                    let Ok(line) = line else { break };
                    let line: String = line.chars().take(protocol::MAX_MESSAGE).collect();
                    // The lock is held until every copy is counted or on
                    // its way to the relay, which counts what it holds
                    // under the same lock once it stops.
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    s.radio[k].sent += 1;
                    s.radio_bytes += line.len() as u64 + 1;
                    // Not activity for `idle_exit`: the study's pilot
                    // chatters every 500 ms for ever, done or not.
                    core.log(&mut s, "radio", Some(k), &line);
                    let others: Vec<(RobotId, Cell)> = (0..s.world.robot_count())
                        .filter(|&j| j != k)
                        .map(|j| (j as RobotId, s.world.pose(j).cell))
                        .collect();
                    if core.stop.load(Ordering::SeqCst) {
                        // Written as the server stops: cut, every copy.
                        s.radio[k].undelivered += others.len() as u64;
                        continue;
                    }
                    let receptions: Vec<Reception> = {
                        let tx = Transmission {
                            tick: core.tick(),
                            from: k as RobotId,
                            at: s.world.pose(k).cell,
                            bytes: line.len() + 1,
                        };
                        let mut out = Vec::new();
                        let mut r = radio.lock().expect("no panic holds the lock");
                        let (radio, rng) = &mut *r;
                        let lost = radio.transmit(&tx, &others, s.world.grid(), rng, &mut out);
                        s.radio[k].lost += lost as u64;
                        s.radio[k].out_of_range += (others.len() - out.len() - lost) as u64;
                        out
                    };
                    for rec in receptions {
                        let due =
                            Instant::now() + Duration::from_millis(rec.delay * core.cfg.tick_ms);
                        let sent = tx.send(Pending {
                            due,
                            seq: seq.fetch_add(1, Ordering::SeqCst),
                            from: k,
                            to: rec.to as usize,
                            line: line.clone(),
                        });
                        if sent.is_err() {
                            s.radio[k].undelivered += 1; // the relay has ended
                        }
                    }
                }
            }));
        }
        Ok(())
    }
}

/// Pilot `k`'s writer: lines from its queue to its standard input, once its
/// robot has answered `init`, in the order they came. Blocks on a full pipe
/// (that pilot is not reading) without holding anything the others need.
fn writer(
    core: Arc<super::Core>,
    k: usize,
    stdin: Option<ChildStdin>,
    queue: mpsc::Receiver<(usize, String)>,
) {
    let mut stdin = stdin;
    let ready = |core: &super::Core| core.shared.lock().expect("no panic holds the lock").ready[k];
    while !core.stop.load(Ordering::SeqCst) {
        if !ready(&core) {
            std::thread::sleep(Duration::from_millis(5));
            continue;
        }
        let (from, line) = match queue.recv_timeout(Duration::from_millis(50)) {
            Ok(item) => item,
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        };
        let written = stdin.as_mut().is_some_and(|w| {
            w.write_all(line.as_bytes())
                .and_then(|_| w.write_all(b"\n"))
                .and_then(|_| w.flush())
                .is_ok()
        });
        let mut s = core.shared.lock().expect("no panic holds the lock");
        if written {
            s.radio[from].delivered += 1;
            s.received[k] += 1;
        } else {
            s.radio[from].not_read += 1;
            stdin = None; // closed: every later line is not read either
        }
    }
    let mut s = core.shared.lock().expect("no panic holds the lock");
    for (from, _) in queue.try_iter() {
        s.radio[from].undelivered += 1;
    }
}
