#!/usr/bin/env bash
# Long fuzzing of the serial codecs (issue #11), not in CI: every target of
# crates/acsm-karel/fuzz for RUNS executions (default 10^8), without a sanitizer (`-s none`:
# the decoders are safe Rust, and it runs 5-10x faster), then each corpus minimised
# (`cargo fuzz cmin`) so that CI's short replay covers what the long run found. Appends one
# line per target to crates/acsm-karel/fuzz/RUNS.md: date, target, executions, seconds,
# corpus files after minimising.
#   scripts/fuzz_long.sh [RUNS] [TARGET...]     (MAX_LEN=N: inputs of at most N bytes,
#                                                 default 256: a few frames and their noise)
set -euo pipefail
RUNS="${1:-100000000}"
shift || true
cd "$(dirname "$0")/../crates/acsm-karel/fuzz"
export RUSTC_BOOTSTRAP=1
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked --version 0.13.2 --quiet
targets=("$@")
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < <(cargo fuzz list)
[ -f RUNS.md ] || printf '| date | target | executions | seconds | corpus files |\n|---|---|---|---|---|\n' > RUNS.md
for t in "${targets[@]}"; do
  log="$(mktemp)"
  start=$(date +%s)
  if ! cargo fuzz run -s none "$t" -- -runs="$RUNS" -max_len="${MAX_LEN:-256}" -print_final_stats=1 > "$log" 2>&1; then
    tail -40 "$log"
    echo "fuzz target $t failed (see the artifact above)"
    exit 1
  fi
  secs=$(( $(date +%s) - start ))
  done_runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo "?")
  cargo fuzz cmin -s none "$t" > "$log" 2>&1 || { tail -20 "$log"; exit 1; }
  files=$(ls "corpus/$t" | wc -l)
  printf '| %s | %s | %s | %s | %s |\n' "$(date -u +%F)" "$t" "$done_runs" "$secs" "$files (max_len ${MAX_LEN:-256})" | tee -a RUNS.md
  rm -f "$log"
done
