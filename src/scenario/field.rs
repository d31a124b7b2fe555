//! One setting of a checked scenario changed by its path in the file
//! (`comm.range`, `sensor.radius`, `body.slip`, `redecide`), from RON
//! text, as a sweep axis or a script does. Owns the path syntax and the
//! splice of a value into a section's RON form; the section's own
//! deserializer parses the value and [`Scenario::check`] judges the
//! result, so any field a scenario file accepts can be set, with the
//! file's own rules and messages.
//!
//! How: the section (`comm`) is written in RON's compact form, the value
//! text replaces the field's text there (a nested path descends into the
//! struct or enum variant that holds it), and the section is read back.
//! A field that does not exist is refused with the fields that do.

use super::Scenario;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The sections of a scenario a path may start with.
pub const SECTIONS: &[&str] = &[
    "sensor",
    "comm",
    "strategy",
    "redecide",
    "targets",
    "movement",
    "costs",
    "body",
    "traffic",
    "schedule",
    "planner",
    "isolation",
    "seed",
    "max_ticks",
    "known",
    "faults",
    "mapping",
    "robots",
];

impl Scenario {
    /// Sets the field at `path` (dot-separated, as in the file:
    /// `comm.range`) to the RON `value` (`20.0`, `Constant(0.1)`,
    /// `every_step`) and checks the scenario again (robots are placed
    /// again). On error the scenario is unchanged and the message says
    /// what is wrong: an unknown field (with the ones there are), a value
    /// of the wrong type, or a value the scenario's checks refuse.
    ///
    /// ```
    /// let mut s = essaim::Scenario::from_file("scenarios/rooms.ron").unwrap();
    /// s.set_field("comm.range", "20.0").unwrap();
    /// assert_eq!(s.comm.range, 20.0);
    /// let e = s.set_field("comm.rnage", "3").unwrap_err();
    /// assert!(e.contains("`rnage`") && e.contains("range"), "{e}");
    /// ```
    pub fn set_field(&mut self, path: &str, value: &str) -> Result<(), String> {
        let mut parts = path.split('.');
        let section = parts.next().unwrap_or_default();
        let rest: Vec<&str> = parts.collect();
        if rest.iter().any(|p| p.is_empty()) || section.is_empty() {
            return Err(format!(
                "`{path}` is not a field path; expected names joined by dots, e.g. comm.range"
            ));
        }
        let mut s = self.clone();
        macro_rules! sections {
            ($($name:ident),*) => {
                match section {
                    $(stringify!($name) => s.$name = set_in(&s.$name, path, &rest, value)?,)*
                    _ => {
                        return Err(format!(
                            "no scenario field `{section}`; a path starts with one of {}",
                            SECTIONS.join(", ")
                        ))
                    }
                }
            };
        }
        sections!(
            sensor, comm, strategy, redecide, targets, movement, costs, body, traffic, schedule,
            planner, isolation, seed, max_ticks, known, faults, mapping, robots
        );
        s.check().map_err(|e| match e {
            super::ScenarioError::Invalid { message, .. } => message,
            e => e.to_string(),
        })?;
        *self = s;
        Ok(())
    }
}

/// `section` with the field at `rest` (below the section) set to `value`.
fn set_in<T: Serialize + DeserializeOwned>(
    section: &T,
    path: &str,
    rest: &[&str],
    value: &str,
) -> Result<T, String> {
    let text = ron::ser::to_string(section).map_err(|e| format!("{path}: {e}"))?;
    let patched = splice(&text, path, rest, value.trim())?;
    ron::from_str(&patched).map_err(|e| {
        // The error is about the value (the rest was written by serde).
        format!("{path} = {}: {}", value.trim(), e.code)
    })
}

/// `text` (one RON value in compact form) with the field at `rest`
/// replaced by `value`.
fn splice(text: &str, path: &str, rest: &[&str], value: &str) -> Result<String, String> {
    let Some((&name, deeper)) = rest.split_first() else {
        return Ok(value.to_string());
    };
    let (open, close) = body(text).ok_or_else(|| {
        let above = &path[..path.len() - rest.iter().map(|p| p.len() + 1).sum::<usize>()];
        format!("{above} is `{text}`, which has no field `{name}`")
    })?;
    let fields = fields(&text[open + 1..close], open + 1);
    match fields.iter().find(|f| f.0 == name) {
        Some(&(_, from, to)) => {
            let inner = splice(&text[from..to], path, deeper, value)?;
            Ok(format!("{}{inner}{}", &text[..from], &text[to..]))
        }
        None => {
            let above = &path[..path.len() - rest.iter().map(|p| p.len() + 1).sum::<usize>()];
            let names: Vec<&str> = fields.iter().map(|f| f.0).collect();
            Err(if names.is_empty() {
                format!("{above} is `{text}`, which has no field `{name}`")
            } else {
                format!(
                    "{above} has no field `{name}`; its fields are {}",
                    names.join(", ")
                )
            })
        }
    }
}

/// The parentheses around a struct's fields in `text`: `(a:1)`, a named
/// variant's `Name(a:1)`, or the struct inside `Some(...)` or a newtype
/// variant `Name((a:1))`.
fn body(text: &str) -> Option<(usize, usize)> {
    let start = text.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
    if !text[start..].starts_with('(') || !text.ends_with(')') {
        return None;
    }
    let (open, close) = (start, text.len() - 1);
    let inner = &text[open + 1..close];
    // One value that is itself a struct: descend into it.
    if fields(inner, 0).is_empty() && matching(inner, 0) == Some(inner.len() - 1) {
        return body(inner).map(|(a, b)| (a + open + 1, b + open + 1));
    }
    Some((open, close))
}

/// The named fields of a struct body (`a:1,b:(c:2)`): name and the span of
/// its value, offset by `base`. Empty for a body without names (a tuple).
fn fields(inner: &str, base: usize) -> Vec<(&str, usize, usize)> {
    let mut out = Vec::new();
    let b = inner.as_bytes();
    let mut k = 0;
    while k < b.len() {
        let name_end = k + inner[k..]
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(inner.len() - k);
        if name_end == k || b.get(name_end) != Some(&b':') {
            return Vec::new();
        }
        let from = name_end + 1;
        let to = value_end(inner, from);
        out.push((&inner[k..name_end], base + from, base + to));
        k = to + 1; // past the comma
    }
    out
}

/// Where the value starting at `from` ends: the next comma at this depth,
/// or the end.
fn value_end(s: &str, from: usize) -> usize {
    let b = s.as_bytes();
    let mut k = from;
    while k < b.len() {
        match b[k] {
            b',' => return k,
            b'(' | b'[' | b'{' => k = matching(s, k).unwrap_or(b.len() - 1),
            b'"' => k = string_end(s, k),
            b'\'' => k = string_end(s, k),
            _ => {}
        }
        k += 1;
    }
    b.len()
}

/// The bracket closing the one at `open`.
fn matching(s: &str, open: usize) -> Option<usize> {
    let b = s.as_bytes();
    let mut depth = 0usize;
    let mut k = open;
    while k < b.len() {
        match b[k] {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            b'"' | b'\'' => k = string_end(s, k),
            _ => {}
        }
        k += 1;
    }
    None
}

/// The quote closing the string or char opened at `k`.
fn string_end(s: &str, k: usize) -> usize {
    let b = s.as_bytes();
    let q = b[k];
    let mut j = k + 1;
    while j < b.len() && b[j] != q {
        if b[j] == b'\\' {
            j += 1;
        }
        j += 1;
    }
    j.min(b.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splices_nested_fields_and_variants() {
        let t = "(range:10.0,loss:Constant(0.0),protocol:Delta(forward:true),name:\"a,b\")";
        let p = |rest: &[&str], v| splice(t, &format!("comm.{}", rest.join(".")), rest, v);
        assert_eq!(
            p(&["range"], "3").unwrap(),
            t.replace("range:10.0", "range:3")
        );
        assert_eq!(
            p(&["protocol", "forward"], "false").unwrap(),
            t.replace("forward:true", "forward:false")
        );
        assert_eq!(
            p(&["name"], "\"c\"").unwrap(),
            t.replace("\"a,b\"", "\"c\"")
        );
        let e = p(&["rnage"], "3").unwrap_err();
        assert!(e.contains("range, loss, protocol, name"), "{e}");
        let e = p(&["loss", "p"], "3").unwrap_err();
        assert!(e.contains("comm.loss is `Constant(0.0)`"), "{e}");
        assert_eq!(
            splice("Some((a:1,b:2))", "x", &["b"], "5").unwrap(),
            "Some((a:1,b:5))"
        );
    }
}
