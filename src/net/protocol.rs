//! Dissemination protocols: what map knowledge a pilot puts in its
//! broadcasts, and how it applies what it receives.
//!
//! A protocol lives inside one pilot and sees only that pilot's map.

use super::{Payload, RobotId};
use crate::map::{LocalMap, Mark};

/// A dissemination protocol. Implement it to change what robots say about
/// their maps; the pilot calls it, the engine never does.
pub trait Protocol: Send {
    fn name(&self) -> &'static str;
    /// Does the robot have map news worth a broadcast?
    fn has_news(&self, map: &LocalMap) -> bool;
    /// The map part of the next broadcast (called once per broadcast).
    fn outgoing(&mut self, map: &LocalMap) -> Payload;
    /// Applies a received payload; returns the number of cells learnt.
    fn incoming(&mut self, from: RobotId, payload: &Payload, map: &mut LocalMap) -> usize;
}

/// Each broadcast carries the cells the robot learnt since its previous
/// broadcast; receivers join them into their maps.
///
/// With `relay` (the default), "learnt" includes cells heard from others, so
/// every robot forwards each cell once, the first time it learns it: news
/// crosses a chain of robots that are each in range of the next, and the
/// echo dies out because a cell already known is not news. Without it, only
/// the robot's own observations are sent, and a robot out of range when they
/// were made never hears of them. Nothing is ever repeated, so a lost
/// message stays lost (protocols that repair losses implement this same
/// trait).
#[derive(Clone, Debug)]
pub struct DeltaBroadcast {
    sent_up_to: Mark,
    relay: bool,
}

impl Default for DeltaBroadcast {
    fn default() -> Self {
        DeltaBroadcast {
            sent_up_to: Mark::default(),
            relay: true,
        }
    }
}

impl DeltaBroadcast {
    /// Own observations only, no forwarding.
    pub fn own_only() -> Self {
        DeltaBroadcast {
            sent_up_to: Mark::default(),
            relay: false,
        }
    }
}

impl Protocol for DeltaBroadcast {
    fn name(&self) -> &'static str {
        "delta"
    }
    fn has_news(&self, map: &LocalMap) -> bool {
        if self.relay {
            map.mark() != self.sent_up_to
        } else {
            map.has_own_changes_since(self.sent_up_to)
        }
    }
    fn outgoing(&mut self, map: &LocalMap) -> Payload {
        let d = map.delta_since(self.sent_up_to, !self.relay);
        self.sent_up_to = map.mark();
        Payload::Delta(d)
    }
    fn incoming(&mut self, _from: RobotId, payload: &Payload, map: &mut LocalMap) -> usize {
        match payload {
            Payload::Delta(d) => map.apply(d),
        }
    }
}
