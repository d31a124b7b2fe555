//! The command line's own code (not part of the library): one file per
//! command under `commands/`, as cargo keeps `src/bin/cargo/commands/`, and
//! what several commands share. Only this part of essaim prints; the
//! library may not depend on it.

pub mod commands;
pub mod outputs;
pub mod overrides;
