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
  before="$2"; after="$3"
  if diff -r "$before" "$after" > /tmp/behaviour_snapshot.diff; then
    echo "behaviour snapshot: $(find "$before" -type f | wc -l) outputs identical"
    exit 0
  fi
  echo "behaviour snapshot: outputs differ"
  head -60 /tmp/behaviour_snapshot.diff
  exit 1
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
