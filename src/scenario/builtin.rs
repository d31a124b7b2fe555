//! The shipped scenarios with inline maps, compiled into the library, so
//! that a program or a test of one's own has them without a checkout of
//! `scenarios/`. Owns the list; reading and checking are the parent's.

use super::{Scenario, ScenarioError};

/// (name, RON text) of each shipped scenario whose map is inline: the
/// files `scenarios/NAME.ron`.
pub const BUILTIN: &[(&str, &str)] = &[
    ("corridor", include_str!("../../scenarios/corridor.ron")),
    ("t_junction", include_str!("../../scenarios/t_junction.ron")),
    ("maze", include_str!("../../scenarios/maze.ron")),
    ("rooms", include_str!("../../scenarios/rooms.ron")),
    ("open", include_str!("../../scenarios/open.ron")),
    ("border", include_str!("../../scenarios/border.ron")),
];

/// A shipped scenario by name (`"maze"`, `"rooms"`, ...; see [`BUILTIN`]),
/// the same as reading `scenarios/NAME.ron`.
///
/// ```
/// use essaim::Simulation;
/// let maze = essaim::scenario::builtin("maze").unwrap();
/// let file = essaim::Scenario::from_file("scenarios/maze.ron").unwrap();
/// let run = |s| Simulation::new(s).unwrap().run().outcome;
/// assert_eq!(run(&maze), run(&file));
/// assert!(essaim::scenario::builtin("mazr").unwrap_err().to_string().contains("maze, rooms"));
/// ```
pub fn builtin(name: &str) -> Result<Scenario, ScenarioError> {
    match BUILTIN.iter().find(|(n, _)| *n == name) {
        Some((n, text)) => {
            Scenario::from_ron(text, &format!("scenarios/{n}.ron"), "scenarios".as_ref())
        }
        None => Err(ScenarioError::Invalid {
            path: name.to_string(),
            message: format!(
                "no built-in scenario `{name}`; built in: {}",
                BUILTIN.iter().map(|b| b.0).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}
