#!/usr/bin/env bash
# The soak test of issue #11 at length: `acsm follow` against the rig, job after job, with a
# fault injected on the LSS line every 2-4 s (silences, noise bursts, 0xFF streams, late
# bytes, hang-ups; a job after a hang-up reconnects). Prints the tally: faults injected,
# faults that had to stop the controller and did, spurious stops, moves commanded outside
# the workspace, jobs led more than 1 in off the crack, panics. CI runs a 45 s version as
# part of `cargo test` (tests/soak.rs).
#   scripts/soak.sh [SECONDS=600] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
export ACSM_SOAK_S="${1:-600}"
[ -n "${2:-}" ] && export ACSM_SOAK_SEED="$2"
cargo test --release --test soak -- --nocapture 2>&1 | grep -E "^soak|test result|panicked"
