//! `essaim merge`: the shards of one sweep combined into one results.csv
//! and summary.csv. Owns this command's flags and printing.
//! It may hold no logic a library user would need.

use std::path::PathBuf;

/// Merge sweep directories (the shards of one sweep) into --out: results.csv and summary.csv.
#[derive(clap::Args)]
pub struct Args {
    /// Directories written by `essaim sweep`.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Merge what is there even if shards are missing or stopped early (the summary then covers fewer runs).
    #[arg(long)]
    partial: bool,
}

pub fn exec(a: Args) -> Result<(), String> {
    let r = crate::sweep::merge(&a.dirs, &a.out, a.partial).map_err(|e| e.to_string())?;
    out!("{}", crate::sweep::summary_table(&r.summary));
    outln!("{} runs merged into {}", r.rows.len(), a.out.display());
    Ok(())
}
