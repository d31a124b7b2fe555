//! `essaim strategies`: the registered strategies, one line each. Owns
//! this listing only.
//! It may hold no logic a library user would need.

/// List the strategies, one line each.
#[derive(clap::Args)]
pub struct Args {}

pub fn exec(_: Args) -> Result<(), String> {
    for (name, about) in crate::strategy::described() {
        outln!("{name:<14} {about}");
    }
    Ok(())
}
