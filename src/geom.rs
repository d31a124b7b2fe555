//! Grid geometry shared by every layer: cells, headings, poses and the
//! line-of-sight walk.
//!
//! Owns nothing stateful. Coordinates follow the scenario files: `x` is the
//! column and `y` the row counted from the top, both from 0. Everything here
//! is integer arithmetic, so results never depend on the platform's floats.

use serde::{Deserialize, Serialize};
use std::fmt;

/// One grid cell, `x` = column, `y` = row from the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Cell {
    /// Column, from 0 at the left.
    pub x: u32,
    /// Row, from 0 at the top.
    pub y: u32,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: u32, y: u32) -> Self {
        Cell { x, y }
    }

    /// Squared Euclidean distance between cell centres (exact, integer).
    pub fn dist2(self, other: Cell) -> u64 {
        let dx = self.x.abs_diff(other.x) as u64;
        let dy = self.y.abs_diff(other.y) as u64;
        dx * dx + dy * dy
    }

    /// Manhattan distance.
    pub fn manhattan(self, other: Cell) -> u32 {
        self.x.abs_diff(other.x) + self.y.abs_diff(other.y)
    }

    /// The neighbour one step along `h`, if it stays inside `dims`.
    pub fn step(self, h: Heading, dims: Dims) -> Option<Cell> {
        let (dx, dy) = h.delta();
        let x = self.x as i64 + dx as i64;
        let y = self.y as i64 + dy as i64;
        if x < 0 || y < 0 || x >= dims.width as i64 || y >= dims.height as i64 {
            None
        } else {
            Some(Cell::new(x as u32, y as u32))
        }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// Width and height of a grid, with the flat `y * width + x` index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dims {
    /// Cells per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl Dims {
    /// A map of `width` × `height` cells.
    pub const fn new(width: u32, height: u32) -> Self {
        Dims { width, height }
    }
    /// How many cells.
    pub fn len(self) -> usize {
        self.width as usize * self.height as usize
    }
    /// Whether there is no cell.
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
    /// Whether `c` lies inside.
    pub fn contains(self, c: Cell) -> bool {
        c.x < self.width && c.y < self.height
    }
    #[inline]
    /// The flat index of `c`: `y * width + x`.
    pub fn index(self, c: Cell) -> usize {
        c.y as usize * self.width as usize + c.x as usize
    }
    #[inline]
    /// The cell at flat index `i`.
    pub fn cell(self, i: usize) -> Cell {
        Cell::new(
            (i % self.width as usize) as u32,
            (i / self.width as usize) as u32,
        )
    }
    /// The 4-neighbours of `c` inside the grid, in heading order N, E, S, W.
    /// The fixed order matters: every search that breaks ties by visiting
    /// order is deterministic because of it.
    pub fn neighbours4(self, c: Cell) -> impl Iterator<Item = (Heading, Cell)> {
        Heading::ORTHOGONAL
            .into_iter()
            .filter_map(move |h| c.step(h, self).map(|n| (h, n)))
    }
}

/// A compass heading. North is towards row 0. The diagonal headings are
/// used only with 8-connected movement.
///
/// Declared orthogonal first so that the four original headings keep their
/// discriminants (0..=3), and with them every trace hash of 4-connected
/// runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Heading {
    /// North: up, toward row 0.
    N,
    /// East: right.
    E,
    /// South: down.
    S,
    /// West: left.
    W,
    /// North-east.
    NE,
    /// South-east.
    SE,
    /// South-west.
    SW,
    /// North-west.
    NW,
}

impl Heading {
    /// The four orthogonal headings, in the order N, E, S, W.
    pub const ORTHOGONAL: [Heading; 4] = [Heading::N, Heading::E, Heading::S, Heading::W];
    /// All eight, orthogonal first.
    pub const ALL8: [Heading; 8] = [
        Heading::N,
        Heading::E,
        Heading::S,
        Heading::W,
        Heading::NE,
        Heading::SE,
        Heading::SW,
        Heading::NW,
    ];

    /// (dx, dy) of one step; y grows downwards.
    pub const fn delta(self) -> (i32, i32) {
        match self {
            Heading::N => (0, -1),
            Heading::E => (1, 0),
            Heading::S => (0, 1),
            Heading::W => (-1, 0),
            Heading::NE => (1, -1),
            Heading::SE => (1, 1),
            Heading::SW => (-1, 1),
            Heading::NW => (-1, -1),
        }
    }

    /// Whether it is one of the four diagonal headings.
    pub const fn is_diagonal(self) -> bool {
        matches!(self, Heading::NE | Heading::SE | Heading::SW | Heading::NW)
    }

    /// Position on the compass in eighths, clockwise from north (N 0, NE 1,
    /// ... NW 7).
    pub const fn compass(self) -> i32 {
        match self {
            Heading::N => 0,
            Heading::NE => 1,
            Heading::E => 2,
            Heading::SE => 3,
            Heading::S => 4,
            Heading::SW => 5,
            Heading::W => 6,
            Heading::NW => 7,
        }
    }

    /// The heading `eighths` eighths of a turn clockwise from `self`
    /// (negative: anticlockwise).
    pub fn rotated(self, eighths: i32) -> Heading {
        const BY_COMPASS: [Heading; 8] = [
            Heading::N,
            Heading::NE,
            Heading::E,
            Heading::SE,
            Heading::S,
            Heading::SW,
            Heading::W,
            Heading::NW,
        ];
        BY_COMPASS[(self.compass() + eighths).rem_euclid(8) as usize]
    }

    /// Signed eighths of a turn from `self` to `to`, clockwise positive,
    /// -3..=4.
    pub fn eighths_to(self, to: Heading) -> i32 {
        let d = (to.compass() - self.compass()).rem_euclid(8);
        if d > 4 { d - 8 } else { d }
    }

    /// Eighths of a turn from `self` to `to`, 0..=4 (a U-turn is 4).
    pub fn eighth_turns(self, to: Heading) -> u32 {
        let d = (to.compass() - self.compass()).rem_euclid(8) as u32;
        d.min(8 - d)
    }

    /// Number of quarter turns from `self` to `to`, 0..=2, rounded up for
    /// a 45° turn.
    pub fn quarter_turns(self, to: Heading) -> u32 {
        self.eighth_turns(to).div_ceil(2)
    }

    /// The heading of a unit step from `a` to its (8-)neighbour `b`.
    pub fn between(a: Cell, b: Cell) -> Option<Heading> {
        let d = (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
        Heading::ALL8.into_iter().find(|h| {
            let (dx, dy) = h.delta();
            (dx as i64, dy as i64) == d
        })
    }

    /// One character for it: `N`, `E`, `S`, `W`, and the diagonals as the
    /// digits of a numeric keypad (`9` north-east, `3`, `1`, `7`).
    pub fn as_char(self) -> char {
        match self {
            Heading::N => 'N',
            Heading::E => 'E',
            Heading::S => 'S',
            Heading::W => 'W',
            Heading::NE => '9',
            Heading::SE => '3',
            Heading::SW => '1',
            Heading::NW => '7',
        }
    }
}

/// How robots move: to the four orthogonal neighbours, or to all eight
/// (a diagonal step needs both orthogonal cells beside it free: no corner
/// cutting).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Movement {
    #[default]
    /// Steps to the four neighbours.
    Four,
    /// Steps to the eight neighbours, diagonals without corner cutting.
    Eight,
}

/// Where a robot stands and which way it faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Pose {
    /// The cell the robot stands on.
    pub cell: Cell,
    /// The way it faces.
    pub heading: Heading,
}

/// Walks the cells that the segment between the centres of `a` and `b`
/// crosses, from `a` (excluded) to `b` (excluded), and returns `false` as
/// soon as `blocked` says one of them stops the line.
///
/// A cell stops the line when the segment passes through its interior. Where
/// the segment goes exactly through a lattice corner, it squeezes between the
/// two cells beside the corner: it is stopped only if both of them block
/// (two obstacles touching diagonally form a wall). The walk is exact integer
/// arithmetic, and the set of cells it tests is the same from either end, so
/// `line_of_sight(a, b, f) == line_of_sight(b, a, f)`.
pub fn line_of_sight(a: Cell, b: Cell, mut blocked: impl FnMut(Cell) -> bool) -> bool {
    let nx = a.x.abs_diff(b.x) as i64;
    let ny = a.y.abs_diff(b.y) as i64;
    let sx: i64 = if b.x >= a.x { 1 } else { -1 };
    let sy: i64 = if b.y >= a.y { 1 } else { -1 };
    let (mut x, mut y) = (a.x as i64, a.y as i64);
    let (mut ix, mut iy) = (0i64, 0i64);
    let at = |x: i64, y: i64| Cell::new(x as u32, y as u32);
    while ix < nx || iy < ny {
        // Sign of where the segment leaves the current cell: through the
        // vertical side (<0), the horizontal side (>0) or the corner (==0).
        let decision = (1 + 2 * ix) * ny - (1 + 2 * iy) * nx;
        if decision == 0 {
            if blocked(at(x + sx, y)) && blocked(at(x, y + sy)) {
                return false;
            }
            x += sx;
            y += sy;
            ix += 1;
            iy += 1;
        } else if decision < 0 {
            x += sx;
            ix += 1;
        } else {
            y += sy;
            iy += 1;
        }
        if (ix < nx || iy < ny) && blocked(at(x, y)) {
            return false;
        }
    }
    true
}

/// Division by a constant as a multiplication (Lemire, Kaser and Kurz,
/// "Faster remainder by direct computation", 2019): exact for dividends
/// below 2^32, which every cell index of a map is. It replaces a hardware
/// division per visited cell in the breadth-first searches of
/// `cost::field` (`cargo bench --bench costs -- nearest_frontier`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FastDiv {
    m: u64,
}

impl FastDiv {
    pub(crate) fn new(d: u64) -> FastDiv {
        debug_assert!(d > 0 && d < 1 << 32);
        FastDiv {
            m: (u64::MAX / d).wrapping_add(1),
        }
    }

    #[inline(always)]
    pub(crate) fn div(self, a: u64) -> u64 {
        debug_assert!(a < 1 << 32);
        if self.m == 0 {
            return a; // d = 1: 2^64 / 1 does not fit in the multiplier
        }
        ((self.m as u128 * a as u128) >> 64) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walls(list: &[(u32, u32)]) -> impl Fn(Cell) -> bool + '_ {
        move |c| list.contains(&(c.x, c.y))
    }

    #[test]
    fn straight_lines_stop_at_walls() {
        let w = [(2, 0)];
        assert!(!line_of_sight(Cell::new(0, 0), Cell::new(4, 0), walls(&w)));
        assert!(
            line_of_sight(Cell::new(0, 0), Cell::new(2, 0), walls(&w)),
            "an obstacle itself is seen"
        );
        assert!(line_of_sight(Cell::new(0, 1), Cell::new(4, 1), walls(&w)));
    }

    #[test]
    fn diagonal_squeeze_needs_both_corner_cells() {
        // Segment (0,0)-(1,1) passes exactly through the shared corner.
        let one = [(1, 0)];
        assert!(line_of_sight(Cell::new(0, 0), Cell::new(1, 1), walls(&one)));
        let both = [(1, 0), (0, 1)];
        assert!(!line_of_sight(
            Cell::new(0, 0),
            Cell::new(1, 1),
            walls(&both)
        ));
        assert!(!line_of_sight(
            Cell::new(1, 1),
            Cell::new(0, 0),
            walls(&both)
        ));
    }

    #[test]
    fn knight_move_crosses_two_cells() {
        // (0,0)->(2,1): the segment passes through (1,0) and (1,1)'s interiors.
        assert!(!line_of_sight(
            Cell::new(0, 0),
            Cell::new(2, 1),
            walls(&[(1, 0)])
        ));
        assert!(!line_of_sight(
            Cell::new(0, 0),
            Cell::new(2, 1),
            walls(&[(1, 1)])
        ));
        assert!(line_of_sight(
            Cell::new(0, 0),
            Cell::new(2, 1),
            walls(&[(0, 1)])
        ));
        assert!(line_of_sight(
            Cell::new(0, 0),
            Cell::new(2, 1),
            walls(&[(2, 0)])
        ));
    }

    #[test]
    fn diagonals() {
        assert_eq!(
            Heading::between(Cell::new(1, 1), Cell::new(2, 0)),
            Some(Heading::NE)
        );
        assert_eq!(Heading::N.eighth_turns(Heading::SW), 3);
        assert_eq!(Heading::N.quarter_turns(Heading::NE), 1);
        assert_eq!(Heading::E.quarter_turns(Heading::W), 2);
    }

    #[test]
    fn quarter_turns() {
        assert_eq!(Heading::N.quarter_turns(Heading::S), 2);
        assert_eq!(Heading::W.quarter_turns(Heading::N), 1);
        assert_eq!(Heading::E.quarter_turns(Heading::E), 0);
    }

    #[test]
    fn fast_division_is_exact_for_every_map_index() {
        let mut divisors: Vec<u64> = (1..=1100).collect();
        divisors.extend([4095, 4096, 4097, 65535, 65536, 1 << 20, (1 << 32) - 1]);
        for d in divisors {
            let f = FastDiv::new(d);
            let mut a: u64 = 0;
            while a < 1 << 32 {
                for b in [a, a + 1, a.saturating_sub(1), a + d - 1, a + d] {
                    if b < 1 << 32 {
                        assert_eq!(f.div(b), b / d, "{b} / {d}");
                    }
                }
                a = a * 3 + 7 + d;
            }
            assert_eq!(f.div((1 << 32) - 1), ((1 << 32) - 1) / d);
        }
    }
}
