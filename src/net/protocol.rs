//! Dissemination protocols: what map knowledge a pilot puts in its
//! broadcasts, and how it applies what it receives.
//!
//! A protocol lives inside one pilot and sees only that pilot's map and the
//! messages it received.

use super::{Message, Payload, RobotId};
use crate::geom::Cell;
use crate::map::{CellState, LocalMap, Mark};

/// A dissemination protocol. Implement it to change what robots say about
/// their maps; the pilot calls it, the engine never does.
pub trait Protocol: Send {
    fn name(&self) -> &'static str;
    /// Does the robot have map news worth a broadcast?
    fn has_news(&self, map: &LocalMap) -> bool;
    /// The map part of the next broadcast (called once per broadcast).
    fn outgoing(&mut self, map: &LocalMap) -> Payload;
    /// Applies a received message's payload; returns the number of cells
    /// learnt. The whole message is given so that a protocol can react to
    /// the sender's state (its position, its intention).
    fn incoming(&mut self, msg: &Message, map: &mut LocalMap) -> usize;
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
///
/// Intention repair (with `relay`): a sender announces its target. When a
/// receiver already knows that the target is no frontier (its neighbours are
/// known), in two messages running, the sender is chasing stale news, so the receiver's next
/// broadcast adds the known cells around that target, once per (sender,
/// target). This stops a robot from driving to a corner that its neighbours
/// explored before it came into their range.
#[derive(Clone, Debug)]
pub struct DeltaBroadcast {
    sent_up_to: Mark,
    relay: bool,
    /// Targets of peers to correct in the next broadcast.
    corrections: Vec<Cell>,
    /// The last target corrected for each peer, sorted by id.
    corrected: Vec<(RobotId, Cell)>,
    /// The last stale target heard from each peer, sorted by id.
    suspects: Vec<(RobotId, Cell)>,
}

/// Cells around a stale target sent back to its robot (Chebyshev radius).
const REPAIR_RADIUS: i64 = 2;

impl Default for DeltaBroadcast {
    fn default() -> Self {
        DeltaBroadcast {
            sent_up_to: Mark::default(),
            relay: true,
            corrections: Vec::new(),
            corrected: Vec::new(),
            suspects: Vec::new(),
        }
    }
}

impl DeltaBroadcast {
    /// Own observations only: no forwarding, no intention repair.
    pub fn own_only() -> Self {
        DeltaBroadcast {
            relay: false,
            ..DeltaBroadcast::default()
        }
    }

    fn note_intention(&mut self, from: RobotId, target: Cell, map: &LocalMap) {
        if !self.relay || !map.dims().contains(target) {
            return;
        }
        let stale = match map.get(target) {
            CellState::Unknown => false,
            CellState::Free => !map.is_frontier(target),
            CellState::Obstacle | CellState::Conflict => true,
        };
        if !stale {
            return;
        }
        // The first message with a stale target is usually crossing our own
        // broadcast of the same cells: answer only if the next message from
        // that sender still aims there.
        let seen_before = match self.suspects.binary_search_by_key(&from, |e| e.0) {
            Ok(k) => std::mem::replace(&mut self.suspects[k].1, target) == target,
            Err(k) => {
                self.suspects.insert(k, (from, target));
                false
            }
        };
        if !seen_before {
            return;
        }
        match self.corrected.binary_search_by_key(&from, |e| e.0) {
            Ok(k) if self.corrected[k].1 == target => return,
            Ok(k) => self.corrected[k].1 = target,
            Err(k) => self.corrected.insert(k, (from, target)),
        }
        if !self.corrections.contains(&target) {
            self.corrections.push(target);
        }
    }
}

impl Protocol for DeltaBroadcast {
    fn name(&self) -> &'static str {
        "delta"
    }

    fn has_news(&self, map: &LocalMap) -> bool {
        if self.relay {
            map.mark() != self.sent_up_to || !self.corrections.is_empty()
        } else {
            map.has_own_changes_since(self.sent_up_to)
        }
    }

    fn outgoing(&mut self, map: &LocalMap) -> Payload {
        let mut d = map.delta_since(self.sent_up_to, !self.relay);
        self.sent_up_to = map.mark();
        let dims = map.dims();
        for t in self.corrections.drain(..) {
            for dy in -REPAIR_RADIUS..=REPAIR_RADIUS {
                for dx in -REPAIR_RADIUS..=REPAIR_RADIUS {
                    let (x, y) = (t.x as i64 + dx, t.y as i64 + dy);
                    if x < 0 || y < 0 || x >= dims.width as i64 || y >= dims.height as i64 {
                        continue;
                    }
                    let c = Cell::new(x as u32, y as u32);
                    let st = map.get(c);
                    if st.is_known() {
                        d.cells.push((dims.index(c) as u32, st));
                    }
                }
            }
        }
        Payload::Delta(d)
    }

    fn incoming(&mut self, msg: &Message, map: &mut LocalMap) -> usize {
        let learnt = match &msg.payload {
            Payload::Delta(d) => map.apply(d),
        };
        if let Some(t) = msg.intention {
            self.note_intention(msg.from, t, map);
        }
        learnt
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Delta;

    fn msg(from: RobotId, intention: Option<Cell>, d: Delta) -> Message {
        Message {
            from,
            seq: 0,
            position: Cell::new(0, 0),
            intention,
            blocked_by: None,
            payload: Payload::Delta(d),
            strategy: Vec::new(),
        }
    }

    #[test]
    fn a_stale_intention_is_answered_once_with_the_cells_around_it() {
        let dims = crate::geom::Dims::new(6, 1);
        let mut mine = LocalMap::new(dims);
        for x in 0..6 {
            mine.observe(Cell::new(x, 0), CellState::Free);
        }
        let mut p = DeltaBroadcast::default();
        let _ = p.outgoing(&mine);
        assert!(!p.has_news(&mine));
        // Robot 3 heads for (4, 0), which this robot knows is no frontier:
        // once may be a crossing message, twice is stale news.
        p.incoming(&msg(3, Some(Cell::new(4, 0)), Delta::default()), &mut mine);
        assert!(!p.has_news(&mine));
        p.incoming(&msg(3, Some(Cell::new(4, 0)), Delta::default()), &mut mine);
        assert!(p.has_news(&mine));
        let Payload::Delta(d) = p.outgoing(&mine);
        let cells: Vec<u32> = d.cells.iter().map(|c| c.0).collect();
        assert_eq!(cells, vec![2, 3, 4, 5]);
        // The same stale target again: no second answer.
        p.incoming(&msg(3, Some(Cell::new(4, 0)), Delta::default()), &mut mine);
        assert!(!p.has_news(&mine));
    }
}
