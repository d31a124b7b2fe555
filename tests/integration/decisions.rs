//! What every shipped scenario × strategy decides, independent of how the
//! trace is encoded: the outcome JSON without `trace_hash` and `events`,
//! and each robot's sequence of orders, acknowledgements and decision
//! notes (as FNV-1a 64 digests of their JSON lines). An exact accelerator
//! may change the trace (fewer, batched events) but never these.
//!
//! The record is `tests/data/decisions/shipped.json` (and `large.json` for
//! the two 64-robot runs of `scenarios/scale/`). To write it again, when a
//! change is meant to alter decisions (and CHANGELOG.md says why):
//!
//! ```sh
//! ESSAIM_RECORD_DECISIONS=1 cargo test --release --test integration decisions
//! ```

use essaim::trace::{TraceEvent, TraceSink};
use essaim::{Scenario, Simulation};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Per-robot digests of the decision events, fed in trace order.
#[derive(Default)]
struct Decisions {
    robots: BTreeMap<u32, u64>,
}

impl TraceSink for Decisions {
    fn record(&mut self, event: &TraceEvent) {
        let robot = match event {
            TraceEvent::Order { robot, .. }
            | TraceEvent::Ack { robot, .. }
            | TraceEvent::Note { robot, .. } => *robot,
            _ => return,
        };
        let line = serde_json::to_string(event).expect("events serialize");
        let h = self.robots.entry(robot).or_insert(FNV_OFFSET);
        for b in line.bytes().chain(std::iter::once(b'\n')) {
            *h = (*h ^ b as u64).wrapping_mul(FNV_PRIME);
        }
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// What one run decided, as recorded.
fn decided(scenario: &Scenario) -> Value {
    let mut sink = Decisions::default();
    let outcome = Simulation::new(scenario)
        .expect("shipped strategies are registered")
        .with_trace(&mut sink)
        .run()
        .outcome;
    let mut v = serde_json::to_value(&outcome).expect("outcomes serialize");
    let o = v.as_object_mut().expect("an outcome is an object");
    o.remove("trace_hash");
    o.remove("events");
    let seqs: Map<String, Value> = sink
        .robots
        .iter()
        .map(|(r, h)| (r.to_string(), Value::String(format!("{h:016x}"))))
        .collect();
    o.insert("robot_sequences".into(), Value::Object(seqs));
    v
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Compares `runs` with the record at `file`, or writes it when
/// `ESSAIM_RECORD_DECISIONS` is set.
fn check(file: &str, runs: Vec<(String, Scenario)>) {
    let path = root().join("tests/data/decisions").join(file);
    let got: BTreeMap<String, Value> = runs.iter().map(|(k, s)| (k.clone(), decided(s))).collect();
    let text = serde_json::to_string_pretty(&got).unwrap();
    if std::env::var_os("ESSAIM_RECORD_DECISIONS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text + "\n").unwrap();
        return;
    }
    // Through the same text as the record, so that a float parsed back
    // (serde_json's default parse may be an ulp off) compares equal.
    let got: BTreeMap<String, Value> = serde_json::from_str(&text).unwrap();
    let want: BTreeMap<String, Value> = serde_json::from_str(
        &std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap();
    assert_eq!(
        want.keys().collect::<Vec<_>>(),
        got.keys().collect::<Vec<_>>(),
        "the runs recorded in {file} are not the runs made"
    );
    let mut differ = Vec::new();
    for (k, w) in &want {
        let g = &got[k];
        // Only the recorded fields count: an outcome may gain fields.
        let (wo, go) = (w.as_object().unwrap(), g.as_object().unwrap());
        let fields: Vec<&String> = wo.keys().filter(|f| wo.get(*f) != go.get(*f)).collect();
        if !fields.is_empty() {
            differ.push(format!("{k}: {fields:?}"));
        }
    }
    assert!(
        differ.is_empty(),
        "{} of {} runs decide otherwise than recorded in {file}:\n{}",
        differ.len(),
        want.len(),
        differ.join("\n")
    );
}

fn shipped_scenarios() -> Vec<PathBuf> {
    let mut v = Vec::new();
    for dir in ["scenarios", "scenarios/figures"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        files.sort();
        v.extend(files);
    }
    v
}

fn key(path: &Path, strategy: &str) -> String {
    let rel = path.strip_prefix(root()).unwrap_or(path);
    format!("{} {strategy}", rel.display())
}

#[test]
fn every_shipped_scenario_and_strategy_decides_as_recorded() {
    let mut runs = Vec::new();
    for path in shipped_scenarios() {
        let base = Scenario::from_file(&path).unwrap();
        for name in crate::common::strategies() {
            let mut s = base.clone();
            s.strategy = name.to_string();
            runs.push((key(&path, name), s));
        }
    }
    check("shipped.json", runs);
}

/// The two 64-robot nearest runs of `scenarios/scale/` (about 25 s).
#[test]
fn the_large_nearest_runs_decide_as_recorded() {
    let runs = ["64room-r1000.ron", "64room-r10.ron"]
        .iter()
        .map(|f| {
            let p = root().join("scenarios/scale").join(f);
            (key(&p, "nearest"), Scenario::from_file(&p).unwrap())
        })
        .collect();
    check("large.json", runs);
}
