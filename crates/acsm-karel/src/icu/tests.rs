use super::*;
use proptest::prelude::*;

fn pts() -> Vec<PathPoint> {
    vec![
        PathPoint {
            x_mm: 120,
            y_mm: -45,
            phi_deg: 30,
        },
        PathPoint {
            x_mm: 1130,
            y_mm: 0,
            phi_deg: -180,
        },
    ]
}

#[test]
fn path_bytes_example() {
    let b = encode_path(&pts()).unwrap();
    assert_eq!(
        std::str::from_utf8(&b).unwrap(),
        "D02  120  -45  30 1130    0-180"
    );
    let ev = PathDecoder::default().feed(&b);
    assert_eq!(ev, vec![PathEvent::Path(pts())]);
}

#[test]
fn encoder_refuses_what_does_not_fit() {
    assert_eq!(encode_path(&[]), Err(EncodeError::Empty));
    let many = vec![
        PathPoint {
            x_mm: 0,
            y_mm: 0,
            phi_deg: 0
        };
        100
    ];
    assert_eq!(
        encode_path(&many),
        Err(EncodeError::TooMany { points: 100 })
    );
    let bad = [PathPoint {
        x_mm: 0,
        y_mm: 0,
        phi_deg: 181,
    }];
    assert!(matches!(
        encode_path(&bad),
        Err(EncodeError::OutOfRange {
            point: 0,
            field: Field::Phi,
            ..
        })
    ));
    // Split: 250 points → 99 + 99 + 54, sharing end points, and each chunk encodes.
    let long: Vec<PathPoint> = (0..250)
        .map(|k| PathPoint {
            x_mm: k,
            y_mm: 0,
            phi_deg: 0,
        })
        .collect();
    let parts = split_path(&long);
    assert_eq!(
        parts.iter().map(|p| p.len()).collect::<Vec<_>>(),
        vec![99, 99, 54]
    );
    assert_eq!(parts[0].last(), parts[1].first());
    assert!(parts.iter().all(|p| encode_path(p).is_ok()));
}

#[test]
fn a_truncated_path_is_an_error_and_the_next_path_still_decodes() {
    let good = encode_path(&pts()).unwrap();
    let mut stream = good[..20].to_vec(); // cut inside the second point
    stream.extend_from_slice(&good);
    let ev = PathDecoder::default().feed(&stream);
    assert!(
        matches!(
            &ev[0],
            PathEvent::Error(IcuError::BadField {
                offset: 17,
                point: 1,
                field: Field::X,
                ..
            })
        ),
        "{ev:?}"
    );
    assert_eq!(ev[1], PathEvent::Path(pts()));
    assert_eq!(ev.len(), 2);
}

#[test]
fn a_bad_field_names_its_offset() {
    let ev = PathDecoder::default().feed(b"D01  12x  -45  30");
    assert_eq!(
        ev,
        vec![PathEvent::Error(IcuError::BadField {
            offset: 3,
            point: 0,
            field: Field::X,
            text: "  12x".into()
        })]
    );
}

#[test]
fn status_bytes_example() {
    let f = StatusFrame {
        kind: StatusKind::CrackPosition,
        x_mm: 512,
        y_mm: -75,
        r_deg: 45,
    };
    assert_eq!(
        f.encode(),
        [0x7F, 0xFF, 0x00, 0x10, 0x02, 0x00, 0xFF, 0xB5, 0x00, 0x2D]
    );
    let mut d = StatusDecoder::default();
    // Split across reads, with noise in front: the noise is reported, the frame decoded.
    let mut bytes = vec![0x00, 0x41];
    bytes.extend_from_slice(&f.encode());
    let mut ev = d.feed(&bytes[..7]);
    ev.extend(d.feed(&bytes[7..]));
    assert_eq!(
        ev,
        vec![
            StatusEvent::Error(IcuError::Stray {
                offset: 0,
                count: 2
            }),
            StatusEvent::Frame(f)
        ]
    );
}

#[test]
fn a_start_word_inside_data_does_not_lose_the_next_frame() {
    let mut d = StatusDecoder::default();
    let a = StatusFrame {
        kind: StatusKind::Update,
        x_mm: 32767,
        y_mm: 0,
        r_deg: 0,
    };
    let b = StatusFrame {
        kind: StatusKind::EndCrack,
        x_mm: 1,
        y_mm: 2,
        r_deg: 3,
    };
    let mut bytes = a.encode().to_vec();
    bytes.extend_from_slice(&b.encode());
    let frames: Vec<_> = d
        .feed(&bytes)
        .into_iter()
        .filter_map(|e| {
            if let StatusEvent::Frame(f) = e {
                Some(f)
            } else {
                None
            }
        })
        .collect();
    assert_eq!(frames, vec![a, b]);
    assert_eq!(
        StatusKind::from_code(9999),
        Some(StatusKind::KarelError(9999))
    );
    assert_eq!(StatusKind::from_code(10000), None);
    assert_eq!(StatusKind::from_code(STATUS_START), None);
}

/// Issue #11: a bare `7F FF` just before a frame was read as a frame of data type 32767
/// (a KAREL error to the ICU, which stopped), swallowing the real frame's start word.
#[test]
fn a_stray_start_word_before_a_frame_is_not_a_frame() {
    let f = StatusFrame {
        kind: StatusKind::CrackPosition,
        x_mm: 512,
        y_mm: -75,
        r_deg: 45,
    };
    for junk in [
        &[0x7F, 0xFF][..],
        &[0x7F, 0xFF, 0x7F, 0xFF],
        &[0x00, 0x7F, 0xFF],
    ] {
        let mut bytes = junk.to_vec();
        bytes.extend_from_slice(&f.encode());
        let ev = StatusDecoder::default().feed(&bytes);
        let frames: Vec<_> = ev
            .iter()
            .filter_map(|e| match e {
                StatusEvent::Frame(f) => Some(*f),
                _ => None,
            })
            .collect();
        assert_eq!(frames, vec![f], "{junk:02x?}: {ev:?}");
    }
}

/// Issue #11: the fields are read as `docs/protocols.md` writes them, strictly: NUMPOINTS
/// two digits, X/Y/PHI right-aligned with an optional `-` only.
#[test]
fn path_fields_are_strict() {
    let ok = b"D01  300    0   0";
    assert_eq!(
        PathDecoder::default().feed(ok),
        vec![PathEvent::Path(vec![PathPoint {
            x_mm: 300,
            y_mm: 0,
            phi_deg: 0
        }])]
    );
    for bad in [
        &b"D 1  300    0   0"[..], // NUMPOINTS ' 1'
        b"D01 +300    0   0",      // a '+'
        b"D01  3 0    0   0",      // a space inside
        b"D01    -    0   0",      // a sign alone
        b"D01  300    0 -0-",      // a sign after digits
        b"D01 0x12    0   0",      // not decimal
    ] {
        let ev = PathDecoder::default().feed(bad);
        assert!(
            ev.iter().all(|e| !matches!(e, PathEvent::Path(_)))
                && ev
                    .iter()
                    .any(|e| matches!(e, PathEvent::Error(IcuError::BadField { .. }))),
            "{:?}: {ev:?}",
            core::str::from_utf8(bad).unwrap()
        );
    }
}

fn point() -> impl Strategy<Value = PathPoint> {
    (-9999i32..=99999, -9999i32..=99999, -180i32..=180).prop_map(|(x, y, p)| PathPoint {
        x_mm: x,
        y_mm: y,
        phi_deg: p,
    })
}

fn status() -> impl Strategy<Value = StatusFrame> {
    (
        1u16..=MAX_ERROR_CODE,
        any::<i16>(),
        any::<i16>(),
        any::<i16>(),
    )
        .prop_map(|(c, x, y, r)| StatusFrame {
            kind: StatusKind::from_code(c).unwrap(),
            x_mm: x,
            y_mm: y,
            r_deg: r,
        })
}

proptest! {
    #[test]
    fn paths_round_trip(points in proptest::collection::vec(point(), 1..=99)) {
        let b = encode_path(&points).unwrap();
        prop_assert_eq!(PathDecoder::default().feed(&b), vec![PathEvent::Path(points)]);
    }

    /// Garbage (no start flag in it), then a valid path: the path is decoded, the garbage
    /// reported once with its length.
    #[test]
    fn paths_resync_after_garbage(garbage in proptest::collection::vec(any::<u8>().prop_filter("no start flag", |b| *b != PATH_START), 1..50), points in proptest::collection::vec(point(), 1..10)) {
        let mut bytes = garbage.clone();
        bytes.extend_from_slice(&encode_path(&points).unwrap());
        let ev = PathDecoder::default().feed(&bytes);
        prop_assert_eq!(ev.last(), Some(&PathEvent::Path(points)));
        prop_assert_eq!(&ev[0], &PathEvent::Error(IcuError::Stray { offset: 0, count: garbage.len() }));
    }

    #[test]
    fn status_frames_round_trip_in_any_split(frames in proptest::collection::vec(status(), 1..20), cut in any::<prop::sample::Index>()) {
        let bytes: Vec<u8> = frames.iter().flat_map(|f| f.encode()).collect();
        let k = cut.index(bytes.len() + 1);
        let mut d = StatusDecoder::default();
        let mut ev = d.feed(&bytes[..k]);
        ev.extend(d.feed(&bytes[k..]));
        let got: Vec<StatusFrame> = ev.into_iter().filter_map(|e| if let StatusEvent::Frame(f) = e { Some(f) } else { None }).collect();
        prop_assert_eq!(got, frames);
    }

    /// Noise without a start word, then frames: every frame survives.
    #[test]
    fn status_resyncs_after_noise(noise in proptest::collection::vec(0u8..0x7F, 0..40), frames in proptest::collection::vec(status(), 1..5)) {
        let mut bytes = noise;
        bytes.extend(frames.iter().flat_map(|f| f.encode()));
        let got: Vec<StatusFrame> = StatusDecoder::default().feed(&bytes).into_iter().filter_map(|e| if let StatusEvent::Frame(f) = e { Some(f) } else { None }).collect();
        prop_assert_eq!(got, frames);
    }

    /// Any bytes at all: neither decoder panics, and the path decoder's error offsets lie
    /// inside the stream.
    #[test]
    fn decoders_are_total(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let mut p = PathDecoder::default();
        for e in p.feed(&bytes) {
            if let PathEvent::Error(IcuError::BadField { offset, .. } | IcuError::Stray { offset, .. }) = e {
                prop_assert!(offset < bytes.len() as u64);
            }
        }
        let _ = StatusDecoder::default().feed(&bytes);
    }
}
