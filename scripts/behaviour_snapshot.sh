#!/usr/bin/env bash
# Behaviour snapshot (issue #10): the outputs that a change that only moves code must leave
# identical to the last digit.
#
#   scripts/behaviour_snapshot.sh ACSM_BINARY OUT_DIR        # write a snapshot
#   scripts/behaviour_snapshot.sh --compare BEFORE_DIR AFTER_DIR   # diff two snapshots
#
# A snapshot holds `acsm modes`, `acsm compare`, four held-out sweeps (seeds 1001-1200:
# Mode 2 point-to-point, the 4 ms streaming interface, rough-voc in Modes 1 and 3, each as
# JSON lines per run) and every built-in scenario's `acsm sim --summary-json`. Take one
# before a change (build the old commit's binary) and one after; --compare exits non-zero
# and shows the first differences when any output changed.
set -euo pipefail

if [[ "${1:-}" == "--compare" ]]; then
  # Wall-clock lines ("simulated … s in … s") differ run to run, and `end_code` (the typed
  # end reason's code, added beside its text in the JSON summaries by issue #10) is new:
  # both are left out of the comparison; everything else must match to the last digit.
  python3 - "$2" "$3" <<'PY'
import json, pathlib, re, sys

def norm(path):
    out = []
    for line in path.read_text().splitlines():
        if re.search(r"simulated .* s in ", line):
            continue
        try:
            v = json.loads(line)
        except ValueError:
            out.append(line)
            continue
        out.append(json.dumps(strip(v), sort_keys=True))
    if path.suffix == ".json":
        return [json.dumps(strip(json.loads(path.read_text())), sort_keys=True)]
    return out

def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k != "end_code"}
    return v

before, after = map(pathlib.Path, sys.argv[1:3])
names = sorted(p.relative_to(before) for p in before.rglob("*") if p.is_file())
bad = 0
for n in names:
    a, b = norm(before / n), (norm(after / n) if (after / n).exists() else None)
    if a != b:
        bad += 1
        print(f"differs: {n}")
        if b is not None:
            for k, (x, y) in enumerate(zip(a, b)):
                if x != y:
                    print(f"  line {k + 1}:\n  - {x[:300]}\n  + {y[:300]}")
                    break
print(f"behaviour snapshot: {len(names) - bad} of {len(names)} outputs identical")
sys.exit(1 if bad else 0)
PY
  exit $?
fi

bin="$(realpath "$1")"; out="$2"
here="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out/sim"
"$bin" modes > "$out/modes.md"
"$bin" compare > "$out/compare.txt"
seeds=(--seeds 200 --first-seed 1001)
"$bin" sweep "${seeds[@]}" --jsonl "$out/sweep-p2p.jsonl" 2>/dev/null > "$out/sweep-p2p.txt"
"$bin" sweep "${seeds[@]}" --config "$here/docs/streaming-4ms.toml" --jsonl "$out/sweep-4ms.jsonl" 2>/dev/null > "$out/sweep-4ms.txt"
"$bin" sweep --scenario rough-voc --mode 1 "${seeds[@]}" --jsonl "$out/sweep-voc-m1.jsonl" 2>/dev/null > "$out/sweep-voc-m1.txt"
"$bin" sweep --scenario rough-voc --mode 3 "${seeds[@]}" --jsonl "$out/sweep-voc-m3.jsonl" 2>/dev/null > "$out/sweep-voc-m3.txt"
for s in $("$bin" scenarios | awk '{print $1}'); do
  "$bin" sim --scenario "$s" --summary-json "$out/sim/$s.json" > /dev/null || true
done
echo "behaviour snapshot of $bin: $(find "$out" -type f | wc -l) outputs in $out"
