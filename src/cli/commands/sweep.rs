//! `essaim sweep`: a sweep file's runs on every core with a progress bar,
//! resumable and shardable. Owns this command's flags and printing; the
//! sweep is a library call.
//! It may hold no logic a library user would need.

use crate::cli::progress::{Pace, duration, grouped, run_status};
use crate::picture::{self, Series};
use crate::sweep::Progress;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Run a sweep (scenarios × strategies × robot counts × seeds) on every core; results.csv and summary.csv in --out.
///
/// Runs already in DIR/results.csv are skipped, so an interrupted sweep resumes. Results are the same
/// byte for byte whatever --jobs, and the union of --shard K/N for K = 1..N equals the unsharded sweep
/// (combine the shards with `essaim merge`).
#[derive(clap::Args)]
pub struct Args {
    /// The sweep file (RON).
    sweep: PathBuf,
    /// Directory for results.csv and summary.csv (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Worker threads (default and most: one per core; never more than the jobs left to run).
    #[arg(long, default_value_t = 0, value_name = "N")]
    jobs: usize,
    /// Run only the K-th of N slices of the jobs (a cluster array task), e.g. 3/8.
    #[arg(long, value_name = "K/N")]
    shard: Option<crate::sweep::Shard>,
    /// No progress bar, no summary table.
    #[arg(long)]
    quiet: bool,
    /// Write a coverage plot, one line per robot count (first scenario and strategy of the sweep), to FILE (.png or .svg).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

pub fn exec(a: Args) -> Result<(), String> {
    sweep(&a.sweep, a.out, a.jobs, a.shard, a.quiet, a.plot.as_deref())
}

fn sweep(
    file: &Path,
    out: PathBuf,
    jobs: usize,
    shard: Option<crate::sweep::Shard>,
    quiet: bool,
    plot: Option<&Path>,
) -> Result<(), String> {
    crate::cli::outputs::check_plot(plot, &[file])?;
    let sw = crate::sweep::Sweep::from_file(file).map_err(|e| e.to_string())?;
    let watch = (!quiet).then(|| Watch::new(&sw)).transpose()?;
    let opts = crate::sweep::RunOptions {
        out: out.clone(),
        jobs,
        shard,
        on_progress: watch
            .clone()
            .map(|w| Box::new(move |p: &Progress<'_>| w.tell(p)) as crate::sweep::OnProgress),
    };
    let report = crate::sweep::run(&sw, &opts).map_err(|e| e.to_string())?;
    if let Some(w) = &watch {
        w.finish();
    }
    if !quiet {
        out!("{}", crate::sweep::summary_table(&report.summary));
        outln!(
            "{} runs done, {} already in {}; results.csv and summary.csv written there",
            report.ran,
            report.skipped,
            out.display()
        );
    }
    if let Some(p) = plot {
        let lines: Vec<Series> = crate::sweep::coverage_by_robots(&sw)
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(|(n, points)| Series {
                label: format!("{n} robots"),
                points,
            })
            .collect();
        let s0 = &sw.scenarios[sw.jobs[0].scenario];
        let title = format!(
            "{} with {}: explored fraction by team size",
            s0.name, sw.jobs[0].strategy
        );
        picture::coverage_plot(&lines, &title, p).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The sweep's progress on standard error: a bar with the runs under way
/// on a terminal; off one, a line per finished run and, every minute, where
/// the runs under way stand (a sweep of hour-long runs is not silent).
#[derive(Clone)]
struct Watch {
    /// Each job's description, by job index.
    names: Arc<Vec<String>>,
    bar: indicatif::ProgressBar,
    state: Arc<Mutex<WatchState>>,
}

struct WatchState {
    pace: Pace,
    /// Runs under way, by job index: when they began, where they stand.
    running: BTreeMap<usize, (Instant, Option<crate::engine::Progress>)>,
    done: u64,
    total: u64,
}

impl Watch {
    fn new(sw: &crate::sweep::Sweep) -> Result<Watch, String> {
        use indicatif::{ProgressBar, ProgressStyle};
        let pace = Pace::new();
        let bar = if pace.is_terminal() {
            let b = ProgressBar::new(0);
            b.set_style(
                ProgressStyle::with_template("{bar:20} {pos}/{len} runs  ETA {eta}  {wide_msg}")
                    .map_err(|e| e.to_string())?,
            );
            b
        } else {
            ProgressBar::hidden()
        };
        Ok(Watch {
            names: Arc::new(sw.jobs.iter().map(|j| sw.describe(j)).collect()),
            bar,
            state: Arc::new(Mutex::new(WatchState {
                pace,
                running: BTreeMap::new(),
                done: 0,
                total: 0,
            })),
        })
    }

    fn tell(&self, p: &Progress<'_>) {
        // A worker that panicked holding the lock leaves the sweep to
        // report it; progress just stops.
        let Ok(mut st) = self.state.lock() else {
            return;
        };
        match *p {
            Progress::Started { job, total } => {
                st.total = total;
                st.running.insert(job.index, (Instant::now(), None));
                self.bar.set_length(total);
            }
            Progress::Running { job, at } => {
                if let Some(r) = st.running.get_mut(&job.index) {
                    r.1 = Some(*at);
                }
                if st.pace.due() {
                    if st.pace.is_terminal() {
                        self.bar.set_message(self.under_way(&st));
                    } else {
                        let line = self.heartbeat(&st);
                        st.pace.show(&line);
                    }
                }
            }
            Progress::Finished {
                job,
                row,
                done,
                total,
            } => {
                let began = st.running.remove(&job.index).map(|r| r.0);
                st.done = done;
                self.bar.set_length(total);
                self.bar.set_position(done);
                {
                    let took =
                        began.map_or(String::new(), |t| format!(" in {}", duration(t.elapsed())));
                    let end = match row.makespan_ticks {
                        Some(m) => format!("makespan {} ticks", grouped(m)),
                        None => format!(
                            "{:.1}% explored after {} ticks",
                            100.0 * row.explored_fraction,
                            grouped(row.finished_ticks)
                        ),
                    };
                    let line = format!(
                        "essaim sweep: [{done}/{total}] {}: {end} ({}){took}",
                        self.names[job.index], row.reason
                    );
                    if st.pace.is_terminal() {
                        self.bar.println(line);
                    } else {
                        st.pace.show(&line);
                    }
                }
            }
        }
    }

    /// The bar's message: the first run under way, and how many others.
    fn under_way(&self, st: &WatchState) -> String {
        let mut it = st.running.iter();
        let Some((&k, (_, at))) = it.next() else {
            return String::new();
        };
        let at = at.map_or("starting".to_string(), |p| {
            format!("tick {}, {:.0}%", grouped(p.tick), 100.0 * p.explored)
        });
        let more = st.running.len() - 1;
        let more = if more > 0 {
            format!(" (+{more} more)")
        } else {
            String::new()
        };
        // The figures first: a narrow terminal cuts the end of the line.
        format!("{at}{more}: {}", self.names[k])
    }

    /// Off a terminal: runs done, then each run under way, one line each.
    fn heartbeat(&self, st: &WatchState) -> String {
        let mut line = format!(
            "essaim sweep: {} of {} runs done after {}",
            st.done,
            st.total,
            duration(st.pace.elapsed())
        );
        for (&k, (began, at)) in &st.running {
            let at = at.as_ref().map_or("starting".to_string(), run_status);
            line += &format!(
                "\n  running for {}: {}: {at}",
                duration(began.elapsed()),
                self.names[k]
            );
        }
        line
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
