//! The binary as a user meets it: the README's commands, bare maps, JSON
//! output, and bad input that ends in a message and exit code 1.

use std::process::{Command, Output};

fn essaim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_essaim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn no_argument_runs_the_built_in_scenario() {
    let o = Command::new(env!("CARGO_BIN_EXE_essaim"))
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("completed (complete)"), "{out}");
    assert!(out.contains("trace hash"), "{out}");
}

#[test]
fn json_has_the_documented_keys() {
    let o = essaim(&["run", "scenarios/rooms.ron", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "scenario",
        "strategy",
        "seed",
        "robots",
        "completed",
        "reason",
        "makespan_ticks",
        "finished_ticks",
        "explored_fraction",
        "total_distance",
        "messages_sent",
        "messages_delivered",
        "bytes_sent",
        "trace_hash",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["completed"], true);
    assert_eq!(v["reason"], "complete");
}

#[test]
fn a_bare_moving_ai_map_runs_with_robots_and_start() {
    let o = essaim(&[
        "run",
        "tests/data/movingai/maze-32-32-4.map",
        "--robots",
        "3",
        "--start",
        "2,1",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["robots"], 3);
    assert_eq!(v["explored_fraction"], 1.0);
    assert_eq!(v["completed"], true);
}

#[test]
fn overrides_change_the_run() {
    let a = essaim(&["run", "scenarios/maze.ron", "--format", "json"]);
    let b = essaim(&[
        "run",
        "scenarios/maze.ron",
        "--format",
        "json",
        "--seed",
        "5",
        "--robots",
        "2",
    ]);
    let va: serde_json::Value = serde_json::from_str(&stdout(&a)).unwrap();
    let vb: serde_json::Value = serde_json::from_str(&stdout(&b)).unwrap();
    assert_eq!(vb["seed"], 5);
    assert_eq!(vb["robots"], 2);
    assert_ne!(va["trace_hash"], vb["trace_hash"]);
}

#[test]
fn trace_file_has_one_json_object_per_event() {
    let path = std::env::temp_dir().join(format!("essaim-trace-{}.jsonl", std::process::id()));
    let o = essaim(&[
        "run",
        "scenarios/corridor.ron",
        "--format",
        "json",
        "--trace",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len() as u64, v["events"].as_u64().unwrap());
    let kinds: std::collections::BTreeSet<&str> =
        lines.iter().map(|l| l["event"].as_str().unwrap()).collect();
    for k in ["order", "ack", "observe", "send", "receive", "note", "end"] {
        assert!(kinds.contains(k), "no {k} event");
    }
    assert!(text.contains("\"decision\""));
    std::fs::remove_file(path).ok();
}

#[test]
fn render_and_validate() {
    let o = essaim(&["render", "scenarios/t_junction.ron"]);
    assert!(o.status.success());
    let map = stdout(&o);
    assert!(
        map.contains('0') && map.contains('1') && map.contains('#'),
        "{map}"
    );
    let o = essaim(&["validate", "scenarios/maze.ron"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("ok"));
}

#[test]
fn bad_input_exits_1_with_a_message_and_no_panic() {
    let cases: &[(&[&str], &str)] = &[
        (&["validate", "tests/data/bad/syntax.ron"], "syntax.ron:8:"),
        (
            &["run", "tests/data/bad/nope.ron"],
            "cannot read tests/data/bad/nope.ron",
        ),
        (
            &[
                "run",
                "tests/data/movingai/maze-32-32-4.map",
                "--start",
                "0,0",
            ],
            "is an obstacle",
        ),
        (
            &[
                "run",
                "tests/data/movingai/maze-32-32-4.map",
                "--start",
                "500,3",
            ],
            "outside the 32x32 map",
        ),
        (
            &["run", "scenarios/maze.ron", "--strategy", "bogus"],
            "valid strategies: nearest",
        ),
        (
            &["run", "scenarios/maze.ron", "--start", "1;1"],
            "expected X,Y",
        ),
        (
            &["run", "tests/data/bad/badchar.map"],
            "badchar.map: map line 6: column 3",
        ),
    ];
    for (args, expect) in cases {
        let o = essaim(args);
        let err = stderr(&o);
        assert_eq!(
            o.status.code(),
            Some(if args.contains(&"1;1") { 2 } else { 1 }),
            "{args:?}: {err}"
        );
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn strategies_lists_every_registered_name() {
    let o = essaim(&["strategies"]);
    assert!(o.status.success());
    let out = stdout(&o);
    for name in crate::common::strategies() {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} missing:\n{out}"
        );
    }
}

#[test]
fn compare_json_has_the_documented_keys() {
    let o = essaim(&[
        "compare",
        "scenarios/t_junction.ron",
        "--strategies",
        "nearest,minpos,random",
        "--seeds",
        "3",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        for key in [
            "strategy",
            "runs",
            "completed",
            "makespan_mean",
            "makespan_ci95",
            "distance_mean",
            "messages_mean",
        ] {
            assert!(r.get(key).is_some(), "missing {key}");
        }
        assert_eq!(r["runs"], 3);
    }
    assert_eq!(rows[1]["strategy"], "minpos");
    let csv = stdout(&essaim(&[
        "compare",
        "scenarios/t_junction.ron",
        "--strategies",
        "nearest",
        "--seeds",
        "2",
        "--format",
        "csv",
    ]));
    assert!(
        csv.starts_with("strategy,runs,completed,makespan_mean"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 2);
}

#[test]
fn compare_rejects_an_unknown_strategy_listing_the_valid_ones() {
    let o = essaim(&[
        "compare",
        "scenarios/maze.ron",
        "--strategies",
        "minpos,bogus",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("unknown strategy `bogus`") && err.contains("hungarian"),
        "{err}"
    );
}

#[test]
fn compare_protocols_and_loss() {
    let o = essaim(&[
        "compare",
        "scenarios/t_junction.ron",
        "--protocols",
        "delta,anti-entropy",
        "--loss",
        "0,0.5",
        "--seeds",
        "2",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[3]["protocol"], "anti-entropy");
    assert_eq!(rows[3]["loss"], 0.5);
    assert!(rows[3]["dropped_mean"].as_f64().unwrap() > 0.0);
    let bad = essaim(&[
        "compare",
        "scenarios/t_junction.ron",
        "--protocols",
        "smoke-signals",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(
        stderr(&bad)
            .contains("valid protocols: delta, full, buffer, radius, nack, ack, anti-entropy")
    );
}

#[test]
fn radio_and_isolation_flags() {
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "scenarios/border.ron", "--format", "json"];
        args.extend_from_slice(extra);
        let o = essaim(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()
    };
    // The file turns isolation on; --isolation-ticks 0 turns it off, and
    // the robots then explore their arms without coming back.
    let on = run(&[]);
    let off = run(&["--isolation-ticks", "0"]);
    assert!(on["makespan_ticks"].as_u64() > off["makespan_ticks"].as_u64());
    let relayed = run(&["--relay-hops", "2", "--range", "6"]);
    assert!(relayed["messages_relayed"].as_u64().unwrap() > 0);
    assert_eq!(off["messages_relayed"], 0);
    // --protocol (one) is --protocols with one name.
    let o = essaim(&[
        "compare",
        "scenarios/t_junction.ron",
        "--protocol",
        "nack",
        "--loss",
        "0.3",
        "--seeds",
        "2",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["protocol"], "nack");
    for key in ["final_divergence", "mean_divergence", "bytes_mean"] {
        assert!(rows[0][key].is_number(), "{key}");
    }
}

#[test]
fn generate_writes_a_map_that_runs_and_is_the_same_for_the_same_seed() {
    let dir = std::env::temp_dir().join(format!("essaim-generate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("maze.map");
    let f = file.to_str().unwrap();
    let o = essaim(&[
        "generate", "maze", "--width", "41", "--height", "21", "--seed", "5", "--out", f,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("41x21 maze map"), "{}", stderr(&o));
    let again = essaim(&[
        "generate", "maze", "--width", "41", "--height", "21", "--seed", "5",
    ]);
    assert_eq!(stdout(&again), std::fs::read_to_string(&file).unwrap());
    let other = essaim(&[
        "generate", "maze", "--width", "41", "--height", "21", "--seed", "6",
    ]);
    assert_ne!(stdout(&other), stdout(&again));
    let run = essaim(&["run", f, "--robots", "3", "--format", "json"]);
    assert!(run.status.success(), "{}", stderr(&run));
    let v: serde_json::Value = serde_json::from_str(&stdout(&run)).unwrap();
    assert_eq!(v["completed"], true);
    let before = std::fs::read(&file).unwrap();
    let txt = dir.join("maze.txt");
    for (args, expect) in [
        (vec!["generate", "maze", "--width", "1"], "too small"),
        (
            vec!["generate", "maze", "--seed", "9", "--out", f],
            "exists: give --force",
        ),
        (
            vec!["generate", "maze", "--out", txt.to_str().unwrap()],
            "expected a .map file",
        ),
        (
            vec![
                "generate",
                "random",
                "--width",
                "3",
                "--height",
                "2",
                "--density",
                "0.999",
            ],
            "no free cell",
        ),
    ] {
        let bad = essaim(&args);
        assert_eq!(bad.status.code(), Some(1), "{args:?}");
        assert!(stderr(&bad).contains(expect), "{args:?}: {}", stderr(&bad));
    }
    assert_eq!(std::fs::read(&file).unwrap(), before, "not replaced");
    assert!(!txt.exists());
    let forced = essaim(&["generate", "maze", "--seed", "9", "--out", f, "--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert_ne!(std::fs::read(&file).unwrap(), before);
    std::fs::remove_dir_all(&dir).ok();
}

/// A reader that has gone before the output (`essaim run … | head`) ends
/// every printing command quietly: status 0, nothing on stderr (no panic
/// "failed printing to stdout: Broken pipe").
#[test]
fn a_closed_pipe_ends_quietly() {
    let commands: &[&[&str]] = &[
        &["run", "scenarios/maze.ron"],
        &["run", "scenarios/maze.ron", "--format", "json"],
        &["strategies"],
        &["validate", "scenarios/maze.ron"],
        &["render", "scenarios/maze.ron"],
        &["generate", "maze", "--width", "301", "--height", "301"],
        &[
            "compare",
            "scenarios/rooms.ron",
            "--seeds",
            "1",
            "--strategies",
            "nearest",
        ],
    ];
    for args in commands {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = Command::new(env!("CARGO_BIN_EXE_essaim"))
            .args(*args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(writer)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {:?} {}",
            o.status,
            stderr(&o)
        );
        assert_eq!(stderr(&o), "", "{args:?}");
    }
}

/// Hostile numbers on the command line get a message and status 1 (issue
/// 12: `--seeds 2^64-1` panicked "capacity overflow", `--idle-exit=1e300`
/// panicked converting to a duration).
#[test]
fn hostile_numbers_are_refused() {
    for (args, expect) in [
        (
            &[
                "compare",
                "scenarios/rooms.ron",
                "--seeds",
                "18446744073709551615",
            ][..],
            "expected a number of seeds from 1 to 1000000",
        ),
        (
            &["serve", "scenarios/rooms.ron", "--idle-exit=1e300"][..],
            "--idle-exit 1e300: expected a number of seconds above 0",
        ),
        (
            &["serve", "scenarios/rooms.ron", "--idle-exit=-1"][..],
            "--idle-exit -1.0: expected",
        ),
    ] {
        let o = essaim(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
}

/// Outputs never clobber, a strategy listed twice is refused, ports never
/// wrap, `--every 0` is refused: each before anything runs or is written.
#[test]
fn outputs_and_flags_that_would_lose_work_are_refused() {
    let dir = std::env::temp_dir().join(format!("essaim-clobber-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let victim = dir.join("victim.ron");
    std::fs::copy("scenarios/rooms.ron", &victim).unwrap();
    let v = victim.to_str().unwrap().to_string();
    let f = dir.join("F").to_str().unwrap().to_string();
    let png = dir.join("a.png").to_str().unwrap().to_string();
    let txt = dir.join("p.txt").to_str().unwrap().to_string();
    // Links to the input, and a link to an output not written yet.
    let link = dir.join("link.ron");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let hard = dir.join("hard.ron");
    std::fs::hard_link(&victim, &hard).unwrap();
    let out_lnk = dir.join("out.lnk");
    std::os::unix::fs::symlink("out.csv", &out_lnk).unwrap();
    let (link, hard) = (link.display().to_string(), hard.display().to_string());
    let out_csv = dir.join("out.csv").display().to_string();
    let out_lnk = out_lnk.display().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["run", &v, "--csv", &f, "--trace", &f],
            "--trace and --csv both name",
        ),
        (
            vec!["run", &v, "--png", &png, "--plot", &png],
            "--png and --plot both name",
        ),
        (vec!["run", &v, "--csv", &v], "is an input of this command"),
        (vec!["run", &v, "--plot", &txt], "expected .png or .svg"),
        (vec!["run", &v, "--every", "0"], "--every 0"),
        (vec!["compare", &v, "--plot", &txt], "expected .png or .svg"),
        (
            vec!["plot", "scenarios", "--out", &txt],
            "expected .png or .svg",
        ),
        (
            vec![
                "compare",
                &v,
                "--strategies",
                "nearest,nearest",
                "--seeds",
                "2",
            ],
            "lists `nearest` twice",
        ),
        (
            vec!["compare", &v, "--protocols", "delta,full,delta"],
            "list `delta` twice",
        ),
        (vec!["compare", &v, "--loss", "0.1,0.1"], "list 0.1 twice"),
        (
            vec!["run", &v, "--csv", &link],
            "is an input of this command",
        ),
        (
            vec!["run", &v, "--trace", &hard],
            "is an input of this command",
        ),
        (
            vec!["run", &v, "--csv", &out_csv, "--trace", &out_lnk],
            "--trace and --csv both name",
        ),
        (
            vec!["serve", &v, "--host-base", "127.0.0.1", "--port", "65534"],
            "beyond 65535",
        ),
        (
            vec!["serve", &v, "--host-base", "127.0.0.1", "--port", "0"],
            "--port 0 with --host-base and 4 robots",
        ),
    ];
    let pgm = dir.join("bare.pgm");
    std::fs::write(&pgm, b"P5\n2 2\n255\n\x00\xff\xff\x00").unwrap();
    let pgm = pgm.to_str().unwrap().to_string();
    let cases: Vec<(Vec<&str>, &str)> = cases
        .into_iter()
        .chain([
            (
                vec!["run", &v, "--cell-size", "2"],
                "--cell-size applies to bare image maps",
            ),
            (
                vec![
                    "run",
                    "tests/data/movingai/64room_005.map",
                    "--cell-size",
                    "0",
                ],
                "--cell-size 0",
            ),
            (vec!["run", &pgm], "a bare .pgm image"),
        ])
        .collect();
    for (args, expect) in cases {
        let o = essaim(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(
        std::fs::read(&victim).unwrap(),
        std::fs::read("scenarios/rooms.ron").unwrap(),
        "the input is intact"
    );
    assert!(!dir.join("F").exists() && !dir.join("p.txt").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_peer_settings_switch_off_one_at_a_time_from_the_command_line() {
    let makespan = |extra: &[&str]| {
        let mut args = vec!["run", "scenarios/peers/maze33-4.ron", "--format", "json"];
        args.extend_from_slice(extra);
        let o = essaim(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        v["makespan_ticks"].as_u64().unwrap()
    };
    // As shipped: the peer's 138 rounds; each switch gives another run.
    assert_eq!(makespan(&[]), 138);
    assert_eq!(makespan(&["--path-ties", "headings"]), 169);
    assert_ne!(makespan(&["--robots-as-obstacles=false"]), 138);
    assert_ne!(makespan(&["--max-move", "none"]), 138);
    assert_ne!(
        makespan(&["--targets", "cells", "--unknown-cost", "none"]),
        138
    );
    // Aiming at unknown cells needs optimistic planning: said, not run.
    let o = essaim(&[
        "run",
        "scenarios/peers/maze33-4.ron",
        "--unknown-cost",
        "none",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--unknown-cost 1"), "{}", stderr(&o));
    let o = essaim(&["run", "scenarios/peers/maze33-4.ron", "--max-move", "some"]);
    assert!(
        stderr(&o).contains("expected a whole number or none"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_short_run_off_a_terminal_writes_no_progress() {
    // Standard error here is a pipe: a progress line would come after a
    // minute; a run of a second must leave standard error empty (scripts
    // read it for errors), with or without --quiet.
    for quiet in [false, true] {
        let mut args = vec!["run", "scenarios/rooms.ron"];
        if quiet {
            args.push("--quiet");
        }
        let o = essaim(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(stderr(&o), "", "--quiet {quiet}");
        assert!(stdout(&o).contains("trace hash"));
    }
}
