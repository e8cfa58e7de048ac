#!/usr/bin/env python3
"""Flash, RAM and worst-case stack of the STM32F405 board image (docs/board.md).

    board_budget.py --elf IMG.elf --ci IMG.ltrans0.ltrans.ci --indirect indirect_calls.txt
                    [--tools-prefix arm-none-eabi-] [--flash-budget B] [--ram-budget B]
                    [--out report.txt] [--no-check]

Flash = every allocated section in the flash region plus the load image of .data; RAM =
.stack (the fixed reserve) + .data + .bss. Stack: GCC's call graph of the image's one
LTO unit (-fcallgraph-info=su: every function's static frame and its calls, after
inlining) gives, for each root, the deepest path. Functions GCC did not compile (the
startup assembly, newlib's memcpy/memset, libgcc) are read from the disassembly: frame =
push/vpush/sub sp in the body, callees = bl/b.w targets. Indirect calls cannot be
followed by either; each call site's source file must have a rule in the --indirect
file listing the functions it may reach (regexes over demangled names), otherwise the
analysis fails. Roots: Reset_Handler (the thread: startup, constructors, main) and every
distinct handler in the vector table, each on top of the other (any nesting, however
unlikely, is counted) with its exception frame: 26 words + 4 bytes alignment = 108 bytes
(the extended frame with FPU state, which the hard-float thread always may have).
Without --no-check the exit status is 1 when a budget or the stack reserve is exceeded,
a frame is dynamic, the graph has a cycle or an indirect call is unresolved.
"""
import argparse
import re
import subprocess
import sys
from collections import defaultdict

EXC_FRAME = 26 * 4 + 4


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elf", required=True)
    ap.add_argument("--ci", required=True)
    ap.add_argument("--indirect", required=True)
    ap.add_argument("--tools-prefix", default="arm-none-eabi-")
    ap.add_argument("--flash-budget", type=int, default=16384)
    ap.add_argument("--ram-budget", type=int, default=4096)
    ap.add_argument("--out")
    ap.add_argument("--no-check", action="store_true")
    a = ap.parse_args()
    tp = a.tools_prefix
    errors = []
    lines = []

    def say(s=""):
        lines.append(s)

    # ---------------------------------------------------------------- sections
    secs = []
    for ln in run([tp + "size", "-A", a.elf]).splitlines():
        m = re.match(r"^(\.\S+)\s+(\d+)\s+(\d+)$", ln)
        if m:
            secs.append((m.group(1), int(m.group(2)), int(m.group(3))))
    flash_secs = [(n, s) for n, s, ad in secs if 0x08000000 <= ad < 0x08100000 and s > 0]
    ram_secs = [(n, s) for n, s, ad in secs if 0x20000000 <= ad < 0x20020000 and s > 0]
    data = sum(s for n, s in ram_secs if n == ".data")
    flash = sum(s for n, s in flash_secs) + data
    ram = sum(s for n, s in ram_secs)
    syms = {}
    for ln in run([tp + "nm", a.elf]).splitlines():
        p = ln.split()
        if len(p) == 3:
            syms[p[2]] = int(p[0], 16)
    stack_size = syms["__stack_top"] - syms["__stack_bottom"]

    say(f"image: {a.elf}")
    say("flash: " + " + ".join(f"{n} {s}" for n, s in flash_secs) + f" + .data load {data} = {flash} B"
        f" (budget {a.flash_budget} B, {100.0 * flash / a.flash_budget:.1f} %)")
    say("RAM:   " + " + ".join(f"{n} {s}" for n, s in ram_secs) + f" = {ram} B"
        f" (budget {a.ram_budget} B, {100.0 * ram / a.ram_budget:.1f} %); stack reserve {stack_size} B")
    if flash > a.flash_budget:
        errors.append(f"flash {flash} B exceeds the budget of {a.flash_budget} B")
    if ram > a.ram_budget:
        errors.append(f"RAM {ram} B exceeds the budget of {a.ram_budget} B")
    for bad in ("_sbrk", "end", "__heap_start", "__end__", "malloc", "_malloc_r"):
        if bad in syms:
            errors.append(f"heap symbol {bad} in the image")

    # ---------------------------------------------------------------- GCC's call graph
    text = open(a.ci).read()
    frame = {}     # name -> bytes
    label = {}     # name -> first label line (GCC's short name)
    calls = defaultdict(list)   # name -> [(callee, site)]
    key = lambda t: t.split(":")[-1]
    for m in re.finditer(r'node: \{ title: "([^"]*)" label: "([^"]*)"', text):
        t, lab = key(m.group(1)), m.group(2)
        label[t] = lab.split("\\n")[0]
        fm = re.search(r"(\d+) bytes \(([^)]*)\)", lab)
        if fm:
            frame[t] = int(fm.group(1))
            if fm.group(2) != "static":
                errors.append(f"{t}: frame is {fm.group(2)} ({fm.group(1)} B), not static")
    for m in re.finditer(r'edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"(?: label: "([^"]*)")?', text):
        calls[key(m.group(1))].append((key(m.group(2)), m.group(3) or ""))

    # ---------------------------------------------------------------- disassembly (non-GCC code)
    dis = run([tp + "objdump", "-d", "--no-show-raw-insn", a.elf])
    asm_frame, asm_calls = {}, defaultdict(list)
    cur = None
    for ln in dis.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", ln)
        if m:
            cur = m.group(1)
            asm_frame[cur] = 0
            continue
        if cur is None or "\t" not in ln:
            continue
        ins = ln.split("\t", 1)[1].strip()
        m = re.match(r"^(push|stmdb)(?:\.w)?\s+(?:sp!,\s*)?\{([^}]*)\}", ins)
        if m:
            asm_frame[cur] += 4 * count_regs(m.group(2))
            continue
        m = re.match(r"^vpush\s+\{([^}]*)\}", ins)
        if m:
            asm_frame[cur] += 8 * count_regs(m.group(1))
            continue
        m = re.match(r"^sub(?:\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)", ins)
        if m:
            asm_frame[cur] += int(m.group(1))
            continue
        m = re.match(r"^(bl|b\.w|b)\s+[0-9a-f]+\s+<([^>+]+)>", ins)
        if m and m.group(2) != cur:
            asm_calls[cur].append((m.group(2), "disassembly"))
        if re.match(r"^blx\s+r", ins):
            asm_calls[cur].append(("__indirect_call", f"{cur} (disassembly)"))

    # ---------------------------------------------------------------- indirect-call rules
    rules = []
    for ln in open(a.indirect):
        ln = ln.split("#", 1)[0].strip()
        if not ln:
            continue
        site, pats = ln.split(":", 1)
        rules.append((site.strip(), [re.compile(p) for p in pats.split()]))
    names = sorted(set(frame) | set(asm_frame))
    demangled = dict(zip(names, demangle(tp, names)))
    resolved_sites = {}

    def indirect_targets(site):
        for s, pats in rules:
            if s in site:
                tg = [n for n in names if n in syms and any(p.search(demangled[n]) for p in pats)]
                resolved_sites[site] = (s, tg)
                return tg
        errors.append(f"unresolved indirect call at {site} (no rule in {a.indirect})")
        return []

    memo, stack = {}, []

    def worst(f):
        if f in memo:
            return memo[f]
        if f in stack:
            errors.append("recursion: " + " -> ".join(stack[stack.index(f):] + [f]))
            return 0, [f]
        stack.append(f)
        if f in frame:
            own, out = frame[f], calls.get(f, [])
        elif f in asm_frame:
            own, out = asm_frame[f], asm_calls.get(f, [])
        else:
            errors.append(f"no frame information for {f}")
            own, out = 0, []
        best, path = 0, []
        for callee, site in out:
            targets = indirect_targets(site) if callee == "__indirect_call" else [callee]
            for t in targets:
                w, p = worst(t)
                if w > best:
                    best, path = w, p
        stack.pop()
        memo[f] = (own + best, [f] + path)
        return memo[f]

    def show(path):
        return " -> ".join(f"{demangled.get(p, p)} [{frame.get(p, asm_frame.get(p, 0))}]" for p in path)

    # Vector table: distinct handlers other than the reset entry.
    vt = syms.get("board_vectors")
    handlers = []
    if vt is None:
        errors.append("no board_vectors in the image")
    else:
        words = read_words(tp, a.elf, vt, 98)
        by_addr = {}
        for n, ad in sorted(syms.items()):  # aliases: prefer Default_Handler's own name
            if (ad & ~1) not in by_addr or n == "Default_Handler":
                by_addr[ad & ~1] = n
        for w in words[2:]:
            if w and (w & ~1) in by_addr and by_addr[w & ~1] not in handlers:
                handlers.append(by_addr[w & ~1])
    thread, tpath = worst("Reset_Handler")
    total = thread
    say("")
    say(f"worst-case stack, thread (Reset_Handler: startup, constructors, main): {thread} B")
    say("  " + show(tpath))
    for h in handlers:
        w, p = worst(h)
        total += w + EXC_FRAME
        say(f"handler {demangled.get(h, h)}: {w} B + {EXC_FRAME} B exception frame")
        say("  " + show(p))
    say(f"worst case, thread + every handler nested: {total} B of the {stack_size} B reserve"
        f" ({100.0 * total / stack_size:.1f} %)")
    if total > stack_size:
        errors.append(f"worst-case stack {total} B exceeds the reserve of {stack_size} B")
    say("")
    say("indirect calls, resolved by hand (rules in " + a.indirect + "):")
    by_rule = defaultdict(list)
    for site, (rule, tg) in sorted(resolved_sites.items()):
        by_rule[rule].append(site.rsplit("/", 1)[-1])
    for rule, tg in ((r, resolved_sites[[s for s in resolved_sites if resolved_sites[s][0] == r][0]][1])
                     for r in by_rule):
        say(f"  {len(by_rule[rule])} site(s) in {rule} ({', '.join(by_rule[rule])}) -> any of:")
        for t in tg:
            w, _ = worst(t)
            say(f"      {demangled.get(t, t)} ({w} B deep)")
    say("")
    say("largest frames: " + ", ".join(f"{demangled.get(n, n)} {frame[n]}"
                                       for n in sorted(frame, key=lambda n: -frame[n])[:6]))
    say("")
    say("verdict: " + ("OK" if not errors else "FAIL\n  " + "\n  ".join(errors)))
    out = "\n".join(lines) + "\n"
    sys.stdout.write(out)
    if a.out:
        with open(a.out, "w") as f:
            f.write(out)
    return 0 if (a.no_check or not errors) else 1


def count_regs(s):
    n = 0
    for part in s.split(","):
        part = part.strip()
        m = re.match(r"^([rds])(\d+)-[rds](\d+)$", part)
        if m:
            n += int(m.group(3)) - int(m.group(2)) + 1
        elif part:
            n += 1
    return n


def demangle(tp, names):
    out = subprocess.run([tp + "c++filt"], input="\n".join(names), check=True, capture_output=True,
                         text=True).stdout.splitlines()
    return out if len(out) == len(names) else names


def read_words(tp, elf, addr, n):
    hexdump = run([tp + "objdump", "-s", "--start-address", hex(addr), "--stop-address",
                   hex(addr + 4 * n), elf])
    data = b""
    for ln in hexdump.splitlines():
        m = re.match(r"^ ([0-9a-f]+) ((?:[0-9a-f]{2,8} ?){1,4})", ln)
        if m:
            data += bytes.fromhex(m.group(2).replace(" ", ""))
    return [int.from_bytes(data[i:i + 4], "little") for i in range(0, len(data) - 3, 4)]


if __name__ == "__main__":
    sys.exit(main())
