//! Progress on standard error for long runs and sweeps: one line rewritten
//! in place on a terminal, a plain line every minute otherwise (a log file,
//! a cluster job's output), and nothing at all for work shorter than that.
//! Owns the wording and the pacing; the figures come from the library's
//! progress reports ([`crate::engine::Progress`],
//! [`crate::sweep::Progress`]). Standard output is never touched: it holds
//! the results.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// A terminal's line is first drawn after this (a short run shows none).
const TTY_FIRST: Duration = Duration::from_secs(1);
/// And redrawn at most this often.
const TTY_EVERY: Duration = Duration::from_millis(200);
/// Off a terminal, a line this often (the first one after as long).
const LOG_EVERY: Duration = Duration::from_secs(60);

/// When to write a progress line, and where.
pub struct Pace {
    tty: bool,
    start: Instant,
    next: Instant,
    drawn: bool,
}

impl Pace {
    /// Paced for standard error as it is (a terminal or not).
    pub fn new() -> Self {
        Pace::with_terminal(std::io::stderr().is_terminal())
    }

    fn with_terminal(tty: bool) -> Self {
        let start = Instant::now();
        Pace {
            tty,
            start,
            next: start + if tty { TTY_FIRST } else { LOG_EVERY },
            drawn: false,
        }
    }

    /// Whether standard error is a terminal (a line redrawn in place).
    pub fn is_terminal(&self) -> bool {
        self.tty
    }

    /// Whether a line is due now; if so, the next one is due a step later.
    pub fn due(&mut self) -> bool {
        let now = Instant::now();
        if now < self.next {
            return false;
        }
        self.next = now + if self.tty { TTY_EVERY } else { LOG_EVERY };
        true
    }

    /// Time since the work began.
    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }

    /// Writes `line`: in place on a terminal, as a line of its own otherwise.
    pub fn show(&mut self, line: &str) {
        let mut e = std::io::stderr().lock();
        // A closed or full standard error must not stop the work.
        let _ = if self.tty {
            write!(e, "\r\x1b[K{line}")
        } else {
            writeln!(e, "{line}")
        };
        let _ = e.flush();
        self.drawn = true;
    }

    /// Removes a terminal's line before the results are printed.
    pub fn clear(&mut self) {
        if self.tty && self.drawn {
            let mut e = std::io::stderr().lock();
            let _ = write!(e, "\r\x1b[K");
            let _ = e.flush();
            self.drawn = false;
        }
    }
}

/// Finished runs of a batch (`essaim compare`), counted on standard error
/// at the pace of a [`Pace`]: "12 of 40 runs done after 1 min 03 s".
pub struct RunCounter {
    total: u64,
    state: std::sync::Mutex<(u64, Pace)>,
}

impl RunCounter {
    pub fn new(total: u64) -> Self {
        RunCounter {
            total,
            state: std::sync::Mutex::new((0, Pace::new())),
        }
    }

    /// One more run is over: `what` says which.
    pub fn done(&self, what: &str) {
        let Ok(mut g) = self.state.lock() else {
            return; // a worker panicked: the batch reports it
        };
        g.0 += 1;
        let (n, pace) = &mut *g;
        if pace.due() {
            let line = format!(
                "{n} of {} runs done after {} (last: {what})",
                self.total,
                duration(pace.elapsed())
            );
            if pace.is_terminal() {
                pace.show(&line);
            } else {
                pace.show(&format!("essaim compare: {line}"));
            }
        }
    }

    /// Clears a terminal's line before the results are printed.
    pub fn finish(&self) {
        if let Ok(mut g) = self.state.lock() {
            g.1.clear();
        }
    }
}

/// Where a run stands: "tick 3 200 of at most 100 000, 61.0% explored,
/// 12.3 M events".
pub fn run_status(p: &crate::engine::Progress) -> String {
    format!(
        "tick {} of at most {}, {:.1}% explored, {} events",
        grouped(p.tick),
        grouped(p.max_ticks),
        100.0 * p.explored,
        compact(p.events)
    )
}

/// 12 345 678 as "12 345 678" (the README's and the tables' way).
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (k, ch) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}

/// A large count in three figures: 950, 12.3 k, 4.56 M, 1.20 G.
pub fn compact(n: u64) -> String {
    let x = n as f64;
    let (v, unit) = match n {
        0..1_000 => return n.to_string(),
        1_000..1_000_000 => (x / 1e3, "k"),
        1_000_000..1_000_000_000 => (x / 1e6, "M"),
        _ => (x / 1e9, "G"),
    };
    let digits = if v < 10.0 {
        2
    } else if v < 100.0 {
        1
    } else {
        0
    };
    format!("{v:.digits$} {unit}")
}

/// A wall time as a person says it: "42 s", "3 min 05 s", "2 h 07 min".
pub fn duration(d: Duration) -> String {
    let s = d.as_secs();
    match s {
        0..60 => format!("{:.1} s", d.as_secs_f64()),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_read_as_in_the_tables() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1000), "1 000");
        assert_eq!(grouped(28_800_000), "28 800 000");
        assert_eq!(compact(950), "950");
        assert_eq!(compact(12_345), "12.3 k");
        assert_eq!(compact(4_560_000), "4.56 M");
        assert_eq!(compact(123_456_789), "123 M");
        assert_eq!(compact(1_200_000_000), "1.20 G");
    }

    #[test]
    fn durations_read_as_said() {
        assert_eq!(duration(Duration::from_millis(4200)), "4.2 s");
        assert_eq!(duration(Duration::from_secs(185)), "3 min 05 s");
        assert_eq!(duration(Duration::from_secs(7620)), "2 h 07 min");
    }

    #[test]
    fn nothing_is_due_before_the_first_step() {
        let mut log = Pace::with_terminal(false);
        assert!(!log.due(), "a log line only after a minute");
        log.next = Instant::now();
        assert!(log.due());
        assert!(!log.due(), "then not again for a minute");
        let mut tty = Pace::with_terminal(true);
        assert!(!tty.due(), "a terminal line only after a second");
    }
}
