//! What a run of a scenario holds in memory at its peak, estimated from
//! the map's size, the robots and the strategy before anything is
//! allocated, so that `essaim validate` says what `essaim run` will need
//! and a run the machine cannot hold is refused with that figure instead
//! of aborting part-way. Owns the estimate; it allocates nothing and
//! changes no run.
//!
//! The figures are bytes per cell, measured as peak resident memory of
//! whole runs on a generated 512² rooms map with 4 and 16 robots (`/usr/bin/time
//! -f %M essaim run rooms-512.map --robots N --strategy S --quiet`, less
//! the 6 MiB of a run on a tiny map), rounded up and then given a quarter
//! more: the shared part (true map, coverage, reachability, the swarm's
//! pooled cost fields) is 17–38 B a cell, each robot's own part (its map,
//! frontier, change log, kept searches) 1–3 B a cell (less with more robots), and utility and
//! dispersion keep a cut cost field of 4 B a cell per robot while deciding.

use super::Scenario;

/// Bytes a cell costs the whole swarm, whatever the robots.
const SHARED_PER_CELL: u64 = 40;
/// Bytes a cell costs each robot.
const ROBOT_PER_CELL: u64 = 2;
/// Bytes a cell costs each robot of a strategy that holds a cost field per
/// robot while deciding (utility, dispersion).
const FIELD_PER_CELL: u64 = 4;
/// What a process holds before any map (code, buffers).
const BASE: u64 = 8 << 20;

/// A run's estimated peak memory, with what it is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Footprint {
    /// Cells of the map.
    pub cells: u64,
    /// Robots.
    pub robots: u64,
    /// Bytes a cell costs in all (shared part plus every robot's).
    pub per_cell: u64,
    /// The estimate, in bytes: a quarter above what was measured.
    pub bytes: u64,
}

impl Footprint {
    /// Refuses a run above `available` bytes (`None`: not known, nothing
    /// refused), saying what it needs and what would make it fit.
    pub fn fits(&self, available: Option<u64>) -> Result<(), String> {
        match available {
            Some(a) if self.bytes > a => Err(format!(
                "this run needs about {} ({} cells × {} bytes for {} robots), more than the {} of memory available: use a smaller map (or --cell-size for an image), fewer robots, or a machine with more memory",
                mib(self.bytes),
                self.cells,
                self.per_cell,
                self.robots,
                mib(a)
            )),
            _ => Ok(()),
        }
    }
}

impl std::fmt::Display for Footprint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "about {}", mib(self.bytes))
    }
}

fn mib(bytes: u64) -> String {
    if bytes >= 10 << 30 {
        format!("{} GiB", bytes >> 30)
    } else {
        format!("{} MiB", bytes.div_ceil(1 << 20))
    }
}

impl Scenario {
    /// Free cells no robot can reach from its start (a room walled off
    /// from every robot): the run counts them in neither `reachable_cells`
    /// nor its explored fraction, so a check says how many there are.
    pub fn unreachable_free_cells(&self) -> usize {
        let starts: Vec<crate::geom::Cell> = self.starts.iter().map(|p| p.cell).collect();
        let (_, reachable) = self.grid.reachable_from(&starts);
        self.grid.free_count().saturating_sub(reachable)
    }

    /// The estimated peak memory of a run of this scenario (see the
    /// module's doc for where the figures come from).
    pub fn footprint(&self) -> Footprint {
        let cells = self.grid.dims().len() as u64;
        let robots = self.starts.len() as u64;
        let own = ROBOT_PER_CELL
            + if matches!(self.strategy.as_str(), "utility" | "dispersion") {
                FIELD_PER_CELL
            } else {
                0
            };
        let per_cell = SHARED_PER_CELL + robots * own;
        let measured = cells.saturating_mul(per_cell);
        Footprint {
            cells,
            robots,
            per_cell,
            bytes: BASE.saturating_add(measured.saturating_add(measured / 4)),
        }
    }
}

/// The memory the system says a new process can use now (Linux:
/// `MemAvailable` of `/proc/meminfo`); `None` elsewhere.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_above_what_is_available_is_refused_with_its_figure() {
        let s = crate::scenario::builtin("rooms").unwrap();
        let f = s.footprint();
        assert_eq!(f.robots, 4);
        assert_eq!(f.per_cell, SHARED_PER_CELL + 4 * ROBOT_PER_CELL);
        assert!(f.fits(None).is_ok());
        assert!(f.fits(Some(f.bytes)).is_ok());
        let e = f.fits(Some(f.bytes - 1)).unwrap_err();
        assert!(e.contains("cells × 48 bytes for 4 robots"), "{e}");
    }
}
