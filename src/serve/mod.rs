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
//!
//! | file | owns |
//! |---|---|
//! | `mod.rs` | configuration, errors, the state the threads share, starting the server |
//! | `session.rs` | one pilot's connection: handshake, framing, orders carried out and answered; the listeners |
//! | `relay.rs` | the pilots' processes and the radio relay between their standard streams |
//! | `run.rs` | the clock, the trace, coverage, the status line, waiting and the outcome |
//! | `protocol.rs` | the study's wire format: frames, orders, the pilot's frame of reference |

pub mod protocol;
mod relay;
mod run;
mod session;

pub use session::MAX_CONNECTIONS;

use crate::engine::Finished;
use crate::geom::Cell;
use crate::metrics::Outcome;
use crate::scenario::Scenario;
use crate::world::World;
use serde::Serialize;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::Child;
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How to serve.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// `None`: robot k listens on 127.0.0.(k+1):`port` (the study's
    /// convention). `Some(h)`: on `h`:`port + k`.
    pub host_base: Option<IpAddr>,
    /// The port (robot k's is `port + k` with a `host_base`).
    pub port: u16,
    /// Wall-clock milliseconds per virtual tick.
    pub tick_ms: u64,
    /// How a message without a newline or a following header ends.
    pub framing: Framing,
    /// A message without a newline or a following header is complete once
    /// the pilot has been quiet this long (with [`Framing::Read`], only a
    /// message that is not a whole order at the end of a read waits).
    pub frame_gap_ms: u64,
    /// Answer with a newline after each message (`None`: as the pilot does).
    pub newline: Option<bool>,
    /// A pilot command template with `{id}`, `{n}` or `{count}`, `{x}`, `{y}` (the
    /// robot's start in the pilot's frame), started once per robot.
    pub pilot: Option<String>,
    /// Exit when no order came for this long (after the first order).
    /// Radio lines do not count: the study's pilot chatters for ever.
    pub idle_exit: Option<Duration>,
    /// Write every connection, order, ack and radio line here, as JSON lines.
    pub trace: Option<PathBuf>,
    /// The trace stops at this many bytes (one `trace-full` line says so;
    /// the closing counts are still written), so that a long run or a
    /// chattering pilot cannot fill the disk.
    pub trace_limit: u64,
    /// Print the live status line on standard error.
    pub status: bool,
}

impl Default for ServeConfig {
    fn default() -> Self {
        ServeConfig {
            host_base: None,
            port: 4646,
            tick_ms: 5,
            framing: Framing::Read,
            frame_gap_ms: 25,
            newline: None,
            pilot: None,
            idle_exit: None,
            trace: None,
            trace_limit: DEFAULT_TRACE_LIMIT,
            status: false,
        }
    }
}

/// [`ServeConfig::trace_limit`] unless told: 1 GiB.
pub const DEFAULT_TRACE_LIMIT: u64 = 1 << 30;

/// Where a pilot's message ends when no newline or next header says so.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Framing {
    /// At the end of a read, if what was read is a whole order (the study's
    /// simulator took each read as one message); otherwise at the quiet gap.
    #[default]
    Read,
    /// Only at the quiet gap (`frame_gap_ms`): every newline-less order
    /// waits that long, but an order cut across reads at a point where it
    /// still parses (`move:1` then `0`) is read whole.
    Gap,
}

/// What can stop `serve` from starting.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// A robot's port could not be opened.
    #[error(
        "cannot listen on {addr} for robot {robot}: {source} (is another server running? on Linux every 127.x address is loopback; elsewhere use --host-base 127.0.0.1)"
    )]
    Bind {
        /// The robot whose port it is.
        robot: usize,
        /// The address.
        addr: SocketAddr,
        /// What the system said.
        source: std::io::Error,
    },
    /// A pilot process could not be started.
    #[error("cannot start pilot {robot} with `{command}`: {source}")]
    Pilot {
        /// The robot it would drive.
        robot: usize,
        /// The command, with its fields filled in.
        command: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// Settings that cannot work together.
    #[error("{0}")]
    Invalid(String),
    /// The trace file could not be written.
    #[error("cannot write the trace {path}: {source}")]
    Trace {
        /// The file.
        path: String,
        /// What the system said.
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
    paths: Vec<crate::trail::Trail>,
    orders: u64,
    /// Radio lines by sending pilot, and what became of each copy.
    radio: Vec<RadioCounts>,
    /// Radio lines written to each pilot's standard input.
    received: Vec<u64>,
    /// Bytes of the radio lines pilots wrote (newline included).
    radio_bytes: u64,
    /// Steps of each robot that another robot stopped.
    robot_stops: Vec<u64>,
    /// Pilot k's robot has done its handshake and answered `init`: radio
    /// lines to it wait until then.
    ready: Vec<bool>,
    junk: u64,
    /// Connections closed at once: the port held [`MAX_CONNECTIONS`].
    refused: u64,
    connected: Vec<bool>,
    last_activity: Option<Instant>,
    trace: Option<std::io::BufWriter<std::fs::File>>,
    /// Bytes written to the trace.
    trace_bytes: u64,
    /// The trace reached its limit.
    trace_full: bool,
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

/// A running server.
pub struct Server {
    core: Arc<Core>,
    scenario: Scenario,
    addrs: Vec<SocketAddr>,
    children: Vec<Child>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

/// The radio lines one pilot wrote, and what became of each copy: every
/// line is offered to each other pilot, so `sent × (robots − 1)` copies
/// are each delivered, lost, out of range, not read or undelivered
/// ([`RadioCounts::accounted`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RadioCounts {
    /// Lines the pilot wrote on its standard output.
    pub sent: u64,
    /// Copies written to a receiving pilot's standard input.
    pub delivered: u64,
    /// Copies the radio model lost (loss, walls, blackouts, bandwidth).
    pub lost: u64,
    /// Copies to pilots beyond the radio range (or out of line of sight).
    pub out_of_range: u64,
    /// Copies a receiver did not take: its queue was full (it stopped
    /// reading, or its robot had not answered `init` yet) or its standard
    /// input was closed.
    pub not_read: u64,
    /// Copies still on their way when the server stopped.
    pub undelivered: u64,
}

impl RadioCounts {
    /// Copies accounted for; equals `sent × (robots − 1)` once the server
    /// has stopped.
    pub fn accounted(&self) -> u64 {
        self.delivered + self.lost + self.out_of_range + self.not_read + self.undelivered
    }
}

/// What a served session did.
pub struct ServeReport {
    /// The outcome, as `essaim run` reports one.
    pub outcome: Outcome,
    /// The end state, for pictures.
    pub finished: Finished,
    /// Inputs that were no orders (bytes outside messages, messages too
    /// long or for no robot order).
    pub junk: u64,
    /// Connections closed at once because their robot's port held
    /// [`MAX_CONNECTIONS`] (or no thread could be started).
    pub refused: u64,
    /// The trace stopped at [`ServeConfig::trace_limit`].
    pub trace_full: bool,
    /// Per pilot (robot id), the radio lines it sent and their fate.
    pub radio: Vec<RadioCounts>,
    /// Per robot, the steps another robot stopped (always 0 with
    /// `traffic: (robots_block: false)`). The study's pilot takes each for
    /// a wall.
    pub robot_stops: Vec<u64>,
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
        if cfg.host_base.is_some() {
            // Ports port..port+n-1, all real: no wrap past 65535, and port 0
            // (any free port) only for a single robot, where it means one.
            if cfg.port == 0 && n > 1 {
                return Err(ServeError::Invalid(format!(
                    "--port 0 with --host-base and {n} robots: robot k listens on port + k, so give a first port (e.g. --port 4646)"
                )));
            }
            if cfg.port as usize + n - 1 > u16::MAX as usize {
                return Err(ServeError::Invalid(format!(
                    "--port {}: {n} robots need ports {}..={}, beyond 65535; choose a port at most {}",
                    cfg.port,
                    cfg.port,
                    cfg.port as usize + n - 1,
                    u16::MAX as usize + 1 - n
                )));
            }
        }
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
        let sensor = scenario.sensor.build();
        let mut world = World::with_movement(
            scenario.grid.clone(),
            &scenario.starts,
            sensor,
            scenario.body,
            scenario.movement,
        );
        world.set_robots_block(scenario.traffic.robots_block);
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
            paths: starts
                .iter()
                .map(|&c| crate::trail::Trail::new(c))
                .collect(),
            orders: 0,
            radio: vec![RadioCounts::default(); n],
            received: vec![0; n],
            radio_bytes: 0,
            robot_stops: vec![0; n],
            ready: vec![false; n],
            junk: 0,
            refused: 0,
            connected: vec![false; n],
            last_activity: None,
            trace,
            trace_bytes: 0,
            trace_full: false,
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
            threads.push(std::thread::spawn(move || session::listener(c, k, l)));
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

    /// Each robot's address, by id.
    pub fn addrs(&self) -> &[SocketAddr] {
        &self.addrs
    }
}
