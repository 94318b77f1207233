//! §3.2's rule as written, for comparison only: "If the height difference between two
//! consecutive points is determined to be greater than the average surface roughness along
//! the profile, the sensor program determines that the edge of a crack has been found. Once
//! both edges of a crack have been found, the location of the center of the crack is
//! determined."
//!
//! The average roughness is the mean |Δh| of the (bridged) profile; an edge is a step beyond
//! `edge_factor` times it (the report's factor is not given: 1 finds an edge in every second
//! step of texture); the first falling edge, then the first rising edge after it whose
//! distance lies within `min_width_mm..max_width_mm`, is the crack. No despiking, no
//! baseline, no depth test: what the report describes, nothing more.

use super::{CrackReading, Detection, DetectorConfig, NoCrack};

pub(super) fn detect(cfg: &DetectorConfig, h: &[f32], spacing_mm: f64) -> Detection {
    let n = h.len();
    let mean_step = h
        .windows(2)
        .map(|w| (w[1] - w[0]).abs() as f64)
        .sum::<f64>()
        / (n - 1) as f64;
    let thr = cfg.edge_factor * mean_step;
    let mut fall: Option<usize> = None;
    for i in 0..n - 1 {
        let step = (h[i + 1] - h[i]) as f64;
        match fall {
            None if step < -thr => fall = Some(i),
            Some(f) if step > thr => {
                let width_mm = (i - f) as f64 * spacing_mm;
                if width_mm < cfg.min_width_mm {
                    continue;
                }
                if width_mm > cfg.max_width_mm {
                    // Too far from this fall: look for the next one.
                    fall = None;
                    continue;
                }
                let floor = h[f + 1..=i].iter().map(|&v| v as f64).sum::<f64>() / (i - f) as f64;
                let surface = 0.5 * (h[f] as f64 + h[i + 1] as f64);
                let centre = 0.5 * ((f + i + 1) as f64);
                return Detection::Crack(CrackReading {
                    offset_mm: (centre - (n - 1) as f64 * 0.5) * spacing_mm,
                    width_mm,
                    depth_mm: surface - floor,
                    confidence: 1.0,
                    score: (surface - floor) / mean_step.max(1e-9),
                    roughness_mm: mean_step,
                });
            }
            _ => {}
        }
    }
    Detection::NoCrack(NoCrack::NoEdgePair)
}
