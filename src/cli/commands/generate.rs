//! `essaim generate`: a deterministic map (rooms, maze, cave, random) as a
//! Moving AI `.map`, to standard output or a file. Owns this command's
//! flags and printing. It may hold no logic a library user would need.

use crate::scenario::generate::{Kind, MapSpec, generate, to_movingai};
use std::path::PathBuf;

/// Generate a map (Moving AI .map) from a seed: rooms with doors, a one-cell maze, a cave or random obstacles.
///
/// The same kind, size, seed and options give the same map on any machine, so a scale run or a sweep
/// needs no map file: `essaim generate rooms --width 1024 --height 1024 --seed 1 --out rooms.map`, then
/// `essaim run rooms.map --robots 256`.
#[derive(clap::Args)]
pub struct Args {
    /// rooms, maze, cave or random.
    kind: String,
    #[arg(long, default_value_t = 64)]
    width: u32,
    #[arg(long, default_value_t = 64)]
    height: u32,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Obstacle probability (random, default 0.2) or initial rock fill (cave, default 0.45).
    #[arg(long, value_name = "P")]
    density: Option<f64>,
    /// Room side in cells, walls excluded (rooms).
    #[arg(long, default_value_t = 32, value_name = "K")]
    room: u32,
    /// Write the map to FILE (a .map) instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Replace FILE if it exists.
    #[arg(long)]
    force: bool,
}

pub fn exec(a: Args) -> Result<(), String> {
    if let Some(p) = &a.out {
        if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("map")) {
            return Err(format!(
                "--out {}: the map is written in the Moving AI format; expected a .map file",
                p.display()
            ));
        }
        if !a.force && std::fs::symlink_metadata(p).is_ok() {
            return Err(format!(
                "--out {} exists: give --force to replace it",
                p.display()
            ));
        }
    }
    let spec = MapSpec {
        kind: Kind::by_name(&a.kind).map_err(|e| e.to_string())?,
        width: a.width,
        height: a.height,
        seed: a.seed,
        density: a.density,
        room: a.room,
    };
    let grid = generate(&spec).map_err(|e| e.to_string())?;
    let text = to_movingai(&grid);
    match &a.out {
        Some(p) => {
            std::fs::write(p, &text).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
            eprintln!(
                "{}: {}x{} {} map, {} free cells",
                p.display(),
                a.width,
                a.height,
                a.kind,
                grid.free_count()
            );
        }
        None => {
            out!("{text}");
        }
    }
    Ok(())
}
