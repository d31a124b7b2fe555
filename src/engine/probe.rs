//! What a run shows while it goes: samples for probes (time series,
//! animation frames) and a cheap progress report for long runs. Owns the
//! [`Probe`] trait, the [`Snapshot`] it reads and [`Progress`]; reads the
//! engine's state, never changes it, and adds nothing to the trace.

use super::Engine;
use crate::geom::Pose;
use crate::ids::Tick;
use crate::map::LocalMap;
use crate::metrics::Coverage;

/// The state of a run at one sampled tick, handed to a [`Probe`].
pub struct Snapshot<'a> {
    /// The tick sampled.
    pub tick: Tick,
    /// The true world's grid.
    pub grid: &'a crate::world::Grid,
    /// Which cells the swarm knows (union of observations).
    pub coverage: &'a Coverage,
    /// Each body's true pose.
    pub poses: Vec<Pose>,
    /// Cells travelled so far, per robot.
    pub distances: Vec<u64>,
    /// Broadcasts so far.
    pub messages_sent: u64,
    /// Bytes broadcast so far (relayed copies included).
    pub bytes_sent: u64,
    /// Mean over robots of the fraction of the swarm's known cells that the
    /// robot does not know.
    pub divergence: f64,
    /// Cells some robot's map has wrong now: (read free but a wall, read a
    /// wall but free, read both ways), as in the outcome's `map_*` keys.
    /// Counted only with sensor noise or odometry drift (each sample then
    /// reads every robot's map); zero, exactly, without.
    pub map_errors: [u64; 3],
    /// Per robot, cells between where it believes it is and where it is
    /// (empty without odometry drift: every error is 0).
    pub pose_errors: Vec<u32>,
    /// Each robot's own map as it stands (an observer's view: probes are
    /// not controllers, and nothing here reaches a pilot).
    pub maps: Vec<&'a LocalMap>,
}

/// Watches a run every few ticks (time series, animation frames). Probes
/// read the run; they cannot change it, and they are not in the trace.
pub trait Probe {
    /// Sample every this many ticks, from tick 0.
    fn every(&self) -> Tick;
    /// Reads the run at one sampled tick (and at the last tick).
    fn sample(&mut self, s: &Snapshot<'_>);
}

impl<P: Probe + ?Sized> Probe for &mut P {
    fn every(&self) -> Tick {
        (**self).every()
    }
    fn sample(&mut self, s: &Snapshot<'_>) {
        (**self).sample(s)
    }
}

/// How far a run has come, handed to the callback of
/// [`Simulation::with_progress`](crate::Simulation::with_progress) every few ticks. Cheap to make (unlike a
/// [`Snapshot`], which copies every pose and, with noise, reads every map),
/// so that a progress line costs nothing on runs of hours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The last tick whose events have all run.
    pub tick: Tick,
    /// The run's tick limit (`max_ticks`).
    pub max_ticks: Tick,
    /// Fraction of the reachable cells the swarm knows.
    pub explored: f64,
    /// Trace events so far.
    pub events: u64,
}

/// What [`Simulation::with_progress`](crate::Simulation::with_progress) calls.
pub type ProgressFn<'a> = Box<dyn FnMut(&Progress) + 'a>;

/// A progress callback and when it is due next.
pub(super) struct ProgressHook<'a> {
    pub every: Tick,
    pub next: Tick,
    pub report: ProgressFn<'a>,
}

impl<'a> Engine<'a> {
    /// Calls `report` every `every` ticks (from tick `every`) with how far
    /// the run has come. It reads the run and cannot change it: a run with
    /// a progress callback is the same run, trace hash included.
    pub(crate) fn with_progress(mut self, every: Tick, report: ProgressFn<'a>) -> Self {
        let every = every.max(1);
        self.progress = Some(ProgressHook {
            every,
            next: every,
            report,
        });
        self
    }

    /// Reports progress if it is due, once every event of tick `self.now`
    /// has run.
    pub(super) fn report_progress(&mut self) {
        let now = self.now;
        if let Some(h) = &mut self.progress
            && now >= h.next
        {
            (h.report)(&Progress {
                tick: now,
                max_ticks: self.max_ticks,
                explored: self.coverage.explored_fraction(),
                events: self.events,
            });
            h.next = now - now % h.every + h.every;
        }
    }

    /// Takes the probes' samples due at ticks up to `until` (inclusive).
    pub(super) fn sample_until(&mut self, until: Tick) {
        if self.probes.is_empty() {
            return;
        }
        let mut probes = std::mem::take(&mut self.probes);
        for (k, probe) in probes.iter_mut().enumerate() {
            while self.next_sample[k] <= until {
                let t = self.next_sample[k];
                probe.sample(&self.snapshot(t));
                self.last_sample[k] = Some(t);
                self.next_sample[k] = t + probe.every().max(1);
            }
        }
        self.probes = probes;
    }

    /// The end state, for probes whose last sample was before it.
    pub(super) fn final_sample(&mut self, end: Tick) {
        let mut probes = std::mem::take(&mut self.probes);
        for (k, probe) in probes.iter_mut().enumerate() {
            if self.last_sample[k] != Some(end) {
                probe.sample(&self.snapshot(end));
                self.last_sample[k] = Some(end);
            }
        }
        self.probes = probes;
    }

    fn snapshot(&self, tick: Tick) -> Snapshot<'_> {
        let divergence = self.divergence();
        Snapshot {
            tick,
            grid: self.world.grid(),
            coverage: &self.coverage,
            poses: (0..self.world.robot_count())
                .map(|r| self.world.pose(r))
                .collect(),
            distances: (0..self.world.robot_count())
                .map(|r| self.world.distance(r))
                .collect(),
            messages_sent: self.messages_sent,
            bytes_sent: self.bytes_sent,
            divergence,
            pose_errors: if self.world.has_odometry_drift() {
                (0..self.world.robot_count())
                    .map(|r| self.world.pose_error(r))
                    .collect()
            } else {
                Vec::new()
            },
            maps: self.pilots.iter().map(|p| p.map()).collect(),
            map_errors: if self.world.has_sensor_noise() || self.world.has_odometry_drift() {
                let maps: Vec<&LocalMap> = self.pilots.iter().map(|p| p.map()).collect();
                crate::metrics::map_errors(&maps, self.world.grid()).1
            } else {
                [0; 3]
            },
        }
    }
}
