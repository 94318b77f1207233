//! Second-order sections run sample by sample: the runtime half of the filter.

/// Most sections a design can have: order 8 → 4 sections.
pub const MAX_SECTIONS: usize = 4;

/// One second-order section, `b0 + b1 z⁻¹ + b2 z⁻²` over `1 + a1 z⁻¹ + a2 z⁻²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    pub b: [f64; 3],
    /// `a1, a2`; `a0` is 1.
    pub a: [f64; 2],
}

impl Biquad {
    pub const IDENTITY: Self = Self {
        b: [1.0, 0.0, 0.0],
        a: [0.0, 0.0],
    };

    /// Gain at z = 1.
    pub fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }
}

/// A cascade of up to [`MAX_SECTIONS`] sections, in the order scipy's `sosfilt` applies them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sos {
    sections: [Biquad; MAX_SECTIONS],
    len: usize,
}

/// The delay line of one channel: two transposed-direct-form-II states per section.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SosState {
    s: [[f64; 2]; MAX_SECTIONS],
}

impl SosState {
    pub const fn new() -> Self {
        Self {
            s: [[0.0; 2]; MAX_SECTIONS],
        }
    }

    /// A state from each section's two delays (scipy's `zi` rows); sections past
    /// [`MAX_SECTIONS`] are ignored.
    pub fn from_sections(delays: &[[f64; 2]]) -> Self {
        let mut st = Self::new();
        for (s, d) in st.s.iter_mut().zip(delays) {
            *s = *d;
        }
        st
    }

    /// The delays of the first `n` sections (scipy's `zf` rows).
    pub fn sections(&self, n: usize) -> &[[f64; 2]] {
        &self.s[..n.min(MAX_SECTIONS)]
    }
}

impl Sos {
    /// A pass-through (no filtering): zero sections.
    pub const PASS: Self = Self {
        sections: [Biquad::IDENTITY; MAX_SECTIONS],
        len: 0,
    };

    /// Builds a cascade from sections; `None` if there are more than [`MAX_SECTIONS`].
    pub fn from_sections(sections: &[Biquad]) -> Option<Self> {
        if sections.len() > MAX_SECTIONS {
            return None;
        }
        let mut s = Self::PASS;
        s.sections[..sections.len()].copy_from_slice(sections);
        s.len = sections.len();
        Some(s)
    }

    pub fn sections(&self) -> &[Biquad] {
        &self.sections[..self.len]
    }

    /// Filters one sample (transposed direct form II, as `scipy.signal.sosfilt`).
    #[inline]
    pub fn process(&self, state: &mut SosState, x: f64) -> f64 {
        let mut v = x;
        for (q, s) in self.sections[..self.len].iter().zip(state.s.iter_mut()) {
            let y = q.b[0] * v + s[0];
            s[0] = q.b[1] * v - q.a[0] * y + s[1];
            s[1] = q.b[2] * v - q.a[1] * y;
            v = y;
        }
        v
    }

    /// Sets `state` to the steady state for a constant input `x`, so that the output starts
    /// at `dc_gain·x` with no transient (used when a crack is first acquired).
    pub fn settle(&self, state: &mut SosState, x: f64) {
        let mut v = x;
        for (q, s) in self.sections[..self.len].iter().zip(state.s.iter_mut()) {
            let y = q.dc_gain() * v;
            s[0] = y - q.b[0] * v;
            s[1] = q.b[2] * v - q.a[1] * y;
            v = y;
        }
    }

    /// Gain at DC of the whole cascade.
    pub fn dc_gain(&self) -> f64 {
        self.sections().iter().map(Biquad::dc_gain).product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settle_starts_at_steady_state() {
        let q = Biquad {
            b: [0.1264852, 0.25297039, 0.1264852],
            a: [-0.83473497, 0.37065463],
        };
        let sos = Sos::from_sections(&[q, q]).unwrap();
        let mut st = SosState::new();
        sos.settle(&mut st, 3.0);
        for _ in 0..10 {
            let y = sos.process(&mut st, 3.0);
            assert!((y - 3.0 * sos.dc_gain()).abs() < 1e-12, "{y}");
        }
    }

    #[test]
    fn too_many_sections_is_refused() {
        assert!(Sos::from_sections(&[Biquad::IDENTITY; 5]).is_none());
    }
}
