//! The robot motion link: the rig's stand-in for a robot vendor's interface (KAREL's move
//! queue behind a serial line). Sans-IO, ASCII lines, one reply per command:
//!
//! | command | reply |
//! |---|---|
//! | `MOVE x y h` (mm, mm, deg) | `OK` — queued; `BUSY` — two moves pending, try again; `ERR text` — refused (out of range) |
//! | `POS` | `POS x y h pending` — the tool's pose and the moves not yet completed |
//! | `HOLD` | `OK` — pending moves dropped, the robot stops where it is |
//!
//! Lines end in `\n` (a `\r` before it is ignored) and are at most [`MAX_LINE`] bytes; longer
//! or unparsable lines give a typed error with their offset, and decoding resumes at the next
//! line.

use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;

pub const MAX_LINE: usize = 96;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    Move {
        x_mm: f64,
        y_mm: f64,
        heading_deg: f64,
    },
    Pos,
    Hold,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    Ok,
    Busy,
    Err(String),
    Pos {
        x_mm: f64,
        y_mm: f64,
        heading_deg: f64,
        pending: u32,
    },
}

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LineError {
    #[error("byte {offset}: line longer than {MAX_LINE} bytes")]
    TooLong { offset: u64 },
    #[error("byte {offset}: cannot read {text:?}")]
    Unparsable { offset: u64, text: String },
}

impl Command {
    pub fn encode(&self) -> String {
        match self {
            Command::Move {
                x_mm,
                y_mm,
                heading_deg,
            } => format!("MOVE {x_mm:.3} {y_mm:.3} {heading_deg:.3}\n"),
            Command::Pos => "POS\n".into(),
            Command::Hold => "HOLD\n".into(),
        }
    }
    fn parse(line: &str) -> Option<Self> {
        let mut w = line.split_ascii_whitespace();
        let c = match w.next()? {
            "MOVE" => {
                let mut num = || w.next()?.parse::<f64>().ok().filter(|v| v.is_finite());
                Command::Move {
                    x_mm: num()?,
                    y_mm: num()?,
                    heading_deg: num()?,
                }
            }
            "POS" => Command::Pos,
            "HOLD" => Command::Hold,
            _ => return None,
        };
        w.next().is_none().then_some(c)
    }
}

impl Reply {
    pub fn encode(&self) -> String {
        match self {
            Reply::Ok => "OK\n".into(),
            Reply::Busy => "BUSY\n".into(),
            // One line: a newline inside the text would split the reply.
            Reply::Err(t) => format!("ERR {}\n", t.replace(['\n', '\r'], " ")),
            Reply::Pos {
                x_mm,
                y_mm,
                heading_deg,
                pending,
            } => format!("POS {x_mm:.3} {y_mm:.3} {heading_deg:.3} {pending}\n"),
        }
    }
    fn parse(line: &str) -> Option<Self> {
        if line == "OK" {
            return Some(Reply::Ok);
        }
        if line == "BUSY" {
            return Some(Reply::Busy);
        }
        if let Some(t) = line.strip_prefix("ERR ") {
            return Some(Reply::Err(t.to_string()));
        }
        let mut w = line.split_ascii_whitespace();
        if w.next()? != "POS" {
            return None;
        }
        let mut num = || w.next()?.parse::<f64>().ok().filter(|v| v.is_finite());
        let (x_mm, y_mm, heading_deg) = (num()?, num()?, num()?);
        let pending = w.next()?.parse().ok()?;
        w.next().is_none().then_some(Reply::Pos {
            x_mm,
            y_mm,
            heading_deg,
            pending,
        })
    }
}

/// Splits a byte stream into lines and parses them with `parse`.
#[derive(Clone, Debug, Default)]
pub struct LineDecoder {
    buf: Vec<u8>,
    offset: u64,
    start: u64,
    overflow: bool,
}

impl LineDecoder {
    fn feed_with<T>(
        &mut self,
        bytes: &[u8],
        parse: impl Fn(&str) -> Option<T>,
        mut on: impl FnMut(Result<T, LineError>),
    ) {
        for &b in bytes {
            let at = self.offset;
            self.offset += 1;
            if b == b'\n' {
                if self.overflow {
                    on(Err(LineError::TooLong { offset: self.start }));
                } else {
                    let text = String::from_utf8_lossy(&self.buf);
                    let text = text.trim_end_matches('\r').trim();
                    if !text.is_empty() {
                        on(parse(text).ok_or_else(|| LineError::Unparsable {
                            offset: self.start,
                            text: text.to_string(),
                        }));
                    }
                }
                self.buf.clear();
                self.overflow = false;
                self.start = at + 1;
            } else if self.buf.len() < MAX_LINE {
                self.buf.push(b);
            } else {
                self.overflow = true;
            }
        }
    }

    /// The robot end: hands each command line to `on`.
    pub fn commands_each(&mut self, bytes: &[u8], on: impl FnMut(Result<Command, LineError>)) {
        self.feed_with(bytes, Command::parse, on)
    }

    /// The controller end: hands each reply line to `on`.
    pub fn replies_each(&mut self, bytes: &[u8], on: impl FnMut(Result<Reply, LineError>)) {
        self.feed_with(bytes, Reply::parse, on)
    }

    /// The robot end: commands, collected.
    pub fn commands(&mut self, bytes: &[u8]) -> Vec<Result<Command, LineError>> {
        let mut out = Vec::new();
        self.commands_each(bytes, |c| out.push(c));
        out
    }

    /// The controller end: replies, collected.
    pub fn replies(&mut self, bytes: &[u8]) -> Vec<Result<Reply, LineError>> {
        let mut out = Vec::new();
        self.replies_each(bytes, |r| out.push(r));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn examples_and_errors() {
        let mut d = LineDecoder::default();
        let got = d.commands(b"MOVE 1.5 -2 30\r\nPOS\nJUMP\nHOLD\n");
        assert_eq!(
            got[0],
            Ok(Command::Move {
                x_mm: 1.5,
                y_mm: -2.0,
                heading_deg: 30.0
            })
        );
        assert_eq!(got[1], Ok(Command::Pos));
        assert_eq!(
            got[2],
            Err(LineError::Unparsable {
                offset: 20,
                text: "JUMP".into()
            })
        );
        assert_eq!(got[3], Ok(Command::Hold));
        let long = [b'A'; 200];
        let mut bytes = long.to_vec();
        bytes.extend_from_slice(b"\nPOS\n");
        let got = LineDecoder::default().commands(&bytes);
        assert_eq!(
            got,
            vec![Err(LineError::TooLong { offset: 0 }), Ok(Command::Pos)]
        );
        assert_eq!(
            LineDecoder::default().replies(b"POS 1 2 3 2\nERR out of range\n")[1],
            Ok(Reply::Err("out of range".into()))
        );
        assert!(LineDecoder::default().commands(b"MOVE 1 2 nan\n")[0].is_err());
    }

    proptest! {
        #[test]
        fn round_trips(x in -2000.0f64..2000.0, y in -2000.0f64..2000.0, h in -180.0f64..180.0, p in 0u32..3) {
            let c = Command::Move { x_mm: x, y_mm: y, heading_deg: h };
            match &LineDecoder::default().commands(c.encode().as_bytes())[..] {
                [Ok(Command::Move { x_mm, y_mm, heading_deg })] => prop_assert!((x_mm - x).abs() < 1e-3 && (y_mm - y).abs() < 1e-3 && (heading_deg - h).abs() < 1e-3),
                other => prop_assert!(false, "{other:?}"),
            }
            let r = Reply::Pos { x_mm: x, y_mm: y, heading_deg: h, pending: p };
            prop_assert_eq!(LineDecoder::default().replies(r.encode().as_bytes()).len(), 1);
        }

        #[test]
        fn total(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let _ = LineDecoder::default().commands(&bytes);
            let _ = LineDecoder::default().replies(&bytes);
        }
    }
}
