//! `essaim plot`: makespan against team size from sweep directories.
//! Owns this command's flags and printing; reading results, summarising
//! and drawing are library calls.
//! It may hold no logic a library user would need.

use crate::picture::{self, TeamSeries};
use std::path::PathBuf;

/// Plot mean makespan (with 95% intervals) against team size from sweep directories, one line per scenario and strategy.
///
/// Reads results.csv in every DIR (several sweeps of one study, e.g. the small teams and the large
/// ones run apart; a run found twice counts once) and draws both axes logarithmic. Prints the summary
/// the plot is made of.
#[derive(clap::Args)]
pub struct Args {
    /// Directories written by `essaim sweep` (or `essaim merge`).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// The plot to write (.png or .svg).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// The plot's title.
    #[arg(long, default_value = "Makespan by team size (mean, 95% interval)")]
    title: String,
}

pub fn exec(a: Args) -> Result<(), String> {
    let inputs: Vec<PathBuf> = a.dirs.iter().map(|d| d.join("results.csv")).collect();
    let refs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    crate::cli::outputs::check_plot(Some(&a.out), &refs)?;
    let mut rows = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (dir, file) in a.dirs.iter().zip(&inputs) {
        if !file.exists() {
            return Err(format!(
                "{}: no results.csv (is it a directory written by `essaim sweep --out`?)",
                dir.display()
            ));
        }
        for r in crate::sweep::read_results(file).map_err(|e| e.to_string())? {
            if seen.insert(r.key()) {
                rows.push(r);
            }
        }
    }
    let summary = crate::sweep::summarise(&rows);
    let lines: Vec<TeamSeries> = crate::sweep::team_size_lines(&summary)
        .into_iter()
        .map(|(label, points)| TeamSeries { label, points })
        .collect();
    if lines.is_empty() {
        return Err(format!(
            "nothing to plot: none of the {} runs completed (makespan is only defined for complete runs)",
            rows.len()
        ));
    }
    picture::team_size_plot(&lines, &a.title, &a.out).map_err(|e| e.to_string())?;
    out!("{}", crate::sweep::summary_table(&summary));
    outln!(
        "{} runs, {} lines: plot written to {}",
        rows.len(),
        lines.len(),
        a.out.display()
    );
    Ok(())
}
