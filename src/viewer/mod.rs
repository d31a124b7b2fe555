//! A run as one self-contained HTML page (`essaim run S --html run.html`):
//! the true map, what the swarm knew at each tick, every robot's cell,
//! heading and trail, a timeline to play, scrub and step, and the coverage
//! curve with a cursor. Everything is inline (no network access, no CDN),
//! so the file opens from disk. Owns the recording of a run for the page
//! and the page's text; it reads the run through a [`Probe`] and may not
//! change it.
//!
//! The data is small by construction: per robot only the ticks its pose
//! changed, per cell the tick the swarm first saw it. With a [`Messages`]
//! recorder on the run's trace the page also shows the radio (each
//! reception as an arc from sender to receiver at its tick, and a list to
//! filter and click) and the decisions (each robot's target as it
//! believed, with the cost and the candidates it chose among); receptions
//! beyond [`MAX_RECEPTIONS`] are left out, and the page says so.
//!
//! ```
//! use essaim::{Scenario, Simulation, viewer::Replay};
//! let s = Scenario::from_ron(
//!     "Scenario(map: Inline([\"#####\", \"#...#\", \"#####\"]), robots: At([(1, 1)]))",
//!     "tiny.ron",
//!     std::path::Path::new("."),
//! )
//! .unwrap();
//! let mut replay = Replay::new(s.starts.len());
//! let run = Simulation::new(&s).unwrap().with_probe(&mut replay).run();
//! let page = essaim::viewer::to_html(&s, &replay, None, &run);
//! assert!(page.starts_with("<!DOCTYPE html>"));
//! assert_eq!(replay.track(0).last().map(|p| p.1), Some(run.poses[0].cell));
//! ```

use crate::engine::{Probe, Snapshot};
use crate::geom::{Cell, Heading, Pose};
use crate::map::CellState;
use crate::pilot::Note;
use crate::trace::{TraceEvent, TraceSink};
use crate::{Finished, Scenario};
use std::fmt::Write;

/// The most receptions a page lists and draws (a 64-robot run on a 512²
/// map makes 27 million).
pub const MAX_RECEPTIONS: usize = 200_000;

/// One decision as the page lists it.
#[derive(Debug, Clone, Copy)]
struct Decision {
    tick: u64,
    robot: u32,
    target: Option<Cell>,
    cost: Option<u32>,
    candidates: usize,
    /// Index into [`Messages::causes`].
    cause: usize,
}

/// Records, from a run's trace, what the page shows of the radio and of
/// the decisions.
#[derive(Debug, Default)]
pub struct Messages {
    /// (tick, from, to, bytes).
    receptions: Vec<(u64, u32, u32, u32)>,
    /// Receptions not kept (beyond [`MAX_RECEPTIONS`]).
    left_out: u64,
    /// (tick sent, from, to) of each reception the channel lost, as many
    /// as [`MAX_RECEPTIONS`].
    lost: Vec<(u64, u32, u32)>,
    lost_left_out: u64,
    decisions: Vec<Decision>,
    causes: Vec<String>,
}

impl Messages {
    /// An empty record.
    pub fn new() -> Self {
        Messages::default()
    }

    /// Receptions kept, and how many were left out.
    pub fn receptions(&self) -> (usize, u64) {
        (self.receptions.len(), self.left_out)
    }

    /// Lost receptions kept, and how many were left out.
    pub fn lost_receptions(&self) -> (usize, u64) {
        (self.lost.len(), self.lost_left_out)
    }
}

impl TraceSink for Messages {
    fn lost(&mut self, tick: u64, from: u32, to: &[u32]) {
        for &r in to {
            if self.lost.len() < MAX_RECEPTIONS {
                self.lost.push((tick, from, r));
            } else {
                self.lost_left_out += 1;
            }
        }
    }

    fn record(&mut self, e: &TraceEvent) {
        match e {
            TraceEvent::Receive {
                tick,
                robot,
                from,
                bytes,
                ..
            } => {
                if self.receptions.len() < MAX_RECEPTIONS {
                    self.receptions.push((*tick, *from, *robot, *bytes));
                } else {
                    self.left_out += 1;
                }
            }
            TraceEvent::Note {
                tick,
                robot,
                note:
                    Note::Decision {
                        target,
                        cost,
                        candidates,
                        cause,
                    },
            } => {
                let k = match self.causes.iter().position(|c| c == cause) {
                    Some(k) => k,
                    None => {
                        self.causes.push(cause.clone());
                        self.causes.len() - 1
                    }
                };
                self.decisions.push(Decision {
                    tick: *tick,
                    robot: *robot,
                    target: *target,
                    cost: *cost,
                    candidates: *candidates,
                    cause: k,
                });
            }
            _ => {}
        }
    }
}

/// The most cells × robots of own maps a page carries: robots 0, 1, ...
/// are recorded while their maps fit (every robot on `rooms`, 16 on a
/// 256×256 map, 4 on a 512×512 one); the page says which.
pub const MAX_MAP_CELLS: usize = 1 << 20;

/// One robot's map as the page replays it.
#[derive(Debug, Default)]
struct OwnMap {
    shadow: Vec<u64>,
    version: Option<usize>,
    /// (tick, cell index, state from then on), in tick order.
    changes: Vec<(u64, u32, CellState)>,
}

/// Records, tick by tick, what the page replays: each robot's pose when
/// it changes, and the cells of the first robots' own maps when they
/// change (as many robots as [`MAX_MAP_CELLS`] allows).
#[derive(Debug, Default)]
pub struct Replay {
    tracks: Vec<Vec<(u64, Cell, Heading)>>,
    /// `None` until the first sample says how large a map is.
    maps: Option<Vec<OwnMap>>,
    scratch: Vec<(u32, CellState)>,
}

impl Replay {
    /// A recorder for a run of `robots` robots.
    pub fn new(robots: usize) -> Self {
        Replay {
            tracks: vec![Vec::new(); robots],
            ..Replay::default()
        }
    }

    /// Robot `r`'s poses, each with the first tick it held it.
    pub fn track(&self, r: usize) -> &[(u64, Cell, Heading)] {
        &self.tracks[r]
    }

    /// How many robots' own maps were recorded (robots `0..n`).
    pub fn recorded_maps(&self) -> usize {
        self.maps.as_ref().map_or(0, Vec::len)
    }

    /// Robot `r`'s map changes, (tick, cell index, state from then on), if
    /// its map was recorded.
    pub fn map_changes(&self, r: usize) -> Option<&[(u64, u32, CellState)]> {
        Some(&self.maps.as_ref()?.get(r)?.changes)
    }
}

impl Probe for Replay {
    fn every(&self) -> u64 {
        1
    }

    fn sample(&mut self, s: &Snapshot<'_>) {
        if self.tracks.len() < s.poses.len() {
            self.tracks.resize(s.poses.len(), Vec::new());
        }
        let cells = s.grid.dims().len().max(1);
        let maps = self.maps.get_or_insert_with(|| {
            let n = s.maps.len().min(MAX_MAP_CELLS / cells);
            (0..n).map(|_| OwnMap::default()).collect()
        });
        for (own, map) in maps.iter_mut().zip(&s.maps) {
            // A map's version moves with every change it takes.
            if own.version == Some(map.version()) {
                continue;
            }
            own.version = Some(map.version());
            self.scratch.clear();
            map.catch_up(&mut own.shadow, &mut self.scratch);
            own.changes
                .extend(self.scratch.iter().map(|&(i, st)| (s.tick, i, st)));
        }
        for (track, &Pose { cell, heading }) in self.tracks.iter_mut().zip(&s.poses) {
            if track
                .last()
                .is_none_or(|&(_, c, h)| c != cell || h != heading)
            {
                track.push((s.tick, cell, heading));
            }
        }
    }
}

/// The page's data as JSON: map rows, the tick each cell was first seen
/// (-1: never) and whether it is reachable, the tracks, the outcome.
fn data_json(s: &Scenario, replay: &Replay, messages: Option<&Messages>, run: &Finished) -> String {
    let dims = s.grid.dims();
    let mut j = String::with_capacity(dims.len() * 4 + 1024);
    j.push_str("{\"name\":");
    j.push_str(&serde_json::to_string(&s.name).unwrap_or_else(|_| "\"\"".into()));
    let _ = write!(
        j,
        ",\"width\":{},\"height\":{},\"eight\":{},\"size\":{},\"end\":{},\"makespan\":{},\"rows\":",
        dims.width,
        dims.height,
        s.movement == crate::geom::Movement::Eight,
        s.body.size,
        run.outcome.finished_ticks,
        run.outcome
            .makespan_ticks
            .map_or("null".to_string(), |m| m.to_string())
    );
    j.push_str(&serde_json::to_string(&s.grid.to_ascii()).unwrap_or_else(|_| "[]".into()));
    // First-seen ticks, and reachability as a string of 0/1.
    j.push_str(",\"seen\":[");
    let coverage = run.coverage.as_ref();
    for i in 0..dims.len() {
        if i > 0 {
            j.push(',');
        }
        match coverage.and_then(|c| c.first_seen(i)) {
            Some(t) => {
                let _ = write!(j, "{t}");
            }
            None => j.push_str("-1"),
        }
    }
    j.push_str("],\"reachable\":\"");
    for i in 0..dims.len() {
        let reachable = coverage.map_or(!s.grid.is_obstacle(dims.cell(i)), |c| c.is_reachable(i));
        j.push(if reachable { '1' } else { '0' });
    }
    j.push_str("\",\"tracks\":[");
    for (r, track) in replay.tracks.iter().enumerate() {
        if r > 0 {
            j.push(',');
        }
        j.push('[');
        for (k, &(t, c, h)) in track.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let _ = write!(j, "{t},{},{},{}", c.x, c.y, h.compass());
        }
        j.push(']');
    }
    j.push(']');
    // Own maps: per recorded robot, flat [tick step, cell step, state,
    // ...]: the tick as a step from the previous change (mostly 0 or 1),
    // the cell as a step from the previous one of the same tick (a tick's
    // changes are in index order) or as itself on a new tick. A third
    // smaller than plain ticks and indices on 64room_005.
    j.push_str(",\"own\":[");
    for (r, own) in replay.maps.iter().flatten().enumerate() {
        if r > 0 {
            j.push(',');
        }
        j.push('[');
        let (mut last_t, mut last_i) = (0, 0);
        for (k, &(t, i, st)) in own.changes.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let di = if k > 0 && t == last_t { i - last_i } else { i };
            let _ = write!(j, "{},{di},{}", t - last_t, st as u8);
            (last_t, last_i) = (t, i);
        }
        j.push(']');
    }
    j.push(']');
    if let Some(m) = messages {
        // Flat arrays: [tick, from, to, bytes, ...] and [tick, robot, x, y,
        // cost, candidates, cause, ...] (-1: none).
        j.push_str(",\"rx\":[");
        for (k, &(t, f, r, b)) in m.receptions.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let _ = write!(j, "{t},{f},{r},{b}");
        }
        // Lost receptions at the tick they would have arrived (the
        // radio's latency after the send; jitter aside): [tick, from, to, ...].
        let _ = write!(j, "],\"rx_left_out\":{},\"lost\":[", m.left_out);
        for (k, &(t, f, r)) in m.lost.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let _ = write!(j, "{},{f},{r}", t + s.comm.latency);
        }
        let _ = write!(j, "],\"lost_left_out\":{},\"decisions\":[", m.lost_left_out);
        for (k, d) in m.decisions.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let (x, y) = d
                .target
                .map_or((-1, -1), |c| (i64::from(c.x), i64::from(c.y)));
            let cost = d.cost.map_or(-1, i64::from);
            let _ = write!(
                j,
                "{},{},{x},{y},{cost},{},{}",
                d.tick, d.robot, d.candidates, d.cause
            );
        }
        j.push_str("],\"causes\":");
        j.push_str(&serde_json::to_string(&m.causes).unwrap_or_else(|_| "[]".into()));
    }
    j.push_str(",\"outcome\":");
    j.push_str(&serde_json::to_string(&run.outcome).unwrap_or_else(|_| "{}".into()));
    j.push('}');
    j
}

/// The whole page for a run recorded by `replay` (and by `messages`, if
/// the run's trace went to one).
pub fn to_html(
    s: &Scenario,
    replay: &Replay,
    messages: Option<&Messages>,
    run: &Finished,
) -> String {
    // No `<`, `>` or `&` inside the JSON's script element (`</script>`
    // would end it, `<!--` would make the parser look for another), and
    // the template filled in one pass, so that a name holding a marker
    // is never filled in itself.
    let data = script_safe(&data_json(s, replay, messages, run));
    let title = html_escape(&s.name);
    let (head, rest) = PAGE.split_once("{{TITLE}}").unwrap_or((PAGE, ""));
    let (middle, tail) = rest.split_once("{{DATA}}").unwrap_or((rest, ""));
    let mut page = String::with_capacity(PAGE.len() + title.len() + data.len());
    for part in [head, &title, middle, &data, tail] {
        page.push_str(part);
    }
    page
}

/// JSON text that holds no `<`, `>` or `&` (escaped as `\u003c`, ...:
/// the same JSON value), so that it can stand inside a `<script>` element.
fn script_safe(json: &str) -> String {
    json.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

/// Two replay pages ([`to_html`]) side by side on one timeline: a slider
/// and Play for both, and a tick scrubbed or played in one is shown in the
/// other. `labels` name the two (e.g. the strategies); the page is
/// self-contained, as each replay is.
pub fn side_by_side(title: &str, labels: [&str; 2], pages: [&str; 2]) -> String {
    let fill = [
        ("{{TITLE}}", html_escape(title)),
        ("{{LABEL_A}}", html_escape(labels[0])),
        ("{{LABEL_B}}", html_escape(labels[1])),
        // In an attribute: every `&`, `<`, `>` and quote escaped, so the
        // page's own markup cannot end it.
        ("{{PAGE_A}}", html_escape(pages[0])),
        ("{{PAGE_B}}", html_escape(pages[1])),
    ];
    // In one pass over the template, so that what is filled in is never
    // read for markers.
    let mut out = String::with_capacity(SIDE.len() + pages[0].len() + pages[1].len());
    let mut rest = SIDE;
    while let Some(at) = rest.find("{{") {
        out.push_str(&rest[..at]);
        match fill.iter().find(|(k, _)| rest[at..].starts_with(k)) {
            Some((k, v)) => {
                out.push_str(v);
                rest = &rest[at + k.len()..];
            }
            None => {
                out.push_str("{{");
                rest = &rest[at + 2..];
            }
        }
    }
    out.push_str(rest);
    out
}

const SIDE: &str = include_str!("../../assets/web/side.html");

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

const PAGE: &str = include_str!("../../assets/web/replay.html");
