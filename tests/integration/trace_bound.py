#!/usr/bin/python3
"""Largest difference between two trace.csv files of the same scenario (rows by t, id).

    trace_bound.py A.csv B.csv [--pos-bound DU]

Prints the largest |dx|, |dy| (positions, DU) and |d vdot_cmd|, |d omega_cmd| over all
rows, and whether the files are byte-identical. Exit 0 when every row of A is in B and
the position differences are within --pos-bound (default 1e-3 DU: 1 % of the paper's
0.1 DU spacing), 1 otherwise.
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--pos-bound", type=float, default=1e-3)
    a = ap.parse_args()
    with open(a.a, newline="") as f:
        ra = {(r["t"], r["id"]): r for r in csv.DictReader(f)}
    with open(a.b, newline="") as f:
        rb = {(r["t"], r["id"]): r for r in csv.DictReader(f)}
    missing = [k for k in ra if k not in rb]
    worst = {c: 0.0 for c in ("x", "y", "vdot_cmd", "omega_cmd")}
    rows = 0
    for k, r in ra.items():
        if k not in rb:
            continue
        if r != rb[k]:
            rows += 1
        for c in worst:
            worst[c] = max(worst[c], abs(float(r[c]) - float(rb[k][c])))
    same = open(a.a, "rb").read() == open(a.b, "rb").read()
    print(f"{'byte-identical' if same else f'{rows} rows differ'}; max |dx| {worst['x']:.3g} |dy| {worst['y']:.3g} DU, "
          f"|d vdot| {worst['vdot_cmd']:.3g}, |d omega| {worst['omega_cmd']:.3g}; {len(missing)} rows missing")
    ok = not missing and worst["x"] <= a.pos_bound and worst["y"] <= a.pos_bound
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
