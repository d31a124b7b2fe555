//! What the driver of a stepped run may read between two ticks: a robot's
//! own map, its body's true pose, its last decision, whether it has
//! crashed, the swarm's coverage and the radio's counters. Read-only;
//! nothing here reaches a robot.

use super::Engine;
use crate::cost::Cost;
use crate::geom::{Cell, Pose};
use crate::ids::Tick;
use crate::map::LocalMap;

/// A robot's latest strategy call, as its decision note says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LastDecision {
    /// When it decided.
    pub tick: Tick,
    /// The target chosen (`None`: no reachable candidate).
    pub target: Option<Cell>,
    /// Its own cost to the target.
    pub cost: Option<Cost>,
}

/// The radio's counts so far, as the outcome reports them at the end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RadioCounters {
    /// Broadcasts sent (relayed copies not included).
    pub messages_sent: u64,
    /// Copies relayed (multi-hop relay).
    pub messages_relayed: u64,
    /// Receptions handed to a robot.
    pub messages_delivered: u64,
    /// Receptions lost (channel loss, blackouts).
    pub messages_dropped: u64,
    /// Bytes sent, by the wire layout.
    pub bytes_sent: u64,
}

impl Engine<'_> {
    /// Robot `r`'s own map, between events.
    pub(crate) fn robot_map(&self, r: usize) -> Option<&LocalMap> {
        self.pilots.get(r).map(|p| p.map())
    }

    /// Where robot `r`'s body stands, between events.
    pub(crate) fn pose(&self, r: usize) -> Option<Pose> {
        (r < self.pilots.len()).then(|| self.world.pose(r))
    }

    /// Robot `r`'s latest decision, if it has made one.
    pub(crate) fn last_decision(&self, r: usize) -> Option<LastDecision> {
        self.last_decision.get(r).copied().flatten()
    }

    /// Whether robot `r` has crashed (and not been revived).
    pub(crate) fn has_crashed(&self, r: usize) -> bool {
        self.crashed.get(r).copied().unwrap_or(false)
    }

    /// Cells (free or obstacle, reachable or not) some robot knows.
    pub(crate) fn known_cells(&self) -> u64 {
        self.coverage.known_total()
    }

    /// The fraction of the reachable free cells some robot knows.
    pub(crate) fn explored_fraction(&self) -> f64 {
        self.coverage.explored_fraction()
    }

    /// The radio's counts so far.
    pub(crate) fn radio_counters(&self) -> RadioCounters {
        RadioCounters {
            messages_sent: self.messages_sent,
            messages_relayed: self.messages_relayed,
            messages_delivered: self.messages_delivered,
            messages_dropped: self.messages_dropped,
            bytes_sent: self.bytes_sent,
        }
    }
}
