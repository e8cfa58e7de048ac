#!/usr/bin/env python3
"""Compare a realtime trace.csv with the lockstep trace.csv of the same scenario.

    compare_traces.py REALTIME_DIR LOCKSTEP_DIR --leader ID [--pos-bound DU] [--cmd-bound X]

What timing may change, and so what is checked (docs/simulator.md, "Realtime mode"):
  * The leader (on the reference) reads only its own sensor sample of tick k, which the
    world sends before SYNC(k) in both modes. Its rows must be identical to lockstep's,
    unless the world saw one of its periods without its command (late or missed, read
    from summary.json): then only the bounds below apply to it.
  * A follower may use its lead's state of period k instead of k - 1 (realtime has no
    barrier: the lead may have sent it already). That is the only timing-dependent input;
    its positions must stay within --pos-bound and its commands within --cmd-bound of
    lockstep's.
  * Each period the world ended without a vehicle's command of that period (late or
    missed, summary.json) held a command one period old: the bounds grow by
    --pos-per-fault and --cmd-per-fault for every such period of any vehicle (a
    follower feels its leads' too).
Prints the largest differences per vehicle; exit 0 when every check holds, 1 otherwise.
"""
import argparse
import csv
import json
import sys


def load(path):
    rows = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows[(r["t"], r["id"])] = r
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("realtime")
    ap.add_argument("lockstep")
    ap.add_argument("--leader", default="1")
    ap.add_argument("--pos-bound", type=float, default=1e-3)
    ap.add_argument("--cmd-bound", type=float, default=0.05)
    ap.add_argument("--pos-per-fault", type=float, default=2e-4)
    ap.add_argument("--cmd-per-fault", type=float, default=0.02)
    a = ap.parse_args()
    rt = load(a.realtime + "/trace.csv")
    ls = load(a.lockstep + "/trace.csv")
    ok = True
    if rt.keys() != ls.keys():
        print(f"FAIL: the traces have different rows ({len(rt)} realtime, {len(ls)} lockstep)")
        return 1
    summary = json.load(open(a.realtime + "/summary.json"))
    timing_faults = {}
    for v in summary["vehicles"]:
        fr = v["frames"]
        timing_faults[str(v["id"])] = fr["late"] + fr["missed"]
    ids = sorted({k[1] for k in rt}, key=int)
    total_faults = sum(timing_faults.values())
    pos_bound = a.pos_bound + a.pos_per_fault * total_faults
    cmd_bound = a.cmd_bound + a.cmd_per_fault * total_faults
    print(f"bounds: position {pos_bound:.3g} DU, command {cmd_bound:.3g} ({total_faults} late or missed periods in all)")
    for vid in ids:
        dpos = dcmd = 0.0
        differ = 0
        for k, r in rt.items():
            if k[1] != vid:
                continue
            l = ls[k]
            dpos = max(dpos, abs(float(r["x"]) - float(l["x"])), abs(float(r["y"]) - float(l["y"])))
            dcmd = max(dcmd, abs(float(r["vdot_cmd"]) - float(l["vdot_cmd"])),
                       abs(float(r["omega_cmd"]) - float(l["omega_cmd"])))
            differ += r != l
        line = f"V{vid}: rows differing {differ}, max |dpos| {dpos:.3g} DU, max |dcmd| {dcmd:.3g}, " \
               f"late+missed periods {timing_faults.get(vid, 0)}"
        good = dpos <= pos_bound and dcmd <= cmd_bound
        if vid == a.leader and timing_faults.get(vid, 0) == 0:
            good = good and differ == 0
            line += " (leader: must equal lockstep)"
        print(("ok: " if good else "FAIL: ") + line)
        ok = ok and good
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
