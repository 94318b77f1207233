"""An independent ICU peer, written from docs/protocols.md with pyserial (not from our Rust).

    python3 tests/python/icu_peer.py PORT PATH.json LOG.jsonl [--truncate-first]

PATH.json is a list of [x_mm, y_mm, phi_deg] integers. Sends the path download, waits for
the acknowledgement, then reads status frames (five big-endian 16-bit words starting with
32767) and writes each as a JSON line until end_crack (32), no_crack (8) or an error code.
Exit 0 on end_crack, 3 otherwise.
"""
import json
import struct
import sys
import time

import serial

port, path_file, log_file = sys.argv[1:4]
truncate_first = "--truncate-first" in sys.argv
points = json.load(open(path_file))


def field(v, width):
    s = f"{int(v):>{width}}"
    assert len(s) == width, (v, width)
    return s


frame = "D" + f"{len(points):02d}" + "".join(field(x, 5) + field(y, 5) + field(p, 4) for x, y, p in points)
link = serial.Serial(port, 4800, bytesize=8, parity=serial.PARITY_ODD, stopbits=1, timeout=0.05)
if truncate_first:
    # A download cut off in the middle of a field, then the whole one (the RPS must resync).
    link.write(frame[: len(frame) // 2].encode("ascii"))
    time.sleep(0.05)
link.write(frame.encode("ascii"))

deadline = time.time() + 60
buf = b""
acked = False
with open(log_file, "w") as log:
    while time.time() < deadline:
        buf += link.read(256)
        if not acked:
            i = buf.find(b"D")
            if i < 0:
                continue
            acked, buf = True, buf[i + 1 :]
        while True:
            i = buf.find(b"\x7f\xff")
            if i < 0 or len(buf) - i < 10:
                break
            _, kind, x, y, r = struct.unpack(">Hhhhh", buf[i : i + 10])
            buf = buf[i + 10 :]
            if kind <= 0:
                continue
            log.write(json.dumps({"code": kind, "x_mm": x, "y_mm": y, "r_deg": r}) + "\n")
            log.flush()
            if kind == 32:
                sys.exit(0)
            if kind == 8 or kind not in (1, 2, 4, 16):
                sys.exit(3)
sys.exit(3)
