//! What can be wrong with a scenario, each error naming the file and where
//! in it (line and column, map row, or robot and cell). Owns the error type
//! and its messages; it checks nothing itself.

use crate::geom::Cell;
use crate::strategy;

/// Everything that can be wrong with a scenario. The message always says
/// which file, and where in it or which robot.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// The RON does not parse, or names a field or variant that does not
    /// exist.
    #[error("{path}:{line}:{col}: {message}")]
    Syntax {
        /// The file.
        path: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// What was found and what was expected.
        message: String,
    },
    /// `line` counts lines of a map file, or rows of an inline map.
    #[error("{path}: map {} {line}: {message}", if *inline { "row" } else { "line" })]
    Map {
        /// The scenario or map file.
        path: String,
        /// The line or row, from 1.
        line: usize,
        /// What is wrong there.
        message: String,
        /// Whether the map is inline in the scenario.
        inline: bool,
    },
    /// A robot cannot start where it is placed.
    #[error("{path}: robot {robot} at {cell}: {problem}")]
    Robot {
        /// The scenario file.
        path: String,
        /// The robot.
        robot: usize,
        /// Its start cell.
        cell: Cell,
        /// Why it cannot start there.
        problem: String,
    },
    /// A value out of its accepted range, or settings that cannot work
    /// together.
    #[error("{path}: {message}")]
    Invalid {
        /// The scenario file.
        path: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// The strategy is not registered.
    #[error("{path}: {source}")]
    Strategy {
        /// The scenario file.
        path: String,
        /// The unknown name, with the registered ones.
        source: strategy::UnknownStrategy,
    },
}
