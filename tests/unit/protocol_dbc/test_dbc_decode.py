#!/usr/bin/python3
"""Decode a log of firmware-encoded frames with docs/formation.dbc and compare.

    test_dbc_decode.py --gen PATH/gen_protocol_log --dbc docs/formation.dbc --workdir DIR [--seed N]

1. The DBC's message names and ids equal the firmware's id_of() table (gen --ids).
2. gen writes a candump -l log of frames made by the firmware encoders and a CSV of the
   values it encoded; python-can reads the log, canmatrix decodes every frame with the
   DBC, and every signal of every frame must match its expectation: physical values
   within one LSB (modulo the wrap range for wrapped positions), raw codes exactly.
   A signal without an expectation, or an expectation without a signal, fails too.
"""
import argparse
import csv
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "host_sim" / "tools"))
import decode_log  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gen", required=True)
    ap.add_argument("--dbc", default=str(ROOT / "docs" / "formation.dbc"))
    ap.add_argument("--workdir", required=True, type=pathlib.Path)
    ap.add_argument("--seed", default="20261213")
    a = ap.parse_args()
    a.workdir.mkdir(parents=True, exist_ok=True)
    db = decode_log.load_dbc(a.dbc)
    failures = []

    # 1. id table
    ids = subprocess.run([a.gen, "--ids"], check=True, capture_output=True, text=True).stdout.split("\n")
    want = {name: int(i) for name, i in (l.split() for l in ids if l.strip())}
    have = {f.name: f.arbitration_id.id for f in db.frames}
    if want != have:
        missing = sorted(set(want) - set(have))[:5]
        extra = sorted(set(have) - set(want))[:5]
        wrong = sorted(n for n in set(want) & set(have) if want[n] != have[n])[:5]
        failures.append(f"id table differs: missing {missing} extra {extra} wrong id {wrong}")
    for f in db.frames:
        if f.arbitration_id.extended:
            failures.append(f"{f.name}: extended id")

    # 2. decode the log
    log = a.workdir / "protocol.log"
    exp_csv = a.workdir / "protocol_expected.csv"
    out = subprocess.run([a.gen, str(log), str(exp_csv), a.seed], check=True, capture_output=True, text=True)
    print(out.stdout.strip())
    expected = {}
    with open(exp_csv, newline="") as fh:
        for row in csv.DictReader(fh):
            expected.setdefault(int(row["line"]), []).append(row)

    checked = 0
    worst = {}
    for line, (msg, frame, sigs, problem) in enumerate(decode_log.decode_log(db, log)):
        rows = expected.pop(line, [])
        if problem:
            failures.append(f"line {line}: {problem}")
            continue
        if frame.name != (rows[0]["message"] if rows else None):
            failures.append(f"line {line}: decoded as {frame.name}, sent {rows[0]['message'] if rows else '?'}")
            continue
        names = {r["signal"] for r in rows}
        if names != set(sigs):
            failures.append(f"line {line} {frame.name}: signals {sorted(sigs)} vs expected {sorted(names)}")
        for r in rows:
            s = sigs.get(r["signal"])
            if s is None:
                continue
            checked += 1
            if r["mode"] == "raw":
                if int(s.raw_value) != int(r["value"]):
                    failures.append(f"line {line} {frame.name}.{r['signal']}: raw {s.raw_value} != {r['value']}")
                continue
            got, val, tol, mod = float(s.phys_value), float(r["value"]), float(r["tol"]), float(r["modulus"])
            err = got - val
            if mod:
                err = (err + mod / 2) % mod - mod / 2
            key = (frame.name.rsplit("_", 1)[0] if frame.name != "SYNC" else "SYNC", r["signal"])
            worst[key] = max(worst.get(key, 0.0), abs(err) / tol)
            if abs(err) > tol:
                failures.append(f"line {line} {frame.name}.{r['signal']}: {got} vs sent {val} (tol {tol})")
    if expected:
        failures.append(f"{len(expected)} expected frames missing from the decoded log")

    print(f"decoded and checked {checked} signal values")
    for (m, s), e in sorted(worst.items()):
        print(f"  {m:14s} {s:6s} worst error {e:.3f} LSB")
    for f in failures[:40]:
        print("FAIL:", f)
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
