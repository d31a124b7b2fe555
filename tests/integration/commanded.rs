//! Robots driven from outside (`Simulation::with_commands`): each carries
//! out the move it is given (turning first when it faces elsewhere, held
//! by walls and robots), keeps its own map from what it senses and hears,
//! and the same moves give the same run.

use essaim::geom::{Cell, Heading};
use essaim::pilot::{Commands, Move};
use essaim::{Scenario, Simulation};

fn corridor() -> Scenario {
    Scenario::from_file(crate::common::scenario_path("corridor.ron")).unwrap()
}

/// Gives `moves` one after the other to robot `r`, stepping until each is
/// over; the tick it ends at.
fn drive(sim: &mut Simulation<'_>, c: &Commands, r: usize, moves: &[Move]) -> u64 {
    for &m in moves {
        c.give(r, m);
        let mut guard = 0;
        while !c.all_over() {
            sim.step();
            guard += 1;
            assert!(guard < 100, "a move never ended");
        }
    }
    sim.tick().unwrap()
}

#[test]
fn moves_are_carried_out_and_what_one_robot_sees_the_others_hear() {
    let s = corridor();
    let c = Commands::new(s.starts.len());
    let mut sim = Simulation::new(&s).unwrap().with_commands(&c);
    sim.step();
    // The rightmost robot goes east five cells; the leftmost is held by
    // its neighbour and turns west, then goes west.
    drive(&mut sim, &c, 3, &[Move::Go(Heading::E); 5]);
    assert_eq!(sim.pose(3).unwrap().cell, Cell::new(16, 1));
    drive(&mut sim, &c, 0, &[Move::Go(Heading::E)]);
    assert_eq!(
        (sim.pose(0).unwrap().cell, c.moved(0)),
        (Cell::new(8, 1), 0)
    );
    drive(&mut sim, &c, 0, &[Move::Go(Heading::W), Move::Stay]);
    let p = sim.pose(0).unwrap();
    assert_eq!((p.cell, p.heading), (Cell::new(7, 1), Heading::W));
    // Robot 0 never went east of x = 8, yet it knows the corridor robot 3
    // saw there: over the radio.
    let far = Cell::new(17, 1);
    let map = sim.robot_map(0).unwrap();
    assert!(map.get(far).is_known(), "heard of");
    assert!(sim.known_cells() > 0);
}

#[test]
fn the_same_moves_give_the_same_run() {
    let run = || {
        let s = corridor();
        let c = Commands::new(s.starts.len());
        let mut trace = Vec::new();
        let mut sim = Simulation::new(&s)
            .unwrap()
            .with_commands(&c)
            .with_trace(&mut trace);
        sim.step();
        for k in 0..6 {
            c.give(
                k % 4,
                if k % 2 == 0 {
                    Move::Go(Heading::E)
                } else {
                    Move::Go(Heading::W)
                },
            );
            for _ in 0..4 {
                sim.step();
            }
        }
        let at: Vec<_> = (0..4).map(|r| sim.pose(r).unwrap()).collect();
        drop(sim);
        (at, trace)
    };
    let (a, ta) = run();
    let (b, tb) = run();
    assert_eq!(a, b);
    assert_eq!(ta, tb);
}
