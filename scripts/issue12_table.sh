#!/usr/bin/env bash
# Issue #12's table: the automatic modes, Mode 2 point to point and streaming at 2 MPH, on
# the held-out seeds (1001-1200) and the development seeds (1-200), as markdown rows.
#
#   scripts/issue12_table.sh [ACSM_BINARY]     # default: target/release/acsm (built first)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/acsm}"
[[ $# -ge 1 ]] || cargo build --release --quiet --bin acsm
row() {
  local label="$1"; shift
  for first in 1001 1; do
    "$bin" sweep --seeds 200 --first-seed "$first" "$@" --summary-json - 2>/dev/null | python3 -c '
import json, sys
s = json.load(sys.stdin)
m = s["max_offset_mm"]
done, n, rms, v = s["completed"], s["seeds"], s["mean_rms_offset_mm"], s["mean_speed_mm_s"]
print("| %s | %s | %d/%d | %.2f | %.1f / %.1f / %.1f | %.0f |" % (sys.argv[1], sys.argv[2], done, n, rms, m["median"], m["p90"], m["worst"], v))
' "$label" "$([[ $first == 1001 ]] && echo "held-out 1001-1200" || echo "development 1-200")"
  done
}
echo "| run | seeds | completed | mean RMS mm | max per run: median / 90th / worst mm | mm/s |"
echo "|---|---|---|---|---|---|"
row "rough-voc, Mode 3" --scenario rough-voc --mode 3
row "rough-voc, Mode 1" --scenario rough-voc --mode 1
row "rough, Mode 2, point to point" --scenario rough --mode 2
row "rough, Mode 2, streaming 4 ms at 894 mm/s" --scenario rough --mode 2 --config docs/configs/streaming-2mph.toml
python3 - "$bin" <<'PY'
import json, math, subprocess, sys, tempfile, pathlib
# report-yx (start 1 in off): the true offset after the first 100 mm of travel.
import acsm
s, series = acsm.simulate(scenario="report-yx")
x, y, off = series["x_mm"], series["y_mm"], series["true_offset_mm"]
travel = [0.0]
for k in range(1, len(x)):
    travel.append(travel[-1] + math.hypot(x[k] - x[k - 1], y[k] - y[k - 1]))
after = [abs(o) for o, d in zip(off, travel) if d > 100.0]
print(f"\nreport-yx (start 1 in off): RMS {s['rms_offset_mm']:.2f} mm, max {s['max_offset_mm']:.2f} mm; after 100 mm of travel max {max(after):.2f} mm; completed {s['completed']}")
PY
