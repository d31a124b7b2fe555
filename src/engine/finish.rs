//! The end of a run: what the engine hands back (the outcome, each
//! robot's final map, pose and trajectory), read off its state once the
//! queue stops. It may not change the run.

use super::{Engine, Finished};
use crate::map::LocalMap;
use crate::metrics::{EndReason, Outcome, RobotOutcome, RunMeasures};
use std::hash::Hasher;

impl Engine<'_> {
    pub(super) fn finish(self, reason: EndReason) -> Finished {
        let finished = match reason {
            EndReason::Complete => self.last_activity.iter().copied().max().unwrap_or(0),
            _ => self.now,
        };
        let maps: Vec<&LocalMap> = self.pilots.iter().map(|p| p.map()).collect();
        let (errors, wrong) = crate::metrics::map_errors(&maps, self.world.grid());
        let per_robot: Vec<RobotOutcome> = (0..self.pilots.len())
            .map(|r| {
                let c = self.carried[r].plus(self.pilots[r].counters());
                RobotOutcome {
                    id: r as u32,
                    distance: self.world.distance(r),
                    idle_ticks: finished.saturating_sub(self.world.busy_ticks(r)),
                    decisions: c.decisions,
                    target_changes: c.target_changes,
                    oscillations: c.oscillations,
                    messages_received: c.messages_received,
                    yields: c.yields,
                    map_false_free: errors[r][0],
                    map_false_obstacle: errors[r][1],
                    map_conflicts: errors[r][2],
                    pose_error: self.world.pose_error(r),
                }
            })
            .collect();
        let measures = RunMeasures {
            scenario: self.labels.scenario.clone(),
            strategy: self.labels.strategy.clone(),
            seed: self.labels.seed,
            reason,
            makespan_ticks: self.coverage.makespan,
            finished_ticks: finished,
            explored_fraction: self.coverage.explored_fraction(),
            reachable_cells: self.coverage.reachable_total(),
            unreachable_cells: (self.world.grid().free_count() as u64)
                .saturating_sub(self.coverage.reachable_total()),
            messages_sent: self.messages_sent,
            messages_relayed: self.messages_relayed,
            messages_delivered: self.messages_delivered,
            bytes_sent: self.bytes_sent,
            messages_dropped: self.messages_dropped,
            duplicates_received: (0..self.pilots.len())
                .map(|r| self.carried[r].duplicates + self.pilots[r].counters().duplicates)
                .sum(),
            final_divergence: self.divergence(),
            mean_divergence: if self.divergence_ticks == 0 {
                self.divergence()
            } else {
                self.divergence_area / self.divergence_ticks as f64
            },
            overlap_cells: self.coverage.overlap_cells,
            map_wrong: wrong,
            pose_error_max: self.pose_error_max,
            events: self.events,
            trace_hash: format!("{:016x}", self.hasher.finish()),
        };
        let outcome = Outcome::new(measures, per_robot);
        Finished {
            outcome,
            maps: self.pilots.into_iter().map(|p| p.into_map()).collect(),
            poses: (0..self.world.robot_count())
                .map(|r| self.world.pose(r))
                .collect(),
            paths: self.paths,
            coverage: Some(self.coverage),
        }
    }
}
