//! The scenario parser and its checks on any text: an error or a
//! scenario, never a panic; a scenario that loads also builds a simulation
//! (runs are left to the random-scenario property test: a fuzzer's maps
//! can be large).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(s) = essaim::Scenario::from_ron(text, "fuzz.ron", std::path::Path::new("/nonexistent"))
    {
        let _ = essaim::Simulation::new(&s);
    }
});
