//! The HTML replay in a real browser: headless Chromium (Debian's
//! `chromium` package; `.ci/run` installs it where it can) opens the page
//! from disk at a tick, runs its script, and the page must show that tick
//! and draw every robot at the cell the run had it on. Without a browser
//! the tests say so on stderr and pass: `.ci/run` prints whether one was
//! found.

use essaim::trace::{TraceEvent, TraceSink};
use essaim::viewer::{Messages, Replay};
use essaim::{Scenario, Simulation};
use std::path::PathBuf;
use std::process::Command;

use crate::common;

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .map(|n| PathBuf::from("/usr/bin").join(n))
        .find(|p| p.exists())
}

/// The DOM of `url` once its script has run (with a virtual-time budget
/// in milliseconds for pages that wait on timers or the network).
fn dom_of(browser: &PathBuf, url: &str, budget_ms: Option<u32>) -> String {
    dom(browser, url, budget_ms, None)
}

/// `dom_of`, in a browser profile of its own when `profile` is given (kept
/// between calls: the page's storage survives from one call to the next,
/// as over a reload).
fn dom(
    browser: &PathBuf,
    url: &str,
    budget_ms: Option<u32>,
    profile: Option<&std::path::Path>,
) -> String {
    let mut cmd = Command::new(browser);
    cmd.args(["--headless", "--no-sandbox", "--disable-gpu"]);
    if let Some(p) = profile {
        cmd.arg(format!("--user-data-dir={}", p.display()));
    }
    if let Some(ms) = budget_ms {
        cmd.arg(format!("--virtual-time-budget={ms}"));
    }
    let out = cmd
        .arg("--dump-dom")
        .arg(url)
        .output()
        .expect("the browser runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The page on disk's DOM, opened with `#fragment`.
fn dom_at(browser: &PathBuf, page: &std::path::Path, fragment: &str) -> String {
    dom_of(
        browser,
        &format!("file://{}#{fragment}", page.display()),
        None,
    )
}

/// A picture of `url` in a window of `size` ("W,H"), for a person to look at.
fn screenshot(browser: &PathBuf, url: &str, size: &str, shot: &std::path::Path) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--window-size={size}"))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(url)
        .output()
        .unwrap();
    assert!(out.status.success() && shot.exists(), "{}", shot.display());
}

fn between<'a>(s: &'a str, open: &str, close: &str) -> &'a str {
    let from = s.find(open).unwrap_or_else(|| {
        let body = s.find("<body").unwrap_or(0);
        let err = s.find("ERR_").map_or("", |k| &s[k..(k + 40).min(s.len())]);
        panic!(
            "no {open} ({err}) in {}",
            &s[body..(body + 300).min(s.len())]
        )
    }) + open.len();
    &s[from..from + s[from..].find(close).unwrap()]
}

#[test]
fn the_replay_shows_the_tick_asked_for_with_every_robot_where_the_run_had_it() {
    let Some(browser) = chromium() else {
        eprintln!(
            "SKIPPED: no Chromium in /usr/bin (apt-get install chromium): the HTML replay was not opened in a browser"
        );
        return;
    };
    let s = Scenario::from_file(common::scenario_path("rooms.ron")).unwrap();
    let mut replay = Replay::new(s.starts.len());
    let mut trace: Vec<TraceEvent> = Vec::new();
    let run = Simulation::new(&s)
        .unwrap()
        .with_probe(&mut replay)
        .with_trace(&mut trace)
        .run();
    let mut messages = Messages::new();
    for e in &trace {
        messages.record(e);
    }
    let dir = std::env::temp_dir().join(format!("essaim-browser-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("rooms.html");
    std::fs::write(
        &page,
        essaim::viewer::to_html(&s, &replay, Some(&messages), &run),
    )
    .unwrap();
    // Hovering a cell: when the swarm first saw it, who knows it since when
    // (every robot's own map is in this page).
    let first = |r: usize, i: u32| {
        replay
            .map_changes(r)
            .unwrap()
            .iter()
            .find(|c| c.1 == i)
            .map(|c| c.0)
    };
    let (_, cell, _) = replay.map_changes(0).unwrap()[60];
    let c = s.grid.dims().cell(cell as usize);
    let dom = dom_at(&browser, &page, &format!("t=150&hover={},{}", c.x, c.y));
    let said = between(&dom, "<div id=\"hovercell\" class=\"small\"", "</div>");
    let swarm = (0..s.starts.len())
        .filter_map(|r| first(r, cell))
        .min()
        .unwrap();
    assert!(
        said.contains(&format!("the swarm saw it at tick {swarm}")),
        "{said}"
    );
    assert!(
        said.contains(&format!("0 (since {})", first(0, cell).unwrap())),
        "{said}"
    );
    assert!(dom.contains("id=\"record\""));
    // A legend of every robot's colour, and a way to save the view.
    let dom = dom_at(&browser, &page, "t=0");
    let legend = between(&dom, "<div id=\"robotlegend\" class=\"small\">", "</div>");
    assert_eq!(
        legend.matches("title=\"robot ").count(),
        s.starts.len(),
        "{legend}"
    );
    assert!(dom.contains("id=\"savepng\""));
    for tick in [0, 57, 150, run.outcome.finished_ticks] {
        let dom = dom_at(&browser, &page, &format!("t={tick}"));
        assert_eq!(
            between(&dom, "<span id=\"tick\">", "</span>"),
            tick.to_string()
        );
        let drawn = between(&dom, "data-cells=\"", "\"");
        let want: Vec<String> = (0..s.starts.len())
            .map(|r| {
                let track = replay.track(r);
                let k = track.partition_point(|&(t, _, _)| t <= tick).max(1) - 1;
                format!("{},{}", track[k].1.x, track[k].1.y)
            })
            .collect();
        assert_eq!(drawn, want.join(";"), "tick {tick}");
        // The radio panel counts this tick's receptions, as the trace has them.
        let heard = trace
            .iter()
            .filter(|e| matches!(e, TraceEvent::Receive { tick: t, .. } if *t == tick))
            .count();
        let said = between(&dom, "<div class=\"small\" id=\"rxcount\">", " reception");
        assert_eq!(said, heard.to_string(), "tick {tick}");
    }
    // One robot's own map, as the run recorded it, at a tick.
    let (tick, r) = (150, 2);
    let dims = s.grid.dims();
    let mut own = vec![essaim::map::CellState::Unknown; dims.len()];
    for &(t, i, st) in replay.map_changes(r).unwrap() {
        if t <= tick {
            own[i as usize] = st;
        }
    }
    use essaim::map::CellState::{Conflict, Free, Obstacle, Unknown};
    let wall = |i: usize| s.grid.is_obstacle(dims.cell(i));
    let known = own.iter().filter(|&&st| st != Unknown).count();
    let wrong = (0..dims.len())
        .filter(|&i| {
            matches!(
                (own[i], wall(i)),
                (Free, true) | (Obstacle, false) | (Conflict, _)
            )
        })
        .count();
    let frontier = (0..dims.len())
        .filter(|&i| {
            own[i] == Free
                && !wall(i)
                && dims
                    .neighbours4(dims.cell(i))
                    .any(|(_, n)| own[dims.index(n)] == Unknown)
        })
        .count();
    let dom = dom_at(&browser, &page, &format!("t={tick}&view={r}"));
    assert_eq!(
        between(&dom, "data-own=\"", "\""),
        format!("robot={r} known={known} frontier={frontier} wrong={wrong}")
    );
    assert!(known < s.grid.free_count() && known > 50, "{known}");
    // A decision's candidates, from the robot's own map: for `nearest` on
    // unit steps the target chosen is one of the nearest, at the cost the
    // robot noted.
    for r in 0..s.starts.len() {
        let dom = dom_at(&browser, &page, &format!("t={tick}&cand={r}"));
        let said = between(&dom, "data-cand=\"", "\"");
        let field = |k: &str| -> i64 {
            said.split(' ')
                .find_map(|kv| kv.strip_prefix(&format!("{k}=")))
                .unwrap()
                .parse()
                .unwrap()
        };
        assert!(field("frontier") > 0, "{said}");
        assert_eq!(field("chosen"), field("min"), "{said}");
        assert_eq!(field("chosen"), field("cost"), "{said}");
    }
    // Zoomed in: the map is drawn at the scale asked for, the robots where
    // they were.
    let dom = dom_at(&browser, &page, "t=150&zoom=30");
    assert_eq!(
        between(&dom, "<span id=\"zoomlabel\" class=\"small\">", "</span>"),
        "30 px/cell"
    );
    // (The map's space is 30 px a cell; the canvas only the frame's size.)
    assert!(
        dom.contains(&format!("width: {}px", s.grid.dims().width * 30)),
        "the map's width"
    );
    // Playing moves the tick on at the chosen speed (60 ticks a second
    // by default; the browser's virtual clock runs the page's timers).
    let played = |ms: u32| -> u64 {
        let dom = dom_of(
            &browser,
            &format!("file://{}#play", page.display()),
            Some(ms),
        );
        between(&dom, "<span id=\"tick\">", "</span>")
            .parse()
            .unwrap()
    };
    let (one, three) = (played(1000), played(3000));
    assert!((30..=90).contains(&one), "{one} ticks after 1 s");
    assert!(
        three > one && (120..=240).contains(&three),
        "{three} ticks after 3 s"
    );
    // The page's own scrubbing benchmark runs and reports a time.
    let dom = dom_at(&browser, &page, "bench");
    let ms: f64 = between(&dom, "<div id=\"bench\" hidden=\"\">", "<")
        .parse()
        .unwrap();
    assert!(ms > 0.0);
    // A picture for a person to look at.
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("replay-rooms-t150.png");
    screenshot(
        &browser,
        &format!("file://{}#t=150", page.display()),
        "1300,620",
        &shot,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `essaim ui` as a person uses it: the page opened at the printed
/// address, a wall painted and a robot placed by mouse events on the map,
/// Save and Launch clicked; the file written must pass `essaim validate`
/// with the wall and the robot in it, and the replay must be served.
#[test]
fn the_editor_saves_what_was_drawn_and_launches_it() {
    let Some(browser) = chromium() else {
        eprintln!(
            "SKIPPED: no Chromium in /usr/bin (apt-get install chromium): the editor was not opened in a browser"
        );
        return;
    };
    let dir = std::env::temp_dir().join(format!("essaim-editor-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(common::scenario_path("rooms.ron"), dir.join("rooms.ron")).unwrap();
    let exe = env!("CARGO_BIN_EXE_essaim");
    let (mut ui, url) = start_ui(&dir);
    // (10, 5) is free in rooms.ron, (20, 16) is free and holds no robot.
    let steps = "wall:10,5;robot:20,16;save;launch";
    let dom = dom_of(&browser, &format!("{url}#selftest={steps}"), Some(60000));

    let said = between(&dom, "<pre id=\"selftest\" data-done=\"1\">", "</pre>");
    assert!(said.contains("wall 10,5: valid"), "{said}");
    assert!(said.contains("saved rooms.ron"), "{said}");
    // The file on disk: valid, with the wall and the fifth robot.
    let check = Command::new(exe)
        .args(["validate", "rooms.ron"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&check.stdout);
    assert!(
        check.status.success() && report.contains("5 robots"),
        "{report}"
    );
    let saved = Scenario::from_file(dir.join("rooms.ron")).unwrap();
    assert!(saved.grid.is_obstacle(essaim::geom::Cell::new(10, 5)));
    assert_eq!(saved.starts[4].cell, essaim::geom::Cell::new(20, 16));
    // The run it launched is the saved scenario's run.
    let want = Simulation::new(&saved).unwrap().run().outcome;
    assert!(
        said.contains(&format!(
            "run 1 complete 5 robots trace {}",
            want.trace_hash
        )),
        "{said}"
    );
    // The replay the ui serves asks for own maps and the radio: it shows
    // what the same run's self-contained page shows.
    let mut replay = essaim::viewer::Replay::new(saved.starts.len());
    let mut messages = essaim::viewer::Messages::new();
    let run = Simulation::new(&saved)
        .unwrap()
        .with_probe(&mut replay)
        .with_trace(&mut messages)
        .run();
    let alone = dir.join("alone.html");
    std::fs::write(
        &alone,
        essaim::viewer::to_html(&saved, &replay, Some(&messages), &run),
    )
    .unwrap();
    for (tick, r) in [(40, 2), (150, 4)] {
        let fragment = format!("t={tick}&view={r}");
        let served = dom_of(
            &browser,
            &format!("{}#{fragment}", url.replace("/?", "/run/1?")),
            Some(5000),
        );
        let embedded = dom_at(&browser, &alone, &fragment);
        for (from, to) in [
            ("data-own=\"", "\""),
            ("<div class=\"small\" id=\"rxcount\">", "<"),
        ] {
            let want = between(&embedded, from, to);
            assert!(want.len() > 20, "{want}");
            assert_eq!(between(&served, from, to), want, "tick {tick}, robot {r}");
        }
    }
    // The page opened again shows the file as saved.
    let again = dom_of(&browser, &url, Some(5000));
    let summary = between(&again, "<div id=\"summary\">", "</div>");
    assert!(summary.contains("648 free cells, 5 robots"), "{summary}");
    // Pictures for a person to look at: the editor, and the replay the
    // launch opened.
    for (name, page) in [
        ("editor-rooms.png", url.clone()),
        ("editor-replay.png", url.replace("/?", "/run/1?")),
    ] {
        let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
        screenshot(&browser, &page, "1400,900", &shot);
    }
    let _ = ui.kill();
    let _ = ui.wait();
    let _ = std::fs::remove_dir_all(&dir);
}

/// `essaim ui rooms.ron` started in `dir`, and the address it printed.
fn start_ui(dir: &std::path::Path) -> (std::process::Child, String) {
    use std::io::{BufRead, BufReader};
    let mut ui = Command::new(env!("CARGO_BIN_EXE_essaim"))
        .args(["ui", "rooms.ron", "--port", "0"])
        .current_dir(dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(ui.stderr.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    assert!(first.contains("this machine only"), "{first}");
    let url = lines
        .find_map(|l| l.ok()?.strip_prefix("open ").map(str::to_string))
        .unwrap();
    // Its standard error read to the end: closed, the server's next line
    // there would end it (a broken pipe).
    std::thread::spawn(move || lines.for_each(drop));
    (ui, url)
}

/// A POST to the ui server at `url` (as printed, with its token).
fn post(url: &str, path: &str, body: &str) -> (u16, String) {
    let (addr, token) = url
        .trim_start_matches("http://")
        .split_once("/?token=")
        .unwrap();
    crate::ui::http(addr, "POST", path, Some(token), body)
}

#[test]
fn the_editor_keeps_edits_through_a_bad_text_and_a_reload_and_follows_a_run() {
    let Some(browser) = chromium() else {
        eprintln!("SKIPPED: no Chromium in /usr/bin: the editor was not opened in a browser");
        return;
    };
    let dir = std::env::temp_dir().join(format!("essaim-editor-keep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(common::scenario_path("rooms.ron"), dir.join("rooms.ron")).unwrap();
    std::fs::copy(
        common::root().join("tests/data/movingai/Berlin_1_256.map"),
        dir.join("Berlin_1_256.map"),
    )
    .unwrap();
    let (mut ui, url) = start_ui(&dir);
    let profile = dir.join("profile");
    // A fast drag along row 3 (x 1 to 14 free), then a text that does not
    // parse, a robot added meanwhile, the text mended; then the Replay tab
    // before any run.
    let steps = "drag:1,3,14,3;breaktext;robot:20,16;state:1,3;fixtext;state:1,3;tab:replay";
    // (An import into a fresh page, apart: it replaces the map.)
    let fresh = dom_of(&browser, &format!("{url}#selftest=import"), Some(30000));
    let imported = between(&fresh, "<pre id=\"selftest\" data-done=\"1\">", "</pre>");
    assert!(
        imported.contains("imported: name office, comment false, 5x3"),
        "{imported}"
    );
    let page = dom(
        &browser,
        &format!("{url}#selftest={steps}"),
        Some(30000),
        Some(&profile),
    );
    let said = between(&page, "<pre id=\"selftest\" data-done=\"1\">", "</pre>");
    assert!(
        said.contains("drag 1,3,14,3: 14 walls on the row"),
        "{said}"
    );
    assert!(
        said.contains("text broken: ✗") && said.contains("are kept"),
        "{said}"
    );
    assert!(
        said.contains("state robots 5 unsaved true unparsed true wall(1,3) 1"),
        "{said}"
    );
    assert!(said.contains("text fixed: valid"), "{said}");
    assert!(
        said.contains("state robots 5 unsaved true unparsed false wall(1,3) 1"),
        "{said}"
    );
    assert!(
        said.contains("tab replay: edit hidden, noreplay shown @"),
        "{said}"
    );
    // Reloaded: the unsaved scenario comes back from the browser's storage.
    let again = dom(&browser, &url, Some(4000), Some(&profile));
    assert!(
        again.contains("restored the unsaved changes"),
        "{}",
        between(&again, "<div id=\"msg\"", "</div>")
    );
    let summary = between(&again, "<div id=\"summary\">", "</div>");
    assert!(summary.contains("5 robots"), "{summary}");
    assert!(
        !again.contains("<span id=\"dirty\" hidden"),
        "marked unsaved"
    );
    // A run launched elsewhere (another tab, then a reload): the page
    // follows it and may stop it.
    let long = serde_json::json!({
        "path": "berlin.ron",
        "ron": "Scenario(map: File(\"Berlin_1_256.map\"), robots: Around(count: 16, start: (5, 5)), strategy: \"hungarian\")",
    })
    .to_string();
    let (status, r) = post(&url, "/api/run", &long);
    assert_eq!(status, 200, "{r}");
    let following = dom_of(&browser, &url, Some(3000));
    assert!(
        between(&following, "<span id=\"status\">", "</span>").starts_with("run 1: tick"),
        "{}",
        between(&following, "<span id=\"status\">", "</span>")
    );
    assert!(
        following.contains("<button id=\"stop\">Stop</button>"),
        "Stop enabled"
    );
    // ...and draws it live: the swarm's cells and every robot, as they go.
    let live = between(&following, "<canvas id=\"live\"", ">");
    let attr = |k: &str| -> u64 {
        between(live, &format!("data-{k}=\""), "\"")
            .parse()
            .unwrap()
    };
    assert!(attr("tick") > 0 && attr("known") > 0, "{live}");
    assert_eq!(attr("robots"), 16, "{live}");
    assert!(
        !following.contains("<div id=\"livewrap\" hidden"),
        "the live view is shown"
    );
    assert!(
        following.contains(
            "<button id=\"launch\" title=\"run this scenario and open its replay\" disabled=\"\">"
        ),
        "Launch disabled"
    );
    post(&url, "/api/stop", "");
    let _ = ui.kill();
    let _ = ui.wait();
    let _ = std::fs::remove_dir_all(&dir);
}

/// `compare --html`: two runs on one timeline. A tick asked of the page is
/// shown by both replays, each telling the page around which tick it drew.
#[test]
fn two_runs_side_by_side_share_one_timeline() {
    let Some(browser) = chromium() else {
        eprintln!("SKIPPED: no Chromium in /usr/bin: the side-by-side page was not opened");
        return;
    };
    let dir = std::env::temp_dir().join(format!("essaim-side-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("side.html");
    let out = Command::new(env!("CARGO_BIN_EXE_essaim"))
        .args([
            "compare",
            "scenarios/rooms.ron",
            "--strategies",
            "nearest,minpos",
            "--seeds",
            "1",
            "--html",
        ])
        .arg(&page)
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for t in [0, 150] {
        let dom = dom_of(
            &browser,
            &format!("file://{}#t={t}", page.display()),
            Some(4000),
        );
        assert_eq!(
            between(&dom, "<body data-ticks=\"", "\""),
            format!("{t},{t}")
        );
        assert_eq!(
            between(&dom, "<span id=\"tick\">", "</span>"),
            t.to_string()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
