#!/usr/bin/env python3
"""Where the firmware's instructions go (issue #15): parses a QEMU trace of the firmware
built with `--features profile` (the first 12 cycles of each fixture, the control cycle
alone: the firmware's reference runs of the detector and of the gradient method are left
out) and sums executed instructions by function.

    cd firmware && cargo build --release --features profile
    qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic -monitor none -serial none \
        -semihosting-config enable=on,target=native -icount shift=0 \
        -d in_asm,exec,nochain -D /tmp/qtrace.log -kernel target/thumbv7em-none-eabihf/release/acsm-firmware
    python3 scripts/m4f_profile.py /tmp/qtrace.log [TOP]

`in_asm` lists each translated block's instructions once; `exec` logs each run of a block
with its address and symbol. The spin loop that calibrates the clock is left out.
"""
import collections
import re
import sys

path = sys.argv[1]
top = int(sys.argv[2]) if len(sys.argv) > 2 else 30
size = {}            # block start -> instructions
counts = collections.Counter()
current = None
trace = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (.*)$")
insn = re.compile(r"^0x([0-9a-f]+):")
with open(path, errors="replace") as f:
    for line in f:
        if line.startswith("IN:"):
            current = None
            continue
        m = insn.match(line)
        if m:
            a = int(m.group(1), 16)
            if current is None:
                current = a
                size[a] = 0
            size[current] += 1
            continue
        m = trace.match(line)
        if m:
            current = None
            pc, sym = int(m.group(1), 16), m.group(2).strip()
            counts[sym] += size.get(pc, 0)
counts.pop("acsm_firmware::spin", None)
for k in [k for k in counts if "spin" in k]:
    counts.pop(k)
total = sum(counts.values())
print(f"{total} instructions traced")
for sym, n in counts.most_common(top):
    print(f"{n:>10} {100 * n / total:5.1f} %  {sym}")
