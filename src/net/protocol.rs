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

/// Each broadcast carries the cells the robot itself observed since its
/// previous broadcast; receivers join them into their maps. Nothing is
/// repeated, so a lost message loses its cells for the receiver (the study's
/// simplest scheme; the lossy radio adds protocols that repair that).
#[derive(Clone, Debug, Default)]
pub struct DeltaBroadcast {
    sent_up_to: Mark,
}

impl Protocol for DeltaBroadcast {
    fn name(&self) -> &'static str {
        "delta"
    }
    fn has_news(&self, map: &LocalMap) -> bool {
        map.has_own_changes_since(self.sent_up_to)
    }
    fn outgoing(&mut self, map: &LocalMap) -> Payload {
        let d = map.delta_since(self.sent_up_to, true);
        self.sent_up_to = map.mark();
        Payload::Delta(d)
    }
    fn incoming(&mut self, _from: RobotId, payload: &Payload, map: &mut LocalMap) -> usize {
        match payload {
            Payload::Delta(d) => map.apply(d),
        }
    }
}
