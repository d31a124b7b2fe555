//! Deterministic map generators (rooms with doors, one-cell mazes,
//! cellular-automaton caves, random obstacles) and the Moving AI writer, so
//! that scale runs and sweeps need no map files. Owns map making only; it
//! may not run anything. Every draw comes from a ChaCha stream of the seed.
//!
//! ```
//! use essaim::scenario::generate::{Kind, MapSpec, generate, to_movingai};
//! let spec = MapSpec { kind: Kind::Maze, width: 21, height: 11, seed: 3, ..MapSpec::default() };
//! let grid = generate(&spec)?;
//! let text = to_movingai(&grid);
//! assert!(text.starts_with("type octile\nheight 11\nwidth 21\nmap\n"));
//! // Same spec, same map.
//! assert_eq!(to_movingai(&generate(&spec)?), text);
//! # Ok::<(), essaim::scenario::generate::GenerateError>(())
//! ```

use crate::geom::{Cell, Dims};
use crate::world::Grid;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The largest side a generated map may have (a 8192² map is 64 Mi cells;
/// a robot's map of it 16 MiB).
pub const MAX_SIDE: u32 = 8192;

/// Which kind of map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Square rooms of `room` cells separated by one-cell walls, every room
    /// reachable: the doors of a random spanning tree, and each other wall
    /// opened with probability one half (as in Moving AI's `64room` maps).
    Rooms,
    /// A perfect maze of one-cell corridors (randomised depth-first search
    /// on the odd cells, as the peers' `create_maze`).
    Maze,
    /// A cave: random fill at `density`, smoothed by a cellular automaton
    /// (a cell becomes rock with 5 or more rock neighbours of 8, free with
    /// 3 or fewer), then only its largest open area kept open.
    Cave,
    /// Each cell an obstacle with probability `density`, independently.
    Random,
}

impl Kind {
    /// The kinds by their command-line names.
    pub const NAMES: [(&'static str, Kind); 4] = [
        ("rooms", Kind::Rooms),
        ("maze", Kind::Maze),
        ("cave", Kind::Cave),
        ("random", Kind::Random),
    ];

    /// The kind named `rooms`, `maze`, `cave` or `random`.
    pub fn by_name(name: &str) -> Result<Kind, GenerateError> {
        Kind::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, k)| k)
            .ok_or_else(|| GenerateError::UnknownKind(name.to_string()))
    }
}

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapSpec {
    /// What kind of map.
    pub kind: Kind,
    /// Cells per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The root of its random draws.
    pub seed: u64,
    /// Obstacle probability for `random` (default 0.2) and the initial rock
    /// fill of `cave` (default 0.45). `None`: the kind's default.
    pub density: Option<f64>,
    /// Room side in cells, walls excluded (`rooms` only; default 32).
    pub room: u32,
}

impl Default for MapSpec {
    fn default() -> Self {
        MapSpec {
            kind: Kind::Rooms,
            width: 64,
            height: 64,
            seed: 1,
            density: None,
            room: 32,
        }
    }
}

/// Why a map cannot be generated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GenerateError {
    /// A kind that is not one of the four.
    #[error("unknown map kind {0:?}: expected one of rooms, maze, cave, random")]
    UnknownKind(String),
    /// A side too short for the kind.
    #[error("a {kind} map of {width}x{height} is too small: each side needs at least {min} cells")]
    TooSmall {
        /// The kind.
        kind: &'static str,
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
        /// The least side the kind needs.
        min: u32,
    },
    /// A side longer than the supported maximum.
    #[error("{width}x{height} is too large: each side may have at most {MAX_SIDE} cells")]
    TooLarge {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
    /// A density outside 0..1.
    #[error("--density must be a number from 0 up to (not including) 1, got {0}")]
    Density(f64),
    /// Rooms of no cell.
    #[error("--room must be at least 1 cell, got {0}")]
    Room(u32),
    /// The map drawn has no free cell: no robot could stand on it.
    #[error(
        "this {kind} map has no free cell (no robot could stand on it): lower --density or try another --seed"
    )]
    NoFreeCell {
        /// The kind.
        kind: &'static str,
    },
}

fn name(k: Kind) -> &'static str {
    Kind::NAMES
        .iter()
        .find(|(_, x)| *x == k)
        .map_or("?", |(n, _)| n)
}

/// Generates the map `spec` describes, the same for the same spec on any
/// machine.
pub fn generate(spec: &MapSpec) -> Result<Grid, GenerateError> {
    let (w, h) = (spec.width, spec.height);
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(GenerateError::TooLarge {
            width: w,
            height: h,
        });
    }
    let min = match spec.kind {
        Kind::Rooms => spec.room.saturating_add(2),
        Kind::Maze => 3,
        Kind::Cave => 3,
        Kind::Random => 1,
    };
    if spec.kind == Kind::Rooms && spec.room == 0 {
        return Err(GenerateError::Room(spec.room));
    }
    if w < min || h < min {
        return Err(GenerateError::TooSmall {
            kind: name(spec.kind),
            width: w,
            height: h,
            min,
        });
    }
    if let Some(d) = spec.density
        && !(0.0..1.0).contains(&d)
    {
        return Err(GenerateError::Density(d));
    }
    let dims = Dims::new(w, h);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let obstacles = match spec.kind {
        Kind::Rooms => rooms(dims, spec.room, &mut rng),
        Kind::Maze => maze(dims, &mut rng),
        Kind::Cave => cave(dims, spec.density.unwrap_or(0.45), &mut rng),
        Kind::Random => {
            let d = spec.density.unwrap_or(0.2);
            (0..dims.len()).map(|_| rng.random::<f64>() < d).collect()
        }
    };
    let grid = Grid::from_cells(dims, &obstacles);
    if grid.free_count() == 0 {
        return Err(GenerateError::NoFreeCell {
            kind: name(spec.kind),
        });
    }
    Ok(grid)
}

/// The map as a Moving AI `.map` file (`.` free, `@` obstacle).
pub fn to_movingai(grid: &Grid) -> String {
    let d = grid.dims();
    let mut s = format!("type octile\nheight {}\nwidth {}\nmap\n", d.height, d.width);
    s.reserve(d.len() + d.height as usize);
    for y in 0..d.height {
        for x in 0..d.width {
            s.push(if grid.is_obstacle(Cell::new(x, y)) {
                '@'
            } else {
                '.'
            });
        }
        s.push('\n');
    }
    s
}

/// Rooms of side `room` on a lattice of pitch `room + 1` (a wall line
/// between rooms, and around the map); rooms cut by the map's far edges are
/// kept if at least one cell is left.
fn rooms(dims: Dims, room: u32, rng: &mut ChaCha8Rng) -> Vec<bool> {
    let (w, h) = (dims.width as usize, dims.height as usize);
    let pitch = room as usize + 1;
    let mut wall = vec![false; dims.len()];
    for y in 0..h {
        for x in 0..w {
            let on_line = x % pitch == 0 || y % pitch == 0 || x == w - 1 || y == h - 1;
            wall[y * w + x] = on_line;
        }
    }
    // Rooms: (column, row) of the lattice, with their inner span.
    let cols = (w - 2).div_ceil(pitch);
    let rows = (h - 2).div_ceil(pitch);
    let span = |k: usize, side: usize| {
        let lo = k * pitch + 1;
        let hi = ((k + 1) * pitch).min(side - 1); // exclusive
        (lo, hi)
    };
    let id = |c: usize, r: usize| r * cols + c;
    // Walls between neighbouring rooms, in a fixed order.
    let mut walls: Vec<(usize, usize, bool)> = Vec::new(); // (col, row, east?)
    for r in 0..rows {
        for c in 0..cols {
            let (xl, xh) = span(c, w);
            let (yl, yh) = span(r, h);
            if xl >= xh || yl >= yh {
                continue;
            }
            if c + 1 < cols && span(c + 1, w).0 < span(c + 1, w).1 {
                walls.push((c, r, true));
            }
            if r + 1 < rows && span(r + 1, h).0 < span(r + 1, h).1 {
                walls.push((c, r, false));
            }
        }
    }
    // A random spanning tree (Kruskal over shuffled walls) keeps every room
    // reachable; the other walls get a door with probability one half.
    for i in (1..walls.len()).rev() {
        let j = rng.random_range(0..=i);
        walls.swap(i, j);
    }
    let mut parent: Vec<usize> = (0..cols * rows).collect();
    fn root(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    let door = (room as usize / 8).max(1);
    for &(c, r, east) in &walls {
        let (a, b) = if east {
            (id(c, r), id(c + 1, r))
        } else {
            (id(c, r), id(c, r + 1))
        };
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        let open = if ra != rb {
            parent[ra] = rb;
            true
        } else {
            rng.random::<f64>() < 0.5
        };
        if !open {
            continue;
        }
        if east {
            let x = (c + 1) * pitch;
            let (yl, yh) = span(r, h);
            let len = door.min(yh - yl);
            let y0 = yl + rng.random_range(0..=(yh - yl - len));
            for y in y0..y0 + len {
                wall[y * w + x] = false;
            }
        } else {
            let y = (r + 1) * pitch;
            let (xl, xh) = span(c, w);
            let len = door.min(xh - xl);
            let x0 = xl + rng.random_range(0..=(xh - xl - len));
            for x in x0..x0 + len {
                wall[y * w + x] = false;
            }
        }
    }
    wall
}

/// A perfect maze: the odd cells are rooms, a randomised depth-first search
/// knocks down the walls between them.
fn maze(dims: Dims, rng: &mut ChaCha8Rng) -> Vec<bool> {
    let (w, h) = (dims.width as usize, dims.height as usize);
    let mut wall = vec![true; dims.len()];
    let (cw, ch) = ((w - 1) / 2, (h - 1) / 2);
    let mut seen = vec![false; cw * ch];
    let mut stack = vec![(0usize, 0usize)];
    seen[0] = true;
    wall[w + 1] = false;
    while let Some(&(cx, cy)) = stack.last() {
        let mut next: Vec<(usize, usize)> = Vec::with_capacity(4);
        if cy > 0 && !seen[(cy - 1) * cw + cx] {
            next.push((cx, cy - 1));
        }
        if cx + 1 < cw && !seen[cy * cw + cx + 1] {
            next.push((cx + 1, cy));
        }
        if cy + 1 < ch && !seen[(cy + 1) * cw + cx] {
            next.push((cx, cy + 1));
        }
        if cx > 0 && !seen[cy * cw + cx - 1] {
            next.push((cx - 1, cy));
        }
        if next.is_empty() {
            stack.pop();
            continue;
        }
        let (nx, ny) = next[rng.random_range(0..next.len())];
        seen[ny * cw + nx] = true;
        let (x0, y0) = (2 * cx + 1, 2 * cy + 1);
        let (x1, y1) = (2 * nx + 1, 2 * ny + 1);
        wall[y1 * w + x1] = false;
        wall[((y0 + y1) / 2) * w + (x0 + x1) / 2] = false;
        stack.push((nx, ny));
    }
    wall
}

/// A cellular-automaton cave, its largest 4-connected open area kept.
fn cave(dims: Dims, density: f64, rng: &mut ChaCha8Rng) -> Vec<bool> {
    let (w, h) = (dims.width as usize, dims.height as usize);
    let border = |x: usize, y: usize| x == 0 || y == 0 || x == w - 1 || y == h - 1;
    let mut rock: Vec<bool> = (0..dims.len())
        .map(|i| border(i % w, i / w) || rng.random::<f64>() < density)
        .collect();
    for _ in 0..5 {
        let mut next = rock.clone();
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let mut n = 0;
                for dy in 0..3 {
                    for dx in 0..3 {
                        if (dx, dy) != (1, 1) && rock[(y + dy - 1) * w + x + dx - 1] {
                            n += 1;
                        }
                    }
                }
                next[y * w + x] = if n >= 5 {
                    true
                } else if n <= 3 {
                    false
                } else {
                    rock[y * w + x]
                };
            }
        }
        rock = next;
    }
    // Keep the largest open area (first found on ties), fill the rest.
    let mut label = vec![u32::MAX; dims.len()];
    let (mut best, mut best_size) = (u32::MAX, 0usize);
    let mut queue = Vec::new();
    let mut next_label = 0u32;
    for s in 0..dims.len() {
        if rock[s] || label[s] != u32::MAX {
            continue;
        }
        let l = next_label;
        next_label += 1;
        label[s] = l;
        queue.clear();
        queue.push(s);
        let mut k = 0;
        while k < queue.len() {
            let i = queue[k];
            k += 1;
            let (x, y) = (i % w, i / w);
            let mut push = |j: usize| {
                if !rock[j] && label[j] == u32::MAX {
                    label[j] = l;
                    queue.push(j);
                }
            };
            if y > 0 {
                push(i - w);
            }
            if x + 1 < w {
                push(i + 1);
            }
            if y + 1 < h {
                push(i + w);
            }
            if x > 0 {
                push(i - 1);
            }
        }
        if queue.len() > best_size {
            best_size = queue.len();
            best = l;
        }
    }
    (0..dims.len())
        .map(|i| rock[i] || label[i] != best)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: Kind, w: u32, h: u32) -> MapSpec {
        MapSpec {
            kind,
            width: w,
            height: h,
            ..MapSpec::default()
        }
    }

    /// Every free cell of `g` reachable from its first free cell.
    fn connected(g: &Grid) -> bool {
        let d = g.dims();
        let Some(first) = (0..d.len()).map(|i| d.cell(i)).find(|&c| g.is_free(c)) else {
            return false;
        };
        let (_, n) = g.reachable_from(&[first]);
        n == g.free_count()
    }

    #[test]
    fn rooms_mazes_and_caves_are_one_connected_area() {
        for kind in [Kind::Rooms, Kind::Maze, Kind::Cave] {
            for (w, h) in [(64, 64), (97, 41), (200, 130)] {
                for seed in 1..4 {
                    let g = generate(&MapSpec {
                        seed,
                        room: 12,
                        ..spec(kind, w, h)
                    })
                    .unwrap();
                    assert!(connected(&g), "{kind:?} {w}x{h} seed {seed}");
                    assert!(
                        g.free_count() > d_len(&g) / 5,
                        "{kind:?} has room to explore"
                    );
                }
            }
        }
    }

    fn d_len(g: &Grid) -> usize {
        g.dims().len()
    }

    #[test]
    fn a_maze_has_one_cell_corridors_and_no_loops() {
        let g = generate(&spec(Kind::Maze, 31, 21)).unwrap();
        // A perfect maze on k odd cells has k - 1 openings: free cells
        // number 2k - 1.
        let k = 15 * 10;
        assert_eq!(g.free_count(), 2 * k - 1);
        for y in 0..20 {
            for x in 0..30 {
                let square = [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)];
                assert!(
                    square.iter().any(|&(a, b)| g.is_obstacle(Cell::new(a, b))),
                    "no 2x2 open square at ({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn random_maps_have_about_the_density_asked() {
        let g = generate(&MapSpec {
            density: Some(0.3),
            ..spec(Kind::Random, 200, 200)
        })
        .unwrap();
        let rock = 1.0 - g.free_count() as f64 / 40_000.0;
        assert!((rock - 0.3).abs() < 0.02, "{rock}");
    }

    #[test]
    fn seeds_give_different_maps_and_the_same_seed_the_same() {
        let a = to_movingai(&generate(&spec(Kind::Cave, 80, 60)).unwrap());
        let b = to_movingai(&generate(&spec(Kind::Cave, 80, 60)).unwrap());
        let c = to_movingai(
            &generate(&MapSpec {
                seed: 2,
                ..spec(Kind::Cave, 80, 60)
            })
            .unwrap(),
        );
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn bad_specs_say_what_is_wrong() {
        let e = generate(&spec(Kind::Maze, 2, 10)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a maze map of 2x10 is too small: each side needs at least 3 cells"
        );
        let e = generate(&spec(Kind::Random, 9000, 10)).unwrap_err();
        assert!(e.to_string().contains("at most 8192"), "{e}");
        let e = generate(&MapSpec {
            density: Some(1.5),
            ..spec(Kind::Random, 10, 10)
        })
        .unwrap_err();
        assert!(e.to_string().contains("--density"), "{e}");
        let e = generate(&MapSpec {
            room: 0,
            ..spec(Kind::Rooms, 10, 10)
        })
        .unwrap_err();
        assert!(e.to_string().contains("--room"), "{e}");
        assert!(
            Kind::by_name("forest")
                .unwrap_err()
                .to_string()
                .contains("rooms, maze")
        );
    }

    #[test]
    fn the_movingai_text_reads_back_as_the_same_grid() {
        let g = generate(&MapSpec {
            room: 6,
            ..spec(Kind::Rooms, 40, 30)
        })
        .unwrap();
        let back = crate::scenario::maps::parse_movingai(&to_movingai(&g), "test").unwrap();
        assert_eq!(to_movingai(&back), to_movingai(&g));
    }
}
