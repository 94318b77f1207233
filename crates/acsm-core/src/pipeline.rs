//! The LSS PC's program (§3.3, Fig 3.4): every profile → detector → saturation → filter,
//! and the most recent filtered value is what the controller gets.
//!
//! Saturation (§3.3.3): when no crack is found, the error is set to the largest value the
//! sensor can return on the side where the crack was last seen, and that value goes through
//! the filter like any other — a saturated analog sensor, which tells the controller more
//! than "no crack found".

use crate::detector::{
    CrackReading, Detection, DetectorConfig, ProfileError, Scratch, detect_with,
};
use crate::filter::{DesignError, LowpassSpec, Sos, SosState, design};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineConfig {
    pub detector: DetectorConfig,
    /// `None`: no filtering (the raw offset passes through).
    pub filter: Option<LowpassSpec>,
    /// Saturation value, the sensor's full scale (±2 in for the byte protocol, §3.3.1; the
    /// emulated field of view is ±37.5 mm, so half of it by default).
    pub saturation_mm: f64,
}

impl Default for PipelineConfig {
    fn default() -> Self {
        Self {
            detector: DetectorConfig::default(),
            filter: Some(LowpassSpec::default()),
            saturation_mm: 37.5,
        }
    }
}

/// What the LSS holds for the controller after a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LssReading {
    /// Filtered offset (mm, + = left), saturated while no crack is in view.
    pub offset_mm: f64,
    /// The unfiltered detection of this profile, if a crack was found.
    pub raw: Option<CrackReading>,
    /// Profiles since a crack was last found (0 = in this one).
    pub profiles_since_crack: u32,
}

impl LssReading {
    pub fn crack_in_view(&self) -> bool {
        self.profiles_since_crack == 0
    }
}

pub struct LssPipeline {
    cfg: PipelineConfig,
    sos: Sos,
    state: SosState,
    last_side: f64,
    since: u32,
    latest: Option<LssReading>,
    /// The detector's working arrays, kept from profile to profile so that none is zeroed
    /// on each (issue #15); they carry nothing from one to the next.
    scratch: Scratch,
}

impl LssPipeline {
    pub fn new(cfg: PipelineConfig) -> Result<Self, DesignError> {
        let sos = match &cfg.filter {
            Some(spec) => design(spec)?,
            None => Sos::PASS,
        };
        Ok(Self {
            cfg,
            sos,
            state: SosState::new(),
            last_side: 1.0,
            since: u32::MAX,
            latest: None,
            scratch: Scratch::new(),
        })
    }

    /// Analyses one profile and returns the new latest reading.
    pub fn process(
        &mut self,
        heights_mm: &[f32],
        spacing_mm: f64,
    ) -> Result<LssReading, ProfileError> {
        let d = detect_with(
            &mut self.scratch,
            &self.cfg.detector,
            heights_mm,
            spacing_mm,
        )?;
        let (value, raw) = match d {
            Detection::Crack(c) => {
                self.last_side = if c.offset_mm >= 0.0 { 1.0 } else { -1.0 };
                self.since = 0;
                (c.offset_mm, Some(c))
            }
            Detection::NoCrack(_) => {
                self.since = self.since.saturating_add(1);
                (self.last_side * self.cfg.saturation_mm, None)
            }
        };
        if self.latest.is_none() {
            // Start the filter at the steady state of the first value, instead of ringing up
            // from zero: its first output (over the DC gain below) is that value. (It was
            // settled on value / DC gain while fed the value itself, so the first outputs
            // read 5 % high for about three samples — issue #14.)
            self.sos.settle(&mut self.state, value);
        }
        // Scale by 1/DC gain so that a steady offset reads true (an even-order Chebyshev I
        // sits at −ripple dB at DC).
        let y = self.sos.process(&mut self.state, value) / self.sos.dc_gain().max(1e-12);
        let r = LssReading {
            offset_mm: y,
            raw,
            profiles_since_crack: self.since,
        };
        self.latest = Some(r);
        Ok(r)
    }

    pub fn latest(&self) -> Option<LssReading> {
        self.latest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(offset_mm: Option<f64>) -> Vec<f32> {
        let spacing = 75.0 / 511.0;
        (0..512)
            .map(|i| {
                let x = (i as f64 - 255.5) * spacing;
                let bump = ((i * 7919) % 13) as f64 * 0.01;
                match offset_mm {
                    Some(o) if (x - o).abs() < 3.0 => (bump - 5.0) as f32,
                    _ => bump as f32,
                }
            })
            .collect()
    }

    /// The first reading is the first offset itself, and so are the next ones while it
    /// holds (no start-up transient), for the report's Chebyshev filter.
    #[test]
    fn the_filter_starts_at_the_first_offset() {
        let mut p = LssPipeline::new(PipelineConfig::default()).unwrap();
        let spacing = 75.0 / 511.0;
        let first = p.process(&profile(Some(-25.4)), spacing).unwrap();
        let c = first.raw.expect("the crack");
        assert!((first.offset_mm - c.offset_mm).abs() < 1e-9, "{first:?}");
        for _ in 0..5 {
            let r = p.process(&profile(Some(-25.4)), spacing).unwrap();
            assert!((r.offset_mm - c.offset_mm).abs() < 1e-9, "{r:?}");
        }
    }

    #[test]
    fn steady_offset_reads_true_and_saturates_on_the_last_side() {
        let mut p = LssPipeline::new(PipelineConfig::default()).unwrap();
        let spacing = 75.0 / 511.0;
        let mut r = p.process(&profile(Some(-10.0)), spacing).unwrap();
        for _ in 0..40 {
            r = p.process(&profile(Some(-10.0)), spacing).unwrap();
        }
        assert!((r.offset_mm + 10.0).abs() < 0.2, "{r:?}");
        assert!(r.crack_in_view());
        for _ in 0..40 {
            r = p.process(&profile(None), spacing).unwrap();
        }
        assert!(!r.crack_in_view() && r.profiles_since_crack == 40);
        assert!(
            (r.offset_mm + 37.5).abs() < 0.1,
            "saturated on the left side: {r:?}"
        );
    }
}
