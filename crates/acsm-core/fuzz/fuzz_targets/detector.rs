//! Any profile — any bit pattern of heights, 0 to 1 100 points — at any spacing, with any
//! method, fold, spike length and thresholds in their ranges, through the crack detector
//! (the LSS's profile is the controller's least trusted input): no panic, no hang (its work
//! does not depend on the values), a length or spacing out of range a typed error, and a
//! reading, when there is one, finite, confident in 0..=1, centred inside the view and no
//! wider than it — and, from the groove method, within its width limits.
#![no_main]
use acsm_core::detector::{
    detect, Detection, DetectorConfig, Method, ProfileError, MAX_POINTS, MAX_SPACING_MM,
    MIN_POINTS, MIN_SPACING_MM,
};
use libfuzzer_sys::fuzz_target;

/// One byte as a value in `lo..=hi`.
fn knob(b: u8, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * b as f64 / 255.0
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 16 {
        return;
    }
    let (head, body) = data.split_at(16);
    let min_width_mm = knob(head[7], 0.0, 5.0);
    let cfg = DetectorConfig {
        method: [Method::Groove, Method::Gradient, Method::Report][head[0] as usize % 3],
        fold: [1, 2, 4][head[1] as usize % 3],
        spike_points: head[2] as u32 % 9,
        min_score: knob(head[3], 0.0, 20.0),
        min_depth_mm: knob(head[4], 0.0, 3.0),
        min_floor_margin: knob(head[5], 0.0, 1.0),
        min_depth_rms: knob(head[6], 0.0, 5.0),
        min_width_mm,
        max_width_mm: min_width_mm.max(0.01) + knob(head[8], 0.0, 80.0),
        edge_factor: knob(head[9], 0.1, 10.0),
        ..DetectorConfig::default()
    };
    // The spacing: as the bytes say (any f64, NaN and ±inf too) or a sensor's 0.01–2 mm.
    let raw = f64::from_le_bytes(head[8..16].try_into().unwrap());
    let spacing = if head[0] & 0x80 != 0 {
        raw
    } else {
        knob(head[10], 0.01, 2.0)
    };
    let heights: Vec<f32> = body
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let n = heights.len();
    match detect(&cfg, &heights, spacing) {
        Err(ProfileError::Length { len, .. }) => {
            assert_eq!(len, n);
            assert!(!(MIN_POINTS..=MAX_POINTS).contains(&n));
        }
        Err(ProfileError::Spacing(s)) => {
            assert!((MIN_POINTS..=MAX_POINTS).contains(&n));
            assert!(!(MIN_SPACING_MM..=MAX_SPACING_MM).contains(&s));
        }
        Err(e @ ProfileError::Config { .. }) => panic!("a configuration in range refused: {e}"),
        Ok(Detection::NoCrack(_)) => {}
        Ok(Detection::Crack(c)) => {
            assert!(
                c.offset_mm.is_finite()
                    && c.width_mm.is_finite()
                    && c.depth_mm.is_finite()
                    && c.score.is_finite()
                    && c.roughness_mm.is_finite(),
                "{c:?}"
            );
            assert!((0.0..=1.0).contains(&c.confidence), "{c:?}");
            let half_view = 0.5 * (n - 1) as f64 * spacing;
            assert!(c.offset_mm.abs() <= half_view * (1.0 + 1e-9) + spacing, "{c:?}");
            assert!(c.width_mm >= 0.0 && c.width_mm <= 2.0 * half_view + spacing, "{c:?}");
            if cfg.method == Method::Groove {
                assert!(
                    c.width_mm <= cfg.max_width_mm * (1.0 + 1e-9),
                    "{c:?} wider than {}",
                    cfg.max_width_mm
                );
            }
        }
    }
});
