//! Writes the measured tables of `docs/results/`, one page per command.
//!
//! ```text
//!  PAGE ──▶ tables::PAGE (runs on every core; each run a function of its seed)
//!       ──▶ Markdown table(s) ──▶ a header (this command, the commit, the machine)
//!       ──▶ --out FILE (or standard output)
//! ```
//!
//! ```sh
//! cargo run --release --example results -- list
//! cargo run --release --example results -- strategies --out docs/results/strategies.md
//! cargo run --release --example results -- team-size --from results/team-size,results/team-size-64 --out docs/results/team-size.md
//! ```
//!
//! The cheap pages are pinned: `tests/integration/results.rs` computes their
//! tables again and compares them with the committed pages, so a changed
//! number fails a test instead of drifting.

mod tables;

use tables::scale;

use std::path::PathBuf;

fn usage() -> String {
    let mut s = String::from(
        "usage: cargo run --release --example results -- PAGE [--out FILE] [--from DIR,DIR...]\n\
         scale: [--rows ID,ID...] [--repeat N] [--bin ESSAIM] [--against OLD_ESSAIM] [--max-ticks N]\npages:\n",
    );
    for p in tables::PAGES {
        s.push_str(&format!("  {:<16} {}\n", p.name, p.about));
    }
    s
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(name) = args.first() else {
        return Err(usage());
    };
    if name == "list" || name == "--help" || name == "-h" {
        print!("{}", usage());
        return Ok(());
    }
    let mut out: Option<PathBuf> = None;
    let mut from: Vec<PathBuf> = Vec::new();
    let mut scale = scale::Options::default();
    // The flags as given, for the page's header (all but --out).
    let mut shown: Vec<String> = Vec::new();
    let mut k = 1;
    while k < args.len() {
        let value = || {
            args.get(k + 1)
                .ok_or_else(|| format!("{} needs a value\n{}", args[k], usage()))
        };
        let number = |what: &str| {
            value()?
                .parse::<u64>()
                .map_err(|_| format!("{what} takes a number, not `{}`", args[k + 1]))
        };
        match args[k].as_str() {
            "--out" => out = Some(PathBuf::from(value()?)),
            "--from" => from.extend(value()?.split(',').map(PathBuf::from)),
            "--rows" => scale.rows = value()?.split(',').map(String::from).collect(),
            "--repeat" => scale.repeat = number("--repeat")?.max(1) as usize,
            "--bin" => scale.bin = PathBuf::from(value()?),
            "--against" => scale.against = Some(PathBuf::from(value()?)),
            "--max-ticks" => scale.max_ticks = Some(number("--max-ticks")?),
            other => {
                return Err(format!(
                    "unknown argument `{other}`\n{}\nscale rows: {}",
                    usage(),
                    scale::row_ids()
                ));
            }
        }
        if !matches!(args[k].as_str(), "--out" | "--from") {
            shown.push(format!("{} {}", args[k], args[k + 1]));
        }
        k += 2;
    }
    let page = tables::PAGES
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| format!("no page `{name}`\n{}", usage()))?;
    let t0 = std::time::Instant::now();
    let body = (page.make)(&tables::Inputs {
        from: from.clone(),
        scale,
    })?;
    let mut command = format!("cargo run --release --example results -- {name}");
    if !from.is_empty() {
        let dirs: Vec<String> = from.iter().map(|p| p.display().to_string()).collect();
        command.push_str(&format!(" --from {}", dirs.join(",")));
    }
    for f in &shown {
        command.push_str(&format!(" {f}"));
    }
    if let Some(o) = &out {
        command.push_str(&format!(" --out {}", o.display()));
    }
    let text = format!(
        "# {}\n\n<!-- Written by the command below; edit the generator (examples/results/tables.rs), not this file. -->\n\n\
         ```sh\n{command}\n```\n\nCommit `{}`, {}, {:.1} s of wall time.\n\n{body}",
        page.title,
        commit(),
        machine(),
        t0.elapsed().as_secs_f64()
    );
    match out {
        Some(p) => std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?,
        None => print!("{text}"),
    }
    Ok(())
}

/// The commit the tables were measured at (with `+changes` when the tree
/// differs from it).
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let id = git(&["rev-parse", "--short=7", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    if dirty { format!("{id}+changes") } else { id }
}

/// Cores and CPU model, from the standard library and `/proc/cpuinfo`.
fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    // Fewer cores than the machine has when the run is pinned (taskset).
    let plural = if cores == 1 { "core" } else { "cores" };
    format!("{cores} {plural} available ({model})")
}
