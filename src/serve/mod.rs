//! `essaim serve`: the simulated robots behind TCP, so that pilots written
//! by someone else (the study's own PIL among them) explore an essaim world.
//!
//! ```text
//!  pilot 0 ──TCP 127.0.0.1:4646──▶ body 0 ┐            ┌─ stdout ─▶ radio relay ─▶ stdin of the
//!  pilot 1 ──TCP 127.0.0.2:4646──▶ body 1 ├─ world ─── │            (the scenario's   other pilots
//!  ...                                     ┘ (shared)   └─ radio model, true positions)
//! ```
//!
//! Owns the listeners, one thread per connection, the shared world (the
//! same [`World`] bodies as in simulation, stepped in wall-clock time: a
//! tick lasts `tick_ms`), the pilots' processes and the relay of their radio
//! lines. Real time makes a served run non-deterministic; the world, the
//! radio model and the trace format are the simulator's.

pub mod protocol;

use crate::body::{Ack, Order};
use crate::cost::Leg;
use crate::engine::Finished;
use crate::geom::{Cell, Heading, Pose};
use crate::map::{CellState, LocalMap};
use crate::metrics::{EndReason, Outcome, RobotOutcome};
use crate::net::{Channel, Reception, RobotId, Transmission};
use crate::scenario::{Scenario, SensorModel};
use crate::world::{BodyOutput, BumpSensor, LineOfSightSensor, Sensor, World};
use protocol::{Frame, Framer, WireOrder};
use serde::Serialize;
use std::collections::BinaryHeap;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

/// How to serve.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// `None`: robot k listens on 127.0.0.(k+1):`port` (the study's
    /// convention). `Some(h)`: on `h`:`port + k`.
    pub host_base: Option<IpAddr>,
    pub port: u16,
    /// Wall-clock milliseconds per virtual tick.
    pub tick_ms: u64,
    /// A message without a newline or a following header is complete once
    /// the pilot has been quiet this long.
    pub frame_gap_ms: u64,
    /// Answer with a newline after each message (`None`: as the pilot does).
    pub newline: Option<bool>,
    /// A pilot command template with `{id}`, `{n}`, `{x}`, `{y}` (the
    /// robot's start in the pilot's frame), started once per robot.
    pub pilot: Option<String>,
    /// Exit when no order and no radio line came for this long (after the
    /// first order).
    pub idle_exit: Option<Duration>,
    pub trace: Option<PathBuf>,
    /// Print the live status line on standard error.
    pub status: bool,
}

impl Default for ServeConfig {
    fn default() -> Self {
        ServeConfig {
            host_base: None,
            port: 4646,
            tick_ms: 5,
            frame_gap_ms: 25,
            newline: None,
            pilot: None,
            idle_exit: None,
            trace: None,
            status: false,
        }
    }
}

/// What can stop `serve` from starting.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error(
        "cannot listen on {addr} for robot {robot}: {source} (is another server running? on Linux every 127.x address is loopback; elsewhere use --host-base 127.0.0.1)"
    )]
    Bind {
        robot: usize,
        addr: SocketAddr,
        source: std::io::Error,
    },
    #[error("cannot start pilot {robot} with `{command}`: {source}")]
    Pilot {
        robot: usize,
        command: String,
        source: std::io::Error,
    },
    #[error("{0}")]
    Invalid(String),
    #[error("cannot write the trace {path}: {source}")]
    Trace {
        path: String,
        source: std::io::Error,
    },
}

/// One line of the serve trace (`--trace`), with wall time and tick.
#[derive(Serialize)]
struct TraceLine<'a> {
    wall_ms: u64,
    tick: u64,
    event: &'a str,
    robot: Option<usize>,
    text: &'a str,
}

struct Shared {
    world: World,
    known: Vec<bool>,
    reachable: Vec<bool>,
    reachable_total: u64,
    known_reachable: u64,
    makespan: Option<u64>,
    paths: Vec<Vec<Cell>>,
    orders: u64,
    relayed: u64,
    /// Receptions the radio model lost (loss, walls, blackouts, bandwidth).
    dropped: u64,
    delivered: u64,
    junk: u64,
    connected: Vec<bool>,
    last_activity: Option<Instant>,
    trace: Option<std::io::BufWriter<std::fs::File>>,
    hasher: crate::trace::StableHasher,
}

struct Core {
    shared: Mutex<Shared>,
    start: Instant,
    cfg: ServeConfig,
    dims: crate::geom::Dims,
    epochs: Vec<AtomicU64>,
    current: Vec<Mutex<Option<TcpStream>>>,
    stop: AtomicBool,
}

impl Core {
    fn tick(&self) -> u64 {
        self.start.elapsed().as_millis() as u64 / self.cfg.tick_ms.max(1)
    }

    fn log(&self, s: &mut Shared, event: &str, robot: Option<usize>, text: &str) {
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
        if let Some(t) = &mut s.trace {
            let _ = serde_json::to_writer(&mut *t, &line);
            let _ = t.write_all(b"\n");
        }
    }

    fn record(&self, s: &mut Shared, r: usize, out: &BodyOutput) {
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
        let here = s.world.pose(r).cell;
        if s.paths[r].last() != Some(&here) {
            s.paths[r].push(here);
        }
    }

    /// Carries out one body order at the pace of the clock; returns the
    /// acknowledgements.
    fn drive(&self, r: usize, order: Order) -> Vec<Ack> {
        let mut acks = Vec::new();
        let mut out = {
            let mut s = self.shared.lock().expect("no panic holds the lock");
            let out = s.world.order(r, order);
            self.record(&mut s, r, &out);
            out
        };
        loop {
            acks.append(&mut out.acks);
            let Some(w) = out.wake_in else { break };
            std::thread::sleep(Duration::from_millis(w * self.cfg.tick_ms));
            let mut s = self.shared.lock().expect("no panic holds the lock");
            out = s.world.wake(r);
            self.record(&mut s, r, &out);
        }
        acks
    }

    /// Answers one order, in the pilot's frame.
    fn execute(&self, r: usize, o: WireOrder) -> String {
        let pose = |me: &Core| {
            me.shared
                .lock()
                .expect("no panic holds the lock")
                .world
                .pose(r)
        };
        match o {
            WireOrder::Init { .. } => {
                // The body stands where the scenario put it; it reports that.
                let p = pose(self);
                let (x, y) = protocol::to_pilot(p.cell, self.dims);
                format!("init:{x},{y},{}", protocol::heading_degrees(p.heading))
            }
            WireOrder::Turn { degrees } => {
                let h = protocol::turned(pose(self).heading, degrees);
                self.drive(r, Order::Turn { heading: h });
                format!("turned:{degrees}")
            }
            WireOrder::Move { cells } => {
                if cells < 0 {
                    let back = protocol::turned(pose(self).heading, 180);
                    self.drive(r, Order::Turn { heading: back });
                }
                let n = cells.unsigned_abs().min(u32::MAX as u64) as u32;
                let done = self
                    .drive(r, Order::Move { cells: n })
                    .iter()
                    .find_map(|a| match a {
                        Ack::Moved { done, .. } => Some(*done),
                        _ => None,
                    })
                    .unwrap_or(0);
                format!("moved:{done}")
            }
            WireOrder::Join { x, y } => {
                let Some(target) = protocol::from_pilot(x, y, self.dims) else {
                    return protocol::IGNORED.to_string();
                };
                let here = pose(self).cell;
                let mut legs = Vec::new();
                if target.x != here.x {
                    legs.push(Leg {
                        heading: if target.x > here.x {
                            Heading::E
                        } else {
                            Heading::W
                        },
                        cells: target.x.abs_diff(here.x),
                    });
                }
                if target.y != here.y {
                    legs.push(Leg {
                        heading: if target.y > here.y {
                            Heading::S
                        } else {
                            Heading::N
                        },
                        cells: target.y.abs_diff(here.y),
                    });
                }
                let acks = self.drive(r, Order::Join { target, legs });
                let at = acks
                    .iter()
                    .find_map(|a| match a {
                        Ack::Joined { at, .. } => Some(*at),
                        _ => None,
                    })
                    .unwrap_or(here);
                let (px, py) = protocol::to_pilot(at, self.dims);
                format!("joined:{px},{py}")
            }
        }
    }
}

/// Reads until `expected` arrived (leading whitespace and a trailing
/// newline allowed), with a deadline. Returns what came after it (a pilot
/// may send its first order right behind the handshake), or `None` if
/// something else came.
fn expect(stream: &mut TcpStream, expected: &str, within: Duration) -> Option<Vec<u8>> {
    let deadline = Instant::now() + within;
    let mut got: Vec<u8> = Vec::new();
    let mut buf = [0u8; 256];
    let want = expected.as_bytes();
    while Instant::now() < deadline {
        let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
        match stream.read(&mut buf) {
            Ok(0) => return None,
            Ok(n) => {
                got.extend_from_slice(&buf[..n]);
                let start = got
                    .iter()
                    .position(|b| !b.is_ascii_whitespace())
                    .unwrap_or(got.len());
                let body = &got[start..];
                if body.len() >= want.len() {
                    if &body[..want.len()] != want {
                        return None;
                    }
                    let mut rest = body[want.len()..].to_vec();
                    while rest.first().is_some_and(|b| matches!(b, b'\r' | b'\n')) {
                        rest.remove(0);
                    }
                    return Some(rest);
                }
                if !want.starts_with(body) {
                    return None;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return None,
        }
    }
    None
}

fn connection(core: Arc<Core>, r: usize, epoch: u64, mut stream: TcpStream) {
    let _ = stream.set_nodelay(true);
    let rest = (|| {
        stream.write_all(protocol::HELLO.as_bytes()).ok()?;
        expect(&mut stream, protocol::APP, Duration::from_secs(5))?;
        stream.write_all(protocol::FILTER.as_bytes()).ok()?;
        expect(&mut stream, protocol::SUBSCRIBE, Duration::from_secs(5))
    })();
    let ok = rest.is_some();
    {
        let mut s = core.shared.lock().expect("no panic holds the lock");
        let text = if ok {
            "handshake done"
        } else {
            "handshake failed: connection dropped"
        };
        core.log(&mut s, "connect", Some(r), text);
        if ok && core.epochs[r].load(Ordering::SeqCst) == epoch {
            s.connected[r] = true;
        }
    }
    if !ok {
        let _ = stream.shutdown(std::net::Shutdown::Both);
        return;
    }
    let gap = Duration::from_millis(core.cfg.frame_gap_ms.max(1));
    let _ = stream.set_read_timeout(Some(gap));
    let mut framer = Framer::default();
    let mut buf = [0u8; 2048];
    let mut early = framer.push(&rest.unwrap_or_default());
    loop {
        if core.epochs[r].load(Ordering::SeqCst) != epoch || core.stop.load(Ordering::SeqCst) {
            break;
        }
        let frames = if !early.is_empty() {
            std::mem::take(&mut early)
        } else {
            match stream.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => framer.push(&buf[..n]),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    framer.flush().into_iter().collect()
                }
                Err(_) => break,
            }
        };
        for f in frames {
            let reply = match f {
                Frame::Message(m) => {
                    {
                        let mut s = core.shared.lock().expect("no panic holds the lock");
                        s.orders += 1;
                        s.last_activity = Some(Instant::now());
                        core.log(&mut s, "order", Some(r), &m);
                    }
                    let reply = match protocol::parse_order(&m) {
                        Ok(o) => core.execute(r, o),
                        Err(_) => protocol::IGNORED.to_string(),
                    };
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    s.last_activity = Some(Instant::now());
                    core.log(&mut s, "ack", Some(r), &reply);
                    Some(reply)
                }
                Frame::Junk(n) | Frame::TooLong(n) => {
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    s.junk += 1;
                    core.log(
                        &mut s,
                        "junk",
                        Some(r),
                        &format!("{n} bytes that are no message, ignored"),
                    );
                    None
                }
            };
            if let Some(reply) = reply {
                let newline = core.cfg.newline.unwrap_or(framer.newline_seen);
                // One write per acknowledgement: the study's pilot takes any
                // incoming bytes as the whole answer.
                if stream
                    .write_all(protocol::ack(&reply, newline).as_bytes())
                    .is_err()
                {
                    break;
                }
            }
        }
    }
    let mut s = core.shared.lock().expect("no panic holds the lock");
    if core.epochs[r].load(Ordering::SeqCst) == epoch {
        s.connected[r] = false;
    }
    core.log(&mut s, "disconnect", Some(r), "connection closed");
}

fn listener(core: Arc<Core>, r: usize, l: TcpListener) {
    let _ = l.set_nonblocking(true);
    while !core.stop.load(Ordering::SeqCst) {
        match l.accept() {
            Ok((stream, _)) => {
                let _ = stream.set_nonblocking(false);
                let epoch = core.epochs[r].fetch_add(1, Ordering::SeqCst) + 1;
                // A second pilot replaces the first, as the study's robots do.
                if let Ok(mut cur) = core.current[r].lock() {
                    if let Some(old) = cur.take() {
                        let _ = old.shutdown(std::net::Shutdown::Both);
                    }
                    *cur = stream.try_clone().ok();
                }
                let c = Arc::clone(&core);
                std::thread::spawn(move || connection(c, r, epoch, stream));
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(10))
            }
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}

/// A radio line waiting for its latency.
#[derive(PartialEq, Eq)]
struct Pending {
    due: Instant,
    seq: u64,
    to: usize,
    line: String,
}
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

/// A running server.
pub struct Server {
    core: Arc<Core>,
    scenario: Scenario,
    addrs: Vec<SocketAddr>,
    children: Vec<Child>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

/// What a served session did.
pub struct ServeReport {
    pub outcome: Outcome,
    pub finished: Finished,
    pub junk: u64,
}

impl Server {
    /// Binds every robot's address, then starts the pilots (if any).
    pub fn start(scenario: &Scenario, cfg: ServeConfig) -> Result<Server, ServeError> {
        if scenario.starts.len() > 254 && cfg.host_base.is_none() {
            return Err(ServeError::Invalid(
                "more than 254 robots do not fit 127.0.0.x; use --host-base".into(),
            ));
        }
        let n = scenario.starts.len();
        let addrs: Vec<SocketAddr> = (0..n)
            .map(|k| match cfg.host_base {
                None => {
                    SocketAddr::new(IpAddr::V4(Ipv4Addr::new(127, 0, 0, k as u8 + 1)), cfg.port)
                }
                Some(h) => SocketAddr::new(h, cfg.port + k as u16),
            })
            .collect();
        let mut listeners = Vec::new();
        for (k, a) in addrs.iter().enumerate() {
            listeners.push(TcpListener::bind(a).map_err(|source| ServeError::Bind {
                robot: k,
                addr: *a,
                source,
            })?);
        }
        let addrs: Vec<SocketAddr> = listeners
            .iter()
            .map(|l| l.local_addr().expect("bound"))
            .collect();
        let sensor: Box<dyn Sensor> = match scenario.sensor.model {
            SensorModel::LineOfSight => Box::new(LineOfSightSensor::new(scenario.sensor.radius)),
            SensorModel::Bump => Box::new(BumpSensor),
        };
        let world = World::with_movement(
            scenario.grid.clone(),
            &scenario.starts,
            sensor,
            scenario.body,
            scenario.movement,
        );
        let starts: Vec<Cell> = scenario.starts.iter().map(|p| p.cell).collect();
        let (reachable, total) = scenario.grid.reachable_from(&starts);
        let trace = match &cfg.trace {
            None => None,
            Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p).map_err(
                |source| ServeError::Trace {
                    path: p.display().to_string(),
                    source,
                },
            )?)),
        };
        let dims = scenario.grid.dims();
        let shared = Shared {
            world,
            known: vec![false; dims.len()],
            reachable,
            reachable_total: total as u64,
            known_reachable: 0,
            makespan: None,
            paths: starts.iter().map(|&c| vec![c]).collect(),
            orders: 0,
            relayed: 0,
            dropped: 0,
            delivered: 0,
            junk: 0,
            connected: vec![false; n],
            last_activity: None,
            trace,
            hasher: crate::trace::StableHasher::default(),
        };
        let core = Arc::new(Core {
            shared: Mutex::new(shared),
            start: Instant::now(),
            cfg: cfg.clone(),
            dims,
            epochs: (0..n).map(|_| AtomicU64::new(0)).collect(),
            current: (0..n).map(|_| Mutex::new(None)).collect(),
            stop: AtomicBool::new(false),
        });
        let mut threads = Vec::new();
        for (k, l) in listeners.into_iter().enumerate() {
            let c = Arc::clone(&core);
            threads.push(std::thread::spawn(move || listener(c, k, l)));
        }
        let mut server = Server {
            core,
            scenario: scenario.clone(),
            addrs,
            children: Vec::new(),
            threads,
        };
        if let Some(template) = &cfg.pilot {
            server.start_pilots(template)?;
        }
        Ok(server)
    }

    pub fn addrs(&self) -> &[SocketAddr] {
        &self.addrs
    }

    fn start_pilots(&mut self, template: &str) -> Result<(), ServeError> {
        let n = self.scenario.starts.len();
        let mut stdins: Vec<Arc<Mutex<Option<ChildStdin>>>> = Vec::new();
        let mut stdouts = Vec::new();
        for k in 0..n {
            let (x, y) = protocol::to_pilot(self.scenario.starts[k].cell, self.core.dims);
            let line = template
                .replace("{id}", &k.to_string())
                .replace("{n}", &n.to_string())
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
            stdins.push(Arc::new(Mutex::new(child.stdin.take())));
            stdouts.push(child.stdout.take());
            self.children.push(child);
        }
        // The relay: lines wait for the radio latency, then go to the
        // receivers in range of the sender (true positions at send time).
        let (tx, rx) = mpsc::channel::<Pending>();
        let core = Arc::clone(&self.core);
        let ins = stdins.clone();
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
                    if let Ok(mut g) = ins[p.to].lock()
                        && let Some(stdin) = g.as_mut()
                    {
                        let _ = stdin
                            .write_all(p.line.as_bytes())
                            .and_then(|_| stdin.write_all(b"\n"));
                        let _ = stdin.flush();
                    }
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    s.delivered += 1;
                }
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
                    let receptions: Vec<Reception> = {
                        let mut s = core.shared.lock().expect("no panic holds the lock");
                        s.relayed += 1;
                        s.last_activity = Some(Instant::now());
                        core.log(&mut s, "radio", Some(k), &line);
                        let others: Vec<(RobotId, Cell)> = (0..s.world.robot_count())
                            .filter(|&j| j != k)
                            .map(|j| (j as RobotId, s.world.pose(j).cell))
                            .collect();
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
                        s.dropped += lost as u64;
                        out
                    };
                    for rec in receptions {
                        let due =
                            Instant::now() + Duration::from_millis(rec.delay * core.cfg.tick_ms);
                        let _ = tx.send(Pending {
                            due,
                            seq: seq.fetch_add(1, Ordering::SeqCst),
                            to: rec.to as usize,
                            line: line.clone(),
                        });
                    }
                }
            }));
        }
        Ok(())
    }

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
            s.relayed,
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

    /// Blocks until `stop` is set, or (with `idle_exit`) until pilots have
    /// been silent that long after the first order, printing the status.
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
                messages_received: 0,
                yields: 0,
            })
            .collect();
        let explored = if s.reachable_total == 0 {
            1.0
        } else {
            s.known_reachable as f64 / s.reachable_total as f64
        };
        use std::hash::Hasher;
        let outcome = Outcome {
            scenario: self.scenario.name.clone(),
            strategy: "external pilots".into(),
            seed: self.scenario.seed,
            robots: n,
            completed: explored == 1.0,
            reason: if explored == 1.0 {
                EndReason::Complete
            } else {
                EndReason::Stalled
            },
            makespan_ticks: s.makespan,
            finished_ticks: tick,
            explored_fraction: explored,
            reachable_cells: s.reachable_total,
            total_distance: per_robot.iter().map(|r| r.distance).sum(),
            idle_ticks: per_robot.iter().map(|r| r.idle_ticks).sum(),
            decisions: 0,
            target_changes: 0,
            messages_sent: s.relayed,
            messages_relayed: 0,
            messages_delivered: s.delivered,
            bytes_sent: 0,
            messages_dropped: s.dropped,
            duplicates_received: 0,
            final_divergence: 0.0,
            mean_divergence: 0.0,
            overlap_cells: 0,
            events: s.orders,
            trace_hash: format!("{:016x}", s.hasher.finish()),
            per_robot,
        };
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
        };
        ServeReport {
            outcome,
            finished,
            junk: s.junk,
        }
    }
}
