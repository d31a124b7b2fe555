//! Protocols a program registers by name, beside the built-in ones of
//! [`ProtocolSpec`]: once registered, a name works wherever a protocol is
//! named (scenario files as `protocol: registered("name")`,
//! [`ProtocolSpec::by_name`], sweeps' `protocols`, `--protocol`). Owns the
//! process-wide list; it may not build anything but a protocol through
//! its factory.

use super::{Protocol, ProtocolSpec};
use crate::ids::RobotId;
use crate::strategy::RegisterError;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::{Arc, RwLock};

/// Builds robot `me`'s protocol for a team of `team` robots.
pub type ProtocolFactory = Arc<dyn Fn(RobotId, u32) -> Box<dyn Protocol> + Send + Sync>;

struct Entry {
    /// Leaked once per registration: names live as long as the process,
    /// as [`ProtocolSpec::name`] promises.
    name: &'static str,
    about: String,
    make: ProtocolFactory,
    /// Whether it broadcasts on a heartbeat (asked of one instance when
    /// registered), so that runs end by `settle_ticks`.
    periodic: bool,
}

static REGISTERED: RwLock<Vec<Entry>> = RwLock::new(Vec::new());

fn registered() -> std::sync::RwLockReadGuard<'static, Vec<Entry>> {
    // A push is the only write: a poisoned lock holds a whole list.
    REGISTERED.read().unwrap_or_else(|e| e.into_inner())
}

/// A registered protocol, by its place in the registry; written in a
/// scenario file by its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegisteredProtocol(u32);

impl RegisteredProtocol {
    /// The name it was registered under.
    pub fn name(self) -> &'static str {
        registered()[self.0 as usize].name
    }

    /// Looks a registered name up.
    pub fn find(name: &str) -> Option<RegisteredProtocol> {
        registered()
            .iter()
            .position(|e| e.name == name)
            .map(|k| RegisteredProtocol(k as u32))
    }

    pub(super) fn build(self, me: RobotId, team: u32) -> Box<dyn Protocol> {
        let make = registered()[self.0 as usize].make.clone();
        make(me, team)
    }

    pub(super) fn periodic(self) -> bool {
        registered()[self.0 as usize].periodic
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
    let ok = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !ok {
        return Err(RegisterError::BadName(name.to_string()));
    }
    let periodic = make(0, 1).heartbeat().is_some();
    let mut list = REGISTERED.write().unwrap_or_else(|e| e.into_inner());
    if ProtocolSpec::NAMES.contains(&name) || list.iter().any(|e| e.name == name) {
        return Err(RegisterError::Taken(name.to_string()));
    }
    list.push(Entry {
        name: Box::leak(name.to_string().into_boxed_str()),
        about: about.to_string(),
        make: Arc::new(make),
        periodic,
    });
    Ok(())
}

/// The registered protocols' names, in registration order.
pub fn registered_names() -> Vec<&'static str> {
    registered().iter().map(|e| e.name).collect()
}

/// Every protocol's name, built-in then registered, with its description
/// for the registered ones.
pub fn protocols_described() -> Vec<(String, String)> {
    ProtocolSpec::NAMES
        .iter()
        .map(|n| (n.to_string(), String::new()))
        .chain(
            registered()
                .iter()
                .map(|e| (e.name.to_string(), e.about.clone())),
        )
        .collect()
}
