//! The ICU link (App. G `icu_com`, `point_send`; SPEC §1.7).
//!
//! **Path download**, ICU → RPS, ASCII: a start flag, NUMPOINTS in 2 characters, then per
//! point X (5 characters), Y (5) and PHI (4); the RPS answers one byte when all points are in.
//! Decisions on the garbled listing (`docs/protocols.md` has byte examples): the start flag
//! and the acknowledgement are both `D` (the listing's `BITE='D'`, written back as the reply);
//! NUMPOINTS is two digits, 01–99; every field is a right-aligned integer — millimetres for X
//! and Y, degrees for PHI — padded with spaces, with an optional `-` (X, Y: −9999..=99999;
//! PHI: −180..=180). A path of more than 99 points does not fit: [`encode_path`] refuses it
//! and [`split_path`] cuts it into downloads of at most 99 points that share their end points.
//!
//! **Status upload**, RPS → ICU, binary: five 2-byte words, big-endian (the KAREL CPU is a
//! 68000): 32767 (start), data type, x, y, r (mm, mm, deg, integers). Data types: update 1,
//! beg_srch 2, beg_ctr 4, no_crack 8, crack_pos 16, end_crack 32; any other positive value
//! is a KAREL error code sent the same way (App. G `handl_err`).
//!
//! Both decoders are total: any byte sequence gives frames and typed errors that name the byte
//! offset, and they resynchronise on the next start without losing the frame that follows.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

/// Start flag of a path download, and the RPS's acknowledgement.
pub const PATH_START: u8 = b'D';
pub const PATH_ACK: u8 = b'D';
/// Most points one download carries (NUMPOINTS has two digits).
pub const MAX_POINTS: usize = 99;
/// First word of a status frame.
pub const STATUS_START: u16 = 32767;
/// The largest data type read as a KAREL error code (App. G `handl_err` sends 4-digit codes;
/// this project's own are 1001–1006). Larger words are not codes: a start word needs more
/// than its two bytes of evidence (issue #11).
pub const MAX_ERROR_CODE: u16 = 9999;
const MAX_ERROR_CODE_PLUS_1: u16 = MAX_ERROR_CODE + 1;

/// One point of a planned path (App. G `build_path`: z = 100, w = 180, p = 0 are implied).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathPoint {
    pub x_mm: i32,
    pub y_mm: i32,
    pub phi_deg: i32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Count,
    X,
    Y,
    Phi,
}

impl Field {
    fn width(self) -> usize {
        match self {
            Field::Count => 2,
            Field::X | Field::Y => 5,
            Field::Phi => 4,
        }
    }
    fn range(self) -> (i32, i32) {
        match self {
            Field::Count => (1, MAX_POINTS as i32),
            Field::X | Field::Y => (-9999, 99999),
            Field::Phi => (-180, 180),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("a path needs at least one point")]
    Empty,
    #[error("{points} points do not fit one download (at most {MAX_POINTS}); split the path")]
    TooMany { points: usize },
    #[error("point {point}: {field:?} = {value} is outside {min}..={max}")]
    OutOfRange {
        point: usize,
        field: Field,
        value: i32,
        min: i32,
        max: i32,
    },
}

/// The bytes of one path download.
pub fn encode_path(points: &[PathPoint]) -> Result<Vec<u8>, EncodeError> {
    if points.is_empty() {
        return Err(EncodeError::Empty);
    }
    if points.len() > MAX_POINTS {
        return Err(EncodeError::TooMany {
            points: points.len(),
        });
    }
    let mut out = Vec::with_capacity(3 + 14 * points.len());
    out.push(PATH_START);
    out.extend_from_slice(format!("{:02}", points.len()).as_bytes());
    for (k, p) in points.iter().enumerate() {
        for (field, value) in [
            (Field::X, p.x_mm),
            (Field::Y, p.y_mm),
            (Field::Phi, p.phi_deg),
        ] {
            let (min, max) = field.range();
            if value < min || value > max {
                return Err(EncodeError::OutOfRange {
                    point: k,
                    field,
                    value,
                    min,
                    max,
                });
            }
            out.extend_from_slice(format!("{value:>w$}", w = field.width()).as_bytes());
        }
    }
    Ok(out)
}

/// Cuts a long path into downloads of at most [`MAX_POINTS`], each starting where the
/// previous one ended (so the RPS moves continuously from one to the next).
pub fn split_path(points: &[PathPoint]) -> Vec<&[PathPoint]> {
    let mut out = Vec::new();
    let mut start = 0;
    while start + 1 < points.len() || (out.is_empty() && !points.is_empty()) {
        let end = (start + MAX_POINTS).min(points.len());
        out.push(&points[start..end]);
        if end == points.len() {
            break;
        }
        start = end - 1;
    }
    out
}

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum IcuError {
    /// A field was not a padded integer in range; the frame is dropped.
    #[error("byte {offset}: {field:?} of point {point} is {text:?}, not an integer in range")]
    BadField {
        offset: u64,
        point: usize,
        field: Field,
        text: String,
    },
    /// Bytes outside a frame that are not a start flag (line noise).
    #[error("byte {offset}: {count} stray bytes before a start flag")]
    Stray { offset: u64, count: usize },
    /// A status frame whose data type is 0 or negative: not a frame; resynchronised.
    #[error("byte {offset}: status data type {value} is not a code")]
    BadType { offset: u64, value: i16 },
}

#[derive(Clone, Debug)]
enum PathState {
    AwaitStart {
        stray: usize,
        since: u64,
    },
    Field {
        field: Field,
        point: usize,
        buf: Vec<u8>,
        start: u64,
    },
}

/// Streaming decoder of path downloads (the RPS end).
#[derive(Clone, Debug)]
pub struct PathDecoder {
    state: PathState,
    offset: u64,
    count: usize,
    x: i32,
    y: i32,
    points: Vec<PathPoint>,
}

/// What a fed byte produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PathEvent {
    /// A whole path: acknowledge it with [`PATH_ACK`].
    Path(Vec<PathPoint>),
    Error(IcuError),
}

impl Default for PathDecoder {
    fn default() -> Self {
        Self {
            state: PathState::AwaitStart { stray: 0, since: 0 },
            offset: 0,
            count: 0,
            x: 0,
            y: 0,
            points: Vec::new(),
        }
    }
}

/// A field's value, strictly as `docs/protocols.md` writes it: NUMPOINTS is two digits
/// (`01`..`99`); X, Y and PHI are right-aligned — spaces, then an optional `-`, then digits
/// to the end of the field. Anything else (`' 5'`, `' +300'`, `'3 00'`, `'  -  '`) is not a
/// field, whatever a lenient integer parser would make of it.
fn parse_field(buf: &[u8], field: Field) -> Option<i32> {
    let digits = match field {
        Field::Count => buf,
        _ => {
            let t = &buf[buf.iter().take_while(|&&b| b == b' ').count()..];
            t.strip_prefix(b"-").unwrap_or(t)
        }
    };
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let v: i32 = core::str::from_utf8(buf).ok()?.trim_start().parse().ok()?;
    let (min, max) = field.range();
    (min..=max).contains(&v).then_some(v)
}

impl PathDecoder {
    /// Bytes seen so far.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// Feeds bytes; hands what they completed to `on`, in order.
    pub fn feed_each(&mut self, bytes: &[u8], mut on: impl FnMut(PathEvent)) {
        for &b in bytes {
            if let Some(e) = self.byte(b) {
                on(e);
            }
        }
    }

    /// Feeds bytes; returns what they completed, in order (a convenience over
    /// [`Self::feed_each`] that collects).
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<PathEvent> {
        let mut out = Vec::new();
        self.feed_each(bytes, |e| out.push(e));
        out
    }

    fn byte(&mut self, b: u8) -> Option<PathEvent> {
        let at = self.offset;
        self.offset += 1;
        match &mut self.state {
            PathState::AwaitStart { stray, since } => {
                if b == PATH_START {
                    let (n, s) = (*stray, *since);
                    self.state = PathState::Field {
                        field: Field::Count,
                        point: 0,
                        buf: Vec::with_capacity(5),
                        start: at + 1,
                    };
                    self.points.clear();
                    if n > 0 {
                        return Some(PathEvent::Error(IcuError::Stray {
                            offset: s,
                            count: n,
                        }));
                    }
                } else {
                    if *stray == 0 {
                        *since = at;
                    }
                    *stray += 1;
                }
                None
            }
            PathState::Field {
                field,
                point,
                buf,
                start,
            } => {
                // A start flag inside a frame: the frame was cut short; begin anew (resync).
                if b == PATH_START {
                    let e = IcuError::BadField {
                        offset: *start,
                        point: *point,
                        field: *field,
                        text: String::from_utf8_lossy(buf).into_owned(),
                    };
                    self.state = PathState::Field {
                        field: Field::Count,
                        point: 0,
                        buf: Vec::with_capacity(5),
                        start: at + 1,
                    };
                    self.points.clear();
                    return Some(PathEvent::Error(e));
                }
                buf.push(b);
                if buf.len() < field.width() {
                    return None;
                }
                let (f, p, s) = (*field, *point, *start);
                let Some(v) = parse_field(buf, f) else {
                    let e = IcuError::BadField {
                        offset: s,
                        point: p,
                        field: f,
                        text: String::from_utf8_lossy(buf).into_owned(),
                    };
                    self.state = PathState::AwaitStart {
                        stray: 0,
                        since: at + 1,
                    };
                    return Some(PathEvent::Error(e));
                };
                let next = |field| PathState::Field {
                    field,
                    point: p,
                    buf: Vec::with_capacity(5),
                    start: at + 1,
                };
                match f {
                    Field::Count => {
                        self.count = v as usize;
                        self.state = next(Field::X);
                    }
                    Field::X => {
                        self.x = v;
                        self.state = next(Field::Y);
                    }
                    Field::Y => {
                        self.y = v;
                        self.state = next(Field::Phi);
                    }
                    Field::Phi => {
                        self.points.push(PathPoint {
                            x_mm: self.x,
                            y_mm: self.y,
                            phi_deg: v,
                        });
                        if self.points.len() == self.count {
                            self.state = PathState::AwaitStart {
                                stray: 0,
                                since: at + 1,
                            };
                            return Some(PathEvent::Path(core::mem::take(&mut self.points)));
                        }
                        self.state = PathState::Field {
                            field: Field::X,
                            point: p + 1,
                            buf: Vec::with_capacity(5),
                            start: at + 1,
                        };
                    }
                }
                None
            }
        }
    }
}

/// What a status frame reports (App. G signal values).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    Update,
    BeginSearch,
    BeginCenter,
    NoCrack,
    CrackPosition,
    EndCrack,
    /// A KAREL error code (`handl_err`).
    KarelError(u16),
}

impl StatusKind {
    /// The listing's name of the data type (App. G), `karel_error` for an error code.
    pub fn name(self) -> &'static str {
        match self {
            StatusKind::Update => "update",
            StatusKind::BeginSearch => "beg_srch",
            StatusKind::BeginCenter => "beg_ctr",
            StatusKind::NoCrack => "no_crack",
            StatusKind::CrackPosition => "crack_pos",
            StatusKind::EndCrack => "end_crack",
            StatusKind::KarelError(_) => "karel_error",
        }
    }

    pub fn code(self) -> u16 {
        match self {
            StatusKind::Update => 1,
            StatusKind::BeginSearch => 2,
            StatusKind::BeginCenter => 4,
            StatusKind::NoCrack => 8,
            StatusKind::CrackPosition => 16,
            StatusKind::EndCrack => 32,
            StatusKind::KarelError(c) => c,
        }
    }

    /// `None` for what is not a code: 0, words with the top bit set (negative as KAREL
    /// integers), and anything above [`MAX_ERROR_CODE`] — 32767 among them, so a stray
    /// start word (`7F FF`) just before a frame is never read as its data type.
    pub fn from_code(c: u16) -> Option<Self> {
        Some(match c {
            0 | MAX_ERROR_CODE_PLUS_1.. => return None,
            1 => StatusKind::Update,
            2 => StatusKind::BeginSearch,
            4 => StatusKind::BeginCenter,
            8 => StatusKind::NoCrack,
            16 => StatusKind::CrackPosition,
            32 => StatusKind::EndCrack,
            other => StatusKind::KarelError(other),
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StatusFrame {
    pub kind: StatusKind,
    pub x_mm: i16,
    pub y_mm: i16,
    pub r_deg: i16,
}

impl StatusFrame {
    pub fn encode(&self) -> [u8; 10] {
        let mut out = [0u8; 10];
        for (k, w) in [
            STATUS_START,
            self.kind.code(),
            self.x_mm as u16,
            self.y_mm as u16,
            self.r_deg as u16,
        ]
        .into_iter()
        .enumerate()
        {
            out[2 * k..2 * k + 2].copy_from_slice(&w.to_be_bytes());
        }
        out
    }
}

/// Streaming decoder of status frames (the ICU end).
#[derive(Clone, Debug, Default)]
pub struct StatusDecoder {
    buf: Vec<u8>,
    /// Stream offset of `buf[0]`.
    base: u64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StatusEvent {
    Frame(StatusFrame),
    Error(IcuError),
}

impl StatusDecoder {
    /// Feeds bytes; returns what they completed, in order (a convenience over
    /// [`Self::feed_each`] that collects).
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<StatusEvent> {
        let mut out = Vec::new();
        self.feed_each(bytes, |e| out.push(e));
        out
    }

    /// Feeds bytes; hands what they completed to `on`, in order. At most 9 bytes (a frame
    /// begun) are kept between calls.
    pub fn feed_each(&mut self, bytes: &[u8], mut on: impl FnMut(StatusEvent)) {
        self.buf.extend_from_slice(bytes);
        let start = STATUS_START.to_be_bytes();
        loop {
            // Find a start word.
            let Some(pos) = self.buf.windows(2).position(|w| w == start) else {
                // Keep a last 0x7F: it may begin a start word.
                let keep = usize::from(self.buf.last() == Some(&start[0]));
                let drop = self.buf.len() - keep;
                if drop > 0 {
                    on(StatusEvent::Error(IcuError::Stray {
                        offset: self.base,
                        count: drop,
                    }));
                }
                self.consume(drop);
                return;
            };
            if pos > 0 {
                on(StatusEvent::Error(IcuError::Stray {
                    offset: self.base,
                    count: pos,
                }));
                self.consume(pos);
            }
            if self.buf.len() < 10 {
                return;
            }
            let word = |k: usize| u16::from_be_bytes([self.buf[2 * k], self.buf[2 * k + 1]]);
            match StatusKind::from_code(word(1)) {
                Some(kind) => {
                    let f = StatusFrame {
                        kind,
                        x_mm: word(2) as i16,
                        y_mm: word(3) as i16,
                        r_deg: word(4) as i16,
                    };
                    on(StatusEvent::Frame(f));
                    self.consume(10);
                }
                None => {
                    // Not a frame after all (a 32767 inside data, or noise): skip one byte.
                    on(StatusEvent::Error(IcuError::BadType {
                        offset: self.base + 2,
                        value: word(1) as i16,
                    }));
                    self.consume(1);
                }
            }
        }
    }

    fn consume(&mut self, n: usize) {
        self.buf.drain(..n);
        self.base += n as u64;
    }
}

#[cfg(test)]
mod tests;
