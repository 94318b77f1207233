//! Any bytes into the ICU path decoder, fed in two pieces: no panic; every reported offset
//! lies inside the input; a path it yields re-encodes to a download it decodes again.
#![no_main]
use acsm_karel::icu::{encode_path, IcuError, PathDecoder, PathEvent};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let cut = data.first().map_or(0, |&b| b as usize % (data.len() + 1));
    let mut d = PathDecoder::default();
    let mut events = d.feed(&data[..cut]);
    events.extend(d.feed(&data[cut..]));
    for e in events {
        match e {
            PathEvent::Error(IcuError::BadField { offset, .. } | IcuError::Stray { offset, .. }) => assert!(offset < data.len() as u64),
            PathEvent::Error(IcuError::BadType { .. }) => unreachable!("not a path error"),
            PathEvent::Path(p) => {
                let bytes = encode_path(&p).expect("a decoded path fits the fields");
                assert_eq!(PathDecoder::default().feed(&bytes), vec![PathEvent::Path(p)]);
            }
        }
    }
});
