//! The LSS link (§3.3.1, §4.7.2, App. C `vs_main`, App. D `sens_com`).
//!
//! One byte per reading at 4800 baud. The controller sends ASCII 26 when it is ready for a
//! reading; the LSS PC, each time it has a new filtered offset, sends it only if a request is
//! pending. Scale 4·25.4/256 mm per count. Two dialects:
//!
//! * **Adept** (App. C): offset binary, `offset = (byte − 128)·scale` for 0..=254; 255 = no crack.
//! * **GMF** (App. D): a signed byte (two's complement), `offset = byte·scale`; 127 = no crack
//!   (`nocrackfnd = 127`). §3.3.1 pairs ±2.0 in with ±126 counts; 126 counts are 50.0 mm at the
//!   listing's scale (±2.0 in would be ±128), so ±126 is taken as the encoder's clamp: the
//!   largest offset sent is ±50.0 mm (1.97 in). The listing's `if ibyte > 127` test is read as
//!   the two's-complement sign (KAREL reads the byte unsigned).

use core::time::Duration;

/// mm per count: 4 in over 256 counts.
pub const SCALE_MM: f64 = 4.0 * 25.4 / 256.0;
/// The controller's request byte (ASCII 26, SUB).
pub const REQUEST: u8 = 26;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    Adept,
    Gmf,
}

/// What one LSS byte says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LssReading {
    /// Crack centre from the sensor centre (mm, + = left), a multiple of [`SCALE_MM`].
    Offset(f64),
    NoCrack,
}

impl Dialect {
    /// Largest |offset| (mm) the dialect can carry.
    /// Both dialects clamp at ±126 counts (§3.3.1), so this is the same for both.
    pub fn full_scale_mm(self) -> f64 {
        126.0 * SCALE_MM
    }

    /// The byte for a reading; offsets are rounded to the nearest count and clamped to the
    /// dialect's full scale (saturation, §3.3.3). A non-finite offset is sent as no crack.
    pub fn encode(self, r: LssReading) -> u8 {
        let counts = match r {
            LssReading::Offset(mm) if mm.is_finite() => {
                libm::round(mm / SCALE_MM).clamp(-126.0, 126.0) as i16
            }
            _ => {
                return match self {
                    Dialect::Adept => 255,
                    Dialect::Gmf => 127,
                };
            }
        };
        match self {
            Dialect::Adept => (counts + 128) as u8,
            Dialect::Gmf => counts as i8 as u8,
        }
    }

    /// What a byte says. Every byte is a valid reading: decoding cannot fail.
    pub fn decode(self, byte: u8) -> LssReading {
        match self {
            Dialect::Adept if byte == 255 => LssReading::NoCrack,
            Dialect::Adept => LssReading::Offset((byte as i16 - 128) as f64 * SCALE_MM),
            Dialect::Gmf if byte == 127 => LssReading::NoCrack,
            Dialect::Gmf => LssReading::Offset(byte as i8 as f64 * SCALE_MM),
        }
    }
}

/// The controller end of the handshake (`sens_com`): send [`REQUEST`], await one byte.
#[derive(Clone, Debug)]
pub struct ControllerLink {
    dialect: Dialect,
    timeout: Duration,
    sent_at: Option<Duration>,
}

/// Errors of the controller end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LinkError {
    /// No reply within the timeout of the request sent at `sent_at`.
    #[error("no LSS reply within {timeout:?} of the request sent at {sent_at:?}")]
    Timeout {
        sent_at: Duration,
        timeout: Duration,
    },
    /// A byte arrived with no request outstanding (noise, or a late reply).
    #[error("unrequested byte 0x{byte:02x} from the LSS")]
    Unrequested { byte: u8 },
}

impl ControllerLink {
    pub fn new(dialect: Dialect, timeout: Duration) -> Self {
        Self {
            dialect,
            timeout,
            sent_at: None,
        }
    }

    /// Whether a request is outstanding.
    pub fn waiting(&self) -> bool {
        self.sent_at.is_some()
    }

    /// Asks for a reading at time `now`: the byte to write.
    pub fn request(&mut self, now: Duration) -> u8 {
        self.sent_at = Some(now);
        REQUEST
    }

    /// A byte from the LSS.
    pub fn on_byte(&mut self, byte: u8) -> Result<LssReading, LinkError> {
        match self.sent_at.take() {
            Some(_) => Ok(self.dialect.decode(byte)),
            None => Err(LinkError::Unrequested { byte }),
        }
    }

    /// Checks the timeout at time `now`; after a timeout the request is dropped.
    pub fn poll(&mut self, now: Duration) -> Result<(), LinkError> {
        match self.sent_at {
            Some(t) if now.saturating_sub(t) > self.timeout => {
                self.sent_at = None;
                Err(LinkError::Timeout {
                    sent_at: t,
                    timeout: self.timeout,
                })
            }
            _ => Ok(()),
        }
    }
}

/// The LSS PC end: a pending-request flag; a new value goes out only if asked for.
#[derive(Clone, Debug, Default)]
pub struct SensorLink {
    pending: bool,
    /// Bytes other than [`REQUEST`] seen (line noise), for the log.
    pub ignored: u64,
}

impl SensorLink {
    /// A byte from the controller.
    pub fn on_byte(&mut self, byte: u8) {
        if byte == REQUEST {
            self.pending = true;
        } else {
            self.ignored += 1;
        }
    }

    /// A new filtered value: the byte to send if a request is pending (§3.3.2).
    pub fn on_new_value(&mut self, dialect: Dialect, r: LssReading) -> Option<u8> {
        if core::mem::take(&mut self.pending) {
            Some(dialect.encode(r))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn byte_examples_from_the_listings() {
        assert_eq!(Dialect::Adept.decode(128), LssReading::Offset(0.0));
        assert_eq!(Dialect::Adept.decode(255), LssReading::NoCrack);
        assert_eq!(
            Dialect::Adept.decode(0),
            LssReading::Offset(-128.0 * SCALE_MM)
        );
        assert_eq!(Dialect::Gmf.decode(127), LssReading::NoCrack);
        assert_eq!(Dialect::Gmf.decode(0xFF), LssReading::Offset(-SCALE_MM));
        assert_eq!(Dialect::Gmf.encode(LssReading::Offset(10.0)), 25); // 10 / 0.396875 = 25.2
        assert_eq!(
            Dialect::Gmf.encode(LssReading::Offset(-10.0)),
            (-25i8) as u8
        );
        assert_eq!(Dialect::Gmf.encode(LssReading::Offset(80.0)), 126); // saturates
        assert_eq!(Dialect::Adept.encode(LssReading::Offset(-80.0)), 2);
        assert_eq!(Dialect::Adept.encode(LssReading::Offset(f64::NAN)), 255);
    }

    proptest! {
        #[test]
        fn offsets_round_trip_within_half_a_count(mm in -60.0f64..60.0, adept in any::<bool>()) {
            let d = if adept { Dialect::Adept } else { Dialect::Gmf };
            match d.decode(d.encode(LssReading::Offset(mm))) {
                LssReading::Offset(back) => {
                    let want = mm.clamp(-d.full_scale_mm(), d.full_scale_mm());
                    prop_assert!((back - want).abs() <= SCALE_MM / 2.0 + 1e-12, "{mm} -> {back}");
                }
                LssReading::NoCrack => prop_assert!(false, "an offset decoded as no crack"),
            }
        }

        #[test]
        fn every_byte_decodes_and_re_encodes_to_itself(b in any::<u8>(), adept in any::<bool>()) {
            let d = if adept { Dialect::Adept } else { Dialect::Gmf };
            let r = d.decode(b);
            // Bytes outside the ±126 clamp (Adept 0, 1; GMF 0x80, 0x81) saturate on re-encoding.
            let back = d.encode(r);
            match d {
                Dialect::Adept if b < 2 => prop_assert_eq!(back, 2),
                Dialect::Gmf if b == 0x80 || b == 0x81 => prop_assert_eq!(back, (-126i8) as u8),
                _ => prop_assert_eq!(back, b),
            }
        }
    }

    #[test]
    fn handshake_both_ends() {
        let mut ctl = ControllerLink::new(Dialect::Gmf, Duration::from_millis(100));
        let mut lss = SensorLink::default();
        // No request: a new value is not sent (the LSS scans again).
        assert_eq!(
            lss.on_new_value(Dialect::Gmf, LssReading::Offset(5.0)),
            None
        );
        lss.on_byte(ctl.request(Duration::from_millis(0)));
        let b = lss
            .on_new_value(Dialect::Gmf, LssReading::Offset(5.0))
            .unwrap();
        assert_eq!(
            lss.on_new_value(Dialect::Gmf, LssReading::Offset(6.0)),
            None,
            "one reply per request"
        );
        assert_eq!(ctl.on_byte(b), Ok(LssReading::Offset(13.0 * SCALE_MM)));
        assert_eq!(ctl.on_byte(b), Err(LinkError::Unrequested { byte: b }));
        // A silent LSS: a timeout, reported once.
        ctl.request(Duration::from_millis(1000));
        assert_eq!(ctl.poll(Duration::from_millis(1050)), Ok(()));
        assert!(matches!(
            ctl.poll(Duration::from_millis(1101)),
            Err(LinkError::Timeout { .. })
        ));
        assert_eq!(ctl.poll(Duration::from_millis(1200)), Ok(()));
        // Noise on the line to the LSS is counted, not obeyed.
        lss.on_byte(b'x');
        assert_eq!(lss.ignored, 1);
        assert_eq!(lss.on_new_value(Dialect::Gmf, LssReading::NoCrack), None);
    }
}
