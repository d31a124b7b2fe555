//! Unit tests of the explorer, fed inputs by hand as the engine would: no
//! world and no engine, which is the point.

use super::*;
use crate::body::{Ack, Observation, StopReason};
use crate::geom::{Dims, Heading};
use crate::map::CellState;
use crate::net::Message;
use crate::net::{DeltaBroadcast, Payload};
use crate::strategy::Nearest;
use rand::SeedableRng;

fn explorer(id: RobotId, dims: Dims) -> Explorer {
    Explorer::new(
        id,
        LocalMap::new(dims),
        Box::new(Nearest),
        Box::new(DeltaBroadcast::default()),
        CostModel::default(),
        ChaCha8Rng::seed_from_u64(1),
        PilotConfig::default(),
    )
}

fn free(cells: &[(u32, u32)]) -> Vec<(Cell, CellState)> {
    cells
        .iter()
        .map(|&(x, y)| (Cell::new(x, y), CellState::Free))
        .collect()
}

/// Starts a pilot at (0, 0) facing east on a 6x1 strip, having seen the
/// first three cells.
fn started(out: &mut Outbox) -> Explorer {
    let mut p = explorer(0, Dims::new(6, 1));
    p.handle(0, Input::Start, out);
    assert_eq!(out.orders, vec![Order::Init]);
    out.clear();
    let pose = Pose {
        cell: Cell::new(0, 0),
        heading: Heading::E,
    };
    let obs = Observation {
        pose,
        cells: free(&[(0, 0), (1, 0), (2, 0)]),
    };
    p.handle(0, Input::Observation(&obs), out);
    p.handle(0, Input::Ack(&Ack::Init { pose }), out);
    p
}

#[test]
fn from_its_first_reading_it_heads_for_the_nearest_frontier() {
    let mut out = Outbox::default();
    let p = started(&mut out);
    assert_eq!(p.target(), Some(Cell::new(2, 0)));
    assert_eq!(out.orders, vec![Order::Move { cells: 2 }]);
    assert!(matches!(
        out.notes[0],
        Note::Decision {
            target: Some(_),
            cost: Some(2),
            ..
        }
    ));
    assert_eq!(out.broadcasts.len(), 1, "first news goes out at once");
    let Payload::Delta(d) = &out.broadcasts[0].payload else {
        panic!("delta payload")
    };
    assert_eq!(d.len(), 3);
}

#[test]
fn blocked_by_a_robot_it_says_so_and_waits() {
    let mut out = Outbox::default();
    let mut p = started(&mut out);
    out.clear();
    let ack = Ack::Moved {
        asked: 2,
        done: 0,
        stop: StopReason::Robot,
    };
    p.handle(1, Input::Ack(&ack), &mut out);
    assert!(out.orders.is_empty(), "no order while waiting");
    assert_eq!(out.broadcasts.len(), 1);
    assert_eq!(out.broadcasts[0].blocked_by, Some(Cell::new(1, 0)));
    assert_eq!(out.timers.len(), 1);
    let (delay, tok) = out.timers[0];
    assert!((2..=4).contains(&delay), "{delay}");
    out.clear();
    p.handle(1 + delay, Input::Timer(tok), &mut out);
    assert_eq!(out.orders, vec![Order::Move { cells: 2 }], "tries again");
}

#[test]
fn asked_to_make_way_it_steps_aside_and_keeps_its_target() {
    // Robot 1 stands at (1, 1) of a plus-shaped area; robot 0 at (1, 2)
    // is blocked by it on its way north.
    let dims = Dims::new(3, 3);
    let mut p = explorer(1, dims);
    let mut out = Outbox::default();
    p.handle(0, Input::Start, &mut out);
    let pose = Pose {
        cell: Cell::new(1, 1),
        heading: Heading::N,
    };
    let obs = Observation {
        pose,
        cells: free(&[(1, 0), (0, 1), (1, 1), (2, 1), (1, 2)])
            .into_iter()
            .chain([
                (Cell::new(0, 0), CellState::Obstacle),
                (Cell::new(2, 0), CellState::Obstacle),
            ])
            .collect(),
    };
    p.handle(0, Input::Observation(&obs), &mut out);
    p.handle(0, Input::Ack(&Ack::Init { pose }), &mut out);
    // Nearest frontier in reading order: (0, 1), to the west.
    assert_eq!(p.target(), Some(Cell::new(0, 1)));
    assert_eq!(
        out.orders.last(),
        Some(&Order::Turn {
            heading: Heading::W
        })
    );
    p.handle(
        1,
        Input::Ack(&Ack::Turned {
            heading: Heading::W,
        }),
        &mut out,
    );
    assert_eq!(out.orders.last(), Some(&Order::Move { cells: 1 }));
    // Something is in its own way too: it waits, blocked.
    p.handle(
        2,
        Input::Ack(&Ack::Moved {
            asked: 1,
            done: 0,
            stop: StopReason::Robot,
        }),
        &mut out,
    );
    let target = p.target();
    out.clear();
    let asked = Message {
        from: 0,
        seq: 4,
        position: Cell::new(1, 2),
        intention: Some(Cell::new(1, 0)),
        blocked_by: Some(Cell::new(1, 1)),
        payload: Payload::Delta(Default::default()),
        strategy: Vec::new(),
    };
    p.handle(2, Input::Message(&asked), &mut out);
    let yielded = out.notes.iter().find_map(|n| match n {
        Note::Yield { for_robot, to } => Some((*for_robot, *to)),
        _ => None,
    });
    let (who, to) = yielded.expect("it makes way");
    assert_eq!(who, 0);
    // (1, 0) is on the requester's way north; (0, 1) and (2, 1) are off
    // it and as far from the requester: the heading order picks east.
    assert_eq!(to, Cell::new(2, 1));
    assert_eq!(
        out.orders,
        vec![Order::Turn {
            heading: Heading::E
        }]
    );
    assert_eq!(p.target(), target, "yielding keeps the target");
}
