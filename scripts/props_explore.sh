#!/usr/bin/env bash
# The property tests with fresh random cases, ROUNDS times at CASES cases each (CI runs them
# with a fixed seed so that a landing is reproducible; this is where new cases are looked
# for). A failure prints proptest's minimal input and saves it under proptest-regressions/,
# which CI then replays: commit that file with the fix.
#   scripts/props_explore.sh [ROUNDS=3] [CASES=2048]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-3}"
cases="${2:-2048}"
unset PROPTEST_RNG_SEED
cargo test --release --workspace --lib --tests --no-run --quiet
for r in $(seq 1 "$rounds"); do
  echo "== round $r of $rounds, $cases cases per property"
  PROPTEST_CASES="$cases" cargo test --release --workspace --lib --quiet 2>&1 \
    | grep -E "test result|FAILED|panicked|minimal failing input" || true
done
