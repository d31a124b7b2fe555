//! Sensors a program registers by name, beside the built-in models of a
//! scenario's `sensor.model`: once registered, a name works in scenario
//! files as `sensor: (model: registered("name"))` and in sweeps' axes.
//! Owns the process-wide list; it builds nothing but a sensor through its
//! factory.

use super::Sensor;
use crate::names::{RegisterError, Registry};
use crate::scenario::SensorSpec;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::Arc;

/// Builds the run's sensor from the scenario's `sensor` section (its
/// radius and noise are there for the sensor to use).
pub type SensorFactory = Arc<dyn Fn(&SensorSpec) -> Box<dyn Sensor> + Send + Sync>;

static REGISTERED: Registry<SensorFactory> = Registry::new("sensor");

/// The names of the built-in sensor models, as a scenario file writes them.
pub const BUILT_IN_SENSORS: [&str; 4] = ["line_of_sight", "bump", "rays", "square"];

/// A registered sensor, by its place in the registry; written in a
/// scenario file by its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegisteredSensor(u32);

impl RegisteredSensor {
    /// The name it was registered under.
    pub fn name(self) -> &'static str {
        REGISTERED.get(self.0 as usize).0
    }

    /// Looks a registered name up.
    pub fn find(name: &str) -> Option<RegisteredSensor> {
        REGISTERED.find(name).map(|k| RegisteredSensor(k as u32))
    }

    /// The sensor, built for `spec`.
    pub fn build(self, spec: &SensorSpec) -> Box<dyn Sensor> {
        (REGISTERED.get(self.0 as usize).1)(spec)
    }
}

impl Serialize for RegisteredSensor {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for RegisteredSensor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        RegisteredSensor::find(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "no sensor registered as `{name}`; registered: {}",
                REGISTERED.names().join(", ")
            ))
        })
    }
}

/// Registers a sensor model under `name`, with a one-line description,
/// for the whole process: a scenario whose `sensor.model` is
/// `registered("name")` senses with `make(&scenario.sensor)`.
///
/// ```
/// use essaim::world::{self, LineOfSightSensor, Sensor};
/// world::register_sensor("wide-eyes", "line of sight, twice the radius", |spec| {
///     Box::new(LineOfSightSensor::new(2.0 * spec.radius)) as Box<dyn Sensor>
/// })?;
/// let text = r#"Scenario(map: Inline(["......"]), robots: At([(0, 0)]),
///     sensor: (model: registered("wide-eyes"), radius: 1.0))"#;
/// let s = essaim::Scenario::from_ron(text, "doc", ".".as_ref()).unwrap();
/// assert!(essaim::Simulation::new(&s).unwrap().run().outcome.completed);
/// # Ok::<(), essaim::names::RegisterError>(())
/// ```
pub fn register_sensor(
    name: &str,
    about: &str,
    make: impl Fn(&SensorSpec) -> Box<dyn Sensor> + Send + Sync + 'static,
) -> Result<(), RegisterError> {
    REGISTERED.add(name, about, Arc::new(make), &BUILT_IN_SENSORS)?;
    Ok(())
}

/// Every registered sensor's name and description, in registration order.
pub fn sensors_described() -> Vec<(&'static str, String)> {
    REGISTERED.described()
}
