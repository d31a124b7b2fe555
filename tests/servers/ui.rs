//! `essaim ui` without a browser: the scenario text it writes reads back
//! to the same file for every shipped scenario, its edits are checked by
//! the same code (and with the same messages) as `essaim validate`, saves
//! refuse what would lose work, and the server answers only with its
//! token. The page itself is driven in a real browser in tests/browser.rs.

use essaim::Scenario;
use essaim::scenario::ScenarioFile;
use essaim::ui::api::{self, Edit, Settings};
use essaim::ui::{Ui, UiConfig, UiError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::common;

fn shipped() -> Vec<PathBuf> {
    let mut v = Vec::new();
    for dir in [
        "scenarios",
        "scenarios/figures",
        "scenarios/peers",
        "scenarios/scale",
        "scenarios/serve",
    ] {
        for e in std::fs::read_dir(common::root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "ron") {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

#[test]
fn every_shipped_scenario_reads_back_from_the_text_the_editor_writes() {
    let mut checked = 0;
    for p in shipped() {
        let text = std::fs::read_to_string(&p).unwrap();
        let Ok(file) = ScenarioFile::parse(&text, &p.display().to_string()) else {
            continue; // a sweep file, not a scenario
        };
        let again = ScenarioFile::parse(&file.to_ron(), "written").unwrap();
        assert_eq!(again, file, "{}", p.display());
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} scenarios read");
}

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("essaim-ui-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn rooms_edit() -> Edit {
    Edit {
        path: "rooms.ron".into(),
        ron: std::fs::read_to_string(common::scenario_path("rooms.ron")).unwrap(),
        ..Edit::default()
    }
}

#[test]
fn an_edit_is_checked_as_essaim_validate_checks_a_file() {
    let root = Path::new(".");
    // A robot put on a wall: the message names the robot and its cell.
    let mut e = rooms_edit();
    e.starts = Some(vec![(2, 2), (0, 0)]);
    let v = api::apply(&e, root);
    assert!(!v.ok);
    let want = Scenario::from_ron(&v.ron, "rooms.ron", root)
        .unwrap_err()
        .to_string();
    assert_eq!(v.error.as_deref(), Some(want.as_str()));
    assert!(want.contains("robot 1 at (0, 0)"), "{want}");
    // The map and robots drawn still come back, to be fixed.
    assert_eq!((v.width, v.height, v.rows.len()), (33, 25, 25));
    assert_eq!(v.starts, vec![(2, 2), (0, 0)]);
    // Text that does not parse: file, line and column.
    let mut e = rooms_edit();
    e.ron = "Scenario(\n  map: Inline([\"...\"]),\n  robots: At([(0, 0)]),\n  speed: 3,\n)".into();
    let v = api::apply(&e, root);
    assert!(
        v.error.as_deref().unwrap().starts_with("rooms.ron:4:"),
        "{:?}",
        v.error
    );
    // The form: an unknown strategy is refused with the list of names.
    let mut e = rooms_edit();
    e.set.strategy = Some("fastest".into());
    let v = api::apply(&e, root);
    assert!(
        v.error.as_deref().unwrap().contains("nearest"),
        "{:?}",
        v.error
    );
    // The form's settings land in the text, as the command line's flags do.
    let mut e = rooms_edit();
    e.set = Settings {
        strategy: Some("minpos".into()),
        protocol: Some("nack".into()),
        loss: Some(0.25),
        range: Some(6.0),
        seed: Some(9),
        ..Settings::default()
    };
    let v = api::apply(&e, root);
    assert!(v.ok, "{:?}", v.error);
    let s = Scenario::from_ron(&v.ron, "rooms.ron", root).unwrap();
    assert_eq!(s.strategy, "minpos");
    assert_eq!(s.comm.protocol.name(), "nack");
    assert_eq!(
        s.comm.settle_ticks, 200,
        "a periodic protocol gets time to settle"
    );
    assert_eq!(s.comm.loss, essaim::world::Loss::Constant(0.25));
    assert_eq!((s.comm.range, s.seed), (6.0, 9));
    // The scenario's opening comment survives the rewrite.
    assert!(v.ron.starts_with("// Four rooms"), "{}", &v.ron[..40]);
}

#[test]
fn an_unchanged_scenario_runs_as_the_file_does() {
    // Served from the repository: the shipped scenarios name maps under
    // `tests/data/`, which must be inside the directory served.
    let root = common::root();
    for name in ["rooms.ron", "movingai_maze.ron", "maze_eight.ron"] {
        let name = format!("scenarios/{name}");
        let e = Edit {
            path: name.clone(),
            ron: std::fs::read_to_string(root.join(&name)).unwrap(),
            ..Edit::default()
        };
        let from_ui = api::scenario_for_run(&e, root).unwrap();
        let from_file = Scenario::from_file(root.join(&name)).unwrap();
        let a = essaim::Simulation::new(&from_ui).unwrap().run().outcome;
        let b = essaim::Simulation::new(&from_file).unwrap().run().outcome;
        assert_eq!(a.trace_hash, b.trace_hash, "{name}");
    }
}

#[test]
fn saves_write_only_valid_scenarios_and_replace_only_what_was_edited() {
    let dir = tempdir("save");
    std::fs::copy(common::scenario_path("rooms.ron"), dir.join("rooms.ron")).unwrap();
    std::fs::write(dir.join("other.ron"), "keep me").unwrap();
    let mut e = rooms_edit();
    e.starts = Some(vec![(0, 0)]);
    let err = api::save(&e, "rooms.ron", false, &dir).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("not saved: rooms.ron: robot 0 at (0, 0)"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("rooms.ron")).unwrap(),
        std::fs::read_to_string(common::scenario_path("rooms.ron")).unwrap(),
        "an invalid scenario is not written"
    );
    let e = rooms_edit();
    assert!(matches!(
        api::save(&e, "other.ron", false, &dir),
        Err(UiError::Exists(_))
    ));
    assert_eq!(
        std::fs::read_to_string(dir.join("other.ron")).unwrap(),
        "keep me"
    );
    assert!(matches!(
        api::save(&e, "x.txt", true, &dir),
        Err(UiError::Request(_))
    ));
    let saved = api::save(&e, "rooms.ron", false, &dir).unwrap();
    assert!(saved.view.ok);
    Scenario::from_file(dir.join("rooms.ron")).unwrap();
    api::save(&e, "sub/copy.ron", false, &dir).unwrap();
    Scenario::from_file(dir.join("sub/copy.ron")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_map_file_is_still_found_from_where_the_scenario_is_saved() {
    let dir = tempdir("mapfile");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::copy(
        common::root().join("tests/data/movingai/Berlin_1_256.map"),
        dir.join("maps/berlin.map"),
    )
    .unwrap();
    let e = Edit {
        path: "maps/berlin.ron".into(),
        ron: "Scenario(map: File(\"berlin.map\"), robots: Around(count: 2, start: (5, 5)))".into(),
        ..Edit::default()
    };
    assert!(api::apply(&e, &dir).ok);
    // One level up: the name gains its directory.
    let up = api::save(&e, "berlin.ron", false, &dir).unwrap();
    assert!(up.note.is_none());
    assert!(
        up.view.ron.contains("File(\"maps/berlin.map\")"),
        "{}",
        up.view.ron
    );
    let a = Scenario::from_file(dir.join("berlin.ron")).unwrap();
    // Saved outside the map's directory: the map is written inline, and
    // the page is told.
    let inl = api::save(&e, "other/outside.ron", false, &dir).unwrap();
    assert!(inl.note.as_deref().unwrap().contains("written inline"));
    let b = Scenario::from_file(dir.join("other/outside.ron")).unwrap();
    // Out of the directory served: refused, and nothing written.
    let e3 = Edit {
        path: "berlin.ron".into(),
        ron: "Scenario(map: File(\"berlin.map\"), robots: Around(count: 2, start: (5, 5)))".into(),
        ..Edit::default()
    };
    assert!(matches!(
        api::save(&e3, "../outside.ron", false, &dir.join("maps")),
        Err(UiError::Forbidden(_))
    ));
    assert!(!dir.join("outside.ron").exists());
    assert_eq!(a.grid.to_ascii(), b.grid.to_ascii());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn imported_maps_are_read_by_the_scenario_code() {
    let root = common::root();
    let m = api::import_file(
        &root.join("tests/data/movingai/Berlin_1_256.map"),
        Default::default(),
        3,
    )
    .unwrap();
    assert_eq!((m.width, m.height, m.starts.len()), (256, 256, 3));
    let bytes = std::fs::read(root.join("tests/data/movingai/Berlin_1_256.map")).unwrap();
    let u = api::import_bytes("berlin.map", &bytes, Default::default(), 3).unwrap();
    assert_eq!((u.rows, u.starts), (m.rows, m.starts));
    let err = api::import_bytes("bad.map", b"type octile\nheight x\n", Default::default(), 1)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("bad.map: map line 2"), "{err}");
    let err = api::import_bytes("office.yaml", b"image: office.pgm\n", Default::default(), 1)
        .unwrap_err()
        .to_string();
    assert!(err.contains("type the .yaml's path"), "{err}");
}

/// A server of the repository opening `rooms`, its address and token.
fn rooms_ui() -> (Ui, String, String) {
    let ui = Ui::bind(UiConfig {
        root: common::root().to_path_buf(),
        ..UiConfig::local(0, Some("scenarios/rooms.ron".into()))
    })
    .unwrap();
    let url = ui.url();
    let (addr, token) = url
        .trim_start_matches("http://")
        .split_once("/?token=")
        .map(|(a, t)| (a.to_string(), t.to_string()))
        .unwrap();
    (ui, addr, token)
}

/// `rooms_ui()` serving on a thread of its own until `stop` is set.
struct Serving {
    addr: String,
    token: String,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    server: std::thread::JoinHandle<Result<(), UiError>>,
}

impl Serving {
    fn rooms() -> Serving {
        let (ui, addr, token) = rooms_ui();
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = stop.clone();
        let server = std::thread::spawn(move || ui.serve(&flag));
        Serving {
            addr,
            token,
            stop,
            server,
        }
    }
}

/// A GET or POST to the server, as (status, body).
pub(crate) fn http(
    addr: &str,
    method: &str,
    path: &str,
    token: Option<&str>,
    body: &str,
) -> (u16, String) {
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    let auth = token.map_or(String::new(), |t| format!("X-Essaim-Token: {t}\r\n"));
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\n{auth}Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    let status = out[9..12].parse().unwrap();
    let body = out.split_once("\r\n\r\n").map_or("", |x| x.1).to_string();
    (status, body)
}

#[test]
fn the_server_answers_only_with_its_token_and_runs_one_scenario_at_a_time() {
    let Serving {
        addr,
        token,
        stop,
        server,
    } = Serving::rooms();
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let (st, body) = http(&addr, "GET", "/", None, "");
    assert_eq!(st, 403);
    assert!(body.contains("access token"));
    assert_eq!(http(&addr, "GET", "/api/info", Some("0000"), "").0, 403);
    let (st, page) = http(&addr, "GET", &format!("/?token={token}"), None, "");
    assert_eq!(st, 200);
    assert!(page.contains("<title>essaim ui</title>"));
    let (st, info) = http(&addr, "GET", "/api/info", Some(&token), "");
    assert_eq!(st, 200);
    let info: serde_json::Value = serde_json::from_str(&info).unwrap();
    let edit = serde_json::json!({ "path": "scenarios/rooms.ron", "ron": info["ron"] }).to_string();
    // Reads and writes keep to the directory served.
    for (method, path) in [
        ("POST", "/api/load?path=../Cargo.toml"),
        ("POST", "/api/load?path=/etc/passwd"),
        ("POST", "/api/import?path=../README.md"),
        ("POST", "/api/save?to=/tmp/essaim-ui-escape.ron"),
        ("POST", "/api/save?to=../escape.ron"),
    ] {
        let (st, r) = http(&addr, method, path, Some(&token), &edit);
        assert_eq!(st, 403, "{path}: {r}");
    }
    assert!(!std::path::Path::new("/tmp/essaim-ui-escape.ron").exists());
    // Once the run is done its page is served.
    assert_eq!(run_to_the_end(&addr, &token, &edit), 1);
    let (_, status) = http(&addr, "GET", "/api/status", Some(&token), "");
    let status: serde_json::Value = serde_json::from_str(&status).unwrap();
    let file = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    let want = essaim::Simulation::new(&file).unwrap().run().outcome;
    assert_eq!(status["outcome"]["trace_hash"], want.trace_hash.as_str());
    let (st, replay) = http(&addr, "GET", "/run/1", Some(&token), "");
    assert_eq!(st, 200);
    assert!(replay.contains("essaim replay: rooms"));
    assert_eq!(http(&addr, "GET", "/run/7", Some(&token), "").0, 404);
    // A long run: a second launch is refused until it is stopped.
    let long = serde_json::json!({
        "path": "berlin.ron",
        "ron": "Scenario(map: File(\"tests/data/movingai/Berlin_1_256.map\"), robots: Around(count: 8, start: (5, 5)), strategy: \"greedy\")",
    })
    .to_string();
    assert_eq!(http(&addr, "POST", "/api/run", Some(&token), &long).0, 200);
    let (st, r) = http(&addr, "POST", "/api/run", Some(&token), &edit);
    assert_eq!(st, 409, "{r}");
    assert!(r.contains("a run is in progress"), "{r}");
    assert_eq!(http(&addr, "POST", "/api/stop", Some(&token), "").0, 200);
    let stopped = loop {
        let (_, s) = http(&addr, "GET", "/api/status", Some(&token), "");
        let s: serde_json::Value = serde_json::from_str(&s).unwrap();
        if s["state"] == "done" {
            break s;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert_eq!(stopped["id"], 2);
    assert_eq!(stopped["outcome"]["reason"], "stopped");
    let (st, r) = http(&addr, "POST", "/api/apply", Some(&token), "{not json");
    assert_eq!(st, 400);
    assert!(r.contains("bad request"), "{r}");
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    server.join().unwrap().unwrap();
}

#[test]
fn a_run_stops_when_asked_and_only_then() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let s = Scenario::from_map_file(
        common::root().join("tests/data/movingai/Berlin_1_256.map"),
        8,
        None,
    )
    .unwrap();
    let stop = AtomicBool::new(true);
    let run = essaim::Simulation::new(&s).unwrap().with_stop(&stop).run();
    assert_eq!(run.outcome.reason, essaim::metrics::EndReason::Stopped);
    assert!(!run.outcome.completed);
    assert!(
        run.outcome.finished_ticks <= 1,
        "{}",
        run.outcome.finished_ticks
    );
    stop.store(false, Ordering::Relaxed);
    let a = essaim::Simulation::new(&s)
        .unwrap()
        .with_stop(&stop)
        .run()
        .outcome;
    let b = essaim::Simulation::new(&s).unwrap().run().outcome;
    assert_eq!(
        a.trace_hash, b.trace_hash,
        "a flag never set changes nothing"
    );
}

fn threads() -> usize {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find_map(|l| {
                l.strip_prefix("Threads:")
                    .map(|n| n.trim().parse().unwrap())
            })
        })
        .unwrap_or(0)
}

#[test]
fn clients_that_stall_mid_request_hold_neither_the_others_nor_the_stop() {
    use essaim::ui::http::{BODY_DEADLINE, HEAD_DEADLINE};
    let Serving {
        addr,
        token,
        stop,
        server,
    } = Serving::rooms();
    // Headers with a body announced, then silence: with the token it holds
    // a worker until the body's deadline; without, it is refused at once,
    // its body never read.
    let mut stalled = Vec::new();
    for k in 0..essaim::ui::WORKERS + 2 {
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        let auth = if k == 0 {
            format!("X-Essaim-Token: {token}\r\n")
        } else {
            String::new()
        };
        write!(
            s,
            "POST /api/apply HTTP/1.1\r\nHost: {addr}\r\n{auth}Content-Length: 5000\r\n\r\n{{\"pa"
        )
        .unwrap();
        stalled.push(s);
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let t = std::time::Instant::now();
    for _ in 0..3 {
        let (st, _) = http(&addr, "GET", "/api/info", Some(&token), "");
        assert_eq!(st, 200);
    }
    assert!(t.elapsed() < HEAD_DEADLINE, "answered while others stall");
    let mut refused = String::new();
    stalled[1].read_to_string(&mut refused).unwrap();
    assert!(refused.starts_with("HTTP/1.1 403"), "{refused}");
    // A client that sends half a head is answered 408 once the head's time
    // is up; one that sends nothing is let go without an answer.
    let mut half = std::net::TcpStream::connect(&addr).unwrap();
    let mut idle = std::net::TcpStream::connect(&addr).unwrap();
    write!(half, "GET /api/info HT").unwrap();
    let t = std::time::Instant::now();
    let mut got = String::new();
    half.read_to_string(&mut got).unwrap();
    assert!(got.starts_with("HTTP/1.1 408"), "{got}");
    assert!(t.elapsed() < HEAD_DEADLINE + std::time::Duration::from_secs(2));
    let mut none = String::new();
    idle.read_to_string(&mut none).unwrap();
    assert_eq!(none, "");
    assert!(BODY_DEADLINE > HEAD_DEADLINE);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let t = std::time::Instant::now();
    server.join().unwrap().unwrap();
    assert!(
        t.elapsed().as_secs() < 2,
        "the stop is not held by stalled clients"
    );
    drop(stalled);
}

#[test]
fn a_flood_of_idle_connections_is_refused_and_the_server_keeps_serving() {
    let Serving {
        addr,
        token,
        stop,
        server,
    } = Serving::rooms();
    assert_eq!(http(&addr, "GET", "/api/status", Some(&token), "").0, 200);
    let before = threads();
    // Ten times what the server holds (workers and queue), kept open.
    let flood: Vec<_> = (0..10 * (essaim::ui::WORKERS + essaim::ui::WAITING))
        .map(|_| std::net::TcpStream::connect(&addr).unwrap())
        .collect();
    std::thread::sleep(std::time::Duration::from_millis(500));
    // (Other tests start threads meanwhile; one per connection would be
    // hundreds.)
    assert!(
        threads() < before + 50,
        "no thread per connection: {before} then {}",
        threads()
    );
    // The excess is answered 503 and closed at once.
    let mut busy = 0;
    for mut s in flood.iter().rev().take(20) {
        let _ = s.set_read_timeout(Some(std::time::Duration::from_millis(200)));
        let mut got = String::new();
        if s.read_to_string(&mut got).is_ok() && got.starts_with("HTTP/1.1 503") {
            busy += 1;
        }
    }
    assert_eq!(busy, 20, "the newest connections are refused");
    drop(flood);
    // Once the flood leaves, the server answers again within a head's time.
    let t = std::time::Instant::now();
    loop {
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        write!(
            s,
            "GET /api/status HTTP/1.1\r\nX-Essaim-Token: {token}\r\n\r\n"
        )
        .unwrap();
        let mut got = String::new();
        let _ = s.read_to_string(&mut got);
        if got.starts_with("HTTP/1.1 200") {
            break;
        }
        assert!(
            t.elapsed() < essaim::ui::http::HEAD_DEADLINE * 3,
            "still refused: {got}"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    server.join().unwrap().unwrap();
}

mod request_heads {
    use essaim::ui::http::{Method, parse_head};
    use proptest::prelude::*;

    fn encode(s: &str) -> String {
        s.bytes()
            .map(|b| match b {
                b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'.' | b'/' => (b as char).to_string(),
                _ => format!("%{b:02X}"),
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Any bytes: an error, not yet whole, or a head that stays the
        /// same head as more bytes arrive.
        #[test]
        fn any_bytes_end_in_an_answer_never_a_panic(
            data in proptest::collection::vec(any::<u8>(), 0..600),
            lead in prop_oneof![Just(&b""[..]), Just(&b"GET / HTTP/1.1\r\n"[..]), Just(&b"POST /api/run HTTP/1.1\r\nContent-Length: "[..])],
        ) {
            let mut bytes = lead.to_vec();
            bytes.extend_from_slice(&data);
            let whole = parse_head(&bytes);
            for cut in 0..bytes.len() {
                if let Ok(Some(h)) = parse_head(&bytes[..cut]) {
                    prop_assert_eq!(&whole, &Ok(Some(h)));
                    break;
                }
            }
        }

        /// A request written by a client reads back as written, whatever
        /// its query holds, and not before its head is whole.
        #[test]
        fn a_written_request_reads_back(
            post in any::<bool>(),
            path in "/[a-z]{0,8}(/[a-z.]{1,8}){0,2}",
            query in proptest::collection::vec(("[a-z_]{1,6}", "\\PC{0,12}"), 0..4),
            token in "[0-9a-f]{32}",
            len in 0u64..1 << 40,
        ) {
            let q: Vec<String> = query.iter().map(|(k, v)| format!("{k}={}", encode(v))).collect();
            let target = if q.is_empty() { path.clone() } else { format!("{path}?{}", q.join("&")) };
            let method = if post { "POST" } else { "GET" };
            let text = format!("{method} {target} HTTP/1.1\r\nHost: 127.0.0.1:1\r\nx-Essaim-TOKEN: {token}\r\nContent-Length: {len}\r\n\r\nbody");
            let (head, used) = parse_head(text.as_bytes()).unwrap().unwrap();
            prop_assert_eq!(used, text.len() - 4);
            prop_assert_eq!(head.method, if post { Method::Post } else { Method::Get });
            prop_assert_eq!(&head.path, &path);
            prop_assert_eq!(head.query.clone(), query);
            prop_assert_eq!(head.header("x-essaim-token"), Some(token.as_str()));
            prop_assert_eq!(head.content_length, len);
            for cut in [0, used / 2, used - 1] {
                prop_assert_eq!(parse_head(&text.as_bytes()[..cut]), Ok(None));
            }
        }
    }
}

#[test]
fn import_settings_that_are_not_numbers_are_refused_not_replaced() {
    let Serving {
        addr,
        token,
        stop,
        server,
    } = Serving::rooms();
    let map = "type octile\nheight 3\nwidth 4\nmap\n....\n....\n....\n";
    let (st, r) = http(
        &addr,
        "POST",
        "/api/import?name=a.map&count=2",
        Some(&token),
        map,
    );
    assert_eq!(st, 200, "{r}");
    let v: serde_json::Value = serde_json::from_str(&r).unwrap();
    assert_eq!(v["starts"].as_array().unwrap().len(), 2);
    for (q, expect) in [
        ("count=abc", "count=abc: expected a whole number of robots"),
        ("count=0", "count=0: expected a whole number of robots"),
        (
            "cell_size=-1",
            "cell_size=-1: expected a whole number of pixels",
        ),
    ] {
        let (st, r) = http(
            &addr,
            "POST",
            &format!("/api/import?name=a.map&{q}"),
            Some(&token),
            map,
        );
        assert_eq!(st, 400, "{q}: {r}");
        assert!(r.contains(expect), "{q}: {r}");
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    server.join().unwrap().unwrap();
}

/// Launches `edit` and waits for its end; returns the run's id.
fn run_to_the_end(addr: &str, token: &str, edit: &str) -> u64 {
    let (st, r) = http(addr, "POST", "/api/run", Some(token), edit);
    assert_eq!(st, 200, "{r}");
    loop {
        let (_, s) = http(addr, "GET", "/api/status", Some(token), "");
        let s: serde_json::Value = serde_json::from_str(&s).unwrap();
        if s["state"] == "done" {
            return s["id"].as_u64().unwrap();
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn a_served_replay_asks_for_own_maps_radio_and_cells_it_does_not_hold() {
    let Serving {
        addr,
        token,
        stop,
        server,
    } = Serving::rooms();
    let (_, info) = http(&addr, "GET", "/api/info", Some(&token), "");
    let info: serde_json::Value = serde_json::from_str(&info).unwrap();
    let edit = serde_json::json!({ "path": "scenarios/rooms.ron", "ron": info["ron"] }).to_string();
    let id = run_to_the_end(&addr, &token, &edit);
    // The same run recorded here, whole.
    let s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    let mut replay = essaim::viewer::Replay::every_map(s.starts.len());
    let mut messages = essaim::viewer::Messages::served();
    let run = essaim::Simulation::new(&s)
        .unwrap()
        .with_probe(&mut replay)
        .with_trace(&mut messages)
        .run();
    let (_, page) = http(&addr, "GET", &format!("/run/{id}"), Some(&token), "");
    let base = format!("/api/run/{id}");
    assert!(page.contains(&format!("\"served\":{{\"base\":\"{base}\"")));
    assert!(!page.contains("\"own\":[") && !page.contains("\"rx\":["));
    let get = |what: &str| http(&addr, "GET", &format!("{base}/{what}"), Some(&token), "");
    for r in 0..s.starts.len() {
        let (st, own) = get(&format!("own?robot={r}"));
        assert_eq!(st, 200);
        assert_eq!(Some(own), essaim::viewer::own_json(&replay, r), "robot {r}");
    }
    // Every reception, window by window, as recorded here.
    let mut receptions = 0;
    for from in (0..=run.outcome.finished_ticks).step_by(256) {
        let (st, rx) = get(&format!("rx?from={from}&to={}", from + 255));
        assert_eq!(st, 200);
        assert_eq!(rx, essaim::viewer::rx_json(&s, &messages, from, from + 255));
        let rx: serde_json::Value = serde_json::from_str(&rx).unwrap();
        let flat = rx["rx"].as_array().unwrap();
        assert!(
            flat.chunks(4)
                .all(|e| (from..from + 256).contains(&e[0].as_u64().unwrap()))
        );
        receptions += flat.len() / 4;
    }
    assert_eq!(receptions as u64, run.outcome.messages_delivered);
    // Who knows a cell: every robot knows its own start at tick 0.
    let start = s.starts[2].cell;
    let (st, who) = get(&format!("cell?x={}&y={}&tick=0", start.x, start.y));
    assert_eq!(st, 200);
    let who: Vec<[u64; 2]> = serde_json::from_str(&who).unwrap();
    assert!(who.contains(&[2, 0]), "{who:?}");
    let end = run.outcome.finished_ticks;
    let (_, all) = get(&format!("cell?x={}&y={}&tick={end}", start.x, start.y));
    let all: Vec<[u64; 2]> = serde_json::from_str(&all).unwrap();
    assert_eq!(all.len(), s.starts.len(), "at the end every robot knows it");
    // Asked wrongly: said what to ask.
    for (what, status, says) in [
        ("rx?from=9&to=3", 400, "ask for 1 to 256 ticks"),
        ("rx?from=0&to=256", 400, "ask for 1 to 256 ticks"),
        ("rx?from=x&to=3", 400, "?from= a whole number"),
        ("own?robot=99", 400, "no robot 99"),
        ("cell?x=999&y=0&tick=0", 400, "outside the"),
        ("seen", 400, "own, rx or cell"),
    ] {
        let (st, r) = get(what);
        assert_eq!((st, r.contains(says)), (status, true), "{what}: {r}");
    }
    // Only the newest run's record is kept.
    let next = run_to_the_end(&addr, &token, &edit);
    assert_eq!(get("own?robot=0").0, 410);
    let (st, _) = http(
        &addr,
        "GET",
        &format!("/api/run/{next}/own?robot=0"),
        Some(&token),
        "",
    );
    assert_eq!(st, 200);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    server.join().unwrap().unwrap();
}
