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

/// The most receptions a [`Messages::served`] record keeps (12 bytes
/// each): the 27 million of a 64-robot run on a 512² map fit.
pub const MAX_SERVED_RECEPTIONS: usize = 32 << 20;

/// Records, from a run's trace, what the page shows of the radio and of
/// the decisions.
#[derive(Debug)]
pub struct Messages {
    /// (from, to, bytes) of each reception, in tick order...
    receptions: Vec<(u32, u32, u32)>,
    /// ... and (tick, index of its first reception) of each tick with one.
    rx_ticks: Vec<(u64, usize)>,
    /// Receptions not kept (beyond `limit`).
    left_out: u64,
    /// (tick sent, from, to) of each reception the channel lost, as many
    /// as `limit`.
    lost: Vec<(u64, u32, u32)>,
    lost_left_out: u64,
    limit: usize,
    decisions: Vec<Decision>,
    causes: Vec<String>,
}

impl Default for Messages {
    fn default() -> Self {
        Messages::keeping(MAX_RECEPTIONS)
    }
}

impl Messages {
    /// An empty record for a page that embeds it: as many receptions as
    /// [`MAX_RECEPTIONS`].
    pub fn new() -> Self {
        Messages::default()
    }

    /// An empty record for a server that hands the radio out by ticks
    /// ([`rx_json`]): as many receptions as [`MAX_SERVED_RECEPTIONS`].
    pub fn served() -> Self {
        Messages::keeping(MAX_SERVED_RECEPTIONS)
    }

    fn keeping(limit: usize) -> Self {
        Messages {
            receptions: Vec::new(),
            rx_ticks: Vec::new(),
            left_out: 0,
            lost: Vec::new(),
            lost_left_out: 0,
            limit,
            decisions: Vec::new(),
            causes: Vec::new(),
        }
    }

    /// Receptions kept, and how many were left out.
    pub fn receptions(&self) -> (usize, u64) {
        (self.receptions.len(), self.left_out)
    }

    /// The receptions kept of ticks `from..=to`, (tick, from, to, bytes),
    /// in tick order.
    fn receptions_within(
        &self,
        from: u64,
        to: u64,
    ) -> impl Iterator<Item = (u64, u32, u32, u32)> + '_ {
        let a = self.rx_ticks.partition_point(|&(t, _)| t < from);
        let b = self.rx_ticks.partition_point(|&(t, _)| t <= to);
        self.rx_ticks[a..b]
            .iter()
            .enumerate()
            .flat_map(move |(k, &(t, start))| {
                let end = self
                    .rx_ticks
                    .get(a + k + 1)
                    .map_or(self.receptions.len(), |n| n.1);
                self.receptions[start..end]
                    .iter()
                    .map(move |&(f, r, b)| (t, f, r, b))
            })
    }

    /// Lost receptions kept, and how many were left out.
    pub fn lost_receptions(&self) -> (usize, u64) {
        (self.lost.len(), self.lost_left_out)
    }
}

impl TraceSink for Messages {
    fn lost(&mut self, tick: u64, from: u32, to: &[u32]) {
        for &r in to {
            if self.lost.len() < self.limit {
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
                if self.receptions.len() < self.limit {
                    if self.rx_ticks.last().is_none_or(|&(t, _)| t != *tick) {
                        self.rx_ticks.push((*tick, self.receptions.len()));
                    }
                    self.receptions.push((*from, *robot, *bytes));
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
    /// Every robot's map, whatever its size (not only [`MAX_MAP_CELLS`]).
    every_map: bool,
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

    /// A recorder that keeps every robot's own map whatever the map's size,
    /// for a server that hands them out one at a time ([`own_json`]).
    pub fn every_map(robots: usize) -> Self {
        Replay {
            every_map: true,
            ..Replay::new(robots)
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
            let n = if self.every_map {
                s.maps.len()
            } else {
                s.maps.len().min(MAX_MAP_CELLS / cells)
            };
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
fn data_json(
    s: &Scenario,
    replay: &Replay,
    messages: Option<&Messages>,
    run: &Finished,
    served: Option<&str>,
) -> String {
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
    // Tracks flat, [tick, x, y, heading, ...], each entry but a track's
    // first as steps from the one before (tick, x and y; mostly 1, 0 or
    // ±1): half the size of absolute entries on a long run.
    j.push_str("\",\"tracks\":[");
    for (r, track) in replay.tracks.iter().enumerate() {
        if r > 0 {
            j.push(',');
        }
        j.push('[');
        let mut last = (0, 0, 0);
        for (k, &(t, c, h)) in track.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let (x, y) = (i64::from(c.x), i64::from(c.y));
            let _ = write!(
                j,
                "{},{},{},{}",
                t - last.0,
                x - last.1,
                y - last.2,
                h.compass()
            );
            last = (t, x, y);
        }
        j.push(']');
    }
    j.push(']');
    // Own maps: per recorded robot, flat [tick step, cell step, state,
    // ...]: the tick as a step from the previous change (mostly 0 or 1),
    // the cell as a step from the previous one of the same tick (a tick's
    // changes are in index order) or as itself on a new tick. A third
    // smaller than plain ticks and indices on 64room_005.
    if let Some(base) = served {
        // Own maps and the radio are asked for when the page needs them.
        let (kept, left_out) = messages.map_or((0, 0), |m| (m.receptions.len(), m.left_out));
        let _ = write!(
            j,
            ",\"served\":{{\"base\":{},\"own\":{},\"rx\":{kept},\"rx_left_out\":{left_out}}}",
            serde_json::to_string(base).unwrap_or_else(|_| "\"\"".into()),
            replay.recorded_maps()
        );
    } else {
        j.push_str(",\"own\":[");
        for (r, own) in replay.maps.iter().flatten().enumerate() {
            if r > 0 {
                j.push(',');
            }
            own_changes(&mut j, own);
        }
        j.push(']');
    }
    if let Some(m) = messages {
        if served.is_none() {
            j.push_str(",\"rx\":");
            radio(
                &mut j,
                m,
                m.receptions_within(0, u64::MAX),
                |_| true,
                s.comm.latency,
            );
            let _ = write!(j, ",\"rx_left_out\":{}", m.left_out);
        }
        // Decisions flat: [tick, robot, x, y, cost, candidates, cause, ...]
        // (-1: none), the tick as a step from the decision before.
        let _ = write!(j, ",\"lost_left_out\":{},\"decisions\":[", m.lost_left_out);
        let mut last = 0;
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
                d.tick - last,
                d.robot,
                d.candidates,
                d.cause
            );
            last = d.tick;
        }
        j.push_str("],\"causes\":");
        j.push_str(&serde_json::to_string(&m.causes).unwrap_or_else(|_| "[]".into()));
    }
    j.push_str(",\"outcome\":");
    j.push_str(&serde_json::to_string(&run.outcome).unwrap_or_else(|_| "{}".into()));
    j.push('}');
    j
}

/// One robot's own map changes, flat: [tick step, cell step, state, ...]:
/// the tick as a step from the previous change (mostly 0 or 1), the cell
/// as a step from the previous one of the same tick (a tick's changes are
/// in index order) or as itself on a new tick. A third smaller than plain
/// ticks and indices on 64room_005.
fn own_changes(j: &mut String, own: &OwnMap) {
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

/// Receptions as a flat array [tick, from, to, bytes, ...], then
/// `,"lost":` and the lost receptions whose arrival tick passes `keep`,
/// at the tick they would have arrived (the radio's latency after the
/// send; jitter aside): [tick, from, to, ...].
fn radio(
    j: &mut String,
    m: &Messages,
    receptions: impl Iterator<Item = (u64, u32, u32, u32)>,
    keep: impl Fn(u64) -> bool,
    latency: u64,
) {
    j.push('[');
    for (k, (t, f, r, b)) in receptions.enumerate() {
        if k > 0 {
            j.push(',');
        }
        let _ = write!(j, "{t},{f},{r},{b}");
    }
    j.push_str("],\"lost\":[");
    let mut first = true;
    for &(t, f, r) in m.lost.iter().filter(|l| keep(l.0 + latency)) {
        if !first {
            j.push(',');
        }
        first = false;
        let _ = write!(j, "{},{f},{r}", t + latency);
    }
    j.push(']');
}

/// Robot `r`'s own map for a page served with [`to_html_served`], as the
/// page embeds one (see `own_changes`); `None` if it was not recorded.
pub fn own_json(replay: &Replay, r: usize) -> Option<String> {
    let own = replay.maps.as_ref()?.get(r)?;
    let mut j = String::with_capacity(own.changes.len() * 8 + 2);
    own_changes(&mut j, own);
    Some(j)
}

/// Who knows cell `i` at `tick` for a page served with [`to_html_served`]:
/// `[[robot, tick it first knew the cell], ...]`, robots in order, from
/// every own map `replay` recorded.
pub fn cell_json(replay: &Replay, i: u32, tick: u64) -> String {
    let mut known = Vec::new();
    for (r, own) in replay.maps.iter().flatten().enumerate() {
        let first = own
            .changes
            .iter()
            .take_while(|c| c.0 <= tick)
            .find(|c| c.1 == i && c.2 != CellState::Unknown);
        if let Some(&(t, _, _)) = first {
            known.push([r as u64, t]);
        }
    }
    serde_json::to_string(&known).unwrap_or_else(|_| "[]".into())
}

/// The radio of ticks `from..=to` for a page served with
/// [`to_html_served`]: `{"rx":[tick, from, to, bytes, ...],"lost":[tick,
/// from, to, ...]}` (lost ones at the tick they would have arrived).
pub fn rx_json(s: &Scenario, messages: &Messages, from: u64, to: u64) -> String {
    let mut j = String::from("{\"rx\":");
    let latency = s.comm.latency;
    radio(
        &mut j,
        messages,
        messages.receptions_within(from, to),
        |t| (from..=to).contains(&t),
        latency,
    );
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
    page_of(s, &data_json(s, replay, messages, run, None))
}

/// The page of [`to_html`] for a server that keeps `replay` and
/// `messages` and answers for them under `base` (`BASE/own?robot=R`:
/// [`own_json`]; `BASE/rx?from=A&to=B`: [`rx_json`]): every robot's own
/// map and the whole radio, without embedding them (a 64-robot run on a
/// 512² map would need hundreds of megabytes).
pub fn to_html_served(
    s: &Scenario,
    replay: &Replay,
    messages: &Messages,
    run: &Finished,
    base: &str,
) -> String {
    page_of(s, &data_json(s, replay, Some(messages), run, Some(base)))
}

fn page_of(s: &Scenario, data: &str) -> String {
    let data = script_safe(data);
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
