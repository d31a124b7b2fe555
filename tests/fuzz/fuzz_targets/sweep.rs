//! The sweep parser on any text (scenario paths point nowhere, so only the
//! sweep's own fields and its errors are exercised).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = essaim::sweep::Sweep::from_ron(text, "fuzz.ron", std::path::Path::new("/nonexistent"));
    }
});
