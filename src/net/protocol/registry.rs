//! Protocols a program registers by name, beside the built-in ones of
//! [`ProtocolSpec`]: once registered, a name works wherever a protocol is
//! named (scenario files as `protocol: registered("name")`,
//! [`ProtocolSpec::by_name`], sweeps' `protocols`, `--protocol`). Owns the
//! process-wide list; it may not build anything but a protocol through
//! its factory.

use super::{Protocol, ProtocolSpec};
use crate::ids::RobotId;
use crate::names::RegisterError;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::Arc;

/// Builds robot `me`'s protocol for a team of `team` robots.
pub type ProtocolFactory = Arc<dyn Fn(RobotId, u32) -> Box<dyn Protocol> + Send + Sync>;

/// What a registration keeps: the factory, and whether the protocol
/// broadcasts on a heartbeat (asked of one instance when registered), so
/// that runs end by `settle_ticks`.
type Entry = (ProtocolFactory, bool);

static REGISTERED: crate::names::Registry<Entry> = crate::names::Registry::new("protocol");

/// A registered protocol, by its place in the registry; written in a
/// scenario file by its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegisteredProtocol(u32);

impl RegisteredProtocol {
    /// The name it was registered under.
    pub fn name(self) -> &'static str {
        REGISTERED.get(self.0 as usize).0
    }

    /// Looks a registered name up.
    pub fn find(name: &str) -> Option<RegisteredProtocol> {
        REGISTERED.find(name).map(|k| RegisteredProtocol(k as u32))
    }

    pub(super) fn build(self, me: RobotId, team: u32) -> Box<dyn Protocol> {
        (REGISTERED.get(self.0 as usize).1.0)(me, team)
    }

    pub(super) fn periodic(self) -> bool {
        REGISTERED.get(self.0 as usize).1.1
    }
}

impl Serialize for RegisteredProtocol {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for RegisteredProtocol {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        RegisteredProtocol::find(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "no protocol registered as `{name}`; registered: {}",
                registered_names().join(", ")
            ))
        })
    }
}

/// Registers a dissemination protocol under `name`, with a one-line
/// description, for the whole process: `make(robot, team_size)` builds
/// each robot's.
///
/// ```
/// use essaim::net::{self, DeltaBroadcast, Protocol, ProtocolSpec};
/// net::register_protocol("own-cells", "own observations only", |_, _| {
///     Box::new(DeltaBroadcast::own_only()) as Box<dyn Protocol>
/// })?;
/// let spec = ProtocolSpec::by_name("own-cells").unwrap();
/// assert_eq!(spec.name(), "own-cells");
/// # Ok::<(), essaim::strategy::RegisterError>(())
/// ```
pub fn register_protocol(
    name: &str,
    about: &str,
    make: impl Fn(RobotId, u32) -> Box<dyn Protocol> + Send + Sync + 'static,
) -> Result<(), RegisterError> {
    let periodic = make(0, 1).heartbeat().is_some();
    REGISTERED.add(
        name,
        about,
        (Arc::new(make), periodic),
        &ProtocolSpec::NAMES,
    )?;
    Ok(())
}

/// The registered protocols' names, in registration order.
pub fn registered_names() -> Vec<&'static str> {
    REGISTERED.names()
}

/// Every protocol's name, built-in then registered, with its description
/// for the registered ones.
pub fn protocols_described() -> Vec<(String, String)> {
    ProtocolSpec::NAMES
        .iter()
        .map(|n| (n.to_string(), String::new()))
        .chain(
            REGISTERED
                .described()
                .into_iter()
                .map(|(n, a)| (n.to_string(), a)),
        )
        .collect()
}
