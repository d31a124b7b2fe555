//! The process-wide lists of names a program registers (strategies,
//! protocols, sensors), each beside the built-in ones of its kind: one
//! `Registry` per kind. Owns the list and the rule for a name; the kinds'
//! modules own what a name builds.
//!
//! Registration is additive (a name, once registered, stays): a run
//! resolves names when it is built, and nothing about a run depends on
//! when or in what order names were registered.

use std::sync::{RwLock, RwLockReadGuard};

/// Why a registration was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RegisterError {
    /// The name is taken, by a built-in one or an earlier registration.
    #[error("a {kind} named `{name}` is already registered")]
    Taken {
        /// What was registered: "strategy", "protocol", "sensor".
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// The name could not be written in a scenario file or on a command line.
    #[error(
        "`{name}` is not a {kind} name; expected letters, digits, `-`, `_` or `.`, starting with a letter"
    )]
    BadName {
        /// What was registered.
        kind: &'static str,
        /// The name.
        name: String,
    },
}

/// One registered name.
pub(crate) struct Entry<F> {
    /// Leaked once per registration, so that names live as long as the
    /// process and can be handed out as `&'static str`.
    pub name: &'static str,
    pub about: String,
    pub make: F,
}

/// The names of one kind a program registered, in registration order.
pub(crate) struct Registry<F> {
    kind: &'static str,
    list: RwLock<Vec<Entry<F>>>,
}

impl<F: Clone> Registry<F> {
    pub const fn new(kind: &'static str) -> Self {
        Registry {
            kind,
            list: RwLock::new(Vec::new()),
        }
    }

    fn read(&self) -> RwLockReadGuard<'_, Vec<Entry<F>>> {
        // A push is the only write: a poisoned lock still holds a whole list.
        self.list.read().unwrap_or_else(|e| e.into_inner())
    }

    /// Adds `name` unless it is malformed, `built_in` or registered; its
    /// index.
    pub fn add(
        &self,
        name: &str,
        about: &str,
        make: F,
        built_in: &[&str],
    ) -> Result<usize, RegisterError> {
        let ok = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
        if !ok {
            return Err(RegisterError::BadName {
                kind: self.kind,
                name: name.to_string(),
            });
        }
        let mut list = self.list.write().unwrap_or_else(|e| e.into_inner());
        if built_in.contains(&name) || list.iter().any(|e| e.name == name) {
            return Err(RegisterError::Taken {
                kind: self.kind,
                name: name.to_string(),
            });
        }
        list.push(Entry {
            name: Box::leak(name.to_string().into_boxed_str()),
            about: about.to_string(),
            make,
        });
        Ok(list.len() - 1)
    }

    /// The index of a registered name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.read().iter().position(|e| e.name == name)
    }

    /// The name and factory at `k` (an index [`add`](Self::add) or
    /// [`find`](Self::find) gave).
    pub fn get(&self, k: usize) -> (&'static str, F) {
        let list = self.read();
        (list[k].name, list[k].make.clone())
    }

    /// Every registered name with its description.
    pub fn described(&self) -> Vec<(&'static str, String)> {
        self.read()
            .iter()
            .map(|e| (e.name, e.about.clone()))
            .collect()
    }

    /// Every registered name.
    pub fn names(&self) -> Vec<&'static str> {
        self.read().iter().map(|e| e.name).collect()
    }
}
