//! The summary of a sweep's rows: one line per (scenario, strategy,
//! robots, protocol, loss) with means and 95% intervals over the seeds, as
//! `summary.csv` and as a table. Owns those formats; it runs nothing.

use super::{BTreeMap, Stat};
use super::{Row, SweepError, io_err};
use serde::Serialize;
use std::path::Path;

/// One configuration's summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SummaryRow {
    /// The scenario's name.
    pub scenario: String,
    /// The strategy's name.
    pub strategy: String,
    /// Robots.
    pub robots: usize,
    /// The protocol's name.
    pub protocol: String,
    /// The constant loss, if the sweep set one.
    pub loss: Option<f64>,
    /// Runs (one per seed).
    pub runs: usize,
    /// Runs that ended `complete`.
    pub completed: usize,
    /// Mean makespan over the runs that reached it.
    pub makespan_mean: f64,
    /// Half-width of its 95% interval.
    pub makespan_ci95: f64,
    /// Mean cells travelled by the team.
    pub distance_mean: f64,
    /// Half-width of its 95% interval.
    pub distance_ci95: f64,
    /// Mean broadcasts.
    pub messages_mean: f64,
    /// Half-width of its 95% interval.
    pub messages_ci95: f64,
    /// Mean bytes sent.
    pub bytes_mean: f64,
    /// Half-width of its 95% interval.
    pub bytes_ci95: f64,
}

/// Mean and 95% CI per (scenario, strategy, robots), in the order the
/// configurations first appear in `rows`.
pub fn summarise(rows: &[Row]) -> Vec<SummaryRow> {
    // The configuration: everything but the seed. The loss is a key by its
    // text, so that floats never decide an ordering.
    type Config = (String, String, usize, String, String);
    let mut order: Vec<Config> = Vec::new();
    let mut groups: BTreeMap<Config, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        let k = (
            r.scenario.clone(),
            r.strategy.clone(),
            r.robots,
            r.protocol.clone(),
            r.loss.map_or(String::new(), |l| format!("{l}")),
        );
        if !groups.contains_key(&k) {
            order.push(k.clone());
        }
        groups.entry(k).or_default().push(r);
    }
    order
        .into_iter()
        .map(|k| {
            let g = &groups[&k];
            let stat = |f: &dyn Fn(&Row) -> Option<f64>| {
                Stat::of(&g.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
            };
            let m = stat(&|r| r.makespan_ticks.map(|t| t as f64));
            let d = stat(&|r| Some(r.total_distance as f64));
            let msg = stat(&|r| Some(r.messages_sent as f64));
            let b = stat(&|r| Some(r.bytes_sent as f64));
            SummaryRow {
                scenario: k.0,
                strategy: k.1,
                robots: k.2,
                protocol: k.3,
                loss: g[0].loss,
                runs: g.len(),
                completed: g.iter().filter(|r| r.completed).count(),
                makespan_mean: m.mean,
                makespan_ci95: m.ci95,
                distance_mean: d.mean,
                distance_ci95: d.ci95,
                messages_mean: msg.mean,
                messages_ci95: msg.ci95,
                bytes_mean: b.mean,
                bytes_ci95: b.ci95,
            }
        })
        .collect()
}

/// Writes `summary.csv`.
pub fn write_summary(path: &Path, rows: &[SummaryRow]) -> Result<(), SweepError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    for r in rows {
        w.serialize(r).map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

/// The summary as an aligned table.
pub fn summary_table(rows: &[SummaryRow]) -> String {
    let mut s = format!(
        "{:<16} {:<14} {:>6} {:<13} {:>5} {:>5} {:>5} {:>16} {:>18} {:>14}\n",
        "scenario",
        "strategy",
        "robots",
        "protocol",
        "loss",
        "runs",
        "done",
        "makespan",
        "distance",
        "bytes"
    );
    let pm = crate::experiment::plus_minus;
    for r in rows {
        let loss = r.loss.map_or("-".to_string(), |l| format!("{l}"));
        s.push_str(&format!(
            "{:<16} {:<14} {:>6} {:<13} {:>5} {:>5} {:>5} {:>16} {:>18} {:>14.0}\n",
            r.scenario,
            r.strategy,
            r.robots,
            r.protocol,
            loss,
            r.runs,
            r.completed,
            pm(r.makespan_mean, r.makespan_ci95),
            pm(r.distance_mean, r.distance_ci95),
            r.bytes_mean
        ));
    }
    s
}

/// A line of makespan against team size: its label, and (robots, mean
/// makespan, 95% half-width) by robots.
pub type TeamLine = (String, Vec<(usize, f64, f64)>);

/// The summary as lines of makespan against team size: one per (scenario,
/// strategy, protocol, loss) in the order they first appear, with (robots,
/// mean makespan, 95% half-width) by robots, over the runs that completed
/// (a configuration where none did has no point). The label names the
/// scenario and strategy, and the protocol and loss when the summary has
/// more than one of them.
pub fn team_size_lines(rows: &[SummaryRow]) -> Vec<TeamLine> {
    let loss = |r: &SummaryRow| r.loss.map_or("-".to_string(), |l| format!("{l}"));
    let several = |f: &dyn Fn(&SummaryRow) -> String| {
        rows.iter()
            .map(f)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
            > 1
    };
    let (protocols, losses) = (several(&|r| r.protocol.clone()), several(&loss));
    let mut lines: Vec<TeamLine> = Vec::new();
    for r in rows.iter().filter(|r| r.completed > 0) {
        let mut label = format!("{} · {}", r.scenario, r.strategy);
        if protocols {
            label.push_str(&format!(" · {}", r.protocol));
        }
        if losses {
            label.push_str(&format!(" · loss {}", loss(r)));
        }
        let point = (r.robots, r.makespan_mean, r.makespan_ci95);
        match lines.iter_mut().find(|(l, _)| *l == label) {
            Some((_, pts)) => pts.push(point),
            None => lines.push((label, vec![point])),
        }
    }
    for (_, pts) in &mut lines {
        pts.sort_by_key(|p| p.0);
    }
    lines
}
