//! The Moving AI `.map` and `.scen` parsers on any text.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = essaim::scenario::maps::parse_movingai(text, "fuzz.map");
        let _ = essaim::scenario::maps::parse_scen(text, "fuzz.scen");
    }
});
