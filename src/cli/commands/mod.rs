//! One module per subcommand: its clap arguments (`Args`) and `exec`,
//! which loads, calls the library and prints. No command holds logic a
//! library user would need.

pub mod compare;
pub mod generate;
pub mod merge;
pub mod plot;
pub mod render;
pub mod run;
pub mod serve;
pub mod strategies;
pub mod sweep;
pub mod ui;
pub mod validate;
