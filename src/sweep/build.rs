//! Putting a sweep together, from a sweep file or in code: every list
//! checked against the scenarios before any run (each axis value set on
//! each scenario), then the jobs in the sweep's fixed order. Owns those
//! checks and that order; it runs nothing.

use super::axes::{Axis, OWN_LISTS};
use super::{Job, MAX_JOBS, Sweep, SweepError};
use crate::scenario::{RobotsSpec, Scenario};
use crate::strategy;
use std::collections::BTreeMap;

/// A sweep put together in code, as a sweep file lists it:
///
/// ```
/// use essaim::sweep::Sweep;
/// let rooms = essaim::Scenario::from_file("scenarios/rooms.ron").unwrap();
/// let sweep = Sweep::builder()
///     .scenario(rooms)
///     .strategies(["nearest", "minpos"])
///     .vary("comm.range", ["3.0", "10.0"])
///     .seeds(2)
///     .build()
///     .unwrap();
/// assert_eq!(sweep.jobs.len(), 2 * 2 * 2);
/// assert_eq!(sweep.scenario_for(&sweep.jobs[2]).unwrap().comm.range, 10.0);
/// ```
#[derive(Clone, Debug, Default)]
pub struct SweepBuilder {
    origin: String,
    scenarios: Vec<(String, Scenario)>,
    strategies: Vec<String>,
    robots: Vec<usize>,
    protocols: Vec<String>,
    loss: Vec<f64>,
    axes: Vec<Axis>,
    seeds: u64,
    places: BTreeMap<String, Vec<(usize, usize)>>,
}

impl SweepBuilder {
    /// An empty sweep: add at least one scenario and one strategy, and the
    /// number of seeds.
    pub fn new() -> SweepBuilder {
        SweepBuilder {
            origin: "sweep".into(),
            ..SweepBuilder::default()
        }
    }

    /// What errors name the sweep by (a file's path; "sweep" by default).
    pub fn origin(mut self, origin: impl Into<String>) -> Self {
        self.origin = origin.into();
        self
    }

    /// Adds a scenario.
    pub fn scenario(self, s: Scenario) -> Self {
        let label = s.origin.clone();
        self.scenario_as(label, s)
    }

    /// Adds a scenario, named `label` in errors (as the sweep file lists it).
    pub fn scenario_as(mut self, label: impl Into<String>, s: Scenario) -> Self {
        self.scenarios.push((label.into(), s));
        self
    }

    /// The strategies, by registered name.
    pub fn strategies<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.strategies.extend(names.into_iter().map(Into::into));
        self
    }

    /// Team sizes, placed around each scenario's robot 0 (none: each
    /// scenario's own robots).
    pub fn robots(mut self, counts: impl IntoIterator<Item = usize>) -> Self {
        self.robots.extend(counts);
        self
    }

    /// Dissemination protocols, by name (none: each scenario's own).
    pub fn protocols<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.protocols.extend(names.into_iter().map(Into::into));
        self
    }

    /// Constant loss rates (none: each scenario's own channel).
    pub fn loss(mut self, rates: impl IntoIterator<Item = f64>) -> Self {
        self.loss.extend(rates);
        self
    }

    /// An axis over any scenario field: its path as in a scenario file
    /// (`comm.range`, `sensor.radius`, `body.slip`, `redecide`) and its
    /// values as RON text (`"5.0"`, `"constant(0.1)"`, `"every_step"`).
    pub fn vary<S: Into<String>>(
        mut self,
        path: impl Into<String>,
        values: impl IntoIterator<Item = S>,
    ) -> Self {
        self.axes.push(Axis {
            path: path.into(),
            values: values.into_iter().map(Into::into).collect(),
        });
        self
    }

    /// Seeds `1..=n`.
    pub fn seeds(mut self, n: u64) -> Self {
        self.seeds = n;
        self
    }

    /// Where each axis value stands in the sweep file, for errors.
    pub(super) fn places(mut self, p: BTreeMap<String, Vec<(usize, usize)>>) -> Self {
        self.places = p;
        self
    }

    /// Checks everything against the scenarios and lists the jobs.
    pub fn build(self) -> Result<Sweep, SweepError> {
        let origin = self.origin.clone();
        let invalid = |message: String| SweepError::Invalid {
            path: origin.clone(),
            message,
        };
        if self.scenarios.is_empty() || self.strategies.is_empty() {
            return Err(invalid(
                "a sweep needs at least one scenario and one strategy".into(),
            ));
        }
        self.check_lists()?;
        for (label, s) in &self.scenarios {
            // Check every robot count against the map now, not mid-sweep.
            for &n in &self.robots {
                let mut t = s.clone();
                let st = s.starts[0].cell;
                t.set_robots(RobotsSpec::Around {
                    count: n,
                    start: (st.x, st.y),
                })
                .map_err(|e| invalid(format!("{label}: {e}")))?;
            }
        }
        // Rows are keyed by scenario name and the lists' values: a repeat
        // would run twice and keep one row (which one depending on thread
        // timing), or mix two maps under one name.
        for (k, (label, s)) in self.scenarios.iter().enumerate() {
            if let Some((other, _)) = self.scenarios[..k].iter().find(|(_, t)| t.name == s.name) {
                return Err(invalid(format!(
                    "scenarios {other:?} and {label:?} are both named `{}`: results are keyed by name, so give one another `name:` (or list a scenario once)",
                    s.name
                )));
            }
        }
        self.check_axes()?;

        let protocols: Vec<Option<String>> = listed(&self.protocols);
        let losses: Vec<Option<f64>> = listed(&self.loss);
        let robots: Vec<Option<usize>> = listed(&self.robots);
        let combos: u128 = self.axes.iter().map(|a| a.values.len() as u128).product();
        // Every job is listed up front (the order is the sweep's identity),
        // so their number is bounded by memory, not by the file.
        let total = (self.scenarios.len() as u128)
            * self.strategies.len() as u128
            * robots.len() as u128
            * protocols.len() as u128
            * losses.len() as u128
            * combos
            * self.seeds as u128;
        if total > MAX_JOBS as u128 {
            let mut by = format!(
                "{} scenarios × {} strategies × {} robot counts × {} protocols × {} losses",
                self.scenarios.len(),
                self.strategies.len(),
                robots.len(),
                protocols.len(),
                losses.len(),
            );
            for a in &self.axes {
                by += &format!(" × {} {}", a.values.len(), a.path);
            }
            return Err(invalid(format!(
                "{total} jobs ({by} × {} seeds); at most {MAX_JOBS}: split it into several sweeps",
                self.seeds
            )));
        }
        let mut jobs = Vec::new();
        for sc in 0..self.scenarios.len() {
            for st in &self.strategies {
                for &r in &robots {
                    for pr in &protocols {
                        for &loss in &losses {
                            for combo in 0..combos as usize {
                                let axes = self.combo(combo);
                                for seed in 1..=self.seeds {
                                    jobs.push(Job {
                                        index: jobs.len(),
                                        scenario: sc,
                                        strategy: st.clone(),
                                        robots: r,
                                        protocol: pr.clone(),
                                        loss,
                                        axes: axes.clone(),
                                        seed,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
        Ok(Sweep {
            scenarios: self.scenarios.into_iter().map(|(_, s)| s).collect(),
            axes: self.axes,
            jobs,
        })
    }

    /// The lists that need no scenario: strategies registered, protocols
    /// known, loss rates probabilities, robot counts from 1, seeds from 1,
    /// each value once.
    pub(super) fn check_lists(&self) -> Result<(), SweepError> {
        let invalid = |message: String| SweepError::Invalid {
            path: self.origin.clone(),
            message,
        };
        if self.seeds == 0 {
            return Err(invalid(
                "seeds is 0; expected the number of seeds to run, from 1".into(),
            ));
        }
        for s in &self.strategies {
            strategy::by_name(s).map_err(|e| invalid(e.to_string()))?;
        }
        for p in &self.protocols {
            crate::net::ProtocolSpec::by_name(p).map_err(invalid)?;
        }
        if let Some(l) = self.loss.iter().find(|l| !(0.0..=1.0).contains(*l)) {
            return Err(invalid(format!(
                "loss lists {l}; expected probabilities in 0..1"
            )));
        }
        if self.robots.contains(&0) {
            return Err(invalid(
                "robots lists 0; every count must be at least 1".into(),
            ));
        }
        fn repeated<T: PartialEq + std::fmt::Debug>(what: &str, v: &[T]) -> Result<(), String> {
            match (1..v.len()).find(|&k| v[..k].contains(&v[k])) {
                Some(k) => Err(format!("{what} lists {:?} twice; each value once", v[k])),
                None => Ok(()),
            }
        }
        repeated("strategies", &self.strategies)
            .and_then(|_| repeated("robots", &self.robots))
            .and_then(|_| repeated("protocols", &self.protocols))
            .and_then(|_| repeated("loss", &self.loss))
            .map_err(invalid)?;
        Ok(())
    }

    /// The value of each axis in combination `k` (the first axis varies
    /// slowest).
    fn combo(&self, mut k: usize) -> Vec<usize> {
        let mut v = vec![0; self.axes.len()];
        for (a, slot) in self.axes.iter().zip(v.iter_mut()).rev() {
            *slot = k % a.values.len();
            k /= a.values.len();
        }
        v
    }

    /// Each axis names a field once, has values, and each value fits each
    /// scenario alone (combinations are checked by [`Sweep::check`]).
    fn check_axes(&self) -> Result<(), SweepError> {
        let at = |path: &str, k: usize| match self.places.get(path).and_then(|p| p.get(k)) {
            Some((line, col)) => format!("{}:{line}:{col}", self.origin),
            None => self.origin.clone(),
        };
        let invalid = |path: String, message: String| SweepError::Invalid { path, message };
        for (i, a) in self.axes.iter().enumerate() {
            if let Some((_, list)) = OWN_LISTS
                .iter()
                .find(|(p, _)| a.path == *p || a.path.starts_with(&format!("{p}.")))
            {
                return Err(invalid(
                    self.origin.clone(),
                    format!(
                        "vary names `{}`; sweep that with the sweep's own `{list}` list",
                        a.path
                    ),
                ));
            }
            if self.axes[..i].iter().any(|b| b.path == a.path) {
                return Err(invalid(
                    self.origin.clone(),
                    format!("vary names `{}` twice; each field once", a.path),
                ));
            }
            if a.values.is_empty() {
                return Err(invalid(
                    self.origin.clone(),
                    format!(
                        "vary gives `{}` no value; expected a list of one or more",
                        a.path
                    ),
                ));
            }
            for (k, v) in a.values.iter().enumerate() {
                if a.values[..k].contains(v) {
                    return Err(invalid(
                        at(&a.path, k),
                        format!("vary lists {v} twice for `{}`; each value once", a.path),
                    ));
                }
                for (label, s) in &self.scenarios {
                    s.clone().set_field(&a.path, v).map_err(|m| {
                        let on = if self.scenarios.len() > 1 {
                            format!(" (on {label})")
                        } else {
                            String::new()
                        };
                        invalid(at(&a.path, k), format!("{m}{on}"))
                    })?;
                }
            }
        }
        Ok(())
    }
}

/// A list's values as options, `[None]` for an empty list (the scenario's
/// own).
fn listed<T: Clone>(v: &[T]) -> Vec<Option<T>> {
    if v.is_empty() {
        vec![None]
    } else {
        v.iter().cloned().map(Some).collect()
    }
}
