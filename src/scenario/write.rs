//! A scenario file written back as RON (what `essaim ui` saves): only the
//! settings that differ from their defaults, one per line, an inline map
//! one row per line, so that the file reads as one a person would write.
//! Owns the text form; reading and checking stay in the parent module.

use super::*;
use serde::Serialize;
use std::fmt::Write;

/// One value in RON's compact form (structs as `(field: value, ...)`).
fn ron_value<T: Serialize>(v: &T) -> String {
    // The types of a scenario file always serialise; an error here would
    // be a bug in a derive, so it is written as a RON comment and the
    // check that follows every save reports the file as invalid.
    ron::ser::to_string(v).unwrap_or_else(|e| format!("/* cannot write: {e} */"))
}

impl ScenarioFile {
    /// The file as RON text that [`Scenario::from_ron`] reads back to an
    /// equal `ScenarioFile`.
    ///
    /// ```
    /// use essaim::scenario::{MapSpec, RobotsSpec, ScenarioFile};
    /// let f = ScenarioFile::new(
    ///     MapSpec::Inline(vec!["#####".into(), "#...#".into(), "#####".into()]),
    ///     RobotsSpec::At(vec![(1, 1)]),
    /// );
    /// let text = f.to_ron();
    /// assert!(text.contains("\"#...#\""));
    /// assert_eq!(ron::from_str::<ScenarioFile>(&text).unwrap(), f);
    /// ```
    pub fn to_ron(&self) -> String {
        let d = ScenarioFile::new(self.map.clone(), self.robots.clone());
        let mut o = String::from("Scenario(\n");
        macro_rules! field {
            ($name:ident) => {
                if self.$name != d.$name {
                    let _ = writeln!(o, "    {}: {},", stringify!($name), ron_value(&self.$name));
                }
            };
        }
        if !self.name.is_empty() {
            let _ = writeln!(o, "    name: {},", ron_value(&self.name));
        }
        match &self.map {
            MapSpec::Inline(rows) => {
                o.push_str("    map: Inline([\n");
                for r in rows {
                    let _ = writeln!(o, "        {},", ron_value(r));
                }
                o.push_str("    ]),\n");
            }
            MapSpec::File(_) => {
                let _ = writeln!(o, "    map: {},", ron_value(&self.map));
                field!(map_import);
            }
        }
        let _ = writeln!(o, "    robots: {},", ron_value(&self.robots));
        field!(sensor);
        field!(comm);
        field!(strategy);
        field!(redecide);
        field!(targets);
        field!(movement);
        field!(costs);
        field!(body);
        field!(traffic);
        field!(schedule);
        field!(planner);
        field!(isolation);
        field!(seed);
        field!(max_ticks);
        field!(known);
        field!(faults);
        field!(mapping);
        o.push_str(")\n");
        o
    }

    /// A file with this map and these robots and every other setting at
    /// its default.
    pub fn new(map: MapSpec, robots: RobotsSpec) -> ScenarioFile {
        ScenarioFile {
            name: String::new(),
            map,
            robots,
            sensor: SensorSpec::default(),
            comm: CommSpec::default(),
            strategy: default_strategy(),
            redecide: Redecide::default(),
            targets: Targets::default(),
            movement: Movement::default(),
            costs: CostModel::default(),
            body: BodyTiming::default(),
            traffic: TrafficSpec::default(),
            schedule: Schedule::default(),
            planner: PlannerSpec::default(),
            isolation: Isolation::default(),
            seed: default_seed(),
            max_ticks: default_max_ticks(),
            known: Vec::new(),
            map_import: ImportOptions::default(),
            faults: Vec::new(),
            mapping: crate::map::Mapping::default(),
        }
    }

    /// Parses scenario text without checking it (errors name `origin`,
    /// line and column).
    pub fn parse(text: &str, origin: &str) -> Result<ScenarioFile, ScenarioError> {
        ron::from_str(text).map_err(|e| ScenarioError::Syntax {
            path: origin.to_string(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        })
    }

    /// The file's map as a grid (map files looked up relative to `base`),
    /// without checking the rest.
    pub fn load_grid(&self, origin: &str, base: &Path) -> Result<Grid, ScenarioError> {
        match &self.map {
            MapSpec::Inline(rows) => parse_ascii(rows.iter().map(|s| s.as_str()), origin, 1)
                .map_err(|e| match e {
                    ScenarioError::Map {
                        path,
                        line,
                        message,
                        ..
                    } => ScenarioError::Map {
                        path,
                        line,
                        message,
                        inline: true,
                    },
                    other => other,
                }),
            MapSpec::File(rel) => maps::load_map_file_with(&base.join(rel), self.map_import)
                .map_err(|e| match e {
                    ScenarioError::Io { path, source } => ScenarioError::Io {
                        path: format!("{path} (the map file named in {origin})"),
                        source,
                    },
                    other => other,
                }),
        }
    }
}
