//! One line of a sweep's `results.csv`: the job's parameters and every
//! outcome field but the per-robot rows, and reading and writing the file.
//! Owns the file's columns; it runs nothing.
//!
//! The row spells the outcome's fields out rather than flattening an
//! [`Outcome`] into it: the csv crate cannot serialize `#[serde(flatten)]`
//! (BurntSushi/rust-csv#155), and the columns keep the order files written
//! earlier have, so that a new field goes last. `Row::of` is the one place
//! an outcome becomes a row; `tests/integration/sweep.rs` fails when the
//! outcome has a field the row lacks or a row differs from its run.

use super::{Job, Sweep, SweepError, io_err, protocol_name, run_key};
use crate::metrics::Outcome;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One line of `results.csv`: the job's parameters, then the outcome,
/// then one column per sweep axis.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The run's position in the sweep's order (what merged shards sort
    /// on).
    pub job: usize,
    /// The scenario's name.
    pub scenario: String,
    /// The strategy's name.
    pub strategy: String,
    /// Robots in the run.
    pub robots: usize,
    /// The protocol's name.
    pub protocol: String,
    /// The constant loss rate swept, empty when the scenario's own channel
    /// was used.
    pub loss: Option<f64>,
    /// The seed.
    pub seed: u64,
    /// As the outcome's [`completed`](crate::Outcome::completed).
    pub completed: bool,
    /// As the outcome's [`reason`](crate::Outcome::reason).
    pub reason: String,
    /// As the outcome's [`makespan_ticks`](crate::Outcome::makespan_ticks).
    pub makespan_ticks: Option<u64>,
    /// As the outcome's [`finished_ticks`](crate::Outcome::finished_ticks).
    pub finished_ticks: u64,
    /// As the outcome's [`explored_fraction`](crate::Outcome::explored_fraction).
    pub explored_fraction: f64,
    /// As the outcome's [`reachable_cells`](crate::Outcome::reachable_cells).
    pub reachable_cells: u64,
    /// As the outcome's [`unreachable_cells`](crate::Outcome::unreachable_cells).
    #[serde(default)]
    pub unreachable_cells: u64,
    /// As the outcome's [`total_distance`](crate::Outcome::total_distance).
    pub total_distance: u64,
    /// As the outcome's [`idle_ticks`](crate::Outcome::idle_ticks).
    pub idle_ticks: u64,
    /// As the outcome's [`decisions`](crate::Outcome::decisions).
    pub decisions: u64,
    /// As the outcome's [`target_changes`](crate::Outcome::target_changes).
    pub target_changes: u64,
    /// As the outcome's [`oscillations`](crate::Outcome::oscillations).
    #[serde(default)]
    pub oscillations: u64,
    /// As the outcome's [`messages_sent`](crate::Outcome::messages_sent).
    pub messages_sent: u64,
    /// As the outcome's [`messages_delivered`](crate::Outcome::messages_delivered).
    pub messages_delivered: u64,
    /// As the outcome's [`bytes_sent`](crate::Outcome::bytes_sent).
    pub bytes_sent: u64,
    /// As the outcome's [`messages_dropped`](crate::Outcome::messages_dropped).
    pub messages_dropped: u64,
    /// As the outcome's [`duplicates_received`](crate::Outcome::duplicates_received).
    pub duplicates_received: u64,
    /// As the outcome's [`final_divergence`](crate::Outcome::final_divergence).
    pub final_divergence: f64,
    /// As the outcome's [`mean_divergence`](crate::Outcome::mean_divergence).
    pub mean_divergence: f64,
    /// As the outcome's [`overlap_cells`](crate::Outcome::overlap_cells).
    pub overlap_cells: u64,
    /// As the outcome's [`events`](crate::Outcome::events).
    pub events: u64,
    /// As the outcome's [`trace_hash`](crate::Outcome::trace_hash).
    pub trace_hash: String,
    /// Cells some robot's final map has wrong (sensor noise); last, so that
    /// the columns before keep their places.
    #[serde(default)]
    pub map_false_free: u64,
    /// As the outcome's [`map_false_obstacle`](crate::Outcome::map_false_obstacle).
    #[serde(default)]
    pub map_false_obstacle: u64,
    /// As the outcome's [`map_conflicts`](crate::Outcome::map_conflicts).
    #[serde(default)]
    pub map_conflicts: u64,
    /// Odometry drift: mean (over robots, at the end) and largest (over
    /// the run) cells between believed and true cell.
    #[serde(default)]
    pub pose_error_mean: f64,
    /// As the outcome's [`pose_error_max`](crate::Outcome::pose_error_max).
    #[serde(default)]
    pub pose_error_max: u32,
    /// As the outcome's [`messages_relayed`](crate::Outcome::messages_relayed).
    #[serde(default)]
    pub messages_relayed: u64,
    /// Each sweep axis's path and value (RON text), the last columns, one
    /// per axis, headed by the path.
    #[serde(skip)]
    pub axes: Vec<(String, String)>,
}

impl Row {
    pub(super) fn of(sweep: &Sweep, job: &Job, o: &Outcome) -> Row {
        let s = &sweep.scenarios[job.scenario];
        Row {
            job: job.index,
            scenario: o.scenario.clone(),
            strategy: o.strategy.clone(),
            robots: o.robots,
            protocol: job
                .protocol
                .clone()
                .unwrap_or_else(|| protocol_name(&s.comm.protocol)),
            loss: job.loss,
            seed: o.seed,
            completed: o.completed,
            reason: o.reason.to_string(),
            makespan_ticks: o.makespan_ticks,
            finished_ticks: o.finished_ticks,
            explored_fraction: o.explored_fraction,
            reachable_cells: o.reachable_cells,
            unreachable_cells: o.unreachable_cells,
            total_distance: o.total_distance,
            idle_ticks: o.idle_ticks,
            decisions: o.decisions,
            target_changes: o.target_changes,
            oscillations: o.oscillations,
            messages_sent: o.messages_sent,
            messages_delivered: o.messages_delivered,
            bytes_sent: o.bytes_sent,
            messages_dropped: o.messages_dropped,
            duplicates_received: o.duplicates_received,
            final_divergence: o.final_divergence,
            mean_divergence: o.mean_divergence,
            overlap_cells: o.overlap_cells,
            events: o.events,
            trace_hash: o.trace_hash.clone(),
            map_false_free: o.map_false_free,
            map_false_obstacle: o.map_false_obstacle,
            map_conflicts: o.map_conflicts,
            pose_error_mean: o.pose_error_mean,
            pose_error_max: o.pose_error_max,
            messages_relayed: o.messages_relayed,
            axes: sweep.axis_values(job),
        }
    }

    /// The configuration and seed that identify a run.
    pub fn key(&self) -> String {
        run_key(
            &self.scenario,
            &self.strategy,
            self.robots,
            &self.protocol,
            self.loss,
            &self.axes,
            self.seed,
        )
    }
}

/// Reads a `results.csv` (missing file: no rows).
pub fn read_results(path: &Path) -> Result<Vec<Row>, SweepError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    // Every row is written with its newline: a sweep killed mid-write
    // leaves a last line without one. Drop it; that run is done again.
    if bytes.last().is_some_and(|&b| b != b'\n') {
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.truncate(keep);
    }
    let bad = |e: String| {
        io_err(
            path,
            format!("not a results file written by essaim sweep: {e}"),
        )
    };
    let mut rd = csv::Reader::from_reader(bytes.as_slice());
    let headers = rd.headers().map_err(|e| bad(e.to_string()))?.clone();
    // The columns past the row's own are the sweep's axes.
    let own = columns().len();
    let axes: Vec<String> = headers.iter().skip(own).map(str::to_string).collect();
    let mut rows = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let mut row: Row = rec
            .deserialize(Some(&headers))
            .map_err(|e| bad(e.to_string()))?;
        row.axes = axes
            .iter()
            .zip(rec.iter().skip(own))
            .map(|(p, v)| (p.clone(), v.to_string()))
            .collect();
        rows.push(row);
    }
    Ok(rows)
}

/// The row's own column names, in order.
fn columns() -> Vec<String> {
    // A plain struct of numbers and strings always serialises.
    record_of(&Row::default())
        .map(|(h, _)| h.iter().map(str::to_string).collect())
        .unwrap_or_default()
}

/// A record's column names and fields, as the csv crate writes them.
pub(super) fn record_of<T: Serialize>(
    item: &T,
) -> Result<(csv::StringRecord, csv::StringRecord), csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(item)?;
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    let mut rd = csv::Reader::from_reader(bytes.as_slice());
    let head = rd.headers()?.clone();
    let mut rec = csv::StringRecord::new();
    rd.read_record(&mut rec)?;
    Ok((head, rec))
}

/// Writes rows as CSV: the row's own columns, then one per axis.
pub(super) struct RowWriter<W: std::io::Write> {
    w: csv::Writer<W>,
    header: bool,
}

impl<W: std::io::Write> RowWriter<W> {
    /// A writer that starts with the header line if `header`.
    pub(super) fn new(out: W, header: bool) -> Self {
        RowWriter {
            w: csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(out),
            header,
        }
    }

    /// Writes one row (after the header line, the first time).
    pub(super) fn write(&mut self, r: &Row) -> Result<(), csv::Error> {
        if std::mem::take(&mut self.header) {
            let mut h = columns();
            h.extend(r.axes.iter().map(|(p, _)| p.clone()));
            self.w.write_record(&h)?;
        }
        let (_, mut rec) = record_of(r)?;
        for (_, v) in &r.axes {
            rec.push_field(v);
        }
        self.w.write_record(&rec)
    }

    /// Flushes what was written.
    pub(super) fn flush(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}

/// Writes `rows` as `results.csv` at `path`, through a temporary file so
/// that a reader never sees half of it.
pub(super) fn write_rows(path: &Path, rows: &[Row]) -> Result<(), SweepError> {
    let tmp = path.with_extension("csv.tmp");
    {
        let f = std::fs::File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        let mut w = RowWriter::new(std::io::BufWriter::new(f), true);
        for r in rows {
            w.write(r).map_err(|e| io_err(&tmp, e))?;
        }
        w.flush().map_err(|e| io_err(&tmp, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

impl crate::experiment::RunFigures for Row {
    fn completed(&self) -> bool {
        self.completed
    }
    fn makespan(&self) -> Option<u64> {
        self.makespan_ticks
    }
    fn distance(&self) -> u64 {
        self.total_distance
    }
    fn messages(&self) -> u64 {
        self.messages_sent
    }
    fn bytes(&self) -> u64 {
        self.bytes_sent
    }
    fn finished(&self) -> u64 {
        self.finished_ticks
    }
}
