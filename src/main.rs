//! The `essaim` command line: run, compare, sweep, serve, validate and
//! render scenarios. It is [`essaim::cli::main`]: the commands live in the
//! library's `cli` module (feature `cli`), so that a program of one's own
//! can register strategies, protocols or sensors and be the same command
//! line with them.

fn main() -> std::process::ExitCode {
    essaim::cli::main()
}
