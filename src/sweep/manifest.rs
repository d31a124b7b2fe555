//! What a sweep directory records about the sweep it belongs to, so that
//! `merge` can tell a complete set of shards from a partial one, and
//! neither `merge` nor a resumed `run` mixes the runs of two sweeps (or of
//! a scenario file before and after it changed). Owns the manifest file
//! and the sweep's digests; it runs nothing.

use super::{Shard, Sweep, SweepError, io_err};
use crate::Scenario;
use serde::{Deserialize, Serialize};
use std::hash::Hasher;
use std::path::Path;

/// `DIR/manifest.ron`, written by [`run`](super::run) before any job.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Jobs in the whole sweep (every shard).
    pub jobs: usize,
    /// This directory's shard `(k, n)`, none for a whole sweep.
    pub shard: Option<(usize, usize)>,
    /// Digest of the whole sweep: every job's key, in order, and every
    /// scenario as resolved (settings, map and starts). Empty in a
    /// directory written before digests were kept: not compared then.
    #[serde(default)]
    pub digest: String,
    /// Each scenario's name and the digest of what it resolved to, so that
    /// a refusal can say which one changed.
    #[serde(default)]
    pub scenarios: Vec<(String, String)>,
}

pub const FILE: &str = "manifest.ron";

impl Manifest {
    /// The record of `sweep`, or of one shard of it.
    pub fn of(sweep: &Sweep, shard: Option<Shard>) -> Manifest {
        let scenarios: Vec<(String, String)> = sweep
            .scenarios
            .iter()
            .map(|s| (s.name.clone(), scenario_digest(s)))
            .collect();
        let mut h = crate::trace::StableHasher::default();
        for (name, d) in &scenarios {
            h.write(name.as_bytes());
            h.write(d.as_bytes());
        }
        for j in &sweep.jobs {
            h.write(sweep.key_of(j).as_bytes());
            h.write(b"\n");
        }
        Manifest {
            jobs: sweep.jobs.len(),
            shard: shard.map(|s| (s.k, s.n)),
            digest: format!("{:016x}", h.finish()),
            scenarios,
        }
    }

    /// `None` if `self` and `other` record the same sweep (or either
    /// predates digests); otherwise what differs, as a clause.
    pub fn differs_from(&self, other: &Manifest) -> Option<String> {
        if self.jobs != other.jobs {
            return Some(format!(
                "one has {} jobs, the other {}",
                self.jobs, other.jobs
            ));
        }
        if self.digest.is_empty() || other.digest.is_empty() || self.digest == other.digest {
            return None;
        }
        let changed: Vec<&str> = self
            .scenarios
            .iter()
            .filter(|(n, d)| other.scenarios.iter().any(|(m, e)| m == n && e != d))
            .map(|(n, _)| n.as_str())
            .collect();
        Some(if !changed.is_empty() {
            format!(
                "scenario `{}` resolved differently (its file, its map or a setting changed in between)",
                changed.join("`, `")
            )
        } else {
            "as many jobs, but other ones (the scenarios, strategies, robots, seeds or axes differ)"
                .into()
        })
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

/// What a scenario resolved to (every setting, the map's cells and the
/// starts; not its origin), as 16 hex digits.
pub fn scenario_digest(s: &Scenario) -> String {
    let mut h = crate::trace::StableHasher::default();
    let settings = (
        (&s.robots, &s.starts, &s.sensor, &s.comm, &s.strategy),
        (&s.redecide, &s.targets, &s.movement, &s.costs, &s.body),
        (&s.traffic, &s.schedule, &s.planner, &s.isolation),
        (s.seed, s.max_ticks, &s.known, &s.faults, &s.mapping),
    );
    // Every part is plain data; were one ever refused, its Debug text
    // stands in (the same for the same scenario, as the digest must be).
    let text = ron::to_string(&settings).unwrap_or_else(|_| format!("{settings:?}"));
    h.write(text.as_bytes());
    let d = s.grid.dims();
    h.write_u32(d.width);
    h.write_u32(d.height);
    for i in 0..d.len() {
        h.write_u8(s.grid.is_obstacle(d.cell(i)) as u8);
    }
    format!("{:016x}", h.finish())
}

/// Checks that the manifests of the directories merged describe one sweep
/// and all of it: the same sweep, every shard of it once (or one whole
/// sweep). Returns the sweep's job count.
pub fn check_complete(dirs: &[&Path], manifests: &[Manifest]) -> Result<usize, String> {
    let jobs = manifests[0].jobs;
    if let Some((d, why)) = dirs
        .iter()
        .zip(manifests)
        .find_map(|(d, m)| m.differs_from(&manifests[0]).map(|w| (d, w)))
    {
        return Err(format!(
            "{} and {} hold runs of different sweeps: {why}",
            dirs[0].display(),
            d.display()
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
