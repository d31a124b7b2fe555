//! Sweep axes over scenario fields: `vary: {"comm.range": [5.0, 10.0]}`
//! in a sweep file, [`SweepBuilder::vary`](super::SweepBuilder::vary) in
//! code. Owns the axes' file form (values kept as the RON text written,
//! so that `constant(0.2)` or `every_step` mean what they mean in a
//! scenario file) and where each value stands in the file, for errors.
//! Setting a value is [`Scenario::set_field`](crate::Scenario::set_field).

use ron::value::RawValue;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One axis: a scenario field and the values it takes, as RON text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Axis {
    /// The field's path, as in a scenario file (`comm.range`).
    pub path: String,
    /// Its values, RON text each (`5.0`, `constant(0.1)`).
    pub values: Vec<String>,
}

/// Paths a sweep sweeps by its own lists: an axis on one of them would
/// give two columns of one name, or keys that disagree with the rows.
pub(super) const OWN_LISTS: &[(&str, &str)] = &[
    ("seed", "seeds"),
    ("strategy", "strategies"),
    ("robots", "robots"),
    ("comm.protocol", "protocols"),
];

/// The `vary` field of a sweep file: axes in the order written.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Vary(pub Vec<Axis>);

impl Serialize for Vary {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for a in &self.0 {
            let raws = a
                .values
                .iter()
                .map(|v| RawValue::from_ron(v).map(|r| r.to_owned()))
                .collect::<Result<Vec<Box<RawValue>>, _>>()
                .map_err(serde::ser::Error::custom)?;
            m.serialize_entry(&a.path, &raws)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Vary {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Vary, D::Error> {
        struct Axes;
        impl<'de> Visitor<'de> for Axes {
            type Value = Vary;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(r#"a map from field paths to lists of values, e.g. {"comm.range": [5.0, 10.0]}"#)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Vary, A::Error> {
                let mut axes = Vec::new();
                while let Some((path, values)) = m.next_entry::<String, Vec<Box<RawValue>>>()? {
                    axes.push(Axis {
                        path,
                        values: values
                            .iter()
                            .map(|v| v.get_ron().trim().to_string())
                            .collect(),
                    });
                }
                Ok(Vary(axes))
            }
        }
        d.deserialize_map(Axes)
    }
}

/// Where each axis value stands in a sweep file's text: `(line, column)`
/// by path and value number. Read apart from the sweep itself, borrowing
/// the text, so that a value's place is known without carrying spans in
/// the file's type.
pub(super) fn positions(text: &str) -> BTreeMap<String, Vec<(usize, usize)>> {
    #[derive(Deserialize)]
    #[serde(rename = "Sweep")]
    struct Only<'a> {
        #[serde(default, borrow)]
        vary: BTreeMap<String, Vec<&'a RawValue>>,
    }
    let Ok(only) = ron::from_str::<Only<'_>>(text) else {
        return BTreeMap::new(); // the sweep's own parse reports it
    };
    only.vary
        .into_iter()
        .map(|(path, values)| {
            let places = values
                .iter()
                .map(|v| {
                    let raw = v.get_ron();
                    let lead = raw.len() - raw.trim_start().len();
                    let at = (raw.as_ptr() as usize - text.as_ptr() as usize) + lead;
                    line_col(text, at)
                })
                .collect();
            (path, places)
        })
        .collect()
}

/// 1-based line and column of byte `at`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |k| k + 1) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_keep_their_text_order_and_place() {
        let text = "(\n  vary: {\"comm.range\": [5, 10.5], \"comm.loss\": [constant(0.2)]},\n)";
        #[derive(Deserialize)]
        struct F {
            vary: Vary,
        }
        let f: F = ron::from_str(text).unwrap();
        assert_eq!(f.vary.0[0].path, "comm.range");
        assert_eq!(f.vary.0[0].values, ["5", "10.5"]);
        assert_eq!(f.vary.0[1].values, ["constant(0.2)"]);
        let p = positions(text);
        assert_eq!(p["comm.range"], [(2, 25), (2, 28)]);
        assert_eq!(p["comm.loss"], [(2, 49)]);
        let back = ron::to_string(&f.vary).unwrap();
        assert!(back.contains("constant(0.2)"), "{back}");
    }
}
