//! Sweeps: byte-identical files whatever the thread count, shards that
//! merge into the unsharded result, resumption that skips finished runs.

use essaim::sweep::{self, RunOptions, Shard, Sweep};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("essaim-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep_file(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = format!(
        "Sweep(scenarios: [{:?}, {:?}], strategies: [\"nearest\", \"minpos\"], robots: [2, 3], seeds: 3)",
        scen.join("corridor.ron"),
        scen.join("maze.ron")
    );
    let p = dir.join("s.ron");
    std::fs::write(&p, text).unwrap();
    p
}

fn opts(out: PathBuf, jobs: usize, shard: Option<Shard>) -> RunOptions {
    RunOptions {
        out,
        jobs,
        shard,
        on_progress: None,
    }
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

#[test]
fn threads_shards_and_resume_give_the_same_files() {
    let base = tmp("main");
    let sw = Sweep::from_file(&sweep_file(&base)).unwrap();
    assert_eq!(sw.jobs.len(), 2 * 2 * 2 * 3);
    let one = base.join("one");
    let r = sweep::run(&sw, &opts(one.clone(), 1, None)).unwrap();
    assert_eq!((r.ran, r.skipped), (24, 0));
    assert!(r.rows.iter().all(|row| row.completed));
    let two = base.join("two");
    sweep::run(&sw, &opts(two.clone(), 2, None)).unwrap();
    // Far more threads than cores or jobs: capped, rather than one thread
    // per job asked for.
    let many = base.join("many");
    sweep::run(&sw, &opts(many.clone(), 100_000, None)).unwrap();
    assert_eq!(
        read(&one.join("results.csv")),
        read(&many.join("results.csv"))
    );
    assert_eq!(
        read(&one.join("results.csv")),
        read(&two.join("results.csv"))
    );
    assert_eq!(
        read(&one.join("summary.csv")),
        read(&two.join("summary.csv"))
    );
    // Three shards, merged.
    let shards: Vec<PathBuf> = (1..=3).map(|k| base.join(format!("shard{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        let r = sweep::run(&sw, &opts(d.clone(), 2, Some(Shard { k: k + 1, n: 3 }))).unwrap();
        assert_eq!(r.ran, 8);
    }
    let merged = base.join("merged");
    // A missing shard is refused (rather than writing part of the rows
    // and exiting 0), unless partial.
    let e = sweep::merge(&shards[..2], &merged, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("shard 3/3 missing"), "{e}");
    let r = sweep::merge(&shards[..2], &base.join("partial"), true).unwrap();
    assert_eq!(r.rows.len(), 16);
    // A shard cut short (its last row lost) is refused too.
    let cut = base.join("cut");
    std::fs::create_dir_all(&cut).unwrap();
    for f in ["manifest.ron", "results.csv"] {
        std::fs::copy(shards[2].join(f), cut.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(cut.join("results.csv")).unwrap();
    let keep: Vec<&str> = text.lines().collect();
    std::fs::write(
        cut.join("results.csv"),
        keep[..keep.len() - 1].join("\n") + "\n",
    )
    .unwrap();
    let e = sweep::merge(
        &[shards[0].clone(), shards[1].clone(), cut],
        &base.join("m2"),
        false,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("hold 23 of the sweep's 24 runs"), "{e}");
    sweep::merge(&shards, &merged, false).unwrap();
    assert_eq!(
        read(&one.join("results.csv")),
        read(&merged.join("results.csv"))
    );
    assert_eq!(
        read(&one.join("summary.csv")),
        read(&merged.join("summary.csv"))
    );
    // Resume: a directory holding one shard's runs only does the others.
    let resumed = shards[1].clone();
    let r = sweep::run(&sw, &opts(resumed.clone(), 2, None)).unwrap();
    assert_eq!((r.ran, r.skipped), (16, 8));
    assert_eq!(
        read(&one.join("results.csv")),
        read(&resumed.join("results.csv"))
    );
    // Nothing left to do the second time.
    let r = sweep::run(&sw, &opts(resumed, 1, None)).unwrap();
    assert_eq!((r.ran, r.skipped), (0, 24));
    std::fs::remove_dir_all(base).ok();
}

#[test]
fn a_truncated_results_file_loses_only_its_last_line() {
    let base = tmp("trunc");
    let sw = Sweep::from_file(&sweep_file(&base)).unwrap();
    let out = base.join("out");
    sweep::run(&sw, &opts(out.clone(), 2, Some(Shard { k: 1, n: 2 }))).unwrap();
    let full = read(&out.join("results.csv"));
    // Cut the file in the middle of its last line, as a killed run would.
    let cut = full.len() - 7;
    std::fs::write(out.join("results.csv"), &full[..cut]).unwrap();
    let r = sweep::run(&sw, &opts(out.clone(), 2, None)).unwrap();
    assert_eq!(r.skipped, 11, "the partial row is run again");
    assert_eq!(r.rows.len(), 24);
    std::fs::remove_dir_all(base).ok();
}

#[test]
fn bad_sweeps_say_what_is_wrong() {
    let base = tmp("bad");
    std::fs::create_dir_all(&base).unwrap();
    let p = base.join("b.ron");
    let rooms = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/rooms.ron");
    for (text, expect) in [
        (
            "Sweep(scenarios: [], strategies: [\"nearest\"], seeds: 2)",
            "at least one scenario",
        ),
        (
            "Sweep(scenarios: [\"x.ron\"], strategies: [\"nope\"], seeds: 2)",
            "unknown strategy `nope`",
        ),
        (
            "Sweep(scenarios: [\"x.ron\"], strategies: [\"nearest\"], seeds: 0)",
            "seeds is 0",
        ),
        (
            "Sweep(scenarios: [\"missing.ron\"], strategies: [\"nearest\"], seeds: 1)",
            "cannot read",
        ),
        ("Sweep(scenario: [])", "b.ron:1:7"),
        // The same scenario twice: refused, since rows are keyed by name and
        // which half were kept would depend on thread timing.
        (
            &format!(
                "Sweep(scenarios: [{rooms:?}, {rooms:?}], strategies: [\"nearest\"], seeds: 1)"
            ),
            "are both named `rooms`",
        ),
        (
            &format!(
                "Sweep(scenarios: [{rooms:?}], strategies: [\"nearest\", \"nearest\"], seeds: 1)"
            ),
            "strategies lists \"nearest\" twice",
        ),
        // 2^64 jobs must be refused, not listed up front.
        (
            &format!(
                "Sweep(scenarios: [{rooms:?}], strategies: [\"nearest\"], seeds: 18446744073709551615)"
            ),
            "at most 1000000",
        ),
    ] {
        std::fs::write(&p, text).unwrap();
        let e = Sweep::from_file(&p).unwrap_err().to_string();
        assert!(e.contains(expect), "{text}: {e}");
    }
    assert!(
        "0/3".parse::<Shard>().is_err()
            && "4/3".parse::<Shard>().is_err()
            && "2/3".parse::<Shard>().is_ok()
    );
    std::fs::remove_dir_all(base).ok();
}

#[test]
fn protocols_and_loss_are_swept_too() {
    let base = tmp("radio");
    std::fs::create_dir_all(&base).unwrap();
    let scen = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join("t_junction.ron");
    let text = format!(
        "Sweep(scenarios: [{scen:?}], strategies: [\"nearest\"], protocols: [\"delta\", \"anti-entropy\"], loss: [0.0, 0.5], seeds: 2)"
    );
    let p = base.join("s.ron");
    std::fs::write(&p, text).unwrap();
    let sw = Sweep::from_file(&p).unwrap();
    assert_eq!(sw.jobs.len(), 8);
    let a = sweep::run(&sw, &opts(base.join("a"), 1, None)).unwrap();
    sweep::run(&sw, &opts(base.join("b"), 2, None)).unwrap();
    assert_eq!(
        read(&base.join("a/results.csv")),
        read(&base.join("b/results.csv"))
    );
    assert_eq!(a.summary.len(), 4, "one line per (protocol, loss)");
    assert!(
        a.rows
            .iter()
            .any(|r| r.protocol == "anti-entropy" && r.loss == Some(0.5) && r.messages_dropped > 0)
    );
    std::fs::write(&p, "Sweep(scenarios: [\"x.ron\"], strategies: [\"nearest\"], protocols: [\"pigeon\"], seeds: 1)").unwrap();
    assert!(
        Sweep::from_file(&p)
            .unwrap_err()
            .to_string()
            .contains("unknown protocol `pigeon`")
    );
    std::fs::remove_dir_all(base).ok();
}

#[test]
fn team_size_plots_come_from_several_sweep_directories() {
    // Two sweeps of one study, the team sizes run apart, and one run in
    // both (a run found twice counts once): one line per (scenario,
    // strategy), points by team size, means over the seeds.
    let base = tmp("team");
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let write = |name: &str, robots: &str| {
        let p = base.join(format!("{name}.ron"));
        std::fs::create_dir_all(&base).unwrap();
        std::fs::write(
            &p,
            format!(
                "Sweep(scenarios: [{:?}], strategies: [\"nearest\", \"greedy\"], robots: [{robots}], seeds: 2)",
                scen.join("maze.ron")
            ),
        )
        .unwrap();
        let out = base.join(name);
        sweep::run(&Sweep::from_file(&p).unwrap(), &opts(out.clone(), 1, None)).unwrap();
        out
    };
    let small = write("small", "4, 1");
    let large = write("large", "4, 8");
    let mut rows = sweep::read_results(&small.join("results.csv")).unwrap();
    let keys: std::collections::BTreeSet<String> = rows.iter().map(|r| r.key()).collect();
    let more = sweep::read_results(&large.join("results.csv")).unwrap();
    rows.extend(more.into_iter().filter(|r| !keys.contains(&r.key())));
    assert_eq!(rows.len(), 2 * 3 * 2);
    let lines = sweep::team_size_lines(&sweep::summarise(&rows));
    let labels: Vec<&str> = lines.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(labels, ["maze · nearest", "maze · greedy"]);
    for (label, pts) in &lines {
        let robots: Vec<usize> = pts.iter().map(|p| p.0).collect();
        assert_eq!(robots, [1, 4, 8], "{label}: sorted by team size");
        let strategy = label.rsplit(' ').next().unwrap();
        for &(n, mean, _) in pts {
            let runs: Vec<f64> = rows
                .iter()
                .filter(|r| r.strategy == strategy && r.robots == n)
                .map(|r| r.makespan_ticks.unwrap() as f64)
                .collect();
            assert_eq!(runs.len(), 2);
            assert_eq!(mean, runs.iter().sum::<f64>() / 2.0, "{label} at {n}");
        }
    }
    // The command: a PNG a person can open, the summary it is made of,
    // and clear refusals.
    let png = base.join("team.png");
    let bin = env!("CARGO_BIN_EXE_essaim");
    let o = std::process::Command::new(bin)
        .args([
            "plot",
            small.to_str().unwrap(),
            large.to_str().unwrap(),
            "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("12 runs, 2 lines: plot written to"), "{out}");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (900, 560));
    let o = std::process::Command::new(bin)
        .args(["plot", base.to_str().unwrap(), "--out"])
        .arg(base.join("x.png"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no results.csv"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn progress_tells_each_run_from_start_to_end_and_changes_no_result() {
    use std::sync::{Arc, Mutex};
    #[derive(Debug, PartialEq)]
    enum Seen {
        Started(usize, u64),
        Running(usize, u64),
        Finished(usize, u64, u64),
    }
    let base = tmp("progress");
    let sw = Sweep::from_file(&sweep_file(&base)).unwrap();
    let plain = base.join("plain");
    sweep::run(&sw, &opts(plain.clone(), 2, None)).unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = seen.clone();
    let watched = base.join("watched");
    let o = RunOptions {
        on_progress: Some(Box::new(move |p: &sweep::Progress<'_>| {
            let e = match *p {
                sweep::Progress::Started { job, total } => Seen::Started(job.index, total),
                sweep::Progress::Running { job, at } => Seen::Running(job.index, at.tick),
                sweep::Progress::Finished {
                    job,
                    row,
                    done,
                    total,
                } => {
                    assert_eq!(row.job, job.index);
                    Seen::Finished(job.index, done, total)
                }
            };
            log.lock().unwrap().push(e);
        })),
        ..opts(watched.clone(), 2, None)
    };
    sweep::run(&sw, &o).unwrap();
    assert_eq!(
        read(&plain.join("results.csv")),
        read(&watched.join("results.csv"))
    );
    let seen = seen.lock().unwrap();
    let total = sw.jobs.len() as u64;
    let done: Vec<u64> = seen
        .iter()
        .filter_map(|e| match e {
            Seen::Finished(_, d, t) => Some((*d, *t)),
            _ => None,
        })
        .map(|(d, t)| {
            assert_eq!(t, total);
            d
        })
        .collect();
    assert_eq!(done, (1..=total).collect::<Vec<_>>(), "runs done count up");
    for j in &sw.jobs {
        let mine: Vec<&Seen> = seen
            .iter()
            .filter(|e| match e {
                Seen::Started(k, _) | Seen::Running(k, _) | Seen::Finished(k, ..) => *k == j.index,
            })
            .collect();
        assert_eq!(
            mine.first(),
            Some(&&Seen::Started(j.index, total)),
            "job {}",
            j.index
        );
        assert!(
            matches!(mine.last(), Some(Seen::Finished(..))),
            "job {}",
            j.index
        );
        let ticks: Vec<u64> = mine
            .iter()
            .filter_map(|e| match e {
                Seen::Running(_, t) => Some(*t),
                _ => None,
            })
            .collect();
        assert!(
            !ticks.is_empty(),
            "job {}: no progress while it ran",
            j.index
        );
        assert!(ticks.windows(2).all(|w| w[0] < w[1]));
        assert!(ticks.iter().all(|&t| t >= sweep::PROGRESS_TICKS));
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn the_command_off_a_terminal_writes_a_line_per_finished_run() {
    // Standard error is a pipe here: no bar, but each finished run on a
    // line of its own (a sweep in a log file must not be silent); results
    // on standard output; nothing at all on standard error with --quiet.
    let base = tmp("cli-lines");
    let file = sweep_file(&base);
    let bin = env!("CARGO_BIN_EXE_essaim");
    let run = |out: &str, quiet: bool| {
        let mut c = std::process::Command::new(bin);
        c.arg("sweep").arg(&file).arg("--out").arg(base.join(out));
        if quiet {
            c.arg("--quiet");
        }
        c.output().unwrap()
    };
    let o = run("loud", false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("essaim sweep: ["))
        .collect();
    assert_eq!(lines.len(), 24, "{err}");
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("essaim sweep: [24/24] ")),
        "{err}"
    );
    assert!(
        lines
            .iter()
            .all(|l| l.contains(" robots, seed ") && l.contains("makespan")),
        "{err}"
    );
    assert!(
        !err.contains('\r'),
        "no terminal control off a terminal: {err:?}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("24 runs done"));
    let o = run("quiet", true);
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stderr), "");
    let _ = std::fs::remove_dir_all(&base);
}

/// `results.csv` is the outcome flattened: every outcome field but the
/// per-robot rows is a column, and each row holds its run's values.
#[test]
fn a_row_is_its_runs_outcome_without_the_robots() {
    let base = tmp("row");
    std::fs::create_dir_all(&base).unwrap();
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let p = base.join("s.ron");
    let text = format!(
        "Sweep(scenarios: [{:?}], strategies: [\"nearest\", \"greedy\"], seeds: 2, loss: [0.2])",
        scen.join("rooms.ron")
    );
    std::fs::write(&p, text).unwrap();
    let sw = Sweep::from_file(&p).unwrap();
    let report = sweep::run(&sw, &opts(base.join("out"), 1, None)).unwrap();
    assert_eq!(report.rows.len(), sw.jobs.len());
    let read_back = sweep::read_results(&base.join("out").join("results.csv")).unwrap();
    assert_eq!(read_back, report.rows);
    for (job, row) in sw.jobs.iter().zip(&read_back) {
        let scenario = sw.scenario_for(job).unwrap();
        let outcome = essaim::Simulation::new(&scenario).unwrap().run().outcome;
        let mut want = serde_json::to_value(&outcome).unwrap();
        want.as_object_mut().unwrap().remove("per_robot");
        let mut got = serde_json::to_value(row).unwrap();
        for key in ["job", "protocol", "loss"] {
            got.as_object_mut().unwrap().remove(key);
        }
        assert_eq!(got, want, "{}", sw.describe(job));
    }
}

#[test]
fn any_scenario_field_is_an_axis_with_its_own_column() {
    let base = tmp("axes");
    std::fs::create_dir_all(&base).unwrap();
    let rooms = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/rooms.ron");
    let text = format!(
        "Sweep(\n    scenarios: [{rooms:?}],\n    strategies: [\"nearest\"],\n    seeds: 2,\n    vary: {{\"comm.range\": [2.0, 20.0], \"redecide\": [target_gone, every_step]}},\n)"
    );
    let p = base.join("s.ron");
    std::fs::write(&p, &text).unwrap();
    let sw = Sweep::from_file(&p).unwrap();
    assert_eq!(sw.jobs.len(), 8);
    let r = sweep::run(&sw, &opts(base.join("a"), 2, None)).unwrap();
    // Each row is the run of the scenario with those fields set.
    let scenario = essaim::Scenario::from_file(&rooms).unwrap();
    for row in &r.rows {
        let mut s = scenario.clone();
        for (path, value) in &row.axes {
            s.set_field(path, value).unwrap();
        }
        s.seed = row.seed;
        let o = essaim::Simulation::new(&s).unwrap().run().outcome;
        assert_eq!(o.trace_hash, row.trace_hash, "{:?}", row.axes);
    }
    let ranges: Vec<&str> = r.rows.iter().map(|r| r.axes[0].1.as_str()).collect();
    assert_eq!(
        ranges,
        ["2.0", "2.0", "2.0", "2.0", "20.0", "20.0", "20.0", "20.0"]
    );
    assert_ne!(
        r.rows[0].trace_hash, r.rows[4].trace_hash,
        "the range matters"
    );
    // One column per axis, in results.csv and summary.csv, read back.
    let csv = String::from_utf8(read(&base.join("a/results.csv"))).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",comm.range,redecide")
    );
    let summary = String::from_utf8(read(&base.join("a/summary.csv"))).unwrap();
    assert!(
        summary
            .lines()
            .next()
            .unwrap()
            .ends_with(",comm.range,redecide")
    );
    assert_eq!(r.summary.len(), 4);
    assert_eq!(
        sweep::read_results(&base.join("a/results.csv")).unwrap(),
        r.rows
    );
    // Resumed: nothing to do. Another set of axes in that directory: refused.
    let again = sweep::run(&sw, &opts(base.join("a"), 2, None)).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 8));
    let other = Sweep::builder()
        .scenario(scenario.clone())
        .strategies(["nearest"])
        .vary("sensor.radius", ["2.0", "3.0", "4.0", "5.0"])
        .seeds(2)
        .build()
        .unwrap();
    let e = sweep::run(&other, &opts(base.join("a"), 2, None)).unwrap_err();
    assert!(
        e.to_string().contains("not this sweep's [sensor.radius]"),
        "{e}"
    );
    // The same sweep built in code writes the same files.
    let built = Sweep::builder()
        .scenario(scenario)
        .strategies(["nearest"])
        .seeds(2)
        .vary("comm.range", ["2.0", "20.0"])
        .vary("redecide", ["target_gone", "every_step"])
        .build()
        .unwrap();
    sweep::run(&built, &opts(base.join("b"), 1, None)).unwrap();
    assert_eq!(
        read(&base.join("a/results.csv")),
        read(&base.join("b/results.csv"))
    );
    std::fs::remove_dir_all(base).ok();
}

#[test]
fn bad_axes_are_refused_where_they_are_written() {
    let base = tmp("bad-axes");
    std::fs::create_dir_all(&base).unwrap();
    let rooms = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/rooms.ron");
    let p = base.join("s.ron");
    for (vary, expect) in [
        (
            "\"comm.rnage\": [2.0]",
            "s.ron:2:23: comm has no field `rnage`; its fields are",
        ),
        (
            "\"comm.range\": [2.0, -1.0]",
            "s.ron:2:28: comm.range is -1",
        ),
        (
            "\"comm.loss\": [sometimes]",
            "s.ron:2:22: comm.loss = sometimes",
        ),
        ("\"comm.range\": [2.0, 2.0]", "lists 2.0 twice"),
        ("\"seed\": [1, 2]", "the sweep's own `seeds` list"),
        ("\"comm.protocol\": [full]", "own `protocols` list"),
        ("\"body.slip\": []", "no value"),
        ("\"max_ticks\": [\"many\"]", "max_ticks = \"many\""),
    ] {
        let text = format!(
            "Sweep(scenarios: [{rooms:?}], strategies: [\"nearest\"], seeds: 1,\nvary: {{{vary}}})"
        );
        std::fs::write(&p, &text).unwrap();
        let e = Sweep::from_file(&p).unwrap_err().to_string();
        assert!(e.contains(expect), "{vary}: {e}");
    }
    // Values that fit alone but not together are refused before any run.
    let scenario = essaim::Scenario::from_file(&rooms).unwrap();
    let sw = Sweep::builder()
        .scenario(scenario)
        .strategies(["nearest"])
        .seeds(1)
        .vary("targets", ["cells", "unknown"])
        .build();
    let e = match sw {
        Ok(sw) => sweep::run(&sw, &opts(base.join("out"), 1, None)).unwrap_err(),
        Err(e) => e,
    };
    assert!(e.to_string().contains("unknown"), "{e}");
    std::fs::remove_dir_all(base).ok();
}

/// Two sweeps of as many jobs, a scenario file changed between a run and
/// its resumption: neither `merge` nor `run` mixes their rows, and each
/// says what differs.
#[test]
fn runs_of_different_sweeps_or_changed_scenarios_are_never_mixed() {
    let base = tmp("mixed");
    std::fs::create_dir_all(&base).unwrap();
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let room = base.join("room.ron");
    let write_room = |robots: &str| {
        std::fs::write(
            &room,
            format!(
                "Scenario(name: \"room\", map: Inline([\"#######\", \"#.....#\", \"#.....#\", \"#######\"]), robots: {robots})"
            ),
        )
        .unwrap()
    };
    write_room("At([(1, 1)])");
    let file = |name: &str, strategies: &str| {
        let p = base.join(name);
        std::fs::write(
            &p,
            format!(
                "Sweep(scenarios: [{:?}, {:?}], strategies: [{strategies}], seeds: 2)",
                scen.join("corridor.ron"),
                room
            ),
        )
        .unwrap();
        Sweep::from_file(&p).unwrap()
    };
    let a = file("a.ron", "\"nearest\", \"greedy\"");
    let b = file("b.ron", "\"nearest\", \"minpos\"");
    assert_eq!(a.jobs.len(), b.jobs.len());
    // Shard 1 of one, shard 2 of the other: refused.
    let (s1, s2) = (base.join("a1"), base.join("b2"));
    sweep::run(&a, &opts(s1.clone(), 1, Some(Shard { k: 1, n: 2 }))).unwrap();
    sweep::run(&b, &opts(s2.clone(), 1, Some(Shard { k: 2, n: 2 }))).unwrap();
    let e = sweep::merge(&[s1.clone(), s2.clone()], &base.join("m"), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("hold runs of different sweeps") && e.contains("other ones"),
        "{e}"
    );
    // Resuming the other sweep into a directory: refused, nothing added.
    let rows = std::fs::read_to_string(s1.join("results.csv")).unwrap();
    let e = sweep::run(&b, &opts(s1.clone(), 1, None))
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds runs of another sweep"), "{e}");
    assert_eq!(
        std::fs::read_to_string(s1.join("results.csv")).unwrap(),
        rows
    );
    // The scenario file changed: its runs are not resumed as if the same.
    write_room("At([(2, 2)])");
    let a2 = file("a.ron", "\"nearest\", \"greedy\"");
    let e = sweep::run(&a2, &opts(s1.clone(), 1, None))
        .unwrap_err()
        .to_string();
    assert!(e.contains("scenario `room` resolved differently"), "{e}");
    // The same sweep, unchanged, resumes.
    write_room("At([(1, 1)])");
    let r = sweep::run(&a, &opts(s1.clone(), 1, None)).unwrap();
    assert_eq!(r.skipped, a.jobs.len() / 2);
    std::fs::remove_dir_all(base).ok();
}
