//! The ASCII map parser (`.txt` files and inline maps) on any text.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = essaim::scenario::maps::parse_ascii(text.lines(), "fuzz.txt", 1);
    }
});
