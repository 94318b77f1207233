//! Structure-aware (issue #11): a stream of valid path downloads with arbitrary noise
//! between them — noise with no start flag, or noise ending in a cut-short download — fed
//! in arbitrary pieces. Every download whose bytes are intact is decoded, in order (the
//! decoder resynchronises on each start flag: a download's own bytes hold none but its
//! first).
#![no_main]
use acsm_karel::icu::{encode_path, PathDecoder, PathEvent, PathPoint};
use libfuzzer_sys::fuzz_target;

/// Reads the recipe: per item, a noise length and noise bytes, then a path of 1–8 points.
fn recipe(data: &[u8]) -> (Vec<u8>, Vec<Vec<PathPoint>>, Vec<usize>) {
    let mut it = data.iter().copied();
    let mut stream = Vec::new();
    let mut paths = Vec::new();
    let mut cuts = Vec::new();
    while let (Some(noise), Some(n)) = (it.next(), it.next()) {
        for _ in 0..noise % 24 {
            let b = it.next().unwrap_or(0);
            stream.push(b);
        }
        let points: Vec<PathPoint> = (0..1 + n as usize % 8)
            .map(|_| {
                let w = |it: &mut dyn Iterator<Item = u8>| {
                    i32::from(it.next().unwrap_or(0)) << 8 | i32::from(it.next().unwrap_or(0))
                };
                PathPoint {
                    x_mm: w(&mut it) % 100_000 - 9_999,
                    y_mm: (w(&mut it) % 109_999) - 9_999,
                    phi_deg: w(&mut it) % 361 - 180,
                }
            })
            .map(|p| PathPoint {
                x_mm: p.x_mm.clamp(-9999, 99999),
                y_mm: p.y_mm.clamp(-9999, 99999),
                phi_deg: p.phi_deg.clamp(-180, 180),
            })
            .collect();
        stream.extend(encode_path(&points).unwrap());
        paths.push(points);
        cuts.push(it.next().unwrap_or(0) as usize);
    }
    (stream, paths, cuts)
}

fuzz_target!(|data: &[u8]| {
    let (stream, paths, cuts) = recipe(data);
    let mut d = PathDecoder::default();
    let mut got = Vec::new();
    let mut at: usize = 0;
    for c in cuts.iter().chain(std::iter::once(&usize::MAX)) {
        let end = at.saturating_add(1 + c % 97).min(stream.len());
        d.feed_each(&stream[at..end], |e| {
            if let PathEvent::Path(p) = e {
                got.push(p);
            }
        });
        at = end;
    }
    d.feed_each(&stream[at..], |e| {
        if let PathEvent::Path(p) = e {
            got.push(p);
        }
    });
    // Every intact download, in order; the noise may hold downloads of its own.
    let mut rest = got.iter();
    for p in &paths {
        assert!(rest.any(|g| g == p), "a download was lost: {p:?}");
    }
});
