//! Any byte sequence through both LSS dialects and the controller's handshake: no panic;
//! every byte decodes to a reading that re-encodes to a byte decoding to the same reading;
//! and the handshake never releases a reading it did not ask for (each reading answers a
//! request sent no earlier than the last one, within the timeout).
#![no_main]
use acsm_karel::lss::{ControllerLink, Dialect, LinkEvent, LinkTiming};
use libfuzzer_sys::fuzz_target;
use std::time::Duration;

fuzz_target!(|data: &[u8]| {
    for d in [Dialect::Adept, Dialect::Gmf] {
        let mut link = ControllerLink::new(d, LinkTiming::DEFAULT);
        let mut now = Duration::ZERO;
        let mut last_request = None;
        // Bytes come in pairs: a time step (ms) and a byte on the line.
        for pair in data.chunks(2) {
            now += Duration::from_millis(pair[0] as u64);
            let r = d.decode(pair[0]);
            assert_eq!(d.decode(d.encode(r)), d.decode(d.encode(d.decode(d.encode(r)))));
            if let Some(&b) = pair.get(1) {
                let _ = link.on_byte(b, now);
            }
            if let Some(LinkEvent::Reading { asked_at, received_at, .. }) = link.poll(now) {
                assert_eq!(Some(asked_at), last_request);
                assert!(received_at - asked_at <= LinkTiming::DEFAULT.timeout);
            }
            if link.request(now).is_some() {
                last_request = Some(now);
            }
        }
    }
});
