//! The summary of a sweep's rows: one line per (scenario, strategy,
//! robots, protocol, loss) with means and 95% intervals over the seeds, as
//! `summary.csv` and as a table. Owns those formats; it runs nothing.

use super::BTreeMap;
use super::{Row, SweepError, io_err};
use crate::experiment::Summary;
use serde::Serialize;
use std::path::Path;

/// Mean and 95% CI per configuration (scenario, strategy, robots,
/// protocol, loss and the axes' values), in the order the configurations
/// first appear in `rows`.
pub fn summarise(rows: &[Row]) -> Vec<Summary> {
    // The configuration: everything but the seed. The loss is a key by its
    // text, so that floats never decide an ordering.
    type Config = (String, String, usize, String, String, Vec<(String, String)>);
    let mut order: Vec<Config> = Vec::new();
    let mut groups: BTreeMap<Config, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        let k = (
            r.scenario.clone(),
            r.strategy.clone(),
            r.robots,
            r.protocol.clone(),
            r.loss.map_or(String::new(), |l| format!("{l}")),
            r.axes.clone(),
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
            let axes = k.5.clone();
            Summary {
                axes,
                ..Summary::of(k.0, k.1, k.2, k.3, g[0].loss, g)
            }
        })
        .collect()
}

/// Writes `summary.csv`.
pub fn write_summary(path: &Path, rows: &[Summary]) -> Result<(), SweepError> {
    // The record of `summary.csv`: its columns and their order are the
    // file format.
    #[derive(Serialize)]
    struct Record<'a> {
        scenario: &'a str,
        strategy: &'a str,
        robots: usize,
        protocol: &'a str,
        loss: Option<f64>,
        runs: usize,
        completed: usize,
        makespan_mean: f64,
        makespan_ci95: f64,
        distance_mean: f64,
        distance_ci95: f64,
        messages_mean: f64,
        messages_ci95: f64,
        bytes_mean: f64,
        bytes_ci95: f64,
    }
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_path(path)
        .map_err(|e| io_err(path, e))?;
    for (k, r) in rows.iter().enumerate() {
        let record = Record {
            scenario: &r.scenario,
            strategy: &r.strategy,
            robots: r.robots,
            protocol: &r.protocol,
            loss: r.loss,
            runs: r.runs,
            completed: r.completed,
            makespan_mean: r.makespan.mean,
            makespan_ci95: r.makespan.ci95,
            distance_mean: r.distance.mean,
            distance_ci95: r.distance.ci95,
            messages_mean: r.messages.mean,
            messages_ci95: r.messages.ci95,
            bytes_mean: r.bytes.mean,
            bytes_ci95: r.bytes.ci95,
        };
        let (head, mut rec) = super::row::record_of(&record).map_err(|e| io_err(path, e))?;
        if k == 0 {
            let mut head = head;
            head.extend(r.axes.iter().map(|(p, _)| p.as_str()));
            w.write_record(&head).map_err(|e| io_err(path, e))?;
        }
        for (_, v) in &r.axes {
            rec.push_field(v);
        }
        w.write_record(&rec).map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

/// The summary as an aligned table (a column per sweep axis after the
/// loss).
pub fn summary_table(rows: &[Summary]) -> String {
    let axes: Vec<&str> = rows
        .first()
        .map(|r| r.axes.iter().map(|(p, _)| p.as_str()).collect())
        .unwrap_or_default();
    // Each axis column as wide as its path or its widest value.
    let widths: Vec<usize> = (0..axes.len())
        .map(|k| {
            rows.iter()
                .filter_map(|r| r.axes.get(k).map(|(_, v)| v.len()))
                .chain([axes[k].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut s = format!(
        "{:<16} {:<14} {:>6} {:<13} {:>5} ",
        "scenario", "strategy", "robots", "protocol", "loss"
    );
    for (a, w) in axes.iter().zip(&widths) {
        s += &format!("{a:>w$} ");
    }
    s += &format!(
        "{:>5} {:>5} {:>16} {:>18} {:>14}\n",
        "runs", "done", "makespan", "distance", "bytes"
    );
    let pm = crate::experiment::plus_minus;
    for r in rows {
        let loss = r.loss.map_or("-".to_string(), |l| format!("{l}"));
        s.push_str(&format!(
            "{:<16} {:<14} {:>6} {:<13} {:>5} ",
            r.scenario, r.strategy, r.robots, r.protocol, loss
        ));
        for ((_, v), w) in r.axes.iter().zip(&widths) {
            s += &format!("{v:>w$} ");
        }
        s.push_str(&format!(
            "{:>5} {:>5} {:>16} {:>18} {:>14.0}\n",
            r.runs,
            r.completed,
            pm(r.makespan.mean, r.makespan.ci95),
            pm(r.distance.mean, r.distance.ci95),
            r.bytes.mean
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
pub fn team_size_lines(rows: &[Summary]) -> Vec<TeamLine> {
    let loss = |r: &Summary| r.loss.map_or("-".to_string(), |l| format!("{l}"));
    let several = |f: &dyn Fn(&Summary) -> String| {
        rows.iter()
            .map(f)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
            > 1
    };
    let (protocols, losses) = (several(&|r| r.protocol.clone()), several(&loss));
    let axes = several(&|r| format!("{:?}", r.axes));
    let mut lines: Vec<TeamLine> = Vec::new();
    for r in rows.iter().filter(|r| r.completed > 0) {
        let mut label = format!("{} · {}", r.scenario, r.strategy);
        if protocols {
            label.push_str(&format!(" · {}", r.protocol));
        }
        if losses {
            label.push_str(&format!(" · loss {}", loss(r)));
        }
        if axes {
            for (p, v) in &r.axes {
                label.push_str(&format!(" · {p} {v}"));
            }
        }
        let point = (r.robots, r.makespan.mean, r.makespan.ci95);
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
