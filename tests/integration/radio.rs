//! The lossy radio: each channel part on its own (line of sight, loss
//! models, jitter, bandwidth, blackouts), then whole runs under loss.

use crate::common;

use essaim::geom::{Cell, Dims};
use essaim::world::Grid;
use essaim::world::channel::{
    Blackout, Channel, LineOfSight, Loss, Overflow, Radio, Reception, Transmission,
};
use essaim::{Scenario, Simulation};

fn open_grid(w: u32, h: u32) -> Grid {
    Grid::from_cells(Dims::new(w, h), &vec![false; (w * h) as usize])
}

fn tx(tick: u64, at: Cell, bytes: usize) -> Transmission {
    Transmission {
        tick,
        from: 0,
        at,
        bytes,
    }
}

/// Sends `n` messages from robot 0 at (0, 0) to robot 1 at `to`; returns
/// how many arrived.
fn delivered(radio: &mut Radio, grid: &Grid, to: Cell, n: u64) -> (u64, Vec<Reception>) {
    let mut rng = essaim::engine::channel_stream(7);
    let mut all = Vec::new();
    for t in 0..n {
        let mut out = Vec::new();
        radio.transmit(
            &tx(t, Cell::new(0, 0), 20),
            &[(1, to)],
            grid,
            &mut rng,
            &mut out,
        );
        all.extend(out);
    }
    (all.len() as u64, all)
}

#[test]
fn constant_loss_loses_its_share() {
    let g = open_grid(20, 1);
    let mut r = Radio::new(10.0, 1);
    r.loss = Loss::Constant(0.3);
    let (got, _) = delivered(&mut r, &g, Cell::new(5, 0), 10_000);
    let lost = 1.0 - got as f64 / 10_000.0;
    assert!((lost - 0.3).abs() < 0.02, "lost {lost}");
}

#[test]
fn ramp_is_certain_up_to_r0_and_fades_to_the_range() {
    let g = open_grid(20, 1);
    let mut r = Radio::new(10.0, 1);
    r.loss = Loss::Ramp(4.0);
    assert_eq!(delivered(&mut r, &g, Cell::new(4, 0), 500).0, 500);
    let mid = delivered(&mut r, &g, Cell::new(7, 0), 4000).0 as f64 / 4000.0;
    assert!((mid - 0.5).abs() < 0.04, "at 7 of (4..10): {mid}");
    assert_eq!(
        delivered(&mut r, &g, Cell::new(11, 0), 100).0,
        0,
        "out of range"
    );
}

#[test]
fn gilbert_elliott_loss_comes_in_bursts() {
    let g = open_grid(20, 1);
    let mut r = Radio::new(10.0, 1);
    r.loss = Loss::GilbertElliott {
        good_to_bad: 0.05,
        bad_to_good: 0.2,
        loss_good: 0.0,
        loss_bad: 0.9,
    };
    let mut rng = essaim::engine::channel_stream(3);
    let n = 20_000;
    let mut lost = Vec::new();
    for t in 0..n {
        let mut out = Vec::new();
        r.transmit(
            &tx(t, Cell::new(0, 0), 20),
            &[(1, Cell::new(3, 0))],
            &g,
            &mut rng,
            &mut out,
        );
        lost.push(out.is_empty());
    }
    // Stationary: bad 0.05 / (0.05 + 0.2) = 0.2 of the time, losing 0.9.
    let rate = lost.iter().filter(|&&l| l).count() as f64 / n as f64;
    assert!((rate - 0.18).abs() < 0.03, "loss rate {rate}");
    // Bursty: a loss follows a loss far more often than the mean rate.
    let after: Vec<bool> = lost.windows(2).filter(|w| w[0]).map(|w| w[1]).collect();
    let p = after.iter().filter(|&&l| l).count() as f64 / after.len() as f64;
    assert!(p > 0.6, "P(loss | loss) = {p}");
}

#[test]
fn walls_block_or_attenuate() {
    let mut cells = vec![false; 7];
    cells[3] = true;
    let g = Grid::from_cells(Dims::new(7, 1), &cells);
    let mut r = Radio::new(10.0, 1);
    assert_eq!(
        delivered(&mut r, &g, Cell::new(6, 0), 100).0,
        100,
        "walls ignored by default"
    );
    r.line_of_sight = LineOfSight::Block;
    assert_eq!(delivered(&mut r, &g, Cell::new(6, 0), 100).0, 0);
    assert_eq!(delivered(&mut r, &g, Cell::new(2, 0), 100).0, 100);
    r.line_of_sight = LineOfSight::Attenuate(0.5);
    let half = delivered(&mut r, &g, Cell::new(6, 0), 4000).0 as f64 / 4000.0;
    assert!((half - 0.5).abs() < 0.04, "one wall at 0.5: {half}");
}

#[test]
fn jitter_spreads_the_latency() {
    let g = open_grid(20, 1);
    let mut r = Radio::new(10.0, 2);
    r.jitter = 3;
    let (_, rx) = delivered(&mut r, &g, Cell::new(1, 0), 400);
    let delays: std::collections::BTreeSet<u64> = rx.iter().map(|x| x.delay).collect();
    assert_eq!(delays.into_iter().collect::<Vec<_>>(), vec![2, 3, 4, 5]);
}

#[test]
fn bandwidth_queues_or_drops() {
    let g = open_grid(20, 1);
    let mut rng = essaim::engine::channel_stream(1);
    let mut r = Radio::new(10.0, 1);
    r.bandwidth = Some(30);
    // Three 20-byte messages in one tick: 60 bytes at 30 a tick.
    let mut delays = Vec::new();
    for _ in 0..3 {
        let mut out = Vec::new();
        r.transmit(
            &tx(5, Cell::new(0, 0), 20),
            &[(1, Cell::new(1, 0))],
            &g,
            &mut rng,
            &mut out,
        );
        delays.push(out[0].delay);
    }
    assert_eq!(
        delays,
        vec![1, 2, 2],
        "the second message finishes in the next tick"
    );
    r.overflow = Overflow::Drop;
    let mut out = Vec::new();
    let lost = r.transmit(
        &tx(9, Cell::new(0, 0), 40),
        &[(1, Cell::new(1, 0))],
        &g,
        &mut rng,
        &mut out,
    );
    assert_eq!(
        (out.len(), lost),
        (0, 1),
        "a message over the cap is dropped"
    );
}

#[test]
fn blackouts_silence_a_robot_or_an_area() {
    let g = open_grid(20, 3);
    let mut r = Radio::new(10.0, 1);
    r.blackouts = vec![
        Blackout::Robot {
            robot: 1,
            from: 10,
            to: 19,
        },
        Blackout::Area {
            rect: (5, 2, 9, 2),
            from: 0,
            to: 100,
        },
    ];
    let mut rng = essaim::engine::channel_stream(1);
    let mut heard = Vec::new();
    for t in 0..30 {
        let mut out = Vec::new();
        r.transmit(
            &tx(t, Cell::new(0, 0), 10),
            &[(1, Cell::new(2, 0)), (2, Cell::new(6, 2))],
            &g,
            &mut rng,
            &mut out,
        );
        heard.push(out.iter().map(|x| x.to).collect::<Vec<_>>());
    }
    // Robot 1 hears ticks sent 0..=8 and 19.. (delivered one tick later);
    // robot 2, in the dark area, never.
    for (t, h) in heard.iter().enumerate() {
        assert_eq!(h.contains(&1), !(9..=18).contains(&t), "tick {t}");
        assert!(!h.contains(&2));
    }
}

#[test]
fn runs_complete_and_stay_deterministic_under_loss() {
    for name in common::SHIPPED {
        for loss in [0.3, 0.7] {
            let mut s = Scenario::from_file(common::scenario_path(name)).unwrap();
            s.comm.loss = Loss::Constant(loss);
            s.recheck().unwrap();
            let a = Simulation::new(&s).unwrap().run().outcome;
            let b = Simulation::new(&s).unwrap().run().outcome;
            assert!(
                a.completed && a.explored_fraction == 1.0,
                "{name} at {loss}: {:?}",
                a.reason
            );
            assert_eq!(a.trace_hash, b.trace_hash);
            let n = (a.messages_delivered + a.messages_dropped) as f64;
            if n > 200.0 {
                let rate = a.messages_dropped as f64 / n;
                assert!(
                    (rate - loss).abs() < 0.06,
                    "{name}: dropped {rate} at {loss}"
                );
            }
            s.seed += 1;
            let c = Simulation::new(&s).unwrap().run().outcome;
            assert_ne!(
                a.trace_hash, c.trace_hash,
                "{name}: the loss draws follow the seed"
            );
        }
    }
}

/// Cells where a robot's map differs from the union of all maps.
fn residual(run: &essaim::Finished) -> Vec<usize> {
    let union = run.union_map();
    let dims = union.dims();
    run.maps
        .iter()
        .map(|m| {
            (0..dims.len())
                .filter(|&i| m.get_index(i) != union.get_index(i))
                .count()
        })
        .collect()
}

fn partitioned(protocol: essaim::net::ProtocolSpec, loss: f64) -> Scenario {
    let mut s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    s.comm.protocol = protocol;
    s.comm.loss = Loss::Constant(loss);
    // Radio silence everywhere for the first 120 ticks: a partition that
    // heals while the robots are still exploring.
    s.comm.blackouts = vec![Blackout::Area {
        rect: (0, 0, 32, 24),
        from: 0,
        to: 120,
    }];
    s.comm.settle_ticks = 400;
    s.recheck().unwrap();
    s
}

#[test]
fn exploration_after_a_partition_converges_with_full_anti_entropy_nack_and_ack() {
    use essaim::net::ProtocolSpec;
    for protocol in [
        ProtocolSpec::Full { period: 10 },
        ProtocolSpec::AntiEntropy { period: 10 },
        ProtocolSpec::by_name("nack").unwrap(),
        ProtocolSpec::by_name("ack").unwrap(),
    ] {
        for loss in [0.0, 0.3, 0.7] {
            let s = partitioned(protocol, loss);
            let run = Simulation::new(&s).unwrap().run();
            assert!(
                run.outcome.completed,
                "{protocol:?} {loss}: {:?}",
                run.outcome.reason
            );
            assert_eq!(
                residual(&run),
                vec![0; 4],
                "{protocol:?} at loss {loss}: every map is the union"
            );
            assert_eq!(run.outcome.final_divergence, 0.0);
            assert!(
                run.outcome.messages_dropped > 0,
                "the partition dropped messages"
            );
        }
    }
}

#[test]
fn exploration_after_a_partition_completes_with_delta_buffer_and_radius() {
    // Exploring robots each end up seeing the whole area, so their maps
    // agree whatever the protocol; the protocol-level test below is the one
    // that tells the protocols apart.
    use essaim::net::ProtocolSpec;
    for protocol in [
        ProtocolSpec::Delta,
        ProtocolSpec::Buffer { k: 5 },
        ProtocolSpec::Radius { radius: 4 },
    ] {
        for loss in [0.0, 0.3, 0.7] {
            let s = partitioned(protocol, loss);
            let run = Simulation::new(&s).unwrap().run();
            assert!(
                run.outcome.completed && run.outcome.explored_fraction == 1.0,
                "{protocol:?} {loss}"
            );
            println!(
                "{protocol:?} loss {loss}: differing cells per robot {:?}, final_divergence {:.5}",
                residual(&run),
                run.outcome.final_divergence
            );
            let d = run.outcome.final_divergence;
            assert!((0.0..=1.0).contains(&d));
        }
    }
}

#[test]
fn the_action_buffer_skips_stamps_it_applied() {
    use essaim::map::{CellState, Delta, LocalMap};
    use essaim::net::{ActionBuffer, Message, Payload, Protocol};
    let dims = Dims::new(4, 1);
    let mut sender_map = LocalMap::new(dims);
    let mut sender = ActionBuffer::new(0, 2);
    let mut receiver = ActionBuffer::new(1, 2);
    let mut recv_map = LocalMap::new(dims);
    let msg = |p: Payload| Message::new(0, 0, Cell::new(0, 0), p);
    let mut payloads = Vec::new();
    for x in 0..3 {
        sender_map.observe(Cell::new(x, 0), CellState::Free);
        payloads.push(sender.outgoing(&sender_map, x as u64));
    }
    // Each payload carries the last two deltas.
    let Payload::Log(l) = &payloads[2] else {
        panic!()
    };
    assert_eq!(
        l.entries.iter().map(|e| e.seq).collect::<Vec<_>>(),
        vec![1, 2]
    );
    // Lose the first message: the second still carries delta 0? No (k = 2
    // keeps 0 and 1), so message 1 repairs it; message 2 adds only delta 2.
    assert_eq!(
        receiver.incoming(&msg(payloads[1].clone()), &mut recv_map, 1),
        2
    );
    assert_eq!(
        receiver.incoming(&msg(payloads[2].clone()), &mut recv_map, 2),
        1
    );
    assert_eq!(
        receiver.incoming(&msg(payloads[2].clone()), &mut recv_map, 3),
        0,
        "duplicates skipped"
    );
    assert_eq!(recv_map, sender_map);
    let _ = Delta::default();
}

/// Protocols alone, without exploration: four robots observe disjoint
/// random cells during the first 40 ticks, while the team is split in two
/// halves that cannot hear each other until tick 80; every message is lost
/// with probability `loss`. After 600 ticks, does every map equal the union?
fn protocol_residual(spec: essaim::net::ProtocolSpec, loss: f64, seed: u64) -> usize {
    use essaim::map::{CellState, LocalMap};
    use essaim::net::{Message, Protocol};
    use rand::{RngExt, SeedableRng};
    let dims = Dims::new(16, 16);
    let n = 4u32;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut maps: Vec<LocalMap> = (0..n).map(|_| LocalMap::new(dims)).collect();
    let mut protos: Vec<Box<dyn Protocol>> = (0..n).map(|r| spec.build(r, n)).collect();
    let heartbeat: Vec<Option<u64>> = protos.iter().map(|p| p.heartbeat()).collect();
    for t in 0..600u64 {
        if t < 40 {
            for (r, m) in maps.iter_mut().enumerate() {
                for _ in 0..3 {
                    let i = rng.random_range(0..dims.len() / 4) * 4 + r;
                    let st = if rng.random_range(0..4) == 0 {
                        CellState::Obstacle
                    } else {
                        CellState::Free
                    };
                    m.observe(dims.cell(i), st);
                }
            }
        }
        for from in 0..n as usize {
            let beat = heartbeat[from].is_some_and(|h| t % h == 0);
            if !(protos[from].has_news(&maps[from], t) || beat) {
                continue;
            }
            let payload = protos[from].outgoing(&maps[from], t);
            let msg = Message::new(from as u32, 0, Cell::new(0, 0), payload);
            for to in 0..n as usize {
                let split = t < 80 && (from < 2) != (to < 2);
                let lost = rng.random::<f64>() < loss;
                if to != from && !split && !lost {
                    protos[to].incoming(&msg, &mut maps[to], t);
                }
            }
        }
    }
    let mut union = LocalMap::new(dims);
    for m in &maps {
        union.merge(m);
    }
    maps.iter()
        .map(|m| {
            (0..dims.len())
                .filter(|&i| m.get_index(i) != union.get_index(i))
                .count()
        })
        .sum()
}

#[test]
fn full_anti_entropy_nack_and_ack_always_converge_buffer_radius_and_delta_may_not() {
    use essaim::net::ProtocolSpec;
    for seed in 1..=3 {
        for loss in [0.0, 0.3, 0.7] {
            for spec in [
                ProtocolSpec::Full { period: 10 },
                ProtocolSpec::AntiEntropy { period: 10 },
                ProtocolSpec::by_name("nack").unwrap(),
                ProtocolSpec::by_name("ack").unwrap(),
            ] {
                assert_eq!(
                    protocol_residual(spec, loss, seed),
                    0,
                    "{spec:?} at loss {loss}, seed {seed}"
                );
            }
        }
    }
    // The others lose what was said across the partition for good.
    let mut lost = Vec::new();
    for spec in [
        ProtocolSpec::Delta,
        ProtocolSpec::Buffer { k: 5 },
        ProtocolSpec::Radius { radius: 4 },
    ] {
        for loss in [0.0, 0.3, 0.7] {
            let r = protocol_residual(spec, loss, 1);
            println!("{spec:?} at loss {loss}: {r} cells missing over all maps");
            lost.push(r);
        }
    }
    assert!(
        lost.iter().all(|&r| r > 0),
        "the partition costs them cells: {lost:?}"
    );
}

/// Four robots in a row two cells apart, each hearing only its neighbours
/// (range 2), with the map known from the start so that nobody moves.
fn pockets(relay_hops: u8) -> Scenario {
    let text = format!(
        "Scenario(
            name: \"pockets\",
            map: Inline([
                \"#########\",
                \"#.#.#.#.#\",
                \"#.......#\",
                \"#########\",
            ]),
            robots: At([(1, 1), (3, 1), (5, 1), (7, 1)]),
            known: [(0, 0, 8, 3)],
            comm: (range: 2.0, relay_hops: {relay_hops}),
        )"
    );
    Scenario::from_ron(&text, "pockets", std::path::Path::new(".")).unwrap()
}

/// (robot, origin) of every reception.
fn receptions(s: &Scenario) -> (essaim::Outcome, Vec<(u32, u32, u32)>) {
    use essaim::trace::TraceEvent;
    let mut t = Vec::new();
    let o = Simulation::new(s).unwrap().with_trace(&mut t).run().outcome;
    let rx = t
        .iter()
        .filter_map(|e| match *e {
            TraceEvent::Receive {
                robot, from, seq, ..
            } => Some((robot, from, seq)),
            _ => None,
        })
        .collect();
    (o, rx)
}

#[test]
fn multi_hop_relay_floods_up_to_the_hop_limit_and_hands_up_each_message_once() {
    let heard_from = |rx: &[(u32, u32, u32)], robot: u32| {
        let mut v: Vec<u32> = rx.iter().filter(|r| r.0 == robot).map(|r| r.1).collect();
        v.sort();
        v.dedup();
        v
    };
    let (o, rx) = receptions(&pockets(0));
    assert!(o.completed);
    assert_eq!(o.messages_relayed, 0);
    assert_eq!(heard_from(&rx, 3), vec![2], "no relay: neighbours only");
    let (o1, rx) = receptions(&pockets(1));
    assert_eq!(heard_from(&rx, 3), vec![1, 2], "one hop more");
    assert!(o1.messages_relayed > 0);
    assert!(o1.bytes_sent > o.bytes_sent, "relayed copies cost bytes");
    let (_, rx) = receptions(&pockets(2));
    assert_eq!(heard_from(&rx, 3), vec![0, 1, 2], "robot 0 reaches robot 3");
    assert_eq!(heard_from(&rx, 0), vec![1, 2, 3]);
    // Robot 1 hears robot 0's message directly and again relayed by robot
    // 2 (which got it from 1): only the first copy is handed up.
    let mut keys = rx.clone();
    keys.sort();
    let n = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), n, "each (robot, origin, seq) handed up once");
    // The relay never sends a robot's own message back to it.
    assert!(rx.iter().all(|r| r.0 != r.1));
    // Deterministic.
    assert_eq!(
        receptions(&pockets(2)).0.trace_hash,
        receptions(&pockets(2)).0.trace_hash
    );
}

#[test]
fn every_protocol_runs_with_every_strategy() {
    use essaim::net::ProtocolSpec;
    for scenario in ["t_junction.ron", "rooms.ron"] {
        for name in ProtocolSpec::NAMES {
            for strategy in crate::common::strategies() {
                let mut s = Scenario::from_file(common::scenario_path(scenario)).unwrap();
                s.set_strategy(strategy).unwrap();
                s.comm.protocol = ProtocolSpec::by_name(name).unwrap();
                s.comm.loss = Loss::Constant(0.3);
                s.comm.settle_ticks = 50;
                s.recheck().unwrap();
                let o = Simulation::new(&s).unwrap().run().outcome;
                assert!(
                    o.completed && o.explored_fraction == 1.0,
                    "{scenario} {name} {strategy}: {:?}, explored {}",
                    o.reason,
                    o.explored_fraction
                );
                assert!(o.bytes_sent > 0 && o.messages_dropped > 0);
            }
        }
    }
}

/// Jitter (a broadcast's receptions at different delays), loss bursts, a
/// bandwidth queue, the relay and a crash: the traces are those recorded
/// before a broadcast's receptions were queued as one event per delay
/// (`essaim run` of these settings at e335080). A change of one reception's
/// order changes them.
#[test]
fn batched_receptions_keep_the_traces_recorded_before_batching() {
    let cases = [
        (
            "comm: (jitter: 3, range: 8.0, relay_hops: 1, bandwidth: Some(400), \
             loss: gilbert_elliott(good_to_bad: 0.1, bad_to_good: 0.3, loss_good: 0.05, loss_bad: 0.8)),",
            [
                ("nearest", "e5a421a9b50c86ea"),
                ("minpos", "41f5980ee05a3aa2"),
                ("greedy", "e7b51d46388c4755"),
            ],
        ),
        (
            "comm: (jitter: 2, range: 1000.0), faults: [Crash(robot: 1, at: 40)],",
            [
                ("nearest", "30ad08f309e90af1"),
                ("minpos", "5688e7f3bb794ac7"),
                ("greedy", "dddb6273179355c7"),
            ],
        ),
    ];
    let rooms = std::fs::read_to_string(common::scenario_path("rooms.ron")).unwrap();
    let end = rooms.trim_end().rfind(')').unwrap();
    for (extra, hashes) in cases {
        let text = format!("{}    {extra}\n{}", &rooms[..end], &rooms[end..]);
        for (strategy, want) in hashes {
            let mut s = Scenario::from_ron(&text, "rooms+radio.ron", common::root()).unwrap();
            s.set_strategy(strategy).unwrap();
            let o = Simulation::new(&s).unwrap().run().outcome;
            assert_eq!(o.trace_hash, want, "{strategy} with {extra}");
        }
    }
}
