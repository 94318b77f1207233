//! Structure-aware (issue #11): a stream of valid status frames with noise between them,
//! fed in arbitrary pieces. Every frame whose bytes are intact is decoded, in order, when the
//! noise holds no 0x7F (no start word can begin in it). Noise that does can swallow the next
//! frame: a frame has no checksum (App. G), so `7F FF 00` + a frame reads as a frame of
//! type 0x007F — the limit `docs/protocols.md` states.
#![no_main]
use acsm_karel::icu::{StatusDecoder, StatusEvent, StatusFrame, StatusKind, MAX_ERROR_CODE};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut it = data.iter().copied();
    let mut stream = Vec::new();
    let mut frames = Vec::new();
    let mut cuts = Vec::new();
    let word = |it: &mut dyn Iterator<Item = u8>| {
        u16::from(it.next().unwrap_or(0)) << 8 | u16::from(it.next().unwrap_or(0))
    };
    while let Some(noise) = it.next() {
        for _ in 0..noise % 24 {
            let b = it.next().unwrap_or(0);
            stream.push(if b == 0x7F { 0x7E } else { b });
        }
        let code = 1 + word(&mut it) % MAX_ERROR_CODE;
        let f = StatusFrame {
            kind: StatusKind::from_code(code).unwrap(),
            x_mm: word(&mut it) as i16,
            y_mm: word(&mut it) as i16,
            r_deg: word(&mut it) as i16,
        };
        stream.extend(f.encode());
        frames.push(f);
        cuts.push(it.next().unwrap_or(0) as usize);
    }
    let mut d = StatusDecoder::default();
    let mut got = Vec::new();
    let mut at: usize = 0;
    for c in &cuts {
        let end = at.saturating_add(1 + c % 23).min(stream.len());
        d.feed_each(&stream[at..end], |e| {
            if let StatusEvent::Frame(f) = e {
                got.push(f);
            }
        });
        at = end;
    }
    d.feed_each(&stream[at..], |e| {
        if let StatusEvent::Frame(f) = e {
            got.push(f);
        }
    });
    assert_eq!(got, frames);
});
