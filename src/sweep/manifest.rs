//! What a sweep directory records about the sweep it belongs to, so that
//! `merge` can tell a complete set of shards from a partial one. Owns the
//! manifest file; it runs nothing.

use super::{Shard, SweepError, io_err};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `DIR/manifest.ron`, written by [`run`](super::run) before any job.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Jobs in the whole sweep (every shard).
    pub jobs: usize,
    /// This directory's shard `(k, n)`, none for a whole sweep.
    pub shard: Option<(usize, usize)>,
}

pub const FILE: &str = "manifest.ron";

impl Manifest {
    /// The record of a sweep of `jobs` jobs, or of one shard of it.
    pub fn new(jobs: usize, shard: Option<Shard>) -> Manifest {
        Manifest {
            jobs,
            shard: shard.map(|s| (s.k, s.n)),
        }
    }

    /// Writes it as `dir/manifest.ron`.
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let p = dir.join(FILE);
        let text = ron::to_string(self).map_err(|e| io_err(&p, e))?;
        std::fs::write(&p, text + "\n").map_err(|e| io_err(&p, e))
    }

    /// The manifest of `dir`; an error names what is wrong and what to do.
    pub fn read(dir: &Path) -> Result<Manifest, SweepError> {
        let p = dir.join(FILE);
        let text = std::fs::read_to_string(&p).map_err(|e| {
            io_err(
                &p,
                format!("{e}; a directory written by essaim sweep has one (an older essaim did not: merge it with --partial)"),
            )
        })?;
        ron::from_str(&text).map_err(|e| io_err(&p, format!("not a sweep manifest: {e}")))
    }
}

/// Checks that the manifests of the directories merged describe one sweep
/// and all of it: the same job count, every shard of it once (or one whole
/// sweep). Returns the sweep's job count.
pub fn check_complete(dirs: &[&Path], manifests: &[Manifest]) -> Result<usize, String> {
    let jobs = manifests[0].jobs;
    if let Some((d, m)) = dirs.iter().zip(manifests).find(|(_, m)| m.jobs != jobs) {
        return Err(format!(
            "{} belongs to a sweep of {} jobs, {} to one of {jobs}: these are not shards of one sweep",
            d.display(),
            m.jobs,
            dirs[0].display()
        ));
    }
    if manifests.iter().any(|m| m.shard.is_none()) {
        return Ok(jobs); // a whole sweep is complete by itself
    }
    let n = manifests[0].shard.map_or(1, |s| s.1);
    if manifests.iter().any(|m| m.shard.is_some_and(|s| s.1 != n)) {
        return Err("the directories were cut into different numbers of shards".into());
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !manifests.iter().any(|m| m.shard == Some((*k, n))))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "shard{} {} missing; give every shard's directory, or --partial to merge what is there",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", ")
        ));
    }
    Ok(jobs)
}
