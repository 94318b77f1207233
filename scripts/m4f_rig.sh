#!/usr/bin/env bash
# The controller on its target, end to end (issue #15, item 5): the firmware's `controller`
# (firmware/src/bin/controller.rs, `acsm follow`'s loop on bare metal) runs on QEMU's
# mps2-an386 Cortex-M4F with its UARTs on pseudo-terminals: UART0 to `acsm icu` (the path
# download and the status stream), UART1 and UART2 to `acsm rig` (the LSS and the robot's
# motion link over real ttys, in real time). It follows the crack to its end; the rig's
# summary says how well. Exit 0 when the rig saw the crack followed to its end, the ICU got
# end_crack and the firmware ended without a fault.
#
#   scripts/m4f_rig.sh [SCENARIO] [MODE]     # default: turn25, Mode 2 (the supervisor's default)
#   M4F_PANIC_AFTER=N scripts/m4f_rig.sh     # a panic after N moves: passes if the robot was
#                                            # held there, the ICU got 1005 and the firmware
#                                            # exited non-zero
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-turn25}"
mode="${2:-2}"
command -v qemu-system-arm >/dev/null || { echo "qemu-system-arm is not installed"; exit 2; }
cargo build --release --quiet --bin acsm
(cd firmware && ACSM_MODE="$mode" ACSM_PANIC_AFTER_MOVES="${M4F_PANIC_AFTER:-}" \
  cargo build --release --quiet --bin controller)
acsm=target/release/acsm
fw=firmware/target/thumbv7em-none-eabihf/release/controller
out="$(mktemp -d)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# QEMU runs free (no -icount): SysTick follows the host's clock, so the links' timing is
# the rig's real time. Its three serial ports are ptys; it prints their names.
qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic -monitor none \
  -serial pty -serial pty -serial pty \
  -semihosting-config enable=on,target=native -kernel "$fw" > "$out/qemu.log" 2>&1 &
qemu=$!
pids+=("$qemu")
for _ in $(seq 50); do
  [[ $(grep -c "char device redirected" "$out/qemu.log" || true) -ge 3 ]] && break
  sleep 0.1
done
pty() { grep "label serial$1" "$out/qemu.log" | grep -o "/dev/pts/[0-9]*"; }
icu_port="$(pty 0)"; lss_port="$(pty 1)"; motion_port="$(pty 2)"
echo "m4f rig: QEMU's UARTs: ICU $icu_port, LSS $lss_port, motion $motion_port"

"$acsm" rig --lss-port "$lss_port" --motion-port "$motion_port" --scenario "$scenario" \
  --max-s 50 --summary-json "$out/rig.json" > "$out/rig.log" 2>&1 &
rig=$!
pids+=("$rig")
sleep 0.5
"$acsm" icu --port "$icu_port" --scenario "$scenario" --timeout-s 50 --log "$out/icu.jsonl" \
  > "$out/icu.log" 2>&1 &
icu=$!
pids+=("$icu")

icu_status=0
wait "$icu" || icu_status=$?
# The firmware exits by semihosting when it ends the job (its exit status is QEMU's); the
# rig when its line closes or its time is up.
fw_status=124
for _ in $(seq 100); do
  if ! kill -0 "$qemu" 2>/dev/null; then
    fw_status=0; wait "$qemu" || fw_status=$?
    break
  fi
  sleep 0.1
done
kill "$qemu" 2>/dev/null || true
# The rig ends by itself once QEMU's side of its lines has closed, and writes its summary
# then: give it the time (killed at once, it had not always written it — a panic ends the
# firmware within a second of the last move, CI on a 2-core machine, session 16).
rig_waited=0
while kill -0 "$rig" 2>/dev/null && (( rig_waited < 100 )); do
  sleep 0.1
  rig_waited=$((rig_waited + 1))
done
kill -0 "$rig" 2>/dev/null && echo "m4f rig: the rig had not ended 10 s after QEMU: stopped"
kill "$rig" 2>/dev/null || true
wait "$rig" 2>/dev/null || true
[[ -s "$out/rig.json" ]] || { echo "m4f rig: the rig wrote no summary"; cat "$out/rig.log"; exit 1; }
grep -v "char device redirected" "$out/qemu.log" || true
echo "m4f rig: icu: $(tail -1 "$out/icu.log")"
python3 - "$out/rig.json" "$icu_status" "$fw_status" "$out/icu.jsonl" "${M4F_PANIC_AFTER:-}" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
icu, fw = int(sys.argv[2]), int(sys.argv[3])
if sys.argv[5]:
    # The injected panic: held where it happened, the ICU told, a non-zero exit.
    n = int(sys.argv[5])
    codes = [json.loads(l)["code"] for l in open(sys.argv[4])]
    ok = s["moves"] == n and s["holds"] >= 1 and 1005 in codes and fw != 0
    print(f"m4f rig: a panic after {n} moves: the rig saw {s['moves']} moves and {s['holds']} "
          f"holds, the ICU's last codes {codes[-3:]}, firmware exit {fw}:",
          "held and told" if ok else "FAILED")
    sys.exit(0 if ok else 1)
print(
    "m4f rig: the rig saw: completed %s, RMS %.2f mm, max %.2f mm, %d moves, %d refused, %.1f s"
    % (s["completed"], s["rms_offset_mm"], s["max_offset_mm"], s["moves"], s["refused"], s["duration_s"])
)
ok = s["completed"] is True and s["refused"] == 0 and icu == 0 and fw == 0
print("m4f rig:", "the crack followed to its end by the firmware" if ok
      else f"FAILED (icu exit {icu}, firmware exit {fw})")
sys.exit(0 if ok else 1)
PY
