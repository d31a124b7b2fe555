//! `essaim sweep`: a sweep file's runs on every core with a progress bar,
//! resumable and shardable. Owns this command's flags and printing; the
//! sweep is a library call.
//! It may hold no logic a library user would need.

use essaim::picture::{self, Series};
use std::path::{Path, PathBuf};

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
    shard: Option<essaim::sweep::Shard>,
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
    shard: Option<essaim::sweep::Shard>,
    quiet: bool,
    plot: Option<&Path>,
) -> Result<(), String> {
    use indicatif::{ProgressBar, ProgressStyle};
    use std::io::IsTerminal;
    crate::cli::outputs::check_plot(plot, &[file])?;
    let sw = essaim::sweep::Sweep::from_file(file).map_err(|e| e.to_string())?;
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}")
                .map_err(|e| e.to_string())?,
        );
        b
    };
    let b2 = bar.clone();
    let opts = essaim::sweep::RunOptions {
        out: out.clone(),
        jobs,
        shard,
        on_progress: Some(Box::new(move |done, total| {
            b2.set_length(total);
            b2.set_position(done);
        })),
    };
    let report = essaim::sweep::run(&sw, &opts).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    if !quiet {
        out!("{}", essaim::sweep::summary_table(&report.summary));
        outln!(
            "{} runs done, {} already in {}; results.csv and summary.csv written there",
            report.ran,
            report.skipped,
            out.display()
        );
    }
    if let Some(p) = plot {
        let lines: Vec<Series> = essaim::sweep::coverage_by_robots(&sw)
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
