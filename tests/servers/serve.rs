//! `essaim serve` as an external pilot meets it: the handshake, orders in
//! the pilot's frame, framing by headers, hostile input, a second pilot
//! replacing the first; then small pilot processes exploring a scenario
//! through the server and its radio relay.

use essaim::Scenario;
use essaim::serve::{ServeConfig, Server};
use std::io::{Read, Write};
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU16, Ordering};
use std::time::{Duration, Instant};

static NEXT: AtomicU16 = AtomicU16::new(0);

/// A base port with `n` free ports after it.
fn free_ports(n: u16) -> u16 {
    loop {
        let base =
            20_000 + (std::process::id() as u16 % 20_000) + NEXT.fetch_add(n + 3, Ordering::SeqCst);
        if (0..n).all(|k| TcpListener::bind(("127.0.0.1", base + k)).is_ok()) {
            return base;
        }
    }
}

fn scenario(name: &str) -> Scenario {
    Scenario::from_file(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

fn server(s: &Scenario, cfg: ServeConfig) -> Server {
    let port = free_ports(s.starts.len() as u16);
    Server::start(
        s,
        ServeConfig {
            host_base: Some(IpAddr::V4(Ipv4Addr::LOCALHOST)),
            port,
            tick_ms: 1,
            ..cfg
        },
    )
    .unwrap()
}

struct Pilot {
    s: TcpStream,
}

impl Pilot {
    fn connect(addr: SocketAddr) -> Pilot {
        let s = TcpStream::connect(addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        // No Nagle: a write goes out when it is made, so "split across
        // writes" means what it says.
        s.set_nodelay(true).unwrap();
        Pilot { s }
    }

    fn read(&mut self) -> String {
        let mut buf = [0u8; 2048];
        let n = self.s.read(&mut buf).unwrap();
        String::from_utf8_lossy(&buf[..n]).into_owned()
    }

    /// Reads until `want` answers arrived (they may come in one read).
    fn read_acks(&mut self, want: usize) -> Vec<String> {
        let mut text = String::new();
        let deadline = Instant::now() + Duration::from_secs(5);
        while text.matches("ROBPILLCH").count() < want && Instant::now() < deadline {
            text.push_str(&self.read());
        }
        text.split("ROBPILLCH")
            .filter(|t| !t.is_empty())
            .map(|t| t.trim().trim_start_matches("/roback~").to_string())
            .collect()
    }

    fn handshake(&mut self) {
        assert_eq!(self.read(), "^ ~ app beglch begair endlch endair rmtend");
        self.s.write_all(b"^app~PIL").unwrap();
        assert_eq!(self.read(), "ROB");
        self.s.write_all(b"^begair~PIL").unwrap();
    }

    fn order(&mut self, o: &str) -> String {
        self.s
            .write_all(format!("PILROBLCH/robord~{o}").as_bytes())
            .unwrap();
        let a = self.read_acks(1);
        assert_eq!(a.len(), 1, "one ack per order: {a:?}");
        a[0].clone()
    }
}

#[test]
fn a_pilot_session_in_the_study_protocol() {
    // Corridor: robots at (8..11, 1) of a 40x3 map, facing east. In the
    // pilot's frame (y up) row 1 of 3 is y = 1.
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    let mut p = Pilot::connect(srv.addrs()[3]);
    p.handshake();
    assert_eq!(p.order("init:11,1,0"), "init:11,1,0");
    // Turn left twice (west), then back east with a relative -180.
    assert_eq!(p.order("turn:90"), "turned:90");
    assert_eq!(p.order("turn:90"), "turned:90");
    assert_eq!(p.order("turn:-180"), "turned:-180");
    // East along the corridor: the wall at x = 39 stops it after 27 cells.
    assert_eq!(p.order("move:100"), "moved:27");
    assert_eq!(p.order("move:1"), "moved:0");
    // Back west: robot 2 stands at x = 10, so robot 3 stops next to it.
    assert_eq!(p.order("move:-100"), "moved:27");
    assert_eq!(p.order("fly:1"), "order:ignoredbadarg");
    assert_eq!(p.order("turn:45"), "order:ignoredbadarg");
    // A message split across writes.
    p.s.write_all(b"PILROBLCH/robord~tu").unwrap();
    std::thread::sleep(Duration::from_millis(5));
    p.s.write_all(b"rn:90").unwrap();
    assert_eq!(p.read_acks(1), vec!["turned:90"]);
    // Two messages in one write, then a newline-terminated one: two acks,
    // then answers end with a newline too.
    p.s.write_all(b"PILROBLCH/robord~turn:-90PILROBLCH/robord~move:0")
        .unwrap();
    assert_eq!(p.read_acks(2), vec!["turned:-90", "moved:0"]);
    p.s.write_all(b"PILROBLCH/robord~turn:0\n").unwrap();
    let raw = p.read();
    assert_eq!(raw, "ROBPILLCH/roback~turned:0\n");
    // join: to (20, 1) in the pilot's frame.
    assert_eq!(p.order("join:20,1"), "joined:20,1");
    let report = srv.finish();
    assert!(report.outcome.total_distance >= 54);
}

#[test]
fn a_newline_less_order_is_answered_without_waiting_for_the_gap() {
    // The study's pilot writes no newline. With the default framing an
    // order that arrives whole in one read is answered at once: with a
    // 3-second gap, well before the gap. With `Framing::Gap` it waits.
    use essaim::serve::Framing;
    let s = scenario("corridor.ron");
    for (framing, gap_ms) in [(Framing::Read, 3000), (Framing::Gap, 300)] {
        let srv = server(
            &s,
            ServeConfig {
                framing,
                frame_gap_ms: gap_ms,
                ..ServeConfig::default()
            },
        );
        let mut p = Pilot::connect(srv.addrs()[3]);
        p.handshake();
        let t = Instant::now();
        assert_eq!(p.order("turn:90"), "turned:90");
        let waited = t.elapsed();
        match framing {
            Framing::Read => assert!(waited < Duration::from_millis(1500), "{waited:?}"),
            Framing::Gap => assert!(waited >= Duration::from_millis(300), "{waited:?}"),
        }
        srv.finish();
    }
}

#[test]
fn init_makes_the_start_observation_as_in_run() {
    // A robot that only answered `init` has seen its start cell and what
    // its sensor reaches from there, as at the start of `essaim run`.
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    let mut p = Pilot::connect(srv.addrs()[0]);
    p.handshake();
    assert_eq!(p.order("init:8,1,0"), "init:8,1,0");
    let o = srv.finish().outcome;
    let run = essaim::Simulation::new(&s).unwrap().run();
    assert!(o.explored_fraction > 0.0, "{o:?}");
    assert!(o.explored_fraction < run.outcome.explored_fraction);
}

#[test]
fn hostile_input_never_blocks_the_other_robots() {
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    // Open and close in a loop, and one that stalls mid-handshake.
    for _ in 0..30 {
        drop(TcpStream::connect(srv.addrs()[0]).unwrap());
    }
    let _stalled = TcpStream::connect(srv.addrs()[1]).unwrap();
    // Robot 2: binary junk, an over-long message, half a message that stalls.
    let mut bad = Pilot::connect(srv.addrs()[2]);
    bad.handshake();
    bad.s
        .write_all(&[
            0xff, 0x00, 0x07, 0x13, 0x80, 0x81, b'\n', 0xfe, 0xfd, 0xfc, 0xfb, 0xfa, 0xf9, 0xf8,
            0xf7,
        ])
        .unwrap();
    let mut long = b"PILROBLCH/robord~move:1".to_vec();
    long.extend(std::iter::repeat_n(b'7', 5000));
    bad.s.write_all(&long).unwrap();
    bad.s.write_all(b"PILROBLCH/robord~mo").unwrap();
    // Meanwhile robot 3's pilot is served normally.
    let mut good = Pilot::connect(srv.addrs()[3]);
    good.handshake();
    assert_eq!(good.order("move:2"), "moved:2");
    // The stalled half message is answered once the stream is quiet.
    assert_eq!(bad.read_acks(1), vec!["order:ignoredbadarg"]);
    // And robot 2 still works.
    assert_eq!(bad.order("turn:90"), "turned:90");
    let report = srv.finish();
    assert!(report.junk >= 2, "junk logged: {}", report.junk);
}

#[test]
fn a_second_pilot_replaces_the_first() {
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    let mut first = Pilot::connect(srv.addrs()[0]);
    first.handshake();
    assert_eq!(first.order("turn:90"), "turned:90");
    let mut second = Pilot::connect(srv.addrs()[0]);
    second.handshake();
    // The first connection is closed by the server.
    let mut buf = [0u8; 16];
    let n = first.s.read(&mut buf).unwrap_or(0);
    assert_eq!(n, 0, "the first pilot's connection is closed");
    assert_eq!(second.order("turn:-90"), "turned:-90");
    drop(srv.finish());
}

#[test]
fn a_pilot_taking_over_a_moving_body_gets_true_answers() {
    // Robot 3 (corridor, at x = 11 facing east) is sent 27 cells east; a
    // second pilot takes it over mid-way and turns it: the turn waits for
    // the move to end, then happens, and the pose says so.
    let s = scenario("corridor.ron");
    let srv = Server::start(
        &s,
        ServeConfig {
            host_base: Some(IpAddr::V4(Ipv4Addr::LOCALHOST)),
            port: free_ports(4),
            tick_ms: 10,
            ..ServeConfig::default()
        },
    )
    .unwrap();
    let mut first = Pilot::connect(srv.addrs()[3]);
    first.handshake();
    assert_eq!(first.order("init:11,1,0"), "init:11,1,0");
    first.s.write_all(b"PILROBLCH/robord~move:100").unwrap();
    std::thread::sleep(Duration::from_millis(80));
    let mut second = Pilot::connect(srv.addrs()[3]);
    second.handshake();
    assert_eq!(second.order("turn:90"), "turned:90");
    assert_eq!(second.order("init:0,0,0"), "init:38,1,90");
    drop(srv.finish());
}

#[test]
fn a_port_probe_never_drops_the_pilot_in_charge() {
    // A bare connect (a port scan, a stray client) and one that stalls in
    // the handshake: the working pilot keeps its robot. Only a newcomer
    // that completes the handshake takes over.
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    let mut pilot = Pilot::connect(srv.addrs()[0]);
    pilot.handshake();
    assert_eq!(pilot.order("turn:90"), "turned:90");
    drop(TcpStream::connect(srv.addrs()[0]).unwrap());
    let mut stalled = Pilot::connect(srv.addrs()[0]);
    assert!(stalled.read().starts_with("^ ~ app"));
    stalled.s.write_all(b"^app~PIL").unwrap();
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(pilot.order("turn:-90"), "turned:-90");
    drop(stalled);
    assert_eq!(pilot.order("turn:90"), "turned:90");
    drop(srv.finish());
}

#[test]
fn idle_exit_counts_orders_not_radio_chatter() {
    // The study's pilot sends a radio line every 500 ms for ever: the
    // server must still stop once no order came for `idle_exit`.
    let dir = std::env::temp_dir().join(format!("essaim-serve-idle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let script = dir.join("chatter.sh");
    std::fs::write(&script, "while :; do echo chat; sleep 0.05; done\n").unwrap();
    let s = scenario("corridor.ron");
    let srv = server(
        &s,
        ServeConfig {
            pilot: Some(format!("sh {}", script.display())),
            idle_exit: Some(Duration::from_millis(400)),
            ..ServeConfig::default()
        },
    );
    let mut p = Pilot::connect(srv.addrs()[0]);
    p.handshake();
    assert_eq!(p.order("turn:90"), "turned:90");
    let t = Instant::now();
    let stop = AtomicBool::new(false);
    let waited = std::thread::scope(|sc| {
        let h = sc.spawn(|| srv.wait(&stop));
        while !h.is_finished() && t.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(20));
        }
        let waited = t.elapsed();
        stop.store(true, Ordering::SeqCst); // a server that never idled out
        waited
    });
    let report = srv.finish();
    assert!(
        waited < Duration::from_secs(10),
        "still serving after {waited:?}"
    );
    assert!(
        report.outcome.messages_sent > 0,
        "the pilots did chatter: {:?}",
        report.outcome
    );
}

#[test]
fn a_pilot_that_stops_reading_blocks_nobody_and_every_line_is_counted() {
    // Robot 0's pilot says 1000 lines of 1000 bytes, in bursts of 100 (a
    // queue holds 640, so a pilot that reads keeps up); robot 1's copies
    // its standard input to a file; robot 2's never reads (its pipe and
    // queue fill up); robot 3's robot answers `init` only after the talk,
    // so its lines wait, bounded, and come in order once it does.
    let dir = std::env::temp_dir().join(format!("essaim-serve-relay-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let script = dir.join("pilot.sh");
    let talk = r#"while [ ! -f "$2/go" ]; do sleep 0.01; done; i=1; while [ $i -le 1000 ]; do printf 'line%05d-%0990d\n' $i 0; [ $((i % 100)) -eq 0 ] && sleep 0.05; i=$((i+1)); done; exec sleep 60"#;
    let text = format!(
        "case $1 in\n0) {talk};;\n2) exec sleep 60;;\n*) exec cat > {}/heard$1.txt;;\nesac\n",
        dir.display()
    );
    std::fs::write(&script, text).unwrap();
    let s = scenario("corridor.ron");
    let srv = server(
        &s,
        ServeConfig {
            pilot: Some(format!("sh {} {{id}} {}", script.display(), dir.display())),
            ..ServeConfig::default()
        },
    );
    let mut pilots: Vec<Pilot> = srv.addrs().iter().map(|&a| Pilot::connect(a)).collect();
    for (k, p) in pilots.iter_mut().enumerate().take(3) {
        p.handshake();
        assert!(p.order(&format!("init:{},1,0", 8 + k)).starts_with("init:"));
    }
    // Robot 0 talks once robots 0 to 2 answered `init` (robot 3 waits).
    std::fs::write(dir.join("go"), "").unwrap();
    let lines = |k: usize| -> Vec<String> {
        std::fs::read_to_string(dir.join(format!("heard{k}.txt")))
            .unwrap_or_default()
            .lines()
            .map(str::to_string)
            .collect()
    };
    let deadline = Instant::now() + Duration::from_secs(20);
    while lines(1).len() < 1000 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(
        lines(1).len(),
        1000,
        "robot 1 heard everything despite robot 2"
    );
    assert!(lines(3).is_empty(), "robot 3 hears nothing before its init");
    pilots[3].handshake();
    assert!(pilots[3].order("init:11,1,0").starts_with("init:"));
    let deadline = Instant::now() + Duration::from_secs(10);
    while lines(3).len() < 640 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(100));
    let late = lines(3);
    assert_eq!(late.len(), 640, "the queue's worth, no more");
    assert!(
        late.iter()
            .enumerate()
            .all(|(i, l)| l.starts_with(&format!("line{:05}-", i + 1))),
        "in the order they were sent"
    );
    let report = srv.finish();
    let c = report.radio[0];
    assert_eq!(c.sent, 1000);
    assert_eq!(c.accounted(), 3 * 1000, "{c:?}");
    let to_2 = report.finished.outcome.per_robot[2].messages_received;
    assert!(
        to_2 < 100,
        "a 64 KiB pipe holds about 65 such lines: {to_2}"
    );
    assert_eq!(c.delivered, 1000 + 640 + to_2);
    assert!(
        c.not_read > 0,
        "robot 2 and the waiting robot 3 lost lines: {c:?}"
    );
    assert_eq!((c.lost, c.out_of_range), (0, 0));
    for (k, c) in report.radio.iter().enumerate() {
        assert_eq!(c.accounted(), 3 * c.sent, "pilot {k}: {c:?}");
    }
    assert_eq!(report.outcome.messages_sent, 1000);
    assert_eq!(report.outcome.messages_delivered, c.delivered);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The command template that starts the test pilot for each robot, with
/// `extra` options.
fn test_pilot_command(extra: &str) -> String {
    format!(
        "{} --ident={{id}} --nbNode={{count}} --x={{x}} --y={{y}} --host={{host}} --port={{port}} {extra}",
        test_pilot().display()
    )
}

/// The test pilot, this crate's example, built next to the tests.
fn test_pilot() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let pilot = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("examples")
        .join("test_pilot");
    assert!(
        pilot.exists(),
        "build the example first: {}",
        pilot.display()
    );
    pilot
}

#[test]
fn the_scenario_radio_model_applies_to_served_pilots() {
    let mut s = scenario("t_junction.ron");
    s.comm.loss = essaim::world::Loss::Constant(1.0);
    s.recheck().unwrap();
    let cfg = ServeConfig {
        pilot: Some(test_pilot_command("")),
        idle_exit: Some(Duration::from_millis(700)),
        ..Default::default()
    };
    let srv = server(&s, cfg);
    let never = AtomicBool::new(false);
    srv.wait(&never);
    let o = srv.finish().outcome;
    assert!(o.messages_sent > 0, "the pilots talked");
    assert_eq!(o.messages_delivered, 0, "a radio that loses everything");
    assert!(o.messages_dropped > 0);
    assert_eq!(o.explored_fraction, 1.0, "each pilot explored alone");
}

#[test]
fn pilot_processes_explore_a_scenario_through_the_radio() {
    let s = scenario("t_junction.ron");
    let trace = std::env::temp_dir().join(format!("essaim-serve-{}.jsonl", std::process::id()));
    let cfg = ServeConfig {
        pilot: Some(test_pilot_command("")),
        idle_exit: Some(Duration::from_millis(700)),
        trace: Some(trace.clone()),
        ..Default::default()
    };
    let srv = server(&s, cfg);
    let never = AtomicBool::new(false);
    srv.wait(&never);
    let report = srv.finish();
    assert_eq!(
        report.outcome.explored_fraction, 1.0,
        "{:?}",
        report.outcome
    );
    assert!(report.outcome.messages_sent > 0, "the pilots talked");
    assert!(
        report.outcome.messages_delivered > 0,
        "and heard each other"
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    for event in [
        "\"connect\"",
        "\"order\"",
        "\"ack\"",
        "\"radio\"",
        "\"end\"",
    ] {
        assert!(text.contains(event), "trace has {event}");
    }
    std::fs::remove_file(trace).ok();
}

#[test]
fn three_study_like_pilots_explore_rooms_through_the_relay_while_one_never_reads() {
    // Pilots as the study's: no newline, and a cell they could not enter is
    // a wall for good; each chatters every millisecond, and pilot 2 never
    // reads, so its pipe fills within the run. Robots overlap, as in the
    // study's simulator, so no pilot ever takes a robot for a wall: the
    // scenario shipped for the study's PIL.
    let s = scenario("serve/study-pil.ron");
    assert!(!s.traffic.robots_block && s.comm.range >= 100.0);
    let cfg = ServeConfig {
        pilot: Some(test_pilot_command(
            "--newline=0 --tries=1 --chatter-ms=1 --deaf=2",
        )),
        idle_exit: Some(Duration::from_millis(700)),
        ..Default::default()
    };
    let srv = server(&s, cfg);
    let never = AtomicBool::new(false);
    srv.wait(&never);
    let report = srv.finish();
    let o = &report.outcome;
    assert!(o.completed, "{:?} at {}", o.reason, o.explored_fraction);
    assert_eq!(
        report.robot_stops,
        vec![0, 0, 0],
        "robots never stop robots"
    );
    let sent: Vec<u64> = report.radio.iter().map(|c| c.sent).collect();
    for (k, c) in report.radio.iter().enumerate() {
        assert_eq!(c.accounted(), 2 * c.sent, "pilot {k}: {c:?}");
        assert_eq!((c.lost, c.out_of_range), (0, 0), "pilot {k}: {c:?}");
    }
    let offered = |j: usize| sent.iter().sum::<u64>() - sent[j];
    let got: Vec<u64> = o.per_robot.iter().map(|r| r.messages_received).collect();
    println!("sent {sent:?}, received {got:?}, radio {:?}", report.radio);
    // The deaf pilot's pipe filled and the rest of its lines were dropped...
    assert!(got[2] < offered(2), "{got:?} of {sent:?}");
    assert!(report.radio.iter().map(|c| c.not_read).sum::<u64>() > 0);
    // ...while the two readers heard (nearly) everything, to the end: a
    // pilot that exits first misses only what was said after it left. How
    // much that is depends on the scheduler: 97-99% on a quiet machine,
    // 93.8% seen with both cores busy, hence 90%; a reader
    // starved by the deaf one would hear far less.
    for j in [0, 1] {
        assert!(
            got[j] as f64 >= 0.90 * offered(j) as f64,
            "reader {j} got {} of {}",
            got[j],
            offered(j)
        );
    }
}

#[test]
fn a_slow_reader_gets_every_line_of_a_burst_in_order() {
    // Robot 0's pilot says 600 lines of 200 bytes at once; robot 1's reads
    // nothing until the talker is done. The burst (120 kB) is more than the
    // reader's pipe holds (64 KiB at most): the rest waits in its queue (640
    // lines, so the burst fits whatever the pipe: under load a new pipe may
    // be given less, and a burst of 800 lost ~80 lines in CI), none is
    // dropped, and the reader then hears all 600 in order. (An earlier
    // version read one line per 2 ms with a `sleep` each: under CI load the
    // 800 forks took longer than the deadline. Reading nothing until the
    // end is the harder case for the queue and forks nothing per line.)
    let dir = std::env::temp_dir().join(format!("essaim-serve-slow-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let script = dir.join("pilot.sh");
    let text = format!(
        "case $1 in\n0) while [ ! -f {d}/go ]; do sleep 0.01; done; i=1; while [ $i -le 600 ]; do printf 'burst%04d-%0190d\\n' $i 0; i=$((i+1)); done; date +%s%N > {d}/done0.txt; exec sleep 60;;\n*) while [ ! -f {d}/done0.txt ]; do sleep 0.01; done; while read -r l; do printf '%s\\n' \"$l\"; done >> {d}/heard1.txt;;\nesac\n",
        d = dir.display()
    );
    std::fs::write(&script, text).unwrap();
    let s = scenario("t_junction.ron");
    let srv = server(
        &s,
        ServeConfig {
            pilot: Some(format!("sh {} {{id}}", script.display())),
            ..ServeConfig::default()
        },
    );
    let mut pilots: Vec<Pilot> = srv.addrs().iter().map(|&a| Pilot::connect(a)).collect();
    for p in pilots.iter_mut() {
        p.handshake();
        assert!(p.order("init:9,2,0").starts_with("init:"));
    }
    // The burst starts once both robots answered `init` (before it, lines
    // would wait in a bounded hold, however loaded the machine).
    std::fs::write(dir.join("go"), "").unwrap();
    let heard = || -> Vec<String> {
        std::fs::read_to_string(dir.join("heard1.txt"))
            .unwrap_or_default()
            .lines()
            .map(str::to_string)
            .collect()
    };
    let talker_done = || dir.join("done0.txt").exists();
    let deadline = Instant::now() + Duration::from_secs(60);
    while !talker_done() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(talker_done(), "the talker finished");
    while heard().len() < 600 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let got = heard();
    let report = srv.finish();
    assert_eq!(
        got.len(),
        600,
        "the slow reader heard the whole burst: {:?}",
        report.radio
    );
    assert!(
        got.iter()
            .enumerate()
            .all(|(i, l)| *l == format!("burst{:04}-{:0190}", i + 1, 0)),
        "in order"
    );
    let c = report.radio[0];
    assert_eq!((c.sent, c.delivered, c.not_read), (600, 600, 0), "{c:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_flood_of_connections_is_refused_and_the_port_keeps_accepting() {
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    let flood: Vec<TcpStream> = (0..300)
        .map(|_| TcpStream::connect(srv.addrs()[0]).unwrap())
        .collect();
    // Meanwhile another robot is served.
    let mut other = Pilot::connect(srv.addrs()[1]);
    other.handshake();
    assert_eq!(other.order("turn:90"), "turned:90");
    // (Time for the listener to take every one of them.)
    std::thread::sleep(Duration::from_millis(300));
    drop(flood);
    // The port held a few in their handshake; once they are let go it
    // accepts a pilot again, and the pilot drives its robot.
    let deadline = Instant::now() + Duration::from_secs(15);
    let mut pilot = loop {
        let mut p = Pilot::connect(srv.addrs()[0]);
        let mut buf = [0u8; 64];
        match p.s.read(&mut buf) {
            Ok(n) if n > 0 => {
                p.s.write_all(b"^app~PIL").unwrap();
                assert_eq!(p.read(), "ROB");
                p.s.write_all(b"^begair~PIL").unwrap();
                break p;
            }
            _ => {
                assert!(
                    Instant::now() < deadline,
                    "robot 0's port never took a pilot again"
                );
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    };
    assert_eq!(pilot.order("turn:90"), "turned:90");
    let report = srv.finish();
    assert!(
        report.refused >= 300 - essaim::serve::MAX_CONNECTIONS as u64,
        "{}",
        report.refused
    );
}

#[test]
fn a_pilot_that_closes_its_side_gets_the_servers_close_at_once() {
    let s = scenario("corridor.ron");
    let srv = server(&s, ServeConfig::default());
    let mut p = Pilot::connect(srv.addrs()[0]);
    p.handshake();
    assert_eq!(p.order("turn:90"), "turned:90");
    p.s.shutdown(std::net::Shutdown::Write).unwrap();
    p.s.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let mut buf = [0u8; 16];
    let t = Instant::now();
    assert_eq!(p.s.read(&mut buf).unwrap(), 0, "the server closed its side");
    assert!(t.elapsed() < Duration::from_secs(1));
    drop(srv.finish());
}

#[test]
fn what_is_no_order_is_not_answered_and_the_trace_is_bounded() {
    let dir = std::env::temp_dir().join(format!("essaim-serve-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("trace.jsonl");
    let s = scenario("corridor.ron");
    let srv = server(
        &s,
        ServeConfig {
            trace: Some(trace.clone()),
            trace_limit: 6000,
            ..ServeConfig::default()
        },
    );
    let mut p = Pilot::connect(srv.addrs()[0]);
    p.handshake();
    // Headers for other apps and messages without an order: no answer.
    for _ in 0..200 {
        p.s.write_all(b"PILXYZLCH/a~b\nPILROBLCH/nothing~here\n")
            .unwrap();
    }
    p.s.set_read_timeout(Some(Duration::from_millis(300)))
        .unwrap();
    let mut buf = [0u8; 64];
    assert!(p.s.read(&mut buf).is_err(), "junk is not answered");
    p.s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    for _ in 0..100 {
        assert_eq!(p.order("turn:90"), "turned:90");
    }
    let report = srv.finish();
    assert_eq!(report.junk, 400);
    assert!(report.trace_full);
    let text = std::fs::read_to_string(&trace).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let closing: usize = lines
        .iter()
        .filter(|l| {
            ["\"radio-counts\"", "\"end\"", "\"trace-full\""]
                .iter()
                .any(|e| l.contains(e))
        })
        .map(|l| l.len() + 1)
        .sum();
    assert!(text.len() - closing <= 6000, "{} bytes", text.len());
    assert_eq!(lines.iter().filter(|l| l.contains("trace-full")).count(), 1);
    assert!(lines.last().unwrap().contains("server stopped"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_radio_line_is_counted_when_the_server_stops_mid_chatter() {
    // Pilots that write radio lines as fast as they can; the server stops
    // while lines are read, relayed, queued and written.
    let s = scenario("corridor.ron");
    for round in 0..4 {
        let srv = server(
            &s,
            ServeConfig {
                pilot: Some("yes essaim-chatter-0123456789".into()),
                ..ServeConfig::default()
            },
        );
        let mut pilots: Vec<Pilot> = srv.addrs().iter().map(|&a| Pilot::connect(a)).collect();
        for (k, p) in pilots.iter_mut().enumerate().take(2) {
            p.handshake();
            assert!(p.order(&format!("init:{},1,0", 8 + k)).starts_with("init:"));
        }
        std::thread::sleep(Duration::from_millis(100 + 50 * round));
        let report = srv.finish();
        for (k, c) in report.radio.iter().enumerate() {
            assert!(c.sent > 0);
            assert_eq!(c.accounted(), 3 * c.sent, "round {round}, pilot {k}: {c:?}");
        }
    }
}
