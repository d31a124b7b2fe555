//! Experiments over many runs: `compare` (strategies × seeds on one
//! scenario) and the statistics they report.
//!
//! Owns running batches and summarising them. Runs go in parallel (rayon)
//! but results are collected in (strategy, seed) order, so every output is
//! the same whatever the number of threads. The library core never calls
//! this module.

use crate::metrics::Outcome;
use crate::report::TimeSeries;
use crate::{Scenario, Simulation, strategy};
use rayon::prelude::*;
use serde::Serialize;

/// Mean and half-width of the 95% confidence interval (Student's t) of a
/// sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// Values in the sample.
    pub n: usize,
    /// Their mean (NaN for an empty sample).
    pub mean: f64,
    /// Half-width: the interval is `mean ± ci95`. 0 for fewer than 2 values.
    pub ci95: f64,
}

/// Two-sided 95% quantiles of Student's t for 1..=30 degrees of freedom
/// (standard tables); beyond, the values for 40, 60, 120 and the normal
/// limit. Written out because this is all the statistics the crate needs.
const T95: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// The t quantile for `df` degrees of freedom.
pub fn t95(df: usize) -> f64 {
    match df {
        0 => f64::NAN,
        1..=30 => T95[df - 1],
        31..=40 => 2.021,
        41..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

impl Stat {
    /// The statistics of `values`.
    pub fn of(values: &[f64]) -> Stat {
        let n = values.len();
        if n == 0 {
            return Stat {
                n,
                mean: f64::NAN,
                ci95: f64::NAN,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        if n < 2 {
            return Stat { n, mean, ci95: 0.0 };
        }
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
        Stat {
            n,
            mean,
            ci95: t95(n - 1) * (var / n as f64).sqrt(),
        }
    }
}

/// What a summary reads of one run: an [`Outcome`], or the row a sweep
/// wrote of one.
pub trait RunFigures {
    /// Whether the run ended `complete`.
    fn completed(&self) -> bool;
    /// Its makespan, if the union ever covered the area.
    fn makespan(&self) -> Option<u64>;
    /// Cells travelled by the team.
    fn distance(&self) -> u64;
    /// Broadcasts.
    fn messages(&self) -> u64;
    /// Bytes sent.
    fn bytes(&self) -> u64;
    /// Tick at which the last robot stopped.
    fn finished(&self) -> u64;
}

impl RunFigures for Outcome {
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

/// One configuration's results over its seeds, for `compare` and for a
/// sweep's summary alike.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// The strategy's name.
    pub strategy: String,
    /// Robots.
    pub robots: usize,
    /// The protocol's name.
    pub protocol: String,
    /// The constant loss rate, when one was set for the runs.
    pub loss: Option<f64>,
    /// Runs (one per seed).
    pub runs: usize,
    /// Runs that ended `complete`.
    pub completed: usize,
    /// Makespan over the runs whose union of knowledge covered the area.
    pub makespan: Stat,
    /// Cells travelled by the team.
    pub distance: Stat,
    /// Broadcasts.
    pub messages: Stat,
    /// Bytes sent.
    pub bytes: Stat,
    /// Tick at which the last robot stopped.
    pub finished: Stat,
    /// A sweep's axes over scenario fields: each path and its value (RON
    /// text) in these runs; empty outside such sweeps.
    pub axes: Vec<(String, String)>,
}

impl Summary {
    /// The summary of `runs`, all of the configuration given.
    pub fn of<R: RunFigures>(
        scenario: String,
        strategy: String,
        robots: usize,
        protocol: String,
        loss: Option<f64>,
        runs: &[&R],
    ) -> Summary {
        let col = |f: &dyn Fn(&R) -> Option<f64>| {
            Stat::of(&runs.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
        };
        Summary {
            scenario,
            strategy,
            robots,
            protocol,
            loss,
            runs: runs.len(),
            completed: runs.iter().filter(|r| r.completed()).count(),
            makespan: col(&|r| r.makespan().map(|t| t as f64)),
            distance: col(&|r| Some(r.distance() as f64)),
            messages: col(&|r| Some(r.messages() as f64)),
            bytes: col(&|r| Some(r.bytes() as f64)),
            finished: col(&|r| Some(r.finished() as f64)),
            axes: Vec::new(),
        }
    }
}

/// Every (strategy, seed) run of `scenario` for seeds `1..=seeds`, in that
/// order.
pub fn run_all(
    scenario: &Scenario,
    strategies: &[String],
    seeds: u64,
) -> Result<Vec<Outcome>, strategy::UnknownStrategy> {
    Ok(run_all_with_series(scenario, strategies, seeds, false)?
        .into_iter()
        .map(|r| r.0)
        .collect())
}

/// As [`run_all`], with each run's time series (sampled every tick) when
/// `series` is set.
pub fn run_all_with_series(
    scenario: &Scenario,
    strategies: &[String],
    seeds: u64,
    series: bool,
) -> Result<Vec<(Outcome, Option<TimeSeries>)>, strategy::UnknownStrategy> {
    run_all_watched(scenario, strategies, seeds, series, &|_, _, _| {})
}

/// As [`run_all_with_series`], telling `done(strategy, seed, outcome)` as
/// each run ends (from the worker threads, in no set order: for progress,
/// not for results, which come back in job order).
pub fn run_all_watched(
    scenario: &Scenario,
    strategies: &[String],
    seeds: u64,
    series: bool,
    done: &(dyn Fn(&str, u64, &Outcome) + Sync),
) -> Result<Vec<(Outcome, Option<TimeSeries>)>, strategy::UnknownStrategy> {
    for s in strategies {
        strategy::by_name(s)?;
    }
    let jobs: Vec<(String, u64)> = strategies
        .iter()
        .flat_map(|s| (1..=seeds).map(move |k| (s.clone(), k)))
        .collect();
    Ok(jobs
        .par_iter()
        .map(|(name, seed)| {
            let mut s = scenario.clone();
            s.strategy = name.clone();
            s.seed = *seed;
            let sim = Simulation::new(&s).expect("checked above");
            let r = if series {
                let mut ts = TimeSeries::new(1);
                let o = sim.with_probe(&mut ts).run().outcome;
                (o, Some(ts))
            } else {
                (sim.run().outcome, None)
            };
            done(name, *seed, &r.0);
            r
        })
        .collect())
}

/// The mean explored fraction over several runs' series, tick by tick (a
/// run that ended keeps its last value).
pub fn mean_explored(series: &[&TimeSeries]) -> Vec<(u64, f64)> {
    let len = series.iter().map(|s| s.rows.len()).max().unwrap_or(0);
    (0..len)
        .map(|k| {
            let tick = series
                .iter()
                .filter_map(|s| s.rows.get(k))
                .map(|r| r.tick)
                .max()
                .unwrap_or(0);
            let sum: f64 = series
                .iter()
                .map(|s| {
                    s.rows
                        .get(k)
                        .or(s.rows.last())
                        .map_or(0.0, |r| r.explored_fraction)
                })
                .sum();
            (tick, sum / series.len().max(1) as f64)
        })
        .collect()
}

/// Summaries per strategy of `runs` (as [`run_all`] returns them) of
/// `scenario`, in the order of `strategies`.
pub fn summarise(scenario: &Scenario, runs: &[Outcome], strategies: &[String]) -> Vec<Summary> {
    strategies
        .iter()
        .map(|name| {
            let mine: Vec<&Outcome> = runs.iter().filter(|o| &o.strategy == name).collect();
            Summary::of(
                scenario.name.clone(),
                name.clone(),
                scenario.starts.len(),
                scenario.comm.protocol.name().to_string(),
                None,
                &mine,
            )
        })
        .collect()
}

/// Why a radio comparison cannot run.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A protocol name that is not one of the shipped protocols.
    #[error("{0}")]
    UnknownProtocol(String),
    /// A (protocol, loss) setting the scenario's checks refuse.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// The scenario's strategy is not registered.
    #[error(transparent)]
    Strategy(#[from] strategy::UnknownStrategy),
    /// A protocol or a loss rate listed twice: its row would be printed
    /// twice.
    #[error("{0}")]
    Repeated(String),
}

/// One (protocol, loss) setting of a radio comparison, over the seeds: the
/// [`Summary`] of its runs (`protocol` and `loss` set) and what the radio
/// did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RadioSummary {
    /// Makespan, distance, messages, bytes and finish over the seeds.
    pub summary: Summary,
    /// Mean receptions the channel lost.
    pub dropped_mean: f64,
    /// Mean final divergence.
    pub final_divergence: f64,
    /// Mean of the mean divergence while exploring.
    pub mean_divergence: f64,
}

/// Every (protocol, loss) pair over seeds `1..=seeds`, with the scenario's
/// strategy, in (protocol, loss) order. `settle_ticks` overrides the
/// scenario's; without it a periodic protocol gets
/// [`ProtocolSpec::DEFAULT_SETTLE_TICKS`](crate::net::ProtocolSpec::DEFAULT_SETTLE_TICKS)
/// where the scenario sets none. `done(protocol, loss, seed, outcome)` is
/// told as each run ends, for progress.
pub fn compare_radio(
    base: &Scenario,
    protocols: &[String],
    losses: &[f64],
    settle_ticks: Option<u64>,
    seeds: u64,
    done: &(dyn Fn(&str, f64, u64, &Outcome) + Sync),
) -> Result<Vec<RadioSummary>, CompareError> {
    use crate::net::ProtocolSpec;
    use crate::world::Loss;
    let specs: Vec<ProtocolSpec> = protocols
        .iter()
        .map(|n| ProtocolSpec::by_name(n))
        .collect::<Result<_, _>>()
        .map_err(CompareError::UnknownProtocol)?;
    if let Some(k) = (1..specs.len()).find(|&k| specs[..k].contains(&specs[k])) {
        return Err(CompareError::Repeated(format!(
            "the protocols list `{}` twice; each protocol once, please",
            protocols[k]
        )));
    }
    if let Some(k) = (1..losses.len()).find(|&k| losses[..k].contains(&losses[k])) {
        return Err(CompareError::Repeated(format!(
            "the loss rates list {} twice; each rate once, please",
            losses[k]
        )));
    }
    let mut rows = Vec::new();
    for (name, spec) in protocols.iter().zip(&specs) {
        for &loss in losses {
            let mut s = base.clone();
            s.comm.set_protocol(*spec);
            s.comm.loss = Loss::Constant(loss);
            if let Some(t) = settle_ticks {
                s.comm.settle_ticks = t;
            }
            s.recheck()?;
            let runs: Vec<Outcome> = run_all_watched(
                &s,
                std::slice::from_ref(&s.strategy),
                seeds,
                false,
                &|_, seed, o| done(name, loss, seed, o),
            )?
            .into_iter()
            .map(|r| r.0)
            .collect();
            let mean =
                |f: fn(&Outcome) -> f64| Stat::of(&runs.iter().map(f).collect::<Vec<_>>()).mean;
            let all: Vec<&Outcome> = runs.iter().collect();
            rows.push(RadioSummary {
                summary: Summary::of(
                    s.name.clone(),
                    s.strategy.clone(),
                    s.starts.len(),
                    name.clone(),
                    Some(loss),
                    &all,
                ),
                dropped_mean: mean(|o| o.messages_dropped as f64),
                final_divergence: mean(|o| o.final_divergence),
                mean_divergence: mean(|o| o.mean_divergence),
            });
        }
    }
    Ok(rows)
}

/// `mean ± ci95` with one decimal, `-` when there were no values.
pub fn plus_minus(mean: f64, ci95: f64) -> String {
    if mean.is_nan() {
        "-".to_string()
    } else {
        format!("{mean:.1} ± {ci95:.1}")
    }
}

/// `compare` as a table.
pub fn summary_table(rows: &[Summary]) -> String {
    let mut s = format!(
        "{:<14} {:>5} {:>9} {:>18} {:>18} {:>18}\n",
        "strategy", "runs", "completed", "makespan", "distance", "messages"
    );
    let pm = plus_minus;
    for r in rows {
        s.push_str(&format!(
            "{:<14} {:>5} {:>9} {:>18} {:>18} {:>18}\n",
            r.strategy,
            r.runs,
            r.completed,
            pm(r.makespan.mean, r.makespan.ci95),
            pm(r.distance.mean, r.distance.ci95),
            pm(r.messages.mean, r.messages.ci95)
        ));
    }
    s
}

/// `compare` as pretty JSON: an array of one object per strategy, with the
/// keys of `compare`'s CSV in the same order.
pub fn summary_json(rows: &[Summary]) -> String {
    // The record of `compare --format json`: its keys and their order are
    // the file format.
    #[derive(Serialize)]
    struct Record<'a> {
        strategy: &'a str,
        runs: usize,
        completed: usize,
        makespan_mean: f64,
        makespan_ci95: f64,
        distance_mean: f64,
        distance_ci95: f64,
        messages_mean: f64,
        messages_ci95: f64,
        bytes_mean: f64,
        finished_mean: f64,
    }
    let records: Vec<Record<'_>> = rows
        .iter()
        .map(|r| Record {
            strategy: &r.strategy,
            runs: r.runs,
            completed: r.completed,
            makespan_mean: r.makespan.mean,
            makespan_ci95: r.makespan.ci95,
            distance_mean: r.distance.mean,
            distance_ci95: r.distance.ci95,
            messages_mean: r.messages.mean,
            messages_ci95: r.messages.ci95,
            bytes_mean: r.bytes.mean,
            finished_mean: r.finished.mean,
        })
        .collect();
    serde_json::to_string_pretty(&records).expect("numbers and strings serialise")
}

/// `compare` as CSV (header line, then one line per strategy).
pub fn summary_csv(rows: &[Summary]) -> String {
    use crate::report::Fixed;
    let mut s = String::from(
        "strategy,runs,completed,makespan_mean,makespan_ci95,distance_mean,distance_ci95,messages_mean,messages_ci95,bytes_mean,finished_mean\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}\n",
            r.strategy,
            r.runs,
            r.completed,
            Fixed(r.makespan.mean),
            Fixed(r.makespan.ci95),
            Fixed(r.distance.mean),
            Fixed(r.distance.ci95),
            Fixed(r.messages.mean),
            Fixed(r.messages.ci95),
            Fixed(r.bytes.mean),
            Fixed(r.finished.mean)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_known_answer() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sample sd 2.138; t(7) = 2.365.
        let s = Stat::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!(
            (s.ci95 - 2.365 * 2.138_089_935 / 8f64.sqrt()).abs() < 1e-6,
            "{}",
            s.ci95
        );
        assert_eq!(Stat::of(&[3.0]).ci95, 0.0);
    }
}
