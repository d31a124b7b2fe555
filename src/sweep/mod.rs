//! Experiment sweeps: the Cartesian product of scenarios × strategies ×
//! robot counts × seeds, run on every core, sharded for a cluster,
//! resumable, with one CSV row per run and a summary per configuration.
//!
//! ```text
//!  sweep.ron ──▶ jobs (fixed order) ──▶ shard K/N keeps jobs k ≡ K−1 (mod N)
//!            ──▶ skip jobs already in DIR/results.csv (resume)
//!            ──▶ rayon, --jobs threads ──▶ append rows as they finish
//!            ──▶ rewrite results.csv sorted by job ──▶ summary.csv
//! ```
//!
//! Owns batch orchestration and its files. Every row is a pure function of
//! its job, and files are written in job order, so results are byte-for-byte
//! the same whatever the thread count or the sharding.

use crate::scenario::{RobotsSpec, Scenario, ScenarioError};
use crate::{Simulation, strategy};
use rayon::prelude::*;

mod axes;
mod build;
mod manifest;
mod row;
mod summary;
pub use axes::{Axis, Vary};
pub use build::SweepBuilder;
pub use manifest::Manifest;
pub use row::{Row, read_results};
use row::{RowWriter, write_rows};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
pub use summary::{TeamLine, summarise, summary_table, team_size_lines, write_summary};

/// Most jobs one sweep may list: a million runs (days on a cluster); the
/// list itself then takes tens of MiB.
pub const MAX_JOBS: usize = 1_000_000;

/// A sweep file as written.
///
/// ```ron
/// Sweep(
///     scenarios: ["rooms.ron", "maze.ron"],  // relative to the sweep file
///     strategies: ["nearest", "minpos"],
///     robots: [2, 4, 8],                      // [] = each scenario's own robots
///     seeds: 10,                              // seeds 1..=10
///     vary: {"comm.range": [5.0, 10.0]},      // any scenario field
/// )
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Sweep", deny_unknown_fields)]
pub struct SweepFile {
    /// Scenario files, relative to the sweep file.
    pub scenarios: Vec<String>,
    /// Strategy names.
    pub strategies: Vec<String>,
    /// Team sizes, placed around each scenario's robot 0 (`[]` = each
    /// scenario's own robots).
    #[serde(default)]
    pub robots: Vec<usize>,
    /// Dissemination protocols by name (`[]` = each scenario's own).
    #[serde(default)]
    pub protocols: Vec<String>,
    /// Constant loss rates (`[]` = each scenario's own channel).
    #[serde(default)]
    pub loss: Vec<f64>,
    /// Seeds `1..=seeds`.
    pub seeds: u64,
    /// Axes over any scenario field, by its path in a scenario file, with
    /// values written as there (`{"comm.range": [5.0, 10.0], "redecide":
    /// [target_gone, every_step]}`); each is a column of the results.
    #[serde(default)]
    pub vary: Vary,
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Position in the sweep's fixed order.
    pub index: usize,
    /// Index into [`Sweep::scenarios`].
    pub scenario: usize,
    /// The strategy's name.
    pub strategy: String,
    /// `None`: the scenario's own robots.
    pub robots: Option<usize>,
    /// `None`: the scenario's own protocol.
    pub protocol: Option<String>,
    /// `None`: the scenario's own channel.
    pub loss: Option<f64>,
    /// For each of [`Sweep::axes`], the index of its value in this run.
    pub axes: Vec<usize>,
    /// The seed.
    pub seed: u64,
}

/// A loaded, checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The scenarios, loaded and checked.
    pub scenarios: Vec<Scenario>,
    /// The axes over scenario fields, in the order given.
    pub axes: Vec<Axis>,
    /// Every run, in the sweep's fixed order.
    pub jobs: Vec<Job>,
}

/// What can go wrong with a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A scenario it names is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The sweep file or a directory to merge is invalid.
    #[error("{path}: {message}")]
    Invalid {
        /// The file or directory.
        path: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        message: String,
    },
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl Sweep {
    /// Reads a sweep file and every scenario it names.
    pub fn from_file(path: &Path) -> Result<Sweep, SweepError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| io_err(path, format!("cannot read: {e}")))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Sweep::from_ron(&text, &path.display().to_string(), &base)
    }

    /// A sweep from its text; `origin` names it in errors, scenario paths
    /// are relative to `base`.
    pub fn from_ron(text: &str, origin: &str, base: &Path) -> Result<Sweep, SweepError> {
        let file: SweepFile = ron::from_str(text).map_err(|e| SweepError::Invalid {
            path: format!("{origin}:{}:{}", e.span.start.line, e.span.start.col),
            message: e.code.to_string(),
        })?;
        let mut b = SweepBuilder::new()
            .origin(origin)
            .strategies(file.strategies)
            .robots(file.robots)
            .protocols(file.protocols)
            .loss(file.loss)
            .seeds(file.seeds)
            .places(axes::positions(text));
        for a in file.vary.0 {
            b = b.vary(a.path, a.values);
        }
        if file.scenarios.is_empty() {
            return b.build(); // says what is missing
        }
        b.check_lists()?;
        for rel in &file.scenarios {
            let p = base.join(rel);
            let s = if p.extension().and_then(|e| e.to_str()) == Some("ron") {
                Scenario::from_file(&p)?
            } else {
                Scenario::from_map_file(&p, 4, None)?
            };
            b = b.scenario_as(rel.clone(), s);
        }
        b.build()
    }

    /// A sweep put together in code ([`SweepBuilder`]).
    pub fn builder() -> SweepBuilder {
        SweepBuilder::new()
    }

    /// The scenario of one job: its scenario with the job's strategy,
    /// seed, robots, protocol and loss. An error (never a panic) for a job
    /// that does not fit the sweep (a sweep built in code may hold one):
    /// a scenario index out of range, an unknown strategy or protocol, a
    /// robot count the map cannot hold, a loss outside 0..1.
    pub fn scenario_for(&self, job: &Job) -> Result<Scenario, SweepError> {
        let invalid = |message: String| SweepError::Invalid {
            path: format!("job {}", job.index),
            message,
        };
        let mut s = self
            .scenarios
            .get(job.scenario)
            .ok_or_else(|| {
                invalid(format!(
                    "names scenario {} of a sweep of {}",
                    job.scenario,
                    self.scenarios.len()
                ))
            })?
            .clone();
        strategy::by_name(&job.strategy).map_err(|e| invalid(e.to_string()))?;
        s.strategy = job.strategy.clone();
        s.seed = job.seed;
        if let Some(n) = job.robots {
            let st = s.starts[0].cell;
            s.set_robots(RobotsSpec::Around {
                count: n,
                start: (st.x, st.y),
            })
            .map_err(|e| invalid(e.to_string()))?;
        }
        if let Some(p) = &job.protocol {
            s.comm
                .set_protocol(crate::net::ProtocolSpec::by_name(p).map_err(invalid)?);
        }
        if let Some(l) = job.loss {
            if !(0.0..=1.0).contains(&l) {
                return Err(invalid(format!("loss {l}; expected a probability in 0..1")));
            }
            s.comm.loss = crate::world::Loss::Constant(l);
        }
        if job.axes.len() != self.axes.len() {
            return Err(invalid(format!(
                "gives {} axis values for a sweep of {} axes",
                job.axes.len(),
                self.axes.len()
            )));
        }
        for (a, &k) in self.axes.iter().zip(&job.axes) {
            let v = a.values.get(k).ok_or_else(|| {
                invalid(format!(
                    "names value {k} of `{}`, which has {}",
                    a.path,
                    a.values.len()
                ))
            })?;
            s.set_field(&a.path, v)
                .map_err(|m| invalid(format!("{}: {m}", self.describe_config(job))))?;
        }
        Ok(s)
    }

    /// Checks that every job fits the sweep ([`scenario_for`](Self::scenario_for)).
    /// Jobs that differ only by seed fit alike, so each configuration is
    /// built once, not once per seed.
    pub fn check(&self) -> Result<(), SweepError> {
        let mut seen = std::collections::BTreeSet::new();
        for j in &self.jobs {
            let key = (
                j.scenario,
                &j.strategy,
                j.robots,
                &j.protocol,
                j.loss.map(f64::to_bits),
                &j.axes,
            );
            if seen.insert(key) {
                self.scenario_for(j)?;
            }
        }
        Ok(())
    }

    /// A job as a person reads it: "64room-r1000, minpos, 64 robots, seed
    /// 2" (with the protocol and the loss rate when the sweep sets them).
    pub fn describe(&self, j: &Job) -> String {
        let s = &self.scenarios[j.scenario];
        let n = j.robots.unwrap_or(s.starts.len());
        let robots = if n == 1 { "robot" } else { "robots" };
        let mut d = format!("{}, {}, {n} {robots}", s.name, j.strategy);
        if let Some(p) = &j.protocol {
            d += &format!(", {p}");
        }
        if let Some(l) = j.loss {
            d += &format!(", loss {l}");
        }
        for (path, value) in self.axis_values(j) {
            d += &format!(", {path} {value}");
        }
        d + &format!(", seed {}", j.seed)
    }

    /// [`describe`](Self::describe) without the seed: the configuration.
    fn describe_config(&self, j: &Job) -> String {
        let d = self.describe(j);
        d.rsplit_once(", seed ")
            .map_or(d.clone(), |(c, _)| c.to_string())
    }

    /// Each axis's path and its value in `j`, as RON text (empty when the
    /// job names a value the axis does not have).
    pub fn axis_values(&self, j: &Job) -> Vec<(String, String)> {
        self.axes
            .iter()
            .zip(&j.axes)
            .map(|(a, &k)| (a.path.clone(), a.values.get(k).cloned().unwrap_or_default()))
            .collect()
    }

    /// The key of a job's row: what identifies a run across files.
    pub fn key_of(&self, j: &Job) -> String {
        let s = &self.scenarios[j.scenario];
        let protocol = j
            .protocol
            .clone()
            .unwrap_or_else(|| protocol_name(&s.comm.protocol));
        run_key(
            &s.name,
            &j.strategy,
            j.robots.unwrap_or(s.starts.len()),
            &protocol,
            j.loss,
            &self.axis_values(j),
            j.seed,
        )
    }
}

fn protocol_name(p: &crate::net::ProtocolSpec) -> String {
    p.name().to_string()
}

fn run_key(
    scenario: &str,
    strategy: &str,
    robots: usize,
    protocol: &str,
    loss: Option<f64>,
    axes: &[(String, String)],
    seed: u64,
) -> String {
    let loss = loss.map_or(String::new(), |l| format!("{l}"));
    let mut k = format!("{scenario}\t{strategy}\t{robots}\t{protocol}\t{loss}");
    for (path, value) in axes {
        k += &format!("\t{path}={value}");
    }
    k + &format!("\t{seed}")
}

/// A shard of a sweep: the K-th of N slices (K from 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, from 1.
    pub k: usize,
    /// How many slices.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("expected K/N with 1 <= K <= N (e.g. 3/8), got {s:?}");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

/// How to run a sweep.
pub struct RunOptions {
    /// The directory `results.csv`, `summary.csv` and `manifest.ron` go to.
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// Run only this slice of the jobs.
    pub shard: Option<Shard>,
    /// Told when a run starts, every [`PROGRESS_TICKS`] ticks of a run
    /// while it goes, and when it is over (for a progress bar or lines);
    /// called from the worker threads.
    pub on_progress: Option<OnProgress>,
}

/// What [`RunOptions::on_progress`] holds.
pub type OnProgress = Box<dyn Fn(&Progress<'_>) + Send + Sync>;

/// Ticks between two [`Progress::Running`] reports of one run.
pub const PROGRESS_TICKS: u64 = 16;

/// What a sweep tells [`RunOptions::on_progress`] while it runs.
#[derive(Debug)]
pub enum Progress<'a> {
    /// A worker began `job`, one of the `total` runs this call makes.
    Started {
        /// The run.
        job: &'a Job,
        /// Runs this call makes.
        total: u64,
    },
    /// `job` is under way, `at` that point of its run.
    Running {
        /// The run.
        job: &'a Job,
        /// How far it has come.
        at: &'a crate::engine::Progress,
    },
    /// `job` is over and its row is in `results.csv`: `done` of the `total`
    /// runs this call makes.
    Finished {
        /// The run.
        job: &'a Job,
        /// Its row.
        row: &'a Row,
        /// Runs of this call finished so far.
        done: u64,
        /// Runs this call makes.
        total: u64,
    },
}

/// What a sweep did.
#[derive(Debug)]
pub struct SweepReport {
    /// Runs made by this call.
    pub ran: usize,
    /// Runs already in `results.csv`, skipped.
    pub skipped: usize,
    /// Every row of `results.csv`, in job order.
    pub rows: Vec<Row>,
    /// The summary written to `summary.csv`.
    pub summary: Vec<crate::experiment::Summary>,
}

/// Runs the sweep's jobs (this shard's, those not already in
/// `out/results.csv`), then rewrites `results.csv` in job order and
/// `summary.csv`.
pub fn run(sweep: &Sweep, opts: &RunOptions) -> Result<SweepReport, SweepError> {
    sweep.check()?;
    std::fs::create_dir_all(&opts.out).map_err(|e| io_err(&opts.out, e))?;
    // What this directory is part of, for `merge`. Resuming into the
    // directory of another sweep would mix their rows; carrying a shard's
    // directory on as the whole sweep (or another shard) is fine.
    let manifest = Manifest::of(sweep, opts.shard);
    let results = opts.out.join("results.csv");
    let existing = read_results(&results)?;
    let paths: Vec<&str> = sweep.axes.iter().map(|a| a.path.as_str()).collect();
    if let Some(r) = existing.first() {
        let there: Vec<&str> = r.axes.iter().map(|(p, _)| p.as_str()).collect();
        if there != paths {
            return Err(io_err(
                &results,
                format!(
                    "holds runs over the axes [{}], not this sweep's [{}]: use another --out",
                    there.join(", "),
                    paths.join(", ")
                ),
            ));
        }
    }
    if opts.out.join(manifest::FILE).exists() {
        let there = Manifest::read(&opts.out)?;
        if let Some(why) = there.differs_from(&manifest) {
            return Err(io_err(
                &opts.out,
                format!("holds runs of another sweep ({why}): use another --out"),
            ));
        }
    }
    manifest.write(&opts.out)?;
    if !existing.is_empty() {
        // Rewrite what survives, so that appending starts on a fresh line
        // even after a cut-off write.
        write_rows(&results, &existing)?;
    }
    let done: std::collections::BTreeSet<_> = existing.iter().map(Row::key).collect();
    let key_of = |j: &Job| sweep.key_of(j);
    let mine: Vec<&Job> = sweep
        .jobs
        .iter()
        .filter(|j| opts.shard.is_none_or(|sh| j.index % sh.n == sh.k - 1))
        .collect();
    let todo: Vec<&Job> = mine
        .iter()
        .copied()
        .filter(|j| !done.contains(&key_of(j)))
        .collect();
    let skipped = mine.len() - todo.len();
    // Rows are appended as runs finish, so that an interrupted sweep keeps
    // its work; the file is rewritten in job order at the end.
    let file = if existing.is_empty() {
        std::fs::File::create(&results)
    } else {
        std::fs::OpenOptions::new().append(true).open(&results)
    }
    .map_err(|e| io_err(&results, e))?;
    let append = RowWriter::new(file, existing.is_empty());
    let sink = Mutex::new((append, 0u64, None::<String>));
    let total = todo.len() as u64;
    let work = || {
        todo.par_iter().for_each(|j| {
            let tell = |p: &Progress<'_>| {
                if let Some(cb) = &opts.on_progress {
                    cb(p)
                }
            };
            tell(&Progress::Started { job: j, total });
            // Checked before the work starts; a job that fails anyway
            // ends the sweep with its error rather than a panic.
            let fail = |e: String| {
                let mut g = sink.lock().expect("no panics while holding the lock");
                g.2.get_or_insert(format!("job {}: {e}", j.index));
            };
            let scenario = match sweep.scenario_for(j) {
                Ok(s) => s,
                Err(e) => return fail(e.to_string()),
            };
            let mut sim = match Simulation::new(&scenario) {
                Ok(s) => s,
                Err(e) => return fail(e.to_string()),
            };
            if opts.on_progress.is_some() {
                sim =
                    sim.with_progress(PROGRESS_TICKS, |at| tell(&Progress::Running { job: j, at }));
            }
            let o = sim.run().outcome;
            let row = Row::of(sweep, j, &o);
            let mut g = sink.lock().expect("no panics while holding the lock");
            if let Err(e) =
                g.0.write(&row)
                    .and_then(|_| g.0.flush().map_err(Into::into))
            {
                g.2.get_or_insert(e.to_string());
            }
            g.1 += 1;
            tell(&Progress::Finished {
                job: j,
                row: &row,
                done: g.1,
                total,
            });
        })
    };
    // More threads than cores, or than jobs, only costs memory (each
    // thread holds a whole simulation): capped there.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = if opts.jobs == 0 {
        rayon::current_num_threads()
    } else {
        opts.jobs.min(cores)
    }
    .min(todo.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| io_err(&opts.out, format!("cannot start {threads} threads: {e}")))?;
    pool.install(work);
    let (w, _, err) = sink.into_inner().expect("no panics while holding the lock");
    drop(w);
    if let Some(e) = err {
        return Err(io_err(&results, e));
    }
    let rows = sort_rows(read_results(&results)?, sweep);
    write_rows(&results, &rows)?;
    let summary = summarise(&rows);
    write_summary(&opts.out.join("summary.csv"), &summary)?;
    Ok(SweepReport {
        ran: todo.len(),
        skipped,
        rows,
        summary,
    })
}

/// Orders rows by the sweep's job order (rows of other configurations, left
/// by an older sweep file, go last in their own order), without duplicates.
fn sort_rows(rows: Vec<Row>, sweep: &Sweep) -> Vec<Row> {
    let mut rank: BTreeMap<String, usize> = BTreeMap::new();
    for j in &sweep.jobs {
        rank.entry(sweep.key_of(j)).or_insert(j.index);
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut keyed: Vec<(usize, usize, Row)> = rows
        .into_iter()
        .enumerate()
        .filter(|(_, r)| seen.insert(r.key()))
        .map(|(k, r)| (rank.get(&r.key()).copied().unwrap_or(usize::MAX), k, r))
        .collect();
    keyed.sort_by_key(|e| (e.0, e.1));
    keyed.into_iter().map(|e| e.2).collect()
}

/// `essaim merge`: the union of several sweep directories' results (the
/// shards of one sweep), sorted by job, written with its summary to `out`.
/// The result equals the unsharded sweep's files.
///
/// Each directory's manifest says how big the sweep is and which shard it
/// holds: a set that is not every shard of one sweep, or whose rows fall
/// short of its job count (a shard stopped early), is refused unless
/// `partial`.
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool) -> Result<SweepReport, SweepError> {
    let refuse = |message: String| SweepError::Invalid {
        path: out.display().to_string(),
        message,
    };
    let mut expected = None;
    if !partial {
        let manifests = dirs
            .iter()
            .map(|d| Manifest::read(d))
            .collect::<Result<Vec<_>, _>>()?;
        let names: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
        if !manifests.is_empty() {
            expected = Some(manifest::check_complete(&names, &manifests).map_err(refuse)?);
        }
    }
    let mut all: Vec<Row> = Vec::new();
    for d in dirs {
        let p = d.join("results.csv");
        if !p.exists() {
            return Err(io_err(
                &p,
                "no results.csv here; expected a directory written by essaim sweep",
            ));
        }
        all.extend(read_results(&p)?);
    }
    all.sort_by_key(|r| r.job);
    let mut seen = std::collections::BTreeSet::new();
    all.retain(|r| seen.insert(r.key()));
    if let Some(n) = expected
        && all.len() != n
    {
        return Err(refuse(format!(
            "the directories hold {} of the sweep's {n} runs (a shard stopped early?): resume it with the same `essaim sweep` command, or merge with --partial",
            all.len()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    write_rows(&out.join("results.csv"), &all)?;
    let summary = summarise(&all);
    write_summary(&out.join("summary.csv"), &summary)?;
    Ok(SweepReport {
        ran: 0,
        skipped: 0,
        rows: all,
        summary,
    })
}

/// A robot count and its mean explored fraction against ticks.
pub type CoverageCurve = (usize, Vec<(u64, f64)>);

/// Mean explored fraction against ticks, one series per robot count, over
/// the seeds of the sweep's first scenario and first strategy (the runs are
/// done again with a time-series probe, in parallel).
pub fn coverage_by_robots(sweep: &Sweep) -> Result<Vec<CoverageCurve>, SweepError> {
    use crate::report::TimeSeries;
    let Some(first) = sweep.jobs.first() else {
        return Ok(Vec::new());
    };
    let jobs: Vec<&Job> = sweep
        .jobs
        .iter()
        .filter(|j| j.scenario == first.scenario && j.strategy == first.strategy)
        .collect();
    let series: Vec<(usize, TimeSeries)> = jobs
        .par_iter()
        .map(|j| {
            let s = sweep.scenario_for(j)?;
            let mut ts = TimeSeries::new(1);
            Simulation::new(&s)
                .map_err(|e| SweepError::Invalid {
                    path: format!("job {}", j.index),
                    message: e.to_string(),
                })?
                .with_probe(&mut ts)
                .run();
            Ok((s.starts.len(), ts))
        })
        .collect::<Result<_, SweepError>>()?;
    let mut counts: Vec<usize> = series.iter().map(|s| s.0).collect();
    counts.sort_unstable();
    counts.dedup();
    Ok(counts
        .into_iter()
        .map(|n| {
            let mine: Vec<&TimeSeries> = series.iter().filter(|s| s.0 == n).map(|s| &s.1).collect();
            (n, crate::experiment::mean_explored(&mine))
        })
        .collect())
}
