#!/usr/bin/env python3
"""Hairline cracks in the closed loop (issue #16, session 28): `acsm sim` over cracks 1–2 mm
wide and 3–10 mm deep, each a random walk of 12 segments of 80 mm turning up to 30° at a
vertex (headings held within ±50°), on dense asphalt (0.3 mm RMS, 4 mm correlation) seen by
a camera 25° off the laser — mostly the camera's shadow. Prints completed runs, mean RMS and
the worst maximum true offset per set-up.

    python3 scripts/hairline_sweep.py [ACSM_BINARY] [RUNS]     # default target/release/acsm, 20

The set-ups: Mode 2 and Mode 3 on the point-to-point plant, and Mode 2 streaming at 2 MPH
(`docs/configs/streaming-2mph.toml`'s plant).
"""
import json
import math
import pathlib
import random
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
acsm = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target/release/acsm")
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 20

SCAN = """[scan]
section = "v"
texture = "dense"
roughness_mm = 0.3
correlation_mm = 4.0
occlusion_deg = 25.0
"""


def crack_file(seed: int, path: pathlib.Path) -> None:
    r = random.Random(seed)
    pts, heading, x, y = [(0.0, 0.0)], 0.0, 0.0, 0.0
    for _ in range(12):
        heading += math.radians(r.uniform(-30, 30))
        heading = max(min(heading, math.radians(50)), math.radians(-50))
        x += 80 * math.cos(heading)
        y += 80 * math.sin(heading)
        pts.append((x, y))
    w, d = r.uniform(1.0, 2.0), r.uniform(3.0, 10.0)
    path.write_text("x_mm,y_mm,width_mm,depth_mm\n"
                    + "".join(f"{px:.1f},{py:.1f},{w:.2f},{d:.2f}\n" for px, py in pts))


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    (tmp / "p2p.toml").write_text(SCAN)
    streaming = (ROOT / "docs/configs/streaming-2mph.toml").read_text()
    (tmp / "2mph.toml").write_text(streaming + "\n" + SCAN)
    for seed in range(1, runs + 1):
        crack_file(seed, tmp / f"crack{seed}.csv")
    for name, mode, cfg in [("Mode 2, point to point", 2, "p2p.toml"),
                            ("Mode 3, point to point", 3, "p2p.toml"),
                            ("Mode 2, streaming at 2 MPH", 2, "2mph.toml")]:
        done, rms, worst = 0, [], 0.0
        for seed in range(1, runs + 1):
            out = tmp / "summary.json"
            subprocess.run([acsm, "sim", "--crack", str(tmp / f"crack{seed}.csv"), "--mode",
                            str(mode), "--config", str(tmp / cfg), "--seed", str(seed),
                            "--allow-incomplete", "--summary-json", str(out)],
                           check=True, capture_output=True)
            s = json.loads(out.read_text())
            done += bool(s["completed"])
            rms.append(s["rms_offset_mm"])
            worst = max(worst, s["max_offset_mm"])
        print(f"{name}: {done} of {runs} completed, mean RMS {sum(rms) / len(rms):.2f} mm, "
              f"worst max {worst:.1f} mm")
