//! `essaim serve`'s framer and order parser on any byte stream, cut into
//! reads at the bytes' own values: frames never panic, and every message
//! the framer finds parses or is refused.
#![no_main]
use essaim::serve::protocol::{Framer, Frame, parse_order};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut f = Framer::default();
    let mut rest = data;
    while !rest.is_empty() {
        let n = (rest[0] as usize % 17 + 1).min(rest.len());
        for frame in f.push(&rest[..n]) {
            if let Frame::Message(m) = frame {
                let _ = parse_order(&m);
            }
        }
        rest = &rest[n..];
    }
    if let Some(Frame::Message(m)) = f.flush() {
        let _ = parse_order(&m);
    }
});
