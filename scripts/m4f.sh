#!/usr/bin/env bash
# The control core on its target (issue #15): builds the firmware for thumbv7em-none-eabihf
# and runs it on QEMU's mps2-an386 (Cortex-M4F), which replays fixtures/m4f/ through the
# whole control cycle, compares every output with the host's and prints the instruction
# counts. Exit status: the firmware's (0 when every output matches).
#
#   scripts/m4f.sh                 # needs qemu-system-arm (Debian: apt-get install qemu-system-arm)
#   scripts/m4f.sh --regenerate    # first rewrites the fixtures from the host
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" == "--regenerate" ]]; then
  cargo run --release --quiet -p acsm-sim --example m4f_fixtures -- fixtures/m4f
fi
command -v qemu-system-arm >/dev/null || { echo "qemu-system-arm is not installed"; exit 2; }
cd firmware
cargo build --release --quiet
# The board never returns if the firmware hangs: a bound on the whole run.
timeout 300 cargo run --release --quiet
