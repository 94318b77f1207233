//! The `serialport` edge: open a port with the report's settings and move bytes between it
//! and a sans-IO codec. Nothing here decides anything about the protocol.

use std::io::{Read, Write};
use std::time::Duration;

/// Line settings. Defaults are the GMF controller's (App. D `open file f2`): 4800 baud,
/// 8 data bits, odd parity, 1 stop bit; a read timeout so a silent peer is noticed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSettings {
    pub baud: u32,
    pub parity: serialport::Parity,
    pub data_bits: serialport::DataBits,
    pub stop_bits: serialport::StopBits,
    pub timeout: Duration,
}

impl Default for LineSettings {
    fn default() -> Self {
        Self {
            baud: 4800,
            parity: serialport::Parity::Odd,
            data_bits: serialport::DataBits::Eight,
            stop_bits: serialport::StopBits::One,
            timeout: Duration::from_millis(100),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    #[error("{path}: {source}")]
    Open {
        path: String,
        source: serialport::Error,
    },
    #[error("serial I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The peer closed its end (EOF or a vanished device).
    #[error("the port was closed by the other end")]
    Closed,
}

/// Opens `path` with `s`.
pub fn open(
    path: &str,
    s: &LineSettings,
) -> Result<Box<dyn serialport::SerialPort>, TransportError> {
    serialport::new(path, s.baud)
        .parity(s.parity)
        .data_bits(s.data_bits)
        .stop_bits(s.stop_bits)
        .timeout(s.timeout)
        .open()
        .map_err(|source| TransportError::Open {
            path: path.to_string(),
            source,
        })
}

/// Opens a port for a loop that polls: reads return at once (timeout 0), with the report's
/// line settings at `baud`.
pub fn open_polled(
    path: &str,
    baud: u32,
) -> Result<Box<dyn serialport::SerialPort>, TransportError> {
    let s = LineSettings {
        baud,
        timeout: Duration::ZERO,
        ..LineSettings::default()
    };
    open(path, &s)
}

/// Reads what is there (up to `buf.len()`): `Ok(0)` on a timeout, [`TransportError::Closed`]
/// when the other end is gone.
pub fn read_some(port: &mut dyn Read, buf: &mut [u8]) -> Result<usize, TransportError> {
    match port.read(buf) {
        Ok(0) => Err(TransportError::Closed),
        Ok(n) => Ok(n),
        Err(e)
            if e.kind() == std::io::ErrorKind::TimedOut
                || e.kind() == std::io::ErrorKind::WouldBlock =>
        {
            Ok(0)
        }
        // The other end closed: serialport reports a hang-up as BrokenPipe; a raw pty reads EIO.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe || e.raw_os_error() == Some(5) => {
            Err(TransportError::Closed)
        }
        Err(e) => Err(TransportError::Io(e)),
    }
}

/// Writes all of `bytes` and flushes; [`TransportError::Closed`] when the other end is gone.
pub fn write_all(port: &mut dyn Write, bytes: &[u8]) -> Result<(), TransportError> {
    port.write_all(bytes).map_err(hung_up_or_io)?;
    port.flush().map_err(hung_up_or_io)?;
    Ok(())
}

/// A write to a line whose other end has gone fails with BrokenPipe or EIO; serialport's
/// flush (tcdrain) drops the errno and says only "flush failed" — on a serial line that is
/// the device gone too (issue #11: `acsm icu` once reported "serial I/O: flush failed"
/// instead of the hang-up, when its next act after the controller left was a write).
fn hung_up_or_io(e: std::io::Error) -> TransportError {
    let flush_failed = e.kind() == std::io::ErrorKind::Other && e.to_string() == "flush failed";
    if e.kind() == std::io::ErrorKind::BrokenPipe || e.raw_os_error() == Some(5) || flush_failed {
        TransportError::Closed
    } else {
        TransportError::Io(e)
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use crate::icu::{StatusDecoder, StatusEvent, StatusFrame, StatusKind};
    use crate::lss::{Dialect, LssReading, SensorLink};
    use serialport::{SerialPort, TTYPort};

    /// The slave side sees its master go away too (a rig whose cable is pulled).
    #[test]
    fn a_slave_sees_its_master_close() {
        let (master, slave) = TTYPort::pair().expect("a pty pair");
        let name = slave.name().unwrap();
        let mut other = serialport::new(&name, 4800)
            .timeout(Duration::ZERO)
            .open_native()
            .unwrap();
        drop(slave);
        drop(master);
        let mut buf = [0u8; 8];
        let r = read_some(&mut other, &mut buf);
        assert!(matches!(r, Err(TransportError::Closed)), "{r:?}");
    }

    /// A write to a line whose other end is gone is a hang-up too, not an I/O error.
    #[test]
    fn a_write_after_the_other_end_went_is_closed() {
        let (master, mut slave) = TTYPort::pair().expect("a pty pair");
        drop(master);
        let r = write_all(&mut slave, b"D 1\r");
        assert!(matches!(r, Err(TransportError::Closed)), "{r:?}");
    }

    /// Over a real pseudo-terminal pair: a status frame, an LSS handshake, and a closed port.
    #[test]
    fn codecs_over_a_pty_pair() {
        let (mut master, mut slave) = TTYPort::pair().expect("a pty pair");
        master.set_timeout(Duration::from_millis(200)).unwrap();
        slave.set_timeout(Duration::from_millis(200)).unwrap();

        let f = StatusFrame {
            kind: StatusKind::NoCrack,
            x_mm: 300,
            y_mm: -20,
            r_deg: 90,
        };
        write_all(&mut slave, &f.encode()).unwrap();
        let mut dec = StatusDecoder::default();
        let mut got = Vec::new();
        let mut buf = [0u8; 64];
        while got.is_empty() {
            let n = read_some(&mut master, &mut buf).unwrap();
            assert!(n > 0, "timed out");
            got.extend(dec.feed(&buf[..n]));
        }
        assert_eq!(got, vec![StatusEvent::Frame(f)]);

        // LSS end on the slave: a request in, one byte out.
        let mut lss = SensorLink::default();
        write_all(&mut master, &[crate::lss::REQUEST]).unwrap();
        let n = read_some(&mut slave, &mut buf).unwrap();
        for &b in &buf[..n] {
            lss.on_byte(b);
        }
        let byte = lss
            .on_new_value(Dialect::Gmf, LssReading::Offset(-12.0))
            .unwrap();
        write_all(&mut slave, &[byte]).unwrap();
        let n = read_some(&mut master, &mut buf).unwrap();
        assert_eq!(
            Dialect::Gmf.decode(buf[n - 1]),
            LssReading::Offset(-30.0 * crate::lss::SCALE_MM)
        );

        // With a zero timeout too (the polling loops use one).
        master.set_timeout(Duration::ZERO).unwrap();
        assert_eq!(read_some(&mut master, &mut buf).unwrap(), 0);
        master.set_timeout(Duration::from_millis(200)).unwrap();
        // Silence is a timeout (Ok(0)), not an error.
        assert_eq!(read_some(&mut master, &mut buf).unwrap(), 0);
        // The other end goes away: Closed, with a zero timeout as well.
        drop(slave);
        master.set_timeout(Duration::ZERO).unwrap();
        let r = read_some(&mut master, &mut buf);
        assert!(matches!(r, Err(TransportError::Closed)), "{r:?}");
    }
}
