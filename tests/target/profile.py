#!/usr/bin/env python3
"""Instructions per function of a target image, from QEMU's own execution log.

Runs the image once under qemu-system-arm with `-d in_asm,exec,nochain` (every
translation block's guest instructions as it is translated; every execution of a
block, unchained, so each one is logged), then charges each executed block's
instructions to the function its instructions belong to (`arm-none-eabi-nm`).
Exact for straight-line blocks; a block that ends in the middle of a function (a
conditional branch) is still attributed instruction by instruction. Not a test: a
tool for docs/performance.md ("where the instructions go").

    tests/target/profile.py build/cortex-m4f/tests/target/step_bench.elf [--top 40]
    tests/target/profile.py build/cortex-m0plus/tests/target/step_bench.elf --machine microbit --cpu cortex-m0
"""
import argparse
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile


def symbols(elf):
    out = subprocess.run(["arm-none-eabi-nm", "-C", "-S", "--defined-only", elf], check=True,
                         capture_output=True, text=True).stdout
    syms = []
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) < 4 or parts[2].lower() not in ("t", "w"):
            continue
        addr, size, name = int(parts[0], 16) & ~1, int(parts[1], 16), parts[3]
        syms.append((addr, size, name))
    syms.sort()
    return syms


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("elf")
    ap.add_argument("--machine", default="mps2-an386")
    ap.add_argument("--cpu", default="cortex-m4")
    ap.add_argument("--top", type=int, default=40)
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--annotate", metavar="TEXT",
                    help="also print the disassembly of the functions whose name contains TEXT, each instruction "
                         "with its execution count")
    args = ap.parse_args()

    syms = symbols(args.elf)
    starts = [s[0] for s in syms]

    def owner(pc):
        i = bisect.bisect_right(starts, pc) - 1
        if i >= 0 and pc < syms[i][0] + max(syms[i][1], 2):
            return syms[i][2]
        return "?"

    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "qemu.log")
        cmd = [args.qemu, "-machine", args.machine, "-cpu", args.cpu, "-nographic", "-monitor", "none",
               "-serial", "none", "-semihosting-config", "enable=on,target=native", "-icount", "shift=7",
               "-kernel", args.elf, "-d", "in_asm,exec,nochain", "-D", log]
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600)
        blocks = {}        # tb start pc -> list of instruction pcs
        executed = collections.Counter()
        cur = None
        insn = re.compile(r"^0x([0-9a-f]+):\s")
        trace = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/")
        with open(log, errors="replace") as f:
            for line in f:
                m = trace.match(line)
                if m:
                    executed[int(m.group(1), 16)] += 1
                    cur = None
                    continue
                if line.startswith("IN:"):
                    cur = []
                    continue
                m = insn.match(line)
                if m is not None and cur is not None:
                    pc = int(m.group(1), 16)
                    if not cur:
                        blocks[pc] = cur
                    cur.append(pc)
                elif line.strip() == "":
                    cur = None
    per = collections.Counter()
    per_pc = collections.Counter()
    total = 0
    for pc, n in executed.items():
        for ipc in blocks.get(pc, [pc]):
            per[owner(ipc)] += n
            per_pc[ipc] += n
            total += n
    print(f"{total} instructions executed in all")
    for name, n in per.most_common(args.top):
        print(f"{n:12d} {100.0 * n / max(total, 1):6.2f}%  {name}")
    if args.annotate:
        dis = subprocess.run(["arm-none-eabi-objdump", "-d", "-C", "--no-show-raw-insn", args.elf], check=True,
                             capture_output=True, text=True).stdout
        show = False
        for line in dis.splitlines():
            m = re.match(r"^([0-9a-f]+) <(.*)>:$", line)
            if m:
                show = args.annotate in m.group(2)
                if show:
                    print(f"\n{m.group(2)}  ({per[owner(int(m.group(1), 16))]} in all)")
                continue
            if show:
                m = re.match(r"^\s+([0-9a-f]+):\s+(.*)$", line)
                if m:
                    print(f"{per_pc[int(m.group(1), 16)]:10d}  {m.group(1)}: {m.group(2)}")


if __name__ == "__main__":
    sys.exit(main())
