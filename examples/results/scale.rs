//! The `scale` page: large runs timed as separate processes of the `essaim`
//! binary, each under `/usr/bin/time` for its peak memory, optionally
//! alternating with an older build of the binary so that two builds are
//! compared on the same noisy machine at the same moment.
//!
//! ```text
//!  rows (64room_005 and generated maps) × --repeat ──▶ essaim run … --format json --quiet
//!      (alternating with --against OLD) ──▶ wall, peak RSS, outcome ──▶ one table row
//! ```

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// What the `scale` page was asked for.
pub struct Options {
    /// Row ids, in the table's order (empty: every row).
    pub rows: Vec<String>,
    /// Runs of each row (per build).
    pub repeat: usize,
    /// The build measured (default: `target/release/essaim`).
    pub bin: PathBuf,
    /// An older build to time alternately with it.
    pub against: Option<PathBuf>,
    /// Cut every run at this tick (a preview; the outcome says `max_ticks`).
    pub max_ticks: Option<u64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rows: Vec::new(),
            repeat: 1,
            bin: root().join("target/release/essaim"),
            against: None,
            max_ticks: None,
        }
    }
}

/// One run of the table.
struct Row {
    id: &'static str,
    what: &'static str,
    /// Arguments of `essaim run` (paths from the crate's root).
    args: &'static [&'static str],
    /// A generated map the row needs: (kind, side).
    map: Option<(&'static str, u32)>,
}

const G1: &str = "scenarios/scale/64room-r1000.ron";

const ROWS: &[Row] = &[
    Row {
        id: "g1",
        what: "nearest, range 1000",
        args: &[G1],
        map: None,
    },
    Row {
        id: "g2",
        what: "nearest, range 10, to the last robot's stop",
        args: &["scenarios/scale/64room-r10.ron"],
        map: None,
    },
    Row {
        id: "greedy",
        what: "greedy, range 1000",
        args: &[G1, "--strategy", "greedy"],
        map: None,
    },
    Row {
        id: "minpos",
        what: "minpos, range 1000",
        args: &[G1, "--strategy", "minpos"],
        map: None,
    },
    Row {
        id: "hungarian",
        what: "hungarian, range 1000",
        args: &[G1, "--strategy", "hungarian"],
        map: None,
    },
    Row {
        id: "utility",
        what: "utility, range 1000",
        args: &[G1, "--strategy", "utility"],
        map: None,
    },
    Row {
        id: "auction",
        what: "auction, range 1000",
        args: &[G1, "--strategy", "auction"],
        map: None,
    },
    Row {
        id: "dispersion",
        what: "dispersion, range 1000",
        args: &[G1, "--strategy", "dispersion"],
        map: None,
    },
    Row {
        id: "minpos-every-step",
        what: "minpos, `redecide: every_step`, range 1000",
        args: &[
            "scenarios/scale/64room-every-step-r1000.ron",
            "--strategy",
            "minpos",
        ],
        map: None,
    },
    Row {
        id: "g5",
        what: "256 robots, nearest, range 1000, generated rooms 1024²",
        args: &[
            "@map", "--robots", "256", "--start", "5,5", "--range", "1000",
        ],
        map: Some(("rooms", 1024)),
    },
    Row {
        id: "g6",
        what: "1 024 robots, nearest, range 10, generated rooms 2048²",
        // A bare map's run stops at 100 000 ticks; this one needs more.
        args: &[
            "@map",
            "--robots",
            "1024",
            "--start",
            "5,5",
            "--max-ticks",
            "2000000",
        ],
        map: Some(("rooms", 2048)),
    },
];

/// The row ids, for the usage text.
pub fn row_ids() -> String {
    ROWS.iter().map(|r| r.id).collect::<Vec<_>>().join(",")
}

/// One measured run.
struct Run {
    wall: f64,
    rss_mib: Option<f64>,
    outcome: Value,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The generated map a row needs, made once under `target/scale-maps/`.
fn generated_map(bin: &Path, kind: &str, side: u32) -> Result<PathBuf, String> {
    let dir = root().join("target/scale-maps");
    let path = dir.join(format!("{kind}-{side}-seed1.map"));
    if path.exists() {
        return Ok(path);
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let side = side.to_string();
    let out = Command::new(bin)
        .args([
            "generate", kind, "--width", &side, "--height", &side, "--seed", "1", "--out",
        ])
        .arg(&path)
        .output()
        .map_err(|e| format!("{}: {e}", bin.display()))?;
    if !out.status.success() {
        return Err(format!(
            "essaim generate: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(path)
}

/// Runs `bin run ARGS --format json --quiet`, under `/usr/bin/time` when
/// it is there (for the peak memory).
fn measure(bin: &Path, args: &[String]) -> Result<Run, String> {
    let time = Path::new("/usr/bin/time");
    let mut cmd = if time.exists() {
        let mut c = Command::new(time);
        c.args(["-f", "essaim-scale-rss-kib %M"]).arg(bin);
        c
    } else {
        Command::new(bin)
    };
    cmd.current_dir(root())
        .arg("run")
        .args(args)
        .args(["--format", "json", "--quiet"]);
    let t0 = Instant::now();
    let out = cmd
        .output()
        .map_err(|e| format!("{}: {e}", bin.display()))?;
    let wall = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        return Err(format!(
            "{} run {}: {}",
            bin.display(),
            args.join(" "),
            stderr.trim()
        ));
    }
    let rss_mib = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("essaim-scale-rss-kib "))
        .filter_map(|v| v.trim().parse::<f64>().ok())
        .next_back()
        .map(|kib| kib / 1024.0);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let json = &stdout[stdout.find('{').ok_or("no outcome JSON in the output")?..];
    let outcome: Value = serde_json::from_str(json).map_err(|e| format!("outcome JSON: {e}"))?;
    Ok(Run {
        wall,
        rss_mib,
        outcome,
    })
}

fn spread(v: &[f64]) -> String {
    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().fold(0.0, f64::max);
    if v.len() == 1 || (hi - lo) < 0.05 {
        format!("{lo:.1}")
    } else {
        format!("{lo:.1}–{hi:.1}")
    }
}

fn millions(x: f64) -> String {
    if x >= 1e6 {
        format!("{:.1} M", x / 1e6)
    } else if x >= 1e3 {
        format!("{:.0} k", x / 1e3)
    } else {
        format!("{x:.0}")
    }
}

/// The outcome fields that must agree between two builds (all but the
/// trace's encoding).
fn decisions(o: &Value) -> Value {
    let mut o = o.clone();
    if let Some(m) = o.as_object_mut() {
        m.remove("trace_hash");
        m.remove("events");
    }
    o
}

/// The page's body.
pub fn page(o: &Options) -> Result<String, String> {
    let rows: Vec<&Row> = if o.rows.is_empty() {
        ROWS.iter().collect()
    } else {
        o.rows
            .iter()
            .map(|id| {
                ROWS.iter()
                    .find(|r| r.id == id)
                    .ok_or_else(|| format!("no row `{id}` (rows: {})", row_ids()))
            })
            .collect::<Result<_, _>>()?
    };
    if !o.bin.exists() {
        return Err(format!(
            "{} does not exist: build it first with `cargo build --release`",
            o.bin.display()
        ));
    }
    let mut table = String::new();
    let against = o.against.is_some();
    table.push_str("| run | wall s | peak RSS MiB | events | receptions | receptions/s | robot-ticks/s | makespan | ends |");
    if against {
        table.push_str(" older build, wall s | speed-up |");
    }
    table.push('\n');
    table.push_str("|---|---|---|---|---|---|---|---|---|");
    if against {
        table.push_str("---|---|");
    }
    table.push('\n');
    let mut commands = String::new();
    for row in rows {
        let mut args: Vec<String> = Vec::new();
        for a in row.args {
            if *a == "@map" {
                let (kind, side) = row.map.expect("a row that names @map has a map");
                let p = generated_map(&o.bin, kind, side)?;
                args.push(p.display().to_string());
            } else {
                args.push(a.to_string());
            }
        }
        if let Some(t) = o.max_ticks {
            args.extend(["--max-ticks".to_string(), t.to_string()]);
        }
        let shown: Vec<String> = row
            .args
            .iter()
            .map(|a| match (*a, row.map) {
                ("@map", Some((kind, side))) => format!("{kind}-{side}.map"),
                _ => a.to_string(),
            })
            .collect();
        commands.push_str(&format!(
            "- `{}`: `essaim run {}{}`{}\n",
            row.id,
            shown.join(" "),
            o.max_ticks
                .map_or(String::new(), |t| format!(" --max-ticks {t}")),
            row.map.map_or(String::new(), |(kind, side)| format!(
                ", the map from `essaim generate {kind} --width {side} --height {side} --seed 1`"
            )),
        ));
        let (mut new, mut old) = (Vec::new(), Vec::new());
        for k in 0..o.repeat {
            eprintln!("scale: {} run {} of {}", row.id, k + 1, o.repeat);
            new.push(measure(&o.bin, &args)?);
            if let Some(b) = &o.against {
                old.push(measure(b, &args)?);
            }
        }
        let first = &new[0].outcome;
        for r in new.iter().chain(&old) {
            if decisions(&r.outcome) != decisions(first) {
                return Err(format!(
                    "{}: two runs of the same row decided differently",
                    row.id
                ));
            }
        }
        let walls: Vec<f64> = new.iter().map(|r| r.wall).collect();
        let best = walls.iter().cloned().fold(f64::INFINITY, f64::min);
        let num = |k: &str| first.get(k).and_then(Value::as_f64).unwrap_or(0.0);
        let robots = num("robots");
        let ticks = num("finished_ticks");
        let rss = new
            .iter()
            .filter_map(|r| r.rss_mib)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        let makespan = first
            .get("makespan_ticks")
            .and_then(Value::as_u64)
            .map_or("-".to_string(), |m| m.to_string());
        let reason = first.get("reason").and_then(Value::as_str).unwrap_or("?");
        table.push_str(&format!(
            "| `{}`: {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            row.id,
            row.what,
            spread(&walls),
            rss.map_or("-".to_string(), |m| format!("{m:.0}")),
            millions(num("events")),
            millions(num("messages_delivered")),
            millions(num("messages_delivered") / best),
            millions(robots * ticks / best),
            makespan,
            reason,
        ));
        if against {
            let olds: Vec<f64> = old.iter().map(|r| r.wall).collect();
            let ratios: Vec<f64> = olds.iter().zip(&walls).map(|(a, b)| a / b).collect();
            table.push_str(&format!(" {} | {}× |", spread(&olds), spread(&ratios)));
        }
        table.push('\n');
    }
    let mut body = String::new();
    body.push_str(
        "Moving AI `64room_005` (512×512, in `tests/data/movingai/`) unless the row says \
         otherwise, robots around (5, 5), seed 1, the default protocol (delta, forwarding), \
         `redecide: target_gone` unless the row says otherwise. Wall time is the fastest to \
         slowest of the runs made; the rates are over the fastest. Receptions are \
         `messages_delivered`; robot-ticks are robots × `finished_ticks`. Peak RSS from \
         `/usr/bin/time`.",
    );
    if against {
        body.push_str(
            " The older build ran alternately with this one, on the same rows; the speed-up is \
             its wall time over this one's, run for run. Both builds decided the same \
             (every outcome field but `trace_hash` and `events`).",
        );
    }
    body.push_str("\n\n");
    body.push_str(&table);
    body.push_str("\nThe rows:\n\n");
    body.push_str(&commands);
    Ok(body)
}
