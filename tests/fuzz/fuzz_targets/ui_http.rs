//! `essaim ui`'s request-head parser on any bytes, and on every prefix of
//! them: an error, "not yet whole" or a head, never a panic; a head once
//! whole stays the same head however much more arrives.
#![no_main]
use essaim::ui::http::parse_head;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let whole = parse_head(data);
    for cut in 0..data.len() {
        if let Ok(Some((head, used))) = parse_head(&data[..cut]) {
            assert_eq!(whole, Ok(Some((head, used))));
            break;
        }
    }
});
