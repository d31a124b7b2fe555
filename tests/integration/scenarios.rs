//! Every shipped scenario completes with nearest; its final map and outcome
//! are pinned by a snapshot (a snapshot change is a behaviour change).

use crate::common;

use essaim::{Scenario, Simulation, report};

#[test]
fn shipped_scenarios_complete_and_match_their_snapshots() {
    for name in common::SHIPPED {
        let s = Scenario::from_file(common::scenario_path(name)).unwrap();
        assert_eq!(s.strategy, "nearest");
        let run = Simulation::new(&s).unwrap().run();
        let o = &run.outcome;
        assert!(o.completed, "{name}: {:?}", o.reason);
        assert_eq!(o.explored_fraction, 1.0, "{name}");
        assert!(o.makespan_ticks.unwrap() <= o.finished_ticks, "{name}");
        assert_eq!(
            o.total_distance,
            o.per_robot.iter().map(|r| r.distance).sum::<u64>()
        );
        let body = format!(
            "{}\n{}",
            report::ascii_map(&run),
            serde_json::to_string_pretty(o).unwrap()
        );
        common::snapshots().bind(|| {
            insta::assert_snapshot!(name.trim_end_matches(".ron"), body);
        });
    }
}

#[test]
fn the_built_in_default_is_rooms() {
    // The binary embeds scenarios/rooms.ron; make sure it parses without
    // its directory around (inline map, no file references).
    let text = std::fs::read_to_string(common::scenario_path("rooms.ron")).unwrap();
    let s = Scenario::from_ron(&text, "built in", std::path::Path::new("/nonexistent")).unwrap();
    assert_eq!(s.starts.len(), 4);
}

#[test]
fn bump_sensor_explores_by_touch() {
    // The study's robots have no range sensor: they learn walls by bumping.
    let rows = ["#######", "#.....#", "#.#.#.#", "#.....#", "#######"];
    let text = format!(
        "Scenario(map: Inline({rows:?}), robots: At([(1, 1), (5, 3)]), sensor: (model: bump))"
    );
    let s = Scenario::from_ron(&text, "bump", ".".as_ref()).unwrap();
    let run = Simulation::new(&s).unwrap().run();
    assert!(run.outcome.completed, "{:?}", run.outcome.reason);
    // Every free cell is stood on or known free, every wall next to a free
    // cell has been bumped into: no frontier left in the union.
    assert_eq!(run.union_map().frontier_count(), 0);
    assert_eq!(run.outcome.explored_fraction, 1.0);
}

#[test]
fn every_redecision_policy_completes_every_shipped_scenario() {
    use essaim::pilot::Redecide;
    for name in common::SHIPPED {
        for policy in [
            Redecide::OnArrival,
            Redecide::TargetGone,
            Redecide::Every(3),
            Redecide::EveryStep,
        ] {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.redecide = policy;
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert!(o.completed, "{name} {policy:?}: {:?}", o.reason);
            assert_eq!(o.explored_fraction, 1.0, "{name} {policy:?}");
        }
    }
}

#[test]
fn crowded_one_cell_mazes_never_deadlock() {
    // Up to 8 robots queued in the maze's one-cell corridors, over seeds:
    // blocked robots must make way or plan around, never wait forever.
    let base = Scenario::from_file(common::scenario_path("maze.ron")).unwrap();
    for count in [2usize, 5, 8] {
        for seed in 1..=6 {
            let mut s = base.clone();
            s.seed = seed;
            s.set_robots(essaim::scenario::RobotsSpec::Around {
                count,
                start: (1, 1),
            })
            .unwrap();
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert!(o.completed, "{count} robots, seed {seed}: {:?}", o.reason);
            assert_eq!(o.explored_fraction, 1.0, "{count} robots, seed {seed}");
        }
    }
}

#[test]
fn redecide_and_costs_parse_from_ron() {
    let rows = ["#####", "#...#", "#####"];
    for (text, expect) in [
        ("on_arrival", essaim::pilot::Redecide::OnArrival),
        ("every(4)", essaim::pilot::Redecide::Every(4)),
        ("every_step", essaim::pilot::Redecide::EveryStep),
    ] {
        let src = format!(
            "Scenario(map: Inline({rows:?}), robots: At([(1, 1)]), redecide: {text}, costs: (step: 2, frontier_step: 1))"
        );
        let s = Scenario::from_ron(&src, "t", ".".as_ref()).unwrap();
        assert_eq!(s.redecide, expect);
        assert_eq!(s.costs.frontier_step, 1);
    }
}

#[test]
fn every_strategy_completes_every_shipped_scenario() {
    for name in common::SHIPPED {
        for strategy in crate::common::strategies() {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.set_strategy(strategy).unwrap();
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert!(o.completed, "{name} {strategy}: {:?}", o.reason);
            assert_eq!(o.explored_fraction, 1.0, "{name} {strategy}");
            assert_eq!(o.strategy, strategy);
        }
    }
}

#[test]
fn segments_as_targets_also_complete() {
    for name in common::SHIPPED {
        for strategy in ["nearest", "minpos", "greedy"] {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.set_strategy(strategy).unwrap();
            s.targets = essaim::strategy::Targets::Segments;
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert!(
                o.completed && o.explored_fraction == 1.0,
                "{name} {strategy} segments: {:?}",
                o.reason
            );
        }
    }
}

#[test]
fn auction_robots_talk_over_the_radio() {
    use essaim::trace::TraceEvent;
    let strategy_messages = |name: &str| {
        let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        s.set_strategy(name).unwrap();
        let mut t = Vec::new();
        let o = Simulation::new(&s)
            .unwrap()
            .with_trace(&mut t)
            .run()
            .outcome;
        assert!(o.completed, "{name}");
        t.iter()
            .map(|e| match e {
                TraceEvent::Send {
                    strategy_messages, ..
                } => *strategy_messages as u64,
                _ => 0,
            })
            .sum::<u64>()
    };
    // Announcements, bids and awards go out with the broadcasts; the other
    // strategies say nothing of their own.
    assert!(strategy_messages("auction") > 10);
    assert_eq!(strategy_messages("nearest"), 0);
    assert_eq!(strategy_messages("minpos"), 0);
}

#[test]
fn eight_connected_movement_completes_every_shipped_scenario() {
    for name in common::SHIPPED {
        for strategy in ["nearest", "minpos"] {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.set_strategy(strategy).unwrap();
            s.movement = essaim::geom::Movement::Eight;
            let mut t = Vec::new();
            let o = Simulation::new(&s)
                .unwrap()
                .with_trace(&mut t)
                .run()
                .outcome;
            assert!(
                o.completed && o.explored_fraction == 1.0,
                "{name} {strategy}: {:?}",
                o.reason
            );
            // Robots really step diagonally where the map allows.
            if *name == "open.ron" {
                let diagonal_turns = t.iter().any(|e| matches!(e, essaim::trace::TraceEvent::Ack { ack: essaim::body::Ack::Turned { heading }, .. } if heading.is_diagonal()));
                assert!(diagonal_turns, "{name}: no diagonal heading used");
            }
        }
    }
}

/// Goes to the reachable frontier farthest from the robot: sends robots
/// past each other on purpose.
struct Farthest;
impl essaim::strategy::Strategy for Farthest {
    fn name(&self) -> &str {
        "farthest"
    }
    fn decide(
        &mut self,
        ctx: &mut essaim::strategy::DecisionContext<'_>,
    ) -> Option<essaim::strategy::Decision> {
        let field = ctx.costs.field(ctx.map, ctx.position);
        ctx.frontiers
            .iter()
            .map(|&f| essaim::strategy::Decision {
                target: f,
                cost: field.cost(f),
            })
            .filter(|d| d.cost != essaim::cost::UNREACHABLE)
            .max_by_key(|d| (d.cost, std::cmp::Reverse((d.target.y, d.target.x))))
    }
}

/// Always heads for one cell, until it stands on it.
struct Corner(essaim::geom::Cell);
impl essaim::strategy::Strategy for Corner {
    fn name(&self) -> &str {
        "corner"
    }
    fn decide(
        &mut self,
        ctx: &mut essaim::strategy::DecisionContext<'_>,
    ) -> Option<essaim::strategy::Decision> {
        let field = ctx.costs.field(ctx.map, ctx.position);
        (ctx.position != self.0).then(|| essaim::strategy::Decision {
            target: self.0,
            cost: field.cost(self.0),
        })
    }
}

#[test]
fn head_on_in_a_one_cell_corridor_one_robot_makes_way() {
    // Two robots that must swap ends of a one-cell corridor with a single
    // side pocket: without a yield rule they would face each other forever.
    let rows = [
        "################",
        "#######.########",
        "#..............#",
        "################",
    ];
    let text = format!(
        "Scenario(map: Inline({rows:?}), robots: At([(3, 2), (12, 2)]), known: [(2, 0, 13, 3)], max_ticks: 2000)"
    );
    let s = Scenario::from_ron(&text, "head-on", ".".as_ref()).unwrap();
    let mut t = Vec::new();
    let run = Simulation::new(&s)
        .unwrap()
        .with_strategy("farthest", |_| Box::new(Farthest))
        .with_trace(&mut t)
        .run();
    let o = &run.outcome;
    assert!(o.completed, "{:?}", o.reason);
    assert_eq!(o.explored_fraction, 1.0);
    let yields: Vec<_> = t
        .iter()
        .filter_map(|e| match e {
            essaim::trace::TraceEvent::Note {
                robot,
                note: essaim::pilot::Note::Yield { to, .. },
                ..
            } => Some((*robot, *to)),
            _ => None,
        })
        .collect();
    assert!(!yields.is_empty(), "someone stepped aside");
    // The deterministic rule: the robot with the larger id gives way.
    assert!(yields.iter().all(|&(r, _)| r == 1), "{yields:?}");
    // Both ends were reached, by someone.
    let all: Vec<_> = run.paths.iter().flatten().collect();
    assert!(
        all.contains(&essaim::geom::Cell::new(1, 2))
            && all.contains(&essaim::geom::Cell::new(14, 2))
    );
}

#[test]
fn survivors_complete_the_exploration_after_a_crash() {
    for strategy in ["nearest", "minpos"] {
        let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        s.set_strategy(strategy).unwrap();
        s.faults = vec![essaim::scenario::Fault::Crash { robot: 1, at: 40 }];
        s.recheck().unwrap();
        let mut t = Vec::new();
        let run = Simulation::new(&s).unwrap().with_trace(&mut t).run();
        let o = &run.outcome;
        assert!(o.completed, "{strategy}: {:?}", o.reason);
        assert_eq!(o.explored_fraction, 1.0, "{strategy}");
        // Robot 1 did nothing after tick 40.
        let late = t.iter().any(|e| match e {
            essaim::trace::TraceEvent::Order { tick, robot: 1, .. }
            | essaim::trace::TraceEvent::Send { tick, robot: 1, .. } => *tick > 40,
            _ => false,
        });
        assert!(!late, "{strategy}: the crashed robot acted");
        assert!(o.per_robot[1].distance <= 40);
        assert_eq!(
            o.final_divergence, 0.0,
            "the survivors' maps are the union of what they know"
        );
    }
}

#[test]
fn lost_acknowledgements_never_block_a_pilot() {
    // The study's deadlock: a pilot waiting forever for an answer that was
    // lost. With a deadline per order it asks its body where it is instead.
    for strategy in ["nearest", "minpos"] {
        let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        s.set_strategy(strategy).unwrap();
        s.faults = vec![essaim::scenario::Fault::AckLoss(0.2)];
        s.recheck().unwrap();
        let mut t = Vec::new();
        let o = Simulation::new(&s)
            .unwrap()
            .with_trace(&mut t)
            .run()
            .outcome;
        assert!(o.completed, "{strategy}: {:?}", o.reason);
        assert_eq!(o.explored_fraction, 1.0);
        let lost = t
            .iter()
            .filter(|e| matches!(e, essaim::trace::TraceEvent::AckLost { .. }))
            .count();
        let requeries = t
            .iter()
            .filter(|e| {
                matches!(
                    e,
                    essaim::trace::TraceEvent::Note {
                        note: essaim::pilot::Note::Requery,
                        ..
                    }
                )
            })
            .count();
        assert!(lost > 50, "{strategy}: {lost} acks lost");
        assert!(
            requeries >= lost / 2,
            "{strategy}: {requeries} requeries for {lost} lost acks"
        );
    }
}

#[test]
fn a_robot_blocked_by_one_that_never_moves_plans_around_after_a_bounded_wait() {
    // A ring corridor; robot 1 crashes at tick 0 on robot 0's way east, so
    // it never answers a request to make way. Robot 0 must wait a bounded
    // time, then go round the other side.
    let rows = [
        "#########",
        "#.......#",
        "#.#####.#",
        "#.......#",
        "#########",
    ];
    let text = format!(
        "Scenario(map: Inline({rows:?}), robots: At([(1, 1), (2, 1)]), known: [(0, 0, 8, 4)], faults: [Crash(robot: 1, at: 0)], max_ticks: 2000)"
    );
    let s = Scenario::from_ron(&text, "ring", ".".as_ref()).unwrap();
    let mut t = Vec::new();
    // Robot 0 heads for the far corner (7, 1): the short way is through
    // robot 1.
    let run = Simulation::new(&s)
        .unwrap()
        .with_strategy("corner", |_| {
            Box::new(Corner(essaim::geom::Cell::new(7, 1)))
        })
        .with_trace(&mut t)
        .run();
    use essaim::body::{Ack, StopReason};
    use essaim::trace::TraceEvent;
    let first_block = t
        .iter()
        .find_map(|e| match e {
            TraceEvent::Ack {
                tick,
                robot: 0,
                ack:
                    Ack::Moved {
                        stop: StopReason::Robot,
                        ..
                    },
            } => Some(*tick),
            _ => None,
        })
        .expect("robot 0 runs into robot 1");
    let replan = t
        .iter()
        .find_map(|e| match e {
            TraceEvent::Note {
                tick,
                robot: 0,
                note: essaim::pilot::Note::Decision { cause, .. },
            } if cause == "blocked: plan around" => Some(*tick),
            _ => None,
        })
        .expect("robot 0 plans around");
    // blocked_retries (3) waits of at most 2 × blocked_wait (2) ticks each,
    // plus the moves that ran into the robot again.
    let cfg = s.traffic;
    let bound = (cfg.blocked_retries as u64 + 1) * (2 * cfg.blocked_wait + 2);
    println!("blocked at tick {first_block}, planned around at {replan} (bound {bound})");
    assert!(
        replan - first_block <= bound,
        "re-planned {} ticks after the first block (bound {bound})",
        replan - first_block
    );
    assert!(
        run.paths[0].contains(&essaim::geom::Cell::new(7, 1)),
        "it got there the long way"
    );
    assert!(run.paths[0].contains(&essaim::geom::Cell::new(4, 3)));
}

/// Moves and joins another robot stopped (of robot `only`, or anyone's).
fn robot_stops(t: &[essaim::trace::TraceEvent], only: Option<u32>) -> usize {
    use essaim::body::{Ack, StopReason};
    t.iter()
        .filter(|e| match e {
            essaim::trace::TraceEvent::Ack {
                robot,
                ack:
                    Ack::Moved {
                        stop: StopReason::Robot,
                        ..
                    }
                    | Ack::Joined {
                        stop: StopReason::Robot,
                        ..
                    },
                ..
            } => only.is_none_or(|r| r == *robot),
            _ => false,
        })
        .count()
}

#[test]
fn robots_that_overlap_pass_through_each_other_and_may_share_a_start() {
    // The head-on corridor above, with the study simulator's rule: robots
    // are drawn over each other, never stopped by one another.
    let rows = [
        "################",
        "#######.########",
        "#..............#",
        "################",
    ];
    let scenario = |robots: &str, traffic: &str| {
        let text = format!(
            "Scenario(map: Inline({rows:?}), robots: At([{robots}]), known: [(2, 0, 13, 3)], {traffic} max_ticks: 2000)"
        );
        Scenario::from_ron(&text, "head-on", ".".as_ref())
    };
    let run = |s: &Scenario| {
        let mut t = Vec::new();
        let run = Simulation::new(s)
            .unwrap()
            .with_strategy("farthest", |_| Box::new(Farthest))
            .with_trace(&mut t)
            .run();
        let robot_stops = robot_stops(&t, None);
        (run, robot_stops)
    };
    let blocking = scenario("(3, 2), (12, 2)", "").unwrap();
    let overlap = scenario("(3, 2), (12, 2)", "traffic: (robots_block: false),").unwrap();
    let (b, b_stops) = run(&blocking);
    let (o, o_stops) = run(&overlap);
    assert!(b_stops > 0, "with blocking the two robots meet head-on");
    assert_eq!(o_stops, 0, "without, no body is ever stopped by a robot");
    assert_eq!(o.outcome.per_robot.iter().map(|r| r.yields).sum::<u64>(), 0);
    assert!(o.outcome.completed, "{:?}", o.outcome.reason);
    println!(
        "blocking: {} ticks, {} cells; overlapping: {} ticks, {} cells",
        b.outcome.finished_ticks,
        b.outcome.total_distance,
        o.outcome.finished_ticks,
        o.outcome.total_distance
    );
    assert!(
        o.outcome.finished_ticks < b.outcome.finished_ticks,
        "no waiting: {} vs {} ticks",
        o.outcome.finished_ticks,
        b.outcome.finished_ticks
    );

    // Two robots on one cell: an error that says how to allow it, then a
    // valid scenario once robots overlap.
    let e = scenario("(3, 2), (3, 2)", "").unwrap_err().to_string();
    assert!(e.contains("robot 1 at (3, 2)"), "{e}");
    assert!(e.contains("robots_block: false"), "{e}");
    let shared = scenario("(3, 2), (3, 2)", "traffic: (robots_block: false),").unwrap();
    let (s, _) = run(&shared);
    assert!(s.outcome.completed, "{:?}", s.outcome.reason);
}

/// Never has a target.
struct Idle;
impl essaim::strategy::Strategy for Idle {
    fn name(&self) -> &str {
        "idle"
    }
    fn decide(
        &mut self,
        _: &mut essaim::strategy::DecisionContext<'_>,
    ) -> Option<essaim::strategy::Decision> {
        None
    }
}

#[test]
fn robots_as_obstacles_plans_around_where_a_robot_said_it_stands() {
    // Robot 0 stands still in the middle of robot 1's straight way east;
    // with the sequential schedule robot 1 has heard where robot 0 is when
    // it plans.
    let rows = ["#######", "#.....#", "#.....#", "#######"];
    let run = |planner: &str| {
        let text = format!(
            "Scenario(map: Inline({rows:?}), robots: At([(3, 1), (1, 1)]), known: [(0, 0, 6, 3)], schedule: sequential, comm: (latency: 0), {planner} max_ticks: 200)"
        );
        let s = Scenario::from_ron(&text, "around.ron", ".".as_ref()).unwrap();
        let mut t = Vec::new();
        let run = Simulation::new(&s)
            .unwrap()
            .with_strategy("corner", |r| {
                if r == 0 {
                    Box::new(Idle) as Box<dyn essaim::strategy::Strategy>
                } else {
                    Box::new(Corner(essaim::geom::Cell::new(5, 1)))
                }
            })
            .with_trace(&mut t)
            .run();
        let robot_stops = robot_stops(&t, Some(1));
        (run, robot_stops)
    };
    let (around, stops) = run("planner: (robots_as_obstacles: true),");
    assert_eq!(stops, 0, "it never ran into robot 0");
    assert!(around.paths[1].contains(&essaim::geom::Cell::new(5, 1)));
    assert!(!around.paths[1].contains(&essaim::geom::Cell::new(3, 1)));
    assert!(
        around.paths[1].iter().any(|c| c.y == 2),
        "it went by the row below"
    );
    let (through, stops) = run("");
    assert!(
        stops > 0,
        "by default it plans through robot 0 and bumps into it"
    );
    assert!(through.paths[1].contains(&essaim::geom::Cell::new(5, 1)));
}

#[test]
fn every_strategy_completes_the_shipped_scenarios_planning_optimistically() {
    // Paths across unknown cells meet walls the robots had not seen: the
    // body stops before them and the pilot plans again, until done.
    for name in common::SHIPPED {
        for strategy in crate::common::strategies() {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.set_strategy(strategy).unwrap();
            s.planner.unknown_cost = Some(1);
            s.recheck().unwrap();
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert!(o.completed, "{name} {strategy}: {:?}", o.reason);
        }
    }
}

#[test]
fn unknown_cells_as_targets_are_the_cells_to_see_not_the_cells_to_see_from() {
    // A strip one cell high seen one cell around: the robot at (0, 0)
    // knows (1, 0), a frontier cell, and not (2, 0) behind it.
    let text = |targets: &str| {
        // One cell per order, so that no target is skipped by a body
        // already entering its next cell.
        format!(
            "Scenario(map: Inline([\"........\"]), robots: At([(0, 0)]), \
             sensor: (model: line_of_sight, radius: 1.0), targets: {targets}, \
             planner: (unknown_cost: Some(1), max_move: Some(1)), max_ticks: 500)"
        )
    };
    let first_targets = |targets: &str| {
        let s = Scenario::from_ron(&text(targets), "corridor", ".".as_ref()).unwrap();
        let mut t = Vec::new();
        let run = Simulation::new(&s).unwrap().with_trace(&mut t).run();
        assert!(run.outcome.completed, "{targets}: {:?}", run.outcome.reason);
        t.iter()
            .filter_map(|e| match e {
                essaim::trace::TraceEvent::Note {
                    note:
                        essaim::pilot::Note::Decision {
                            target: Some(c), ..
                        },
                    ..
                } => Some((c.x, c.y)),
                _ => None,
            })
            .take(3)
            .collect::<Vec<_>>()
    };
    assert_eq!(first_targets("cells"), vec![(1, 0), (2, 0), (3, 0)]);
    assert_eq!(first_targets("unknown"), vec![(2, 0), (3, 0), (4, 0)]);

    // Without optimistic planning no path ends in an unknown cell: refused,
    // with what to add.
    let e = Scenario::from_ron(
        &text("unknown").replace("unknown_cost: Some(1), ", ""),
        "corridor",
        ".".as_ref(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown_cost: Some(1)"), "{e}");
}

#[test]
fn every_strategy_completes_the_shipped_scenarios_aiming_at_unknown_cells() {
    for name in common::SHIPPED {
        for strategy in crate::common::strategies() {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.set_strategy(strategy).unwrap();
            s.planner.unknown_cost = Some(1);
            s.targets = essaim::strategy::Targets::Unknown;
            s.recheck().unwrap();
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert!(
                o.completed && o.explored_fraction == 1.0,
                "{name} {strategy}: {:?}",
                o.reason
            );
        }
    }
}

#[test]
fn one_cell_move_orders_let_the_pilot_look_after_every_cell() {
    let moves = |max_move: &str| {
        let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
        if !max_move.is_empty() {
            s.planner.max_move = Some(max_move.parse().unwrap());
            s.recheck().unwrap();
        }
        let mut t = Vec::new();
        let run = Simulation::new(&s).unwrap().with_trace(&mut t).run();
        assert!(run.outcome.completed, "{:?}", run.outcome.reason);
        let mut longest = 0;
        let mut cut_short = 0;
        for e in &t {
            match e {
                essaim::trace::TraceEvent::Order {
                    order: essaim::body::Order::Move { cells },
                    ..
                } => longest = longest.max(*cells),
                essaim::trace::TraceEvent::Ack {
                    ack:
                        essaim::body::Ack::Moved {
                            asked,
                            done,
                            stop: essaim::body::StopReason::Interrupted,
                        },
                    ..
                } if done < asked => cut_short += 1,
                _ => {}
            }
        }
        (longest, cut_short, run.outcome.total_distance)
    };
    let (longest, cut_short, whole) = moves("");
    assert!(longest > 1, "by default an order covers a whole leg");
    assert!(
        cut_short > 0,
        "and a target that vanishes on the way cuts it short, a cell after the news"
    );
    let (longest, cut_short, single) = moves("1");
    assert_eq!(longest, 1);
    assert_eq!(cut_short, 0, "a one-cell order is over when the news comes");
    println!("rooms: {whole} cells walked with whole legs, {single} cell by cell");
    let e = Scenario::from_ron(
        "Scenario(map: Inline([\"...\"]), robots: At([(0, 0)]), planner: (max_move: Some(0)))",
        "x",
        ".".as_ref(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("max_move: Some(0)"), "{e}");
}
