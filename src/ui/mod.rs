//! `essaim ui`: the study's simulator window as a local web app. One page
//! edits a scenario (walls and free cells, size, robots, strategy,
//! protocol, loss, range, seed), loads and saves it as RON checked by the
//! same code as `essaim validate`, imports Moving AI, ASCII, ROS and PNG
//! maps, launches a run, draws it live while it goes and then shows its
//! replay ([`crate::viewer`]) with every message.
//!
//! ```text
//!  browser ──HTTP 127.0.0.1──▶ http::serve ─▶ Ui (routes) ─┬─ api::apply / save / load / import (the scenario module's code)
//!   (editor.html)             (4 workers,                   └─ one run at a time on its own thread ─┬─ live::LiveProbe ─▶ /api/live
//!                              bounded queue)                                                        └─ viewer::to_html ─▶ /run/N
//! ```
//!
//! | file | owns |
//! |---|---|
//! | `mod.rs` | the routes, the token, the run in progress and its pages |
//! | `http.rs` | sockets, request heads, deadlines and bounds; no routes |
//! | `api.rs` | what each route does with a scenario |
//! | `paths.rs` | which files a request may read or write |
//! | `live.rs` | what the page draws while a run goes |
//!
//! Owns the HTTP routes, the access token and the run in progress; it may
//! not change how a scenario is read, checked or run (it calls the same
//! functions as the command line). The server listens on 127.0.0.1 unless
//! told otherwise, and every request must carry the token printed at start
//! (a web page elsewhere cannot read it, so it cannot drive the editor or
//! write files through it).
//!
//! ```no_run
//! use essaim::ui::{Ui, UiConfig};
//! let ui = Ui::bind(UiConfig::local(0, Some("scenarios/rooms.ron".into())))?;
//! println!("open {}", ui.url());
//! ui.serve(&std::sync::atomic::AtomicBool::new(false))?;
//! # Ok::<(), essaim::ui::UiError>(())
//! ```

pub mod api;
pub mod http;
mod live;
pub mod paths;

use crate::metrics::Outcome;
use crate::viewer::{Messages, Replay};
use crate::{Scenario, Simulation};
use http::{Head, Method, Reply};
use serde::Serialize;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Largest request body read (a 1024×1024 map inline is about 1 MiB).
const MAX_BODY: u64 = 64 << 20;
/// Replay pages kept for the browser to fetch (the newest ones).
const KEEP_PAGES: usize = 4;

/// Where and on what the editor works.
#[derive(Clone, Debug)]
pub struct UiConfig {
    /// The address to listen on.
    pub addr: SocketAddr,
    /// Paths in requests are relative to this directory (where `essaim ui`
    /// was started).
    pub root: PathBuf,
    /// The scenario (or bare map) to open, relative to `root`; `None`: a
    /// new one.
    pub open: Option<String>,
}

impl UiConfig {
    /// 127.0.0.1:`port` (0: any free port), from the current directory.
    pub fn local(port: u16, open: Option<String>) -> UiConfig {
        UiConfig {
            addr: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port),
            root: PathBuf::from("."),
            open,
        }
    }
}

/// What can go wrong, each with the HTTP status the page gets.
#[derive(Debug, thiserror::Error)]
pub enum UiError {
    /// The address could not be opened.
    #[error("cannot listen on {addr}: {message}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// What the system said.
        message: String,
    },
    /// The request asks for something impossible or invalid (400).
    #[error("{0}")]
    Request(String),
    /// The file to save exists and is not the one being edited (409).
    #[error("{0} exists: confirm to replace it")]
    Exists(String),
    /// A run is already in progress (409).
    #[error("a run is in progress: stop it or wait for it")]
    Busy,
    /// A file could not be read or written (500).
    #[error("{0}")]
    Io(String),
    /// The path leads outside the directory the ui serves, or to a file
    /// that is not a regular file (403).
    #[error("{0}")]
    Forbidden(String),
    /// What was asked for is no longer kept (410).
    #[error("{0}")]
    Gone(String),
}

impl UiError {
    fn status(&self) -> u16 {
        match self {
            UiError::Request(_) => 400,
            UiError::Gone(_) => 410,
            UiError::Exists(_) | UiError::Busy => 409,
            UiError::Forbidden(_) => 403,
            UiError::Bind { .. } | UiError::Io(_) => 500,
        }
    }
}

/// The run in progress or last finished.
struct RunSlot {
    id: u64,
    stop: Arc<AtomicBool>,
    tick: Arc<AtomicU64>,
    max_ticks: u64,
    /// What the page draws while it goes.
    live: Arc<Mutex<live::Live>>,
    /// `Some` once it ended.
    done: Option<Outcome>,
}

#[derive(Default)]
struct Runs {
    current: Option<RunSlot>,
    next_id: u64,
    /// (id, page), newest last.
    pages: Vec<(u64, Arc<String>)>,
    /// The newest finished run's whole record, which its page asks for
    /// (every robot's own map, the radio by ticks, who knows a cell).
    record: Option<(u64, Arc<Record>)>,
}

/// What a served replay page asks for ([`viewer::to_html_served`]).
///
/// [`viewer::to_html_served`]: crate::viewer::to_html_served
struct Record {
    scenario: Scenario,
    replay: Replay,
    messages: Messages,
}

/// Ticks of radio one request may ask for.
const RADIO_TICKS: u64 = 256;

/// Threads that answer requests.
pub const WORKERS: usize = 4;
/// Requests that may wait for a worker before the next is turned away.
pub const WAITING: usize = 32;

/// The editor's server.
pub struct Ui {
    listener: TcpListener,
    token: String,
    cfg: UiConfig,
    runs: Arc<Mutex<Runs>>,
    /// The scenario a page opens: (path, text when it is not on disk).
    /// A save or a load makes its file the one a page opens next.
    current: Mutex<(String, String)>,
}

/// The status the page polls.
#[derive(Serialize)]
struct Status {
    /// `none`, `running` or `done`.
    state: &'static str,
    id: u64,
    tick: u64,
    max_ticks: u64,
    outcome: Option<Outcome>,
}

impl Ui {
    /// Listens on `cfg.addr` and reads the scenario to open.
    pub fn bind(cfg: UiConfig) -> Result<Ui, UiError> {
        let first = first_scenario(&cfg)?;
        let listener = TcpListener::bind(cfg.addr).map_err(|e| UiError::Bind {
            addr: cfg.addr,
            message: e.to_string(),
        })?;
        Ok(Ui {
            listener,
            token: new_token(),
            cfg,
            runs: Arc::new(Mutex::new(Runs::default())),
            current: Mutex::new(first),
        })
    }

    /// The address to open, with its token.
    pub fn url(&self) -> String {
        let addr = self.listener.local_addr().unwrap_or(self.cfg.addr);
        format!("http://{addr}/?token={}", self.token)
    }

    /// Answers requests until `stop` is set (checked every 50 ms); a run in
    /// progress is stopped then. Requests are answered by [`WORKERS`]
    /// threads from a queue of [`WAITING`] connections (the next one is
    /// answered 503 at once); no thread is started per connection. A
    /// request without the token is refused before its body is read, and a
    /// client that stalls holds one worker at most [`http::HEAD_DEADLINE`]
    /// (or [`http::BODY_DEADLINE`] with the token), never the stop.
    pub fn serve(self, stop: &AtomicBool) -> Result<(), UiError> {
        let ui = Arc::new(self);
        let result = http::serve(&ui.listener, Arc::clone(&ui), WORKERS, WAITING, stop)
            .map_err(|e| UiError::Io(format!("the server stopped: {e}")));
        if let Some(r) = &lock(&ui.runs).current {
            r.stop.store(true, Ordering::Relaxed);
        }
        result
    }
}

impl http::Handler for Ui {
    fn admit(&self, head: &Head) -> Option<Reply> {
        if head.path == "/favicon.ico" {
            // Browsers ask for it without the token: no icon, and no error.
            return Some(Reply::new(204, "image/x-icon", Vec::new()));
        }
        let token_ok = head.query("token") == Some(self.token.as_str())
            || head.header("x-essaim-token") == Some(self.token.as_str());
        if !token_ok {
            return Some(Reply::text(
                403,
                "essaim ui: open the address `essaim ui` printed when it started (it carries the access token).\n",
            ));
        }
        if head.content_length > MAX_BODY {
            return Some(error_with(
                413,
                &UiError::Request(format!("request larger than {} MiB", MAX_BODY >> 20)),
            ));
        }
        None
    }

    fn answer(&self, head: Head, body: Vec<u8>) -> Reply {
        let post = head.method == Method::Post;
        let path = head.path.as_str();
        let q = |k: &str| head.query(k).map(str::to_string);
        let root = &self.cfg.root;
        let reply = match (post, path) {
            (false, "/") => Ok(text(200, "text/html; charset=utf-8", EDITOR.to_string())),
            (false, "/api/info") => json(&serde_json::json!({
                "path": self.current().0,
                "ron": self.current().1,
                "root": root.display().to_string(),
                "strategies": crate::strategy::names(),
                "protocols": crate::net::ProtocolSpec::names(),
            })),
            (true, "/api/apply") => edit_of(&body)
                .map(|e| api::apply(&e, root))
                .and_then(|v| json(&v)),
            (true, "/api/load") => {
                let path = q("path").unwrap_or_default();
                let view = api::load(&path, root);
                if view.is_ok() {
                    self.opened(&path);
                }
                view.and_then(|v| json(&v))
            }
            (true, "/api/save") => edit_of(&body).and_then(|e| {
                let to = q("to").unwrap_or_else(|| e.path.clone());
                let overwrite = q("overwrite").as_deref() == Some("1");
                let saved = api::save(&e, &to, overwrite, root)?;
                self.opened(&saved.path);
                json(&saved)
            }),
            (true, "/api/import") => {
                let number = |key: &str, default: u32, what: &str| match q(key) {
                    None => Ok(default),
                    Some(v) => v.parse::<u32>().ok().filter(|&n| n >= 1).ok_or_else(|| {
                        UiError::Request(format!("import: {key}={v}: expected {what}, 1 or more"))
                    }),
                };
                let count = number("count", 4, "a whole number of robots");
                let cell_size = number("cell_size", 1, "a whole number of pixels per cell side");
                let (count, cell_size) = match (count, cell_size) {
                    (Ok(c), Ok(k)) => (c as usize, k),
                    (Err(e), _) | (_, Err(e)) => return error(&e),
                };
                let opts = crate::scenario::ImportOptions {
                    cell_size,
                    ..Default::default()
                };
                match (q("path"), q("name")) {
                    (Some(p), _) => paths::readable(root, &p)
                        .and_then(|full| api::import_file(&full, opts, count)),
                    (None, Some(n)) => api::import_bytes(&n, &body, opts, count),
                    (None, None) => Err(UiError::Request(
                        "import: give ?path=FILE or ?name=FILE with the file as the body".into(),
                    )),
                }
                .and_then(|i| json(&i))
            }
            (true, "/api/run") => edit_of(&body)
                .and_then(|e| api::scenario_for_run(&e, root))
                .and_then(|s| self.launch(s))
                .and_then(|id| json(&serde_json::json!({ "id": id }))),
            (true, "/api/stop") => {
                if let Some(r) = &lock(&self.runs).current {
                    r.stop.store(true, Ordering::Relaxed);
                }
                json(&serde_json::json!({}))
            }
            (false, "/api/status") => json(&self.status()),
            (false, "/api/live") => {
                let at = |k: &str| q(k).and_then(|v| v.parse().ok()).unwrap_or(0);
                let runs = lock(&self.runs);
                match &runs.current {
                    Some(r) => {
                        let l = r.live.lock().unwrap_or_else(|p| p.into_inner());
                        let mut v = serde_json::to_value(l.view(at("from"), at("curve")))
                            .map_err(|e| UiError::Io(e.to_string()));
                        if let Ok(serde_json::Value::Object(m)) = &mut v {
                            m.insert("id".into(), r.id.into());
                            m.insert("done".into(), r.done.is_some().into());
                        }
                        v.and_then(|v| json(&v))
                    }
                    None => Err(UiError::Request("no run yet".into())),
                }
            }
            (false, p) if p.starts_with("/api/run/") => self.record_part(p, &q),
            (false, p) if p.starts_with("/run/") => {
                let id: Option<u64> = p[5..].trim_end_matches(".html").parse().ok();
                let runs = lock(&self.runs);
                match runs.pages.iter().find(|(k, _)| Some(*k) == id) {
                    Some((_, page)) => Ok(text(200, "text/html; charset=utf-8", page.to_string())),
                    None => Ok(text(
                        404,
                        "text/plain; charset=utf-8",
                        format!("no replay {p}: only the last {KEEP_PAGES} runs are kept\n"),
                    )),
                }
            }
            _ => Ok(text(
                404,
                "text/plain; charset=utf-8",
                format!("no page {path}\n"),
            )),
        };
        reply.unwrap_or_else(|e| error(&e))
    }
}

impl Ui {
    /// (path, text) of the scenario a page opens: the file last saved or
    /// loaded, as it is on disk now.
    fn current(&self) -> (String, String) {
        let c = self
            .current
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone();
        match paths::readable(&self.cfg.root, &c.0)
            .and_then(|p| std::fs::read_to_string(p).map_err(|e| UiError::Io(e.to_string())))
        {
            Ok(text) if c.0.ends_with(".ron") => (c.0, text),
            _ => c,
        }
    }

    fn opened(&self, path: &str) {
        let mut c = self.current.lock().unwrap_or_else(|p| p.into_inner());
        c.0 = path.to_string();
    }

    fn status(&self) -> Status {
        let runs = lock(&self.runs);
        match &runs.current {
            None => Status {
                state: "none",
                id: 0,
                tick: 0,
                max_ticks: 0,
                outcome: None,
            },
            Some(r) => Status {
                state: if r.done.is_some() { "done" } else { "running" },
                id: r.id,
                tick: r.tick.load(Ordering::Relaxed),
                max_ticks: r.max_ticks,
                outcome: r.done.clone(),
            },
        }
    }

    /// Starts `s` on a thread of its own; its page is kept when it ends.
    fn launch(&self, s: Scenario) -> Result<u64, UiError> {
        let mut runs = lock(&self.runs);
        if runs.current.as_ref().is_some_and(|r| r.done.is_none()) {
            return Err(UiError::Busy);
        }
        runs.next_id += 1;
        let id = runs.next_id;
        let stop = Arc::new(AtomicBool::new(false));
        let tick = Arc::new(AtomicU64::new(0));
        let live = Arc::new(Mutex::new(live::Live::default()));
        runs.current = Some(RunSlot {
            id,
            stop: stop.clone(),
            tick: tick.clone(),
            max_ticks: s.max_ticks,
            live: live.clone(),
            done: None,
        });
        let shared = self.runs.clone();
        std::thread::spawn(move || {
            let mut replay = Replay::every_map(s.starts.len());
            let mut messages = Messages::served();
            // `s` was checked, so its strategy exists; were it not, the
            // slot is freed so that the page does not wait for ever.
            let run = match Simulation::new(&s) {
                Ok(sim) => sim
                    .with_probe(&mut replay)
                    .with_probe(live::LiveProbe::new(live, tick))
                    .with_trace(&mut messages)
                    .with_stop(&stop)
                    .run(),
                Err(_) => {
                    let mut runs = lock(&shared);
                    if runs.current.as_ref().is_some_and(|r| r.id == id) {
                        runs.current = None;
                    }
                    return;
                }
            };
            let base = format!("/api/run/{id}");
            let page = crate::viewer::to_html_served(&s, &replay, &messages, &run, &base);
            let record = Record {
                scenario: s,
                replay,
                messages,
            };
            let mut runs = lock(&shared);
            runs.pages.push((id, Arc::new(page)));
            // The one before goes: a 64-robot run on a 512² map keeps
            // about 600 MB.
            runs.record = Some((id, Arc::new(record)));
            let excess = runs.pages.len().saturating_sub(KEEP_PAGES);
            runs.pages.drain(..excess);
            if let Some(r) = runs.current.as_mut().filter(|r| r.id == id) {
                r.done = Some(run.outcome);
            }
        });
        Ok(id)
    }
}

impl Ui {
    /// `/api/run/N/own?robot=R`, `/api/run/N/rx?from=A&to=B` and
    /// `/api/run/N/cell?x=X&y=Y&tick=T`: parts of run N's record.
    fn record_part(
        &self,
        path: &str,
        q: &impl Fn(&str) -> Option<String>,
    ) -> Result<Reply, UiError> {
        let rest = &path["/api/run/".len()..];
        let (id, part) = rest.split_once('/').unwrap_or((rest, ""));
        let id: Option<u64> = id.parse().ok();
        let record = lock(&self.runs)
            .record
            .clone()
            .filter(|(k, _)| Some(*k) == id)
            .map(|(_, r)| r)
            .ok_or_else(|| {
                UiError::Gone(format!(
                    "run {}: only the newest run's record is kept (its page still plays; run it again for the rest)",
                    id.map_or("?".into(), |i| i.to_string())
                ))
            })?;
        let number = |k: &str| -> Result<u64, UiError> {
            q(k).and_then(|v| v.parse().ok())
                .ok_or_else(|| UiError::Request(format!("{part}: give ?{k}= a whole number")))
        };
        let body = match part {
            "own" => {
                let r = number("robot")?;
                crate::viewer::own_json(&record.replay, r as usize).ok_or_else(|| {
                    UiError::Request(format!("own: no robot {r} in run {}", id.unwrap_or(0)))
                })?
            }
            "rx" => {
                let (from, to) = (number("from")?, number("to")?);
                if to < from || to - from >= RADIO_TICKS {
                    return Err(UiError::Request(format!(
                        "rx: ask for 1 to {RADIO_TICKS} ticks (from {from} to {to})"
                    )));
                }
                crate::viewer::rx_json(&record.scenario, &record.messages, from, to)
            }
            "cell" => {
                let (x, y, tick) = (number("x")?, number("y")?, number("tick")?);
                let dims = record.scenario.grid.dims();
                if x >= u64::from(dims.width) || y >= u64::from(dims.height) {
                    return Err(UiError::Request(format!(
                        "cell: ({x}, {y}) is outside the {}×{} map",
                        dims.width, dims.height
                    )));
                }
                let i = (y * u64::from(dims.width) + x) as u32;
                crate::viewer::cell_json(&record.replay, i, tick)
            }
            _ => {
                return Err(UiError::Request(format!(
                    "no part `{part}` of a run: own, rx or cell"
                )));
            }
        };
        Ok(text(200, "application/json", body))
    }
}

fn lock(m: &Mutex<Runs>) -> std::sync::MutexGuard<'_, Runs> {
    // A run thread that panicked leaves the list usable.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// (path, RON text) of the scenario the page opens with.
fn first_scenario(cfg: &UiConfig) -> Result<(String, String), UiError> {
    use crate::scenario::{MapSpec, RobotsSpec, ScenarioFile};
    let Some(open) = &cfg.open else {
        let mut rows = vec!["#".repeat(32)];
        rows.extend((0..14).map(|_| format!("#{}#", ".".repeat(30))));
        rows.push("#".repeat(32));
        let f = ScenarioFile::new(MapSpec::Inline(rows), RobotsSpec::At(vec![(1, 1), (2, 1)]));
        return Ok(("scenario.ron".into(), f.to_ron()));
    };
    let full = cfg.root.join(open);
    if open.ends_with(".ron") {
        let text = std::fs::read_to_string(&full)
            .map_err(|e| UiError::Io(format!("cannot read {}: {e}", full.display())))?;
        return Ok((open.clone(), text));
    }
    // A bare map: a new scenario beside it that names it.
    let imported = api::import_file(&full, Default::default(), 4)?;
    let name = full
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let f = ScenarioFile::new(MapSpec::File(name), RobotsSpec::At(imported.starts));
    let path = PathBuf::from(open).with_extension("ron");
    Ok((path.display().to_string(), f.to_ron()))
}

/// 128 bits from the operating system's generator (not a simulation draw:
/// it only guards the server).
fn new_token() -> String {
    use rand::RngExt;
    let mut rng = rand::rng();
    format!("{:016x}{:016x}", rng.random::<u64>(), rng.random::<u64>())
}

fn edit_of(body: &[u8]) -> Result<api::Edit, UiError> {
    serde_json::from_slice(body).map_err(|e| UiError::Request(format!("bad request: {e}")))
}

fn text(status: u16, kind: &'static str, body: String) -> Reply {
    Reply::new(status, kind, body)
}

fn json<T: Serialize>(v: &T) -> Result<Reply, UiError> {
    let body = serde_json::to_string(v).map_err(|e| UiError::Io(e.to_string()))?;
    Ok(text(200, "application/json", body))
}

fn error(e: &UiError) -> Reply {
    error_with(e.status(), e)
}

fn error_with(status: u16, e: &UiError) -> Reply {
    let body =
        serde_json::json!({ "error": e.to_string(), "exists": matches!(e, UiError::Exists(_)) });
    text(status, "application/json", body.to_string())
}

const EDITOR: &str = include_str!("../../assets/web/editor.html");
