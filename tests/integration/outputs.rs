//! Results files and pictures: the CSV time series, the run picture, the
//! animation and the coverage plot.

use crate::common;

use essaim::picture::{self, Animation, Series};
use essaim::report::TimeSeries;
use essaim::{Scenario, Simulation};

fn rooms() -> Scenario {
    Scenario::from_file(common::scenario_path("rooms.ron")).unwrap()
}

#[test]
fn csv_time_series_has_stable_columns_and_ends_explored() {
    let s = rooms();
    let mut ts = TimeSeries::new(10);
    let run = Simulation::new(&s).unwrap().with_probe(&mut ts).run();
    let csv = ts.to_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "tick,explored_fraction,messages_sent,bytes_sent,divergence,distance_0,distance_1,distance_2,distance_3,map_false_free,map_false_obstacle,map_conflicts,pose_error_mean,pose_error_max"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let ticks: Vec<u64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(ticks.windows(2).all(|w| w[0] < w[1]));
    // Every 10 ticks from 0, plus the last tick of the run (the last
    // message may land after the last robot stopped).
    let end = *ticks.last().unwrap();
    assert!(end >= run.outcome.finished_ticks);
    assert_eq!(
        rows.len() as u64,
        end / 10 + 1 + u64::from(!end.is_multiple_of(10))
    );
    assert!(
        ticks[..ticks.len() - 1]
            .iter()
            .enumerate()
            .all(|(k, &t)| t == 10 * k as u64)
    );
    let last = rows.last().unwrap();
    assert_eq!(last[1], "1.000000");
    assert_eq!(last[2].parse::<u64>().unwrap(), run.outcome.messages_sent);
    let robots = run.outcome.robots;
    let dist: u64 = last[5..5 + robots]
        .iter()
        .map(|d| d.parse::<u64>().unwrap())
        .sum();
    assert_eq!(dist, run.outcome.total_distance);
    // Explored fraction never goes down; divergence is a fraction.
    let ex: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    assert!(ex.windows(2).all(|w| w[0] <= w[1]));
    assert!(
        rows.iter()
            .all(|r| (0.0..=1.0).contains(&r[4].parse::<f64>().unwrap()))
    );
}

#[test]
fn probes_do_not_change_the_run() {
    let s = rooms();
    let plain = Simulation::new(&s).unwrap().run().outcome.trace_hash;
    let mut ts = TimeSeries::new(3);
    let mut anim = Animation::new(s.grid.dims(), 7);
    let probed = Simulation::new(&s)
        .unwrap()
        .with_probe(&mut ts)
        .with_probe(&mut anim)
        .run()
        .outcome
        .trace_hash;
    assert_eq!(plain, probed);
}

#[test]
fn the_run_picture_shows_walls_robots_and_trails() {
    let s = rooms();
    let run = Simulation::new(&s).unwrap().run();
    let img = picture::render_run(&s.grid, &run);
    let k = picture::scale_for(s.grid.dims(), 1024);
    assert_eq!(
        (img.width(), img.height()),
        (s.grid.dims().width * k, s.grid.dims().height * k)
    );
    // (1, 0) is a wall the robots saw: black.
    let px = |x: u32, y: u32| *img.get_pixel(x * k + k / 2, y * k + k / 2);
    assert_eq!(px(1, 0).0, [20, 20, 20]);
    // Each robot's final cell has its colour at the centre.
    for (r, p) in run.poses.iter().enumerate() {
        assert_eq!(
            px(p.cell.x, p.cell.y),
            picture::robot_colour(r),
            "robot {r}"
        );
    }
    // Each robot's trail shows in its colour somewhere along its path
    // (trails cross, the last drawn wins).
    for (r, path) in run.paths.iter().enumerate() {
        assert!(
            path.iter()
                .any(|c| px(c.x, c.y) == picture::robot_colour(r)),
            "robot {r}'s trail"
        );
    }
}

#[test]
fn animation_and_plots_are_written() {
    let dir = std::env::temp_dir().join(format!("essaim-pictures-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = rooms();
    let mut anim = Animation::new(s.grid.dims(), 25);
    let mut ts = TimeSeries::new(1);
    let run = Simulation::new(&s)
        .unwrap()
        .with_probe(&mut anim)
        .with_probe(&mut ts)
        .run();
    let end = ts.rows.last().unwrap().tick;
    assert!(end >= run.outcome.finished_ticks);
    assert_eq!(
        anim.frames() as u64,
        end / 25 + 1 + u64::from(!end.is_multiple_of(25))
    );
    let gif = dir.join("run.gif");
    anim.save_gif(&gif, 80).unwrap();
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    let series = [Series {
        label: "nearest".into(),
        points: ts.explored(),
    }];
    let png = dir.join("plot.png");
    picture::coverage_plot(&series, "rooms", &png).unwrap();
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let svg = dir.join("plot.svg");
    picture::coverage_plot(&series, "rooms", &svg).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("explored fraction") && text.contains("nearest") && text.contains("ticks")
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn an_html_replay_is_self_contained_and_holds_the_run() {
    let s = rooms();
    let mut replay = essaim::viewer::Replay::new(s.starts.len());
    let mut messages = essaim::viewer::Messages::new();
    let run = Simulation::new(&s)
        .unwrap()
        .with_probe(&mut replay)
        .with_trace(&mut messages)
        .run();
    let page = essaim::viewer::to_html(&s, &replay, Some(&messages), &run);
    // Opens from disk: nothing fetched.
    for outside in ["http://", "https://", "<script src", "<link", "@import"] {
        assert!(!page.contains(outside), "the page names {outside}");
    }
    let open = "<script id=\"data\" type=\"application/json\">";
    let from = page.find(open).unwrap() + open.len();
    let to = from + page[from..].find("</script>").unwrap();
    let d: serde_json::Value = serde_json::from_str(&page[from..to]).unwrap();
    let dims = s.grid.dims();
    assert_eq!(d["width"], dims.width);
    assert_eq!(d["end"], run.outcome.finished_ticks);
    // Each robot's track starts where it started and ends where it stands.
    let tracks = d["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), s.starts.len());
    for (r, t) in tracks.iter().enumerate() {
        // Entries after the first are steps from the one before.
        let mut t: Vec<i64> = t
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_i64().unwrap())
            .collect();
        for k in (4..t.len()).step_by(4) {
            for f in 0..3 {
                t[k + f] += t[k + f - 4];
            }
        }
        assert_eq!(
            (t[0], t[1], t[2]),
            (
                0,
                i64::from(s.starts[r].cell.x),
                i64::from(s.starts[r].cell.y)
            )
        );
        let n = t.len();
        let end = run.poses[r].cell;
        assert_eq!(
            (t[n - 3], t[n - 2]),
            (i64::from(end.x), i64::from(end.y)),
            "robot {r}"
        );
        // One entry per change of pose, in tick order.
        assert!(
            t.chunks(4)
                .collect::<Vec<_>>()
                .windows(2)
                .all(|w| w[0][0] < w[1][0])
        );
    }
    // Every reception, and every decision, is on the page.
    assert_eq!(
        d["rx"].as_array().unwrap().len() as u64,
        4 * run.outcome.messages_delivered
    );
    assert_eq!(
        d["decisions"].as_array().unwrap().len() as u64,
        7 * run.outcome.decisions
    );
    // What the swarm knew by the makespan is every reachable cell.
    let seen: Vec<i64> = d["seen"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    let reachable = d["reachable"].as_str().unwrap().as_bytes();
    let m = run.outcome.makespan_ticks.unwrap() as i64;
    let by_makespan = (0..dims.len())
        .filter(|&i| reachable[i] == b'1' && seen[i] >= 0 && seen[i] <= m)
        .count();
    assert_eq!(by_makespan as u64, run.outcome.reachable_cells);
    let before = (0..dims.len())
        .filter(|&i| reachable[i] == b'1' && seen[i] >= 0 && seen[i] < m)
        .count();
    assert!(
        (before as u64) < run.outcome.reachable_cells,
        "the last cell came at the makespan"
    );
}

/// The own maps a replay records, played back, are each robot's map: at
/// the end its final map, cell for cell, on a perfect and on a noisy run;
/// and a large map records as many robots as the budget allows.
#[test]
fn a_replay_records_each_robots_own_map_as_it_was() {
    use essaim::map::CellState;
    for noise in [0.0, 0.05] {
        let mut s = rooms();
        s.sensor.noise.false_free = noise;
        s.sensor.noise.false_obstacle = noise;
        s.recheck().unwrap();
        let mut replay = essaim::viewer::Replay::new(s.starts.len());
        let run = Simulation::new(&s).unwrap().with_probe(&mut replay).run();
        assert_eq!(replay.recorded_maps(), s.starts.len());
        let dims = s.grid.dims();
        for r in 0..s.starts.len() {
            let changes = replay.map_changes(r).unwrap();
            let mut state = vec![CellState::Unknown; dims.len()];
            for w in changes.windows(2) {
                assert!(w[0].0 <= w[1].0, "in tick order");
            }
            for &(_, i, st) in changes {
                state[i as usize] = st;
            }
            for (i, st) in state.iter().enumerate() {
                assert_eq!(
                    *st,
                    run.maps[r].get_index(i),
                    "robot {r}, cell {i}, noise {noise}"
                );
            }
            // A robot knows its start cell from tick 0, and learns the
            // rest as it goes.
            assert_eq!(changes[0].0, 0);
            assert!(changes.last().unwrap().0 > 10);
        }
    }
    let s = Scenario::from_map_file(
        common::root().join("tests/data/movingai/Berlin_1_256.map"),
        20,
        None,
    )
    .unwrap();
    let mut s = s;
    s.max_ticks = 30;
    let mut replay = essaim::viewer::Replay::new(s.starts.len());
    Simulation::new(&s).unwrap().with_probe(&mut replay).run();
    assert_eq!(
        replay.recorded_maps(),
        essaim::viewer::MAX_MAP_CELLS / (256 * 256)
    );
    assert!(replay.map_changes(15).is_some() && replay.map_changes(16).is_none());
}

/// Lost receptions reach the replay as side information: as many as the
/// outcome counts dropped, each to a robot that did not hear that send,
/// and the trace (its hash) is the same whether a sink takes them or not.
#[test]
fn a_replay_lists_the_receptions_the_radio_lost_without_changing_the_trace() {
    let mut s = rooms();
    s.comm.loss = essaim::world::Loss::Constant(0.3);
    s.recheck().unwrap();
    let mut messages = essaim::viewer::Messages::new();
    let with = Simulation::new(&s)
        .unwrap()
        .with_trace(&mut messages)
        .run()
        .outcome;
    let without = Simulation::new(&s).unwrap().run().outcome;
    assert_eq!(with.trace_hash, without.trace_hash);
    let (kept, left_out) = messages.lost_receptions();
    assert_eq!(left_out, 0);
    assert_eq!(kept as u64, with.messages_dropped);
    assert!(with.messages_dropped > 100, "{}", with.messages_dropped);
    // Each loss is a robot that did not hear that send.
    #[derive(Default)]
    struct Both(Vec<essaim::trace::TraceEvent>, Vec<(u64, u32, u32)>);
    impl essaim::trace::TraceSink for Both {
        fn record(&mut self, e: &essaim::trace::TraceEvent) {
            self.0.push(e.clone());
        }
        fn lost(&mut self, tick: u64, from: u32, to: &[u32]) {
            self.1.extend(to.iter().map(|&r| (tick, from, r)));
        }
    }
    let mut both = Both::default();
    Simulation::new(&s).unwrap().with_trace(&mut both).run();
    assert_eq!(both.1.len() as u64, with.messages_dropped);
    let heard: std::collections::BTreeSet<(u64, u32, u32)> = both
        .0
        .iter()
        .filter_map(|e| match *e {
            essaim::trace::TraceEvent::Receive {
                tick, robot, from, ..
            } => Some((tick, from, robot)),
            _ => None,
        })
        .collect();
    for &(t, f, r) in &both.1 {
        assert_ne!(f, r);
        assert!(
            !heard.contains(&(t + s.comm.latency, f, r)),
            "{t} {f} → {r}"
        );
    }
}

#[test]
fn a_gif_streamed_as_the_run_goes_is_the_gif_of_the_frames_kept() {
    let s = rooms();
    let dir = std::env::temp_dir().join(format!("essaim-gif-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (kept_path, streamed_path) = (dir.join("kept.gif"), dir.join("streamed.gif"));
    let mut kept = Animation::new(s.grid.dims(), 9);
    let mut streamed = Animation::streaming_gif(s.grid.dims(), 9, &streamed_path, 80).unwrap();
    Simulation::new(&s)
        .unwrap()
        .with_probe(&mut kept)
        .with_probe(&mut streamed)
        .run();
    kept.save_gif(&kept_path, 80).unwrap();
    assert!(
        streamed.save_gif(&kept_path, 80).is_err(),
        "its frames are in its file"
    );
    assert_eq!(streamed.frames(), kept.frames());
    assert_eq!(streamed.finish().unwrap(), kept.frames());
    let (a, b) = (
        std::fs::read(&kept_path).unwrap(),
        std::fs::read(&streamed_path).unwrap(),
    );
    assert!(a.len() > 1000 && a.starts_with(b"GIF89a"));
    assert_eq!(a, b);
    std::fs::remove_dir_all(dir).ok();
}

/// A name written to break out of the page's markup (a comment opened
/// inside the data's script element, a closing tag, the template's own
/// markers) is shown as text and the page's data still reads back.
#[test]
fn a_hostile_scenario_name_stays_text_in_the_replay_page() {
    let mut s = rooms();
    let name = "<!--<script>x</script>{{DATA}}{{TITLE}}&'\"";
    s.name = name.to_string();
    let mut replay = essaim::viewer::Replay::new(s.starts.len());
    let run = Simulation::new(&s).unwrap().with_probe(&mut replay).run();
    let page = essaim::viewer::to_html(&s, &replay, None, &run);
    assert_eq!(page.matches("<script").count(), 2, "the page's own two");
    assert!(!page.contains("<!--<script>"));
    assert!(page.contains(
        "<title>essaim replay: &lt;!--&lt;script&gt;x&lt;/script&gt;{{DATA}}{{TITLE}}&amp;&#39;&quot;</title>"
    ));
    let open = "<script id=\"data\" type=\"application/json\">";
    let from = page.find(open).unwrap() + open.len();
    let data = &page[from..from + page[from..].find("</script>").unwrap()];
    assert!(!data.contains('<'));
    let d: serde_json::Value = serde_json::from_str(data).unwrap();
    assert_eq!(d["name"], name);
}

/// Names a terminal or a spreadsheet would execute are refused, with what
/// was wrong; a map file's name is made safe instead.
#[test]
fn names_that_a_terminal_or_a_spreadsheet_would_run_are_refused() {
    let room = "map: Inline([\"#####\", \"#...#\", \"#####\"]), robots: At([(1, 1)])";
    for (name, expect) in [
        ("red\u{1b}[31m", "control character U+001B"),
        ("=HYPERLINK(\"x\")", "takes for a formula"),
        ("@SUM(A1)", "takes for a formula"),
    ] {
        let text = format!("Scenario(name: {name:?}, {room})");
        let e = Scenario::from_ron(&text, "n.ron", std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "{name:?}: {e}");
    }
    let dir = std::env::temp_dir().join(format!("essaim-names-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map = dir.join("=cmd\u{1b}.map");
    std::fs::write(&map, "type octile\nheight 1\nwidth 3\nmap\n...\n").unwrap();
    let s = Scenario::from_map_file(&map, 1, None).unwrap();
    assert_eq!(s.name, "_=cmd_");
    std::fs::remove_dir_all(dir).ok();
}
