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

/// The controller end of the handshake (`sens_com`): send [`REQUEST`], await one byte —
/// and use it only if it can be told to answer that request.
///
/// A reply carries nothing that names its request, so the rules are about timing
/// (`docs/protocols.md`, "Which byte answers which request"):
///
/// 1. One request at a time; a reply must arrive within [`LinkTiming::timeout`] of it.
/// 2. A reply is held for [`LinkTiming::guard`]: a second byte within it makes both a
///    *burst* (line noise), and neither is used.
/// 3. After any fault — a timeout, an unrequested byte, a burst — the link is out of sync.
///    It asks again only once the line has been quiet for [`LinkTiming::quiet`] (a byte in
///    that time is a late reply or noise: dropped, and the quiet starts again), and the
///    first reply after that is a *probation* reply: it restores sync but is not used, since
///    it may still answer an older request.
/// 4. The link starts out of sync (the line's state before the controller opened it is
///    unknown).
///
/// With an LSS whose replies are all late by more than the timeout, every request times out
/// and no reading is ever used; a reply out of turn can only be used if it is between two
/// and three timeouts old and an on-time probation reply came before it, and the
/// controller's silence budget (`link.max_lss_timeouts` timeouts without a usable reading,
/// in `acsm-rps`) ends the run first in every other case. That bound rests on the line
/// keeping its bytes in order, as a serial line does: an LSS that let a later reply
/// overtake an earlier one (a sender with two queues) could land a reply of any age alone in
/// a window, and no rule on timing can tell it from the right one.
#[derive(Clone, Debug)]
pub struct ControllerLink {
    dialect: Dialect,
    timing: LinkTiming,
    phase: Phase,
    /// When the last reading was used (or the link started).
    last_good: Duration,
    /// Timeouts and bytes dropped since then.
    timeouts: u32,
    dropped: u32,
    silent_told: bool,
}

/// The link's timing rules (`[link]` in the controller's config).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkTiming {
    /// A reply must arrive within this of its request.
    pub timeout: Duration,
    /// After a fault, the line must be this quiet before the next request.
    pub quiet: Duration,
    /// A reply is used only if no other byte follows it within this.
    pub guard: Duration,
    /// No usable reading for longer than this is the link's fault ([`LinkEvent::Silent`]).
    pub silence: Duration,
}

impl LinkTiming {
    /// The defaults: a 100 ms timeout (§4.7.2: the LSS answers within a scan, 30 ms, plus its
    /// processing), as long a quiet, a guard of about a byte and a half at 4800 baud, and
    /// three timeouts' silence.
    pub const DEFAULT: Self = Self {
        timeout: Duration::from_millis(100),
        quiet: Duration::from_millis(100),
        guard: Duration::from_millis(3),
        silence: Duration::from_millis(300),
    };
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Out of sync: waiting for the line to be quiet since `since`.
    Resync { since: Duration },
    /// In sync, nothing asked: may ask.
    Ready,
    /// A request out at `sent_at`; `probation`: its reply restores sync, not used.
    Asked { sent_at: Duration, probation: bool },
    /// A reply in hand since `at`, released when the guard has passed with no other byte.
    Held {
        byte: u8,
        sent_at: Duration,
        at: Duration,
        probation: bool,
    },
}

/// Why a byte from the LSS was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dropped {
    /// No request was outstanding.
    Unrequested,
    /// It came while the link resynchronised: a late reply or noise.
    OutOfSync,
    /// The first reply after a resync (it may answer an older request).
    Probation,
    /// It and the byte before it came within the guard of each other.
    Burst,
    /// It came after its request had timed out.
    Late,
}

impl Dropped {
    pub fn text(self) -> &'static str {
        match self {
            Dropped::Unrequested => "no request was outstanding",
            Dropped::OutOfSync => "the link was resynchronising (a late reply or noise)",
            Dropped::Probation => "the first reply after a resync may answer an older request",
            Dropped::Burst => "two bytes within the guard (line noise)",
            Dropped::Late => "it came after its request timed out",
        }
    }
}

/// What the controller end has to say.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinkEvent {
    /// A reading that answers the request sent at `asked_at`, received at `received_at`.
    Reading {
        reading: LssReading,
        asked_at: Duration,
        received_at: Duration,
    },
    /// No reply within the timeout of the request sent at `sent_at`.
    Timeout {
        sent_at: Duration,
        timeout: Duration,
    },
    /// `count` bytes not used (the last one `byte`), and why.
    Dropped { byte: u8, count: u8, why: Dropped },
    /// No usable reading since `since` for longer than [`LinkTiming::silence`], with this
    /// many timeouts and bytes dropped meanwhile (told once; the controller holds).
    Silent {
        since: Duration,
        timeouts: u32,
        dropped: u32,
    },
}

/// Errors of the controller end, for logs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LinkError {
    /// No reply within the timeout of the request sent at `sent_at`.
    #[error("no LSS reply within {timeout:?} of the request sent at {sent_at:?}")]
    Timeout {
        sent_at: Duration,
        timeout: Duration,
    },
    /// A byte that was not used as a reading.
    #[error("LSS byte 0x{byte:02x} dropped ({count} in all): {}", why.text())]
    Dropped { byte: u8, count: u8, why: Dropped },
    /// No usable reading for longer than the budget.
    #[error("no usable LSS reading since {since:?} ({timeouts} timeouts, {dropped} bytes dropped)")]
    Silent {
        since: Duration,
        timeouts: u32,
        dropped: u32,
    },
}

impl ControllerLink {
    pub fn new(dialect: Dialect, timing: LinkTiming) -> Self {
        Self {
            dialect,
            timing,
            phase: Phase::Resync {
                since: Duration::ZERO,
            },
            last_good: Duration::ZERO,
            timeouts: 0,
            dropped: 0,
            silent_told: false,
        }
    }

    /// Whether a request or a reply is outstanding.
    pub fn waiting(&self) -> bool {
        matches!(self.phase, Phase::Asked { .. } | Phase::Held { .. })
    }

    /// Whether the link is in sync (its last exchange was clean).
    pub fn in_sync(&self) -> bool {
        !matches!(
            self.phase,
            Phase::Resync { .. }
                | Phase::Asked {
                    probation: true,
                    ..
                }
                | Phase::Held {
                    probation: true,
                    ..
                }
        )
    }

    /// Asks for a reading at time `now`, if the rules allow one now: the byte to write.
    pub fn request(&mut self, now: Duration) -> Option<u8> {
        let probation = match self.phase {
            Phase::Ready => false,
            Phase::Resync { since } if now.saturating_sub(since) >= self.timing.quiet => true,
            _ => return None,
        };
        self.phase = Phase::Asked {
            sent_at: now,
            probation,
        };
        Some(REQUEST)
    }

    fn out_of_sync(&mut self, now: Duration) {
        self.phase = Phase::Resync { since: now };
    }

    /// A byte from the LSS at time `now`. A reply is not released at once: [`Self::poll`]
    /// gives it once the guard has passed.
    pub fn on_byte(&mut self, byte: u8, now: Duration) -> Option<LinkEvent> {
        let e = self.byte_event(byte, now);
        if let Some(LinkEvent::Dropped { count, .. }) = e {
            self.dropped = self.dropped.saturating_add(count as u32);
        }
        e
    }

    fn byte_event(&mut self, byte: u8, now: Duration) -> Option<LinkEvent> {
        let dropped = |count, why| Some(LinkEvent::Dropped { byte, count, why });
        match self.phase {
            Phase::Ready => {
                self.out_of_sync(now);
                dropped(1, Dropped::Unrequested)
            }
            Phase::Resync { .. } => {
                self.out_of_sync(now);
                dropped(1, Dropped::OutOfSync)
            }
            Phase::Asked { sent_at, .. } if now.saturating_sub(sent_at) > self.timing.timeout => {
                self.out_of_sync(now);
                dropped(1, Dropped::Late)
            }
            Phase::Asked { sent_at, probation } => {
                self.phase = Phase::Held {
                    byte,
                    sent_at,
                    at: now,
                    probation,
                };
                None
            }
            Phase::Held { .. } => {
                self.out_of_sync(now);
                dropped(2, Dropped::Burst)
            }
        }
    }

    /// Checks the clock at time `now`: a reply whose guard has passed, a timeout (after
    /// which the link resynchronises), or the silence budget run out.
    pub fn poll(&mut self, now: Duration) -> Option<LinkEvent> {
        let e = self.clock_event(now);
        match e {
            Some(LinkEvent::Reading { .. }) => {
                self.last_good = now;
                self.timeouts = 0;
                self.dropped = 0;
                self.silent_told = false;
            }
            Some(LinkEvent::Timeout { .. }) => self.timeouts = self.timeouts.saturating_add(1),
            Some(LinkEvent::Dropped { count, .. }) => {
                self.dropped = self.dropped.saturating_add(count as u32)
            }
            _ => {}
        }
        if e.is_none()
            && !self.silent_told
            && now.saturating_sub(self.last_good) > self.timing.silence
        {
            self.silent_told = true;
            return Some(LinkEvent::Silent {
                since: self.last_good,
                timeouts: self.timeouts,
                dropped: self.dropped,
            });
        }
        e
    }

    /// Restarts the silence budget at `now` (when the controller starts reading).
    pub fn start(&mut self, now: Duration) {
        self.last_good = now;
        self.phase = Phase::Resync { since: now };
    }

    fn clock_event(&mut self, now: Duration) -> Option<LinkEvent> {
        match self.phase {
            Phase::Asked { sent_at, .. } if now.saturating_sub(sent_at) > self.timing.timeout => {
                self.out_of_sync(now);
                Some(LinkEvent::Timeout {
                    sent_at,
                    timeout: self.timing.timeout,
                })
            }
            Phase::Held {
                byte,
                sent_at,
                at,
                probation,
            } if now.saturating_sub(at) >= self.timing.guard => {
                self.phase = Phase::Ready;
                if probation {
                    Some(LinkEvent::Dropped {
                        byte,
                        count: 1,
                        why: Dropped::Probation,
                    })
                } else {
                    Some(LinkEvent::Reading {
                        reading: self.dialect.decode(byte),
                        asked_at: sent_at,
                        received_at: at,
                    })
                }
            }
            _ => None,
        }
    }
}

impl LinkEvent {
    /// The event as an error for the log, if it is one.
    pub fn error(&self) -> Option<LinkError> {
        match *self {
            LinkEvent::Reading { .. } => None,
            LinkEvent::Timeout { sent_at, timeout } => {
                Some(LinkError::Timeout { sent_at, timeout })
            }
            LinkEvent::Dropped { byte, count, why } => {
                Some(LinkError::Dropped { byte, count, why })
            }
            LinkEvent::Silent {
                since,
                timeouts,
                dropped,
            } => Some(LinkError::Silent {
                since,
                timeouts,
                dropped,
            }),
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

    fn ms(t: u64) -> Duration {
        Duration::from_millis(t)
    }

    /// Waits out the start-up quiet and a probation exchange: the link in sync.
    fn synced(ctl: &mut ControllerLink, t: &mut u64) {
        *t += 100;
        assert_eq!(ctl.request(ms(*t)), Some(REQUEST));
        assert_eq!(ctl.on_byte(0, ms(*t + 10)), None);
        assert!(matches!(
            ctl.poll(ms(*t + 13)),
            Some(LinkEvent::Dropped {
                why: Dropped::Probation,
                ..
            })
        ));
        *t += 13;
        assert!(ctl.in_sync());
    }

    #[test]
    fn handshake_both_ends() {
        let mut ctl = ControllerLink::new(Dialect::Gmf, LinkTiming::DEFAULT);
        let mut lss = SensorLink::default();
        // No request: a new value is not sent (the LSS scans again).
        assert_eq!(
            lss.on_new_value(Dialect::Gmf, LssReading::Offset(5.0)),
            None
        );
        // The link starts out of sync: no request before the line has been quiet 100 ms.
        assert_eq!(ctl.request(ms(50)), None);
        let mut t = 0;
        synced(&mut ctl, &mut t);
        lss.on_byte(ctl.request(ms(t)).unwrap());
        let b = lss
            .on_new_value(Dialect::Gmf, LssReading::Offset(5.0))
            .unwrap();
        assert_eq!(
            lss.on_new_value(Dialect::Gmf, LssReading::Offset(6.0)),
            None,
            "one reply per request"
        );
        assert_eq!(ctl.on_byte(b, ms(t + 20)), None, "held for the guard");
        assert_eq!(ctl.poll(ms(t + 22)), None);
        assert_eq!(
            ctl.poll(ms(t + 23)),
            Some(LinkEvent::Reading {
                reading: LssReading::Offset(13.0 * SCALE_MM),
                asked_at: ms(t),
                received_at: ms(t + 20),
            })
        );
        // A second byte with nothing asked: unrequested, and the link resynchronises.
        assert!(matches!(
            ctl.on_byte(b, ms(t + 30)),
            Some(LinkEvent::Dropped {
                why: Dropped::Unrequested,
                ..
            })
        ));
        assert_eq!(ctl.request(ms(t + 129)), None, "quiet for 100 ms first");
        t += 130;
        assert_eq!(ctl.request(ms(t)), Some(REQUEST));
        // A silent LSS: a timeout, reported once, then the quiet again.
        assert_eq!(ctl.poll(ms(t + 100)), None);
        assert!(matches!(
            ctl.poll(ms(t + 101)),
            Some(LinkEvent::Timeout { .. })
        ));
        assert_eq!(ctl.poll(ms(t + 150)), None);
        // The late reply is dropped and restarts the quiet.
        assert!(matches!(
            ctl.on_byte(b, ms(t + 150)),
            Some(LinkEvent::Dropped {
                why: Dropped::OutOfSync,
                ..
            })
        ));
        assert_eq!(ctl.request(ms(t + 201)), None);
        // Noise on the line to the LSS is counted, not obeyed.
        lss.on_byte(b'x');
        assert_eq!(lss.ignored, 1);
        assert_eq!(lss.on_new_value(Dialect::Gmf, LssReading::NoCrack), None);
    }

    #[test]
    fn a_burst_after_a_request_is_noise_not_a_reading() {
        let mut ctl = ControllerLink::new(Dialect::Gmf, LinkTiming::DEFAULT);
        let mut t = 0;
        synced(&mut ctl, &mut t);
        ctl.request(ms(t)).unwrap();
        assert_eq!(ctl.on_byte(0x10, ms(t + 10)), None);
        assert_eq!(
            ctl.on_byte(0x11, ms(t + 10)),
            Some(LinkEvent::Dropped {
                byte: 0x11,
                count: 2,
                why: Dropped::Burst
            })
        );
        assert!(!ctl.in_sync());
        assert_eq!(ctl.poll(ms(t + 50)), None, "nothing released");
    }

    /// A reading the controller end used: when it asked, and the request the byte truly
    /// answered (`None`: it was noise).
    /// One byte's time on the line at 4800 baud (10 bits: 2.08 ms), whole ms.
    const BYTE_MS: u64 = 2;

    #[derive(Debug)]
    struct Used {
        asked_at: u64,
        answers: Option<u64>,
        received_at: u64,
    }

    /// A model LSS PC on a line that delays its bytes and adds noise, against the controller
    /// end run as `acsm follow` runs it (ask whenever allowed, look every ms). The LSS scans
    /// every 30 ms and answers the latest request it has (a pending flag, §3.3.2) 7 ms after
    /// a scan; its k-th byte reaches the controller `late(k)` ms after that, but never
    /// before the byte sent ahead of it has (a serial line is first in, first out: one
    /// byte, 10 bits at 4800 baud, takes 2 ms); `noise(t)` bytes of noise arrive at t.
    /// Returns the readings used and when the silence budget ran out, if it did (the run
    /// stops there, as the controller does).
    fn bench(
        ms_total: u64,
        mut late: impl FnMut(u64) -> u64,
        mut noise: impl FnMut(u64) -> usize,
    ) -> (std::vec::Vec<Used>, Option<u64>) {
        let mut ctl = ControllerLink::new(Dialect::Gmf, LinkTiming::DEFAULT);
        // (arrival, byte, the request it answers)
        let mut line: std::vec::Vec<(u64, u8, Option<u64>)> = std::vec::Vec::new();
        let mut pending = None;
        let mut held = None;
        let mut used = std::vec::Vec::new();
        let mut k = 0;
        let mut last_reply_at = 0;
        for now in 0..ms_total {
            if now % 30 == 0 {
                if let Some(req) = pending.take() {
                    let at = (now + 7 + late(k)).max(last_reply_at + BYTE_MS);
                    line.push((at, 0x10, Some(req)));
                    last_reply_at = at;
                    k += 1;
                }
            }
            for _ in 0..noise(now) {
                line.push((now, 0x5A, None));
            }
            line.sort_by_key(|x| x.0);
            while line.first().is_some_and(|x| x.0 <= now) {
                let (_, byte, answers) = line.remove(0);
                held = match ctl.on_byte(byte, ms(now)) {
                    None => Some(answers),
                    Some(_) => None,
                };
            }
            match ctl.poll(ms(now)) {
                Some(LinkEvent::Reading {
                    asked_at,
                    received_at,
                    ..
                }) => used.push(Used {
                    asked_at: asked_at.as_millis() as u64,
                    answers: held.take().flatten(),
                    received_at: received_at.as_millis() as u64,
                }),
                Some(LinkEvent::Silent { .. }) => return (used, Some(now)),
                _ => {}
            }
            if ctl.request(ms(now)).is_some() {
                pending = Some(now);
            }
        }
        (used, None)
    }

    #[test]
    fn an_lss_on_time_is_read_every_scan() {
        let (used, silent) = bench(3_000, |_| 0, |_| 0);
        assert_eq!(silent, None);
        // After the start-up quiet (100 ms) and the probation reply, one per 30 ms scan.
        assert!(used.len() >= 90, "{}", used.len());
        assert!(used.iter().all(|u| u.answers == Some(u.asked_at)));
    }

    #[test]
    fn unrequested_bytes_every_7_ms_give_no_reading_and_end_in_silence() {
        let (used, silent) = bench(3_000, |_| 0, |t| (t % 7 == 0) as usize);
        assert!(used.is_empty(), "{used:?}");
        // Never quiet for 100 ms, so never a request: the budget (3 × 100 ms) runs out.
        assert_eq!(silent, Some(301));
    }

    proptest! {
        /// An LSS whose every reply is late by the same amount: on time (≤ 100 ms after the
        /// request) it is read; late, no reading at all is used — never a stale one.
        #[test]
        fn a_late_lss_never_gives_a_stale_reading(late in 0u64..2_000) {
            let (used, silent) = bench(5_000, |_| late, |_| 0);
            for u in &used {
                prop_assert_eq!(u.answers, Some(u.asked_at), "{:?}", u);
            }
            if late <= 50 {
                prop_assert!(used.len() > 40 && silent.is_none(), "{} {:?}", used.len(), silent);
            }
            if late > 100 {
                prop_assert!(used.is_empty() && silent.is_some());
            }
        }

        /// Replies late by anything up to half a second, each its own: a reading used that
        /// answers an older request is never older than the silence budget (300 ms).
        #[test]
        fn a_jittery_lss_gives_no_reading_older_than_the_budget(
            lates in proptest::collection::vec(0u64..500, 200),
        ) {
            let (used, _) = bench(5_000, |k| lates[k as usize % lates.len()], |_| 0);
            for u in &used {
                let asked = u.answers.unwrap();
                prop_assert!(u.received_at - asked <= 300, "{:?}", u);
            }
        }

        /// Bursts of 2–3 noise bytes at random times, the LSS on time: every reading used is
        /// the LSS's own answer to its request.
        #[test]
        fn noise_bursts_are_never_readings(
            at in proptest::collection::btree_set(0u64..5_000, 0..60),
            len in 2usize..4,
        ) {
            let (used, _) = bench(5_000, |_| 0, |t| if at.contains(&t) { len } else { 0 });
            for u in &used {
                prop_assert_eq!(u.answers, Some(u.asked_at), "{:?}", u);
            }
        }
    }
}
