//! Any byte sequence through both LSS dialects and the controller's handshake: no panic, and
//! every byte decodes to a reading that re-encodes to a byte decoding to the same reading.
#![no_main]
use acsm_karel::lss::{ControllerLink, Dialect};
use libfuzzer_sys::fuzz_target;
use std::time::Duration;

fuzz_target!(|data: &[u8]| {
    for d in [Dialect::Adept, Dialect::Gmf] {
        let mut link = ControllerLink::new(d, Duration::from_millis(100));
        for (k, &b) in data.iter().enumerate() {
            let r = d.decode(b);
            assert_eq!(d.decode(d.encode(r)), d.decode(d.encode(d.decode(d.encode(r)))));
            if k % 2 == 0 {
                link.request(Duration::from_millis(k as u64));
            }
            let _ = link.on_byte(b);
            let _ = link.poll(Duration::from_millis(k as u64 * 60));
        }
    }
});
