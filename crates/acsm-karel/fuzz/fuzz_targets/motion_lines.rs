//! Any bytes into the motion-link line decoder, both directions: no panic.
#![no_main]
use acsm_karel::motion::LineDecoder;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = LineDecoder::default().commands(data);
    let _ = LineDecoder::default().replies(data);
});
