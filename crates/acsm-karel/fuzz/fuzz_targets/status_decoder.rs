//! Any bytes into the status decoder: no panic; frames it yields re-encode to themselves.
#![no_main]
use acsm_karel::icu::{StatusDecoder, StatusEvent};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut d = StatusDecoder::default();
    for e in d.feed(data) {
        if let StatusEvent::Frame(f) = e {
            let again: Vec<_> = StatusDecoder::default().feed(&f.encode());
            assert_eq!(again, vec![StatusEvent::Frame(f)]);
        }
    }
});
