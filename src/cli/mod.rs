//! The command line's own code (not part of the library): one file per
//! command under `commands/`, as cargo keeps `src/bin/cargo/commands/`, and
//! what several commands share. Only this part of essaim prints; the
//! library may not depend on it.

/// Writes a command's results to standard output, as `print!` does, but a
/// reader that has gone (`essaim run … | head`, `| true`) is no error: the
/// command stops there and exits quietly (see [`STDOUT_CLOSED`]). Any other
/// write error is the command's error. Use inside a function returning
/// `Result<_, String>`.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!($($t)*))?
    };
}

/// [`out!`] with a newline, as `println!`.
macro_rules! outln {
    () => {
        out!("\n")
    };
    ($($t:tt)*) => {
        out!("{}\n", format_args!($($t)*))
    };
}

pub mod commands;
pub mod outputs;
pub mod overrides;
pub mod progress;

/// The error a command returns when its reader has gone: `main` exits
/// quietly (status 0, no message) on it, as `cat` or `ripgrep` do.
pub const STDOUT_CLOSED: &str = "standard output closed";

/// What [`out!`] calls.
pub fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<(), String> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    match o.write_fmt(args).and_then(|_| o.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(STDOUT_CLOSED.into()),
        Err(e) => Err(format!("cannot write to standard output: {e}")),
    }
}
