#!/usr/bin/env bash
# Runs the serial suites (tests/serial_rig.rs and tests/lss_link.rs, real pty pairs) N times
# in a row and counts the passes (issue #11: they must pass 50 runs in a row on a 2-core
# machine).
#
#   scripts/serial_loop.sh [N]        # default 50; stops at the first failure with its log
#   KEEP_GOING=1 scripts/serial_loop.sh N   # runs all N and counts the failures (a rate)
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-50}"
suites=(--test serial_rig --test lss_link)
cargo test --release "${suites[@]}" --no-run --quiet
log="$(mktemp)"
failed=0
for i in $(seq 1 "$n"); do
  if ! cargo test --release "${suites[@]}" --quiet > "$log" 2>&1; then
    failed=$((failed + 1))
    if [[ -z "${KEEP_GOING:-}" ]]; then
      tail -60 "$log"
      echo "serial suite: $((i - 1)) of $n runs passed; run $i failed"
      exit 1
    fi
    cp "$log" "${SERIAL_LOOP_LOGS:-/tmp}/serial_loop_failed_run_$i.log"
    echo "run $i: FAILED: $(grep -E -- '--- FAILED' "$log" | tr '\n' ' ') (log: ${SERIAL_LOOP_LOGS:-/tmp}/serial_loop_failed_run_$i.log)"
    continue
  fi
  echo "run $i: $(grep -E '^test result' "$log" | tr '\n' ' ')"
done
echo "serial suite: $((n - failed)) of $n runs passed"
[[ "$failed" == 0 ]]
