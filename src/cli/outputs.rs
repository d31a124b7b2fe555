//! The files a run can write besides its outcome (`--trace`, `--csv`,
//! `--png`, `--gif`, `--plot`, `--html`) and the run that writes them. Owns output
//! paths and their errors; it may not change the scenario.

use crate::cli::progress::{Pace, duration, run_status};
use crate::picture::{self, Animation, Series};
use crate::report::TimeSeries;
use crate::trace::JsonLines;
use crate::{Finished, Scenario, Simulation};
use std::path::{Path, PathBuf};

/// Files a run can write besides its outcome.
#[derive(clap::Args, Default)]
pub struct Outputs {
    /// Write every event (orders, acks, observations, messages, decisions) to FILE as JSON lines.
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
    /// Write the time series (tick, explored_fraction, messages_sent, bytes_sent, divergence, distance_0..) to FILE as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write a picture of the end state to FILE (PNG): the true map, explored area, trajectories, robots, frontiers left.
    #[arg(long, value_name = "FILE")]
    pub png: Option<PathBuf>,
    /// Write an animation of the run to FILE (GIF), a frame every --every ticks.
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Write the coverage plot (explored fraction against ticks) to FILE (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write a replay of the run to FILE (one self-contained HTML page: the map, what the swarm knew at each tick, robots and trails, a timeline to play and scrub, the coverage curve).
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
    /// Sampling period in ticks for --csv, --gif and --plot.
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub every: u64,
    /// No progress line on standard error (a run longer than a second shows one on a terminal, a line a minute otherwise).
    #[arg(long)]
    pub quiet: bool,
}

impl Outputs {
    /// Refuses, before anything runs, outputs that would destroy work: two
    /// outputs on one file, an output onto one of the `inputs`, a picture
    /// whose extension is not its format, and a sampling period of 0.
    pub fn check(&self, inputs: &[&Path]) -> Result<(), String> {
        if self.every == 0 {
            return Err("--every 0: expected a sampling period of at least 1 tick".into());
        }
        let named: Vec<(&str, &Path)> = [
            ("--trace", &self.trace),
            ("--csv", &self.csv),
            ("--png", &self.png),
            ("--gif", &self.gif),
            ("--plot", &self.plot),
            ("--html", &self.html),
        ]
        .into_iter()
        .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
        .collect();
        check_paths(&named, inputs)?;
        for (flag, p) in &named {
            let ext = extension(p);
            let allowed: &[&str] = match *flag {
                "--png" => &["png"],
                "--gif" => &["gif"],
                "--plot" => &["png", "svg"],
                "--html" => &["html", "htm"],
                _ => &[],
            };
            let image = ["png", "gif", "svg", "jpg", "jpeg"].contains(&ext.as_str());
            if (!allowed.is_empty() && !allowed.contains(&ext.as_str()))
                || (allowed.is_empty() && image)
            {
                let want = if allowed.is_empty() {
                    "a text file (e.g. .jsonl, .csv)".to_string()
                } else {
                    allowed
                        .iter()
                        .map(|e| format!(".{e}"))
                        .collect::<Vec<_>>()
                        .join(" or ")
                };
                return Err(format!(
                    "{flag} {}: the file's extension says another format; expected {want}",
                    p.display()
                ));
            }
        }
        Ok(())
    }
}

/// [`Outputs::check`] for a command whose only picture is a `--plot`.
pub fn check_plot(plot: Option<&Path>, inputs: &[&Path]) -> Result<(), String> {
    Outputs {
        plot: plot.map(Path::to_path_buf),
        every: 1,
        ..Outputs::default()
    }
    .check(inputs)
}

fn extension(p: &Path) -> String {
    p.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Two outputs on one file, or an output on an input: compared by where
/// they lead (links followed, even to a file not yet made, `.` and `..`
/// resolved) and, for files that exist, by device and inode, so that a
/// symbolic or a hard link is the file it names.
pub fn check_paths(outputs: &[(&str, &Path)], inputs: &[&Path]) -> Result<(), String> {
    let keys: Vec<FileKey> = outputs.iter().map(|(_, p)| FileKey::of(p)).collect();
    for (k, (flag, p)) in outputs.iter().enumerate() {
        if let Some((other, _)) = outputs[..k]
            .iter()
            .zip(&keys)
            .find(|(_, q)| q.same(&keys[k]))
            .map(|(o, _)| o)
        {
            return Err(format!(
                "{other} and {flag} both name {}: each output needs a file of its own",
                p.display()
            ));
        }
        if inputs.iter().any(|i| FileKey::of(i).same(&keys[k])) {
            return Err(format!(
                "{flag} {} is an input of this command: refusing to overwrite it",
                p.display()
            ));
        }
    }
    Ok(())
}

/// Where a path leads, and which file it is when it exists.
struct FileKey {
    path: PathBuf,
    inode: Option<(u64, u64)>,
}

impl FileKey {
    fn of(p: &Path) -> FileKey {
        let mut abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        // A link's target, followed by hand so that a dangling link (an
        // output not written yet) still names the file it would write.
        for _ in 0..40 {
            match std::fs::read_link(&abs) {
                Ok(to) => abs = abs.parent().map_or(to.clone(), |d| d.join(&to)),
                Err(_) => break,
            }
        }
        let path = match (abs.parent(), abs.file_name()) {
            (Some(dir), Some(name)) => std::fs::canonicalize(dir)
                .map(|d| d.join(name))
                .unwrap_or(abs.clone()),
            _ => abs,
        };
        FileKey {
            inode: inode(&path),
            path,
        }
    }

    fn same(&self, o: &FileKey) -> bool {
        self.path == o.path || (self.inode.is_some() && self.inode == o.inode)
    }
}

#[cfg(unix)]
fn inode(p: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn inode(_: &Path) -> Option<(u64, u64)> {
    None
}

pub fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Runs `s`, writing the outputs asked for.
pub fn simulate(s: &Scenario, out: &Outputs) -> Result<Finished, String> {
    let mut series = TimeSeries::new(out.every);
    // Encoded as the run goes: one frame in memory at a time.
    let mut anim = match &out.gif {
        Some(p) => Some(
            Animation::streaming_gif(s.grid.dims(), out.every, p, 80).map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    let mut replay = crate::viewer::Replay::new(s.starts.len());
    let mut messages = crate::viewer::Messages::new();
    let mut pace = (!out.quiet).then(Pace::new);
    let mut sim = Simulation::new(s).map_err(|e| e.to_string())?;
    if out.csv.is_some() || out.plot.is_some() {
        sim = sim.with_probe(&mut series);
    }
    if let Some(anim) = anim.as_mut() {
        sim = sim.with_probe(anim);
    }
    if out.html.is_some() {
        sim = sim.with_probe(&mut replay);
    }
    if let Some(pace) = pace.as_mut() {
        sim = sim.with_progress(1, |at| {
            if pace.due() {
                let line = format!("{}, {}", run_status(at), duration(pace.elapsed()));
                if pace.is_terminal() {
                    pace.show(&line);
                } else {
                    pace.show(&format!("essaim: {line}"));
                }
            }
        });
    }
    let html = out.html.is_some();
    let run = match &out.trace {
        None if html => sim.with_trace(&mut messages).run(),
        None => sim.run(),
        Some(path) => {
            let file = std::fs::File::create(path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            let mut sink = JsonLines::new(std::io::BufWriter::new(file));
            let run = if html {
                sim.with_trace(Both(&mut sink, &mut messages)).run()
            } else {
                sim.with_trace(&mut sink).run()
            };
            sink.finish()
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            run
        }
    };
    if let Some(p) = pace.as_mut() {
        p.clear();
    }
    if let Some(p) = &out.csv {
        write_file(p, &series.to_csv())?;
    }
    if let Some(p) = &out.plot {
        let line = Series {
            label: format!("{} ({} robots)", run.outcome.strategy, run.outcome.robots),
            points: series.explored(),
        };
        picture::coverage_plot(&[line], &format!("{}: explored fraction", s.name), p)
            .map_err(|e| e.to_string())?;
    }
    if let Some(p) = &out.png {
        picture::save_run_png(&s.grid, &run, p).map_err(|e| e.to_string())?;
    }
    if let Some(anim) = anim {
        anim.finish().map_err(|e| e.to_string())?;
    }
    if let Some(p) = &out.html {
        write_file(
            p,
            &crate::viewer::to_html(s, &replay, Some(&messages), &run),
        )?;
    }
    Ok(run)
}

/// One trace to two sinks (`--trace` and `--html`).
struct Both<'a, A, B>(&'a mut A, &'a mut B);

impl<A: crate::trace::TraceSink, B: crate::trace::TraceSink> crate::trace::TraceSink
    for Both<'_, A, B>
{
    fn record(&mut self, e: &crate::trace::TraceEvent) {
        self.0.record(e);
        self.1.record(e);
    }
    fn lost(&mut self, tick: u64, from: crate::net::RobotId, to: &[crate::net::RobotId]) {
        self.0.lost(tick, from, to);
        self.1.lost(tick, from, to);
    }
}
