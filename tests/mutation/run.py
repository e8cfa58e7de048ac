#!/usr/bin/env python3
"""Mutation campaign (docs/reliability.md): applies each mutant of mutants.py to the
source tree, one at a time, rebuilds only the tests that should kill it in the host
preset (build/host, incremental), runs them with ctest, and restores the file
whatever happens (try/finally; the original bytes are written back). Reports killed /
survived per mutant, the kill rate, and writes build/host/mutation/results.json.

  tests/mutation/run.py                 # every mutant
  tests/mutation/run.py --only ID ...   # some of them
  tests/mutation/run.py --list

A mutant is killed when a selected test fails (or times out); one that does not
compile counts as killed by the compiler only if --count-build-failures is given
(otherwise it is reported as invalid and left out of the rate). Needs the host
preset configured (cmake --preset host). Refuses to start with uncommitted changes
in the files it mutates, and checks `git status` of them afterwards.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from mutants import MUTANTS  # noqa: E402

BUILD = os.path.join(ROOT, "build", "host")


def sh(cmd, timeout):
    try:
        p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
        return p.returncode, p.stdout.decode(errors="replace")
    except subprocess.TimeoutExpired as e:
        return "timeout", (e.stdout or b"").decode(errors="replace")


def dirty(paths):
    r = subprocess.run(["git", "status", "--porcelain", "--"] + sorted(paths), cwd=ROOT, stdout=subprocess.PIPE)
    return r.stdout.decode().strip()


def build_and_test(tests, jobs, timeout):
    rc, out = sh(["nice", "-n", "5", "cmake", "--build", BUILD, "-j", str(jobs), "--target"] + tests, timeout)
    if rc != 0:
        return "build_failed", out[-3000:]
    regex = "^(" + "|".join(tests) + ")$"
    rc, out = sh(["ctest", "--test-dir", BUILD, "-R", regex, "--timeout", str(timeout), "-j", str(jobs)], timeout * 2)
    if rc == 0:
        return "survived", out[-2000:]
    return "killed", out[-2000:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=int, default=600)
    ap.add_argument("--count-build-failures", action="store_true")
    args = ap.parse_args()
    ids = [m[0] for m in MUTANTS]
    assert len(set(ids)) == len(ids), "duplicate mutant ids"
    chosen = [m for m in MUTANTS if not args.only or m[0] in args.only]
    if args.list:
        for m in MUTANTS:
            print(f"{m[0]:40s} {m[1]}  -> {' '.join(m[4])}")
        return 0
    files = {m[1] for m in chosen}
    if dirty(files):
        print("refusing: uncommitted changes in\n" + dirty(files), file=sys.stderr)
        return 2
    # Every mutant's original text must occur exactly once (a stale mutant is an error).
    for mid, path, old, new, tests in chosen:
        text = open(os.path.join(ROOT, path), encoding="utf-8").read()
        if text.count(old) != 1:
            print(f"{mid}: original text occurs {text.count(old)} times in {path}", file=sys.stderr)
            return 2
    # The unmutated tests must pass first (otherwise every mutant looks killed).
    baseline_tests = sorted({t for m in chosen for t in m[4]})
    verdict, out = build_and_test(baseline_tests, args.jobs, args.timeout)
    if verdict != "survived":
        print("baseline fails: " + verdict + "\n" + out, file=sys.stderr)
        return 2
    results = []
    t_all = time.time()
    for mid, path, old, new, tests in chosen:
        full = os.path.join(ROOT, path)
        with open(full, "rb") as f:
            original = f.read()
        t0 = time.time()
        try:
            with open(full, "wb") as f:
                f.write(original.decode("utf-8").replace(old, new, 1).encode("utf-8"))
            verdict, out = build_and_test(tests, args.jobs, args.timeout)
        finally:
            with open(full, "wb") as f:
                f.write(original)
        dt = time.time() - t0
        results.append({"id": mid, "file": path, "tests": tests, "verdict": verdict, "seconds": round(dt, 1),
                        "tail": out[-600:] if verdict != "killed" else ""})
        print(f"{verdict:13s} {mid:40s} {path} ({dt:.0f} s)", flush=True)
    # Restore the build to the unmutated sources (and prove the restore worked).
    verdict, out = build_and_test(baseline_tests, args.jobs, args.timeout)
    left = dirty(files)
    killed = sum(r["verdict"] == "killed" or (args.count_build_failures and r["verdict"] == "build_failed")
                 for r in results)
    invalid = sum(r["verdict"] == "build_failed" for r in results) if not args.count_build_failures else 0
    counted = len(results) - invalid
    rate = 100.0 * killed / counted if counted else 0.0
    print(f"\nmutants: {len(results)}, killed {killed}, survived {counted - killed}, invalid (did not build) {invalid}")
    print(f"kill rate: {rate:.1f} % ({time.time() - t_all:.0f} s)")
    for r in results:
        if r["verdict"] == "survived":
            print(f"  survivor: {r['id']} ({r['file']}; tests {' '.join(r['tests'])})")
    print(f"tree after the campaign: {'clean' if not left else 'DIRTY: ' + left}; baseline after restore: {verdict}")
    os.makedirs(os.path.join(BUILD, "mutation"), exist_ok=True)
    with open(os.path.join(BUILD, "mutation", "results.json"), "w") as f:
        json.dump({"results": results, "killed": killed, "counted": counted, "rate": rate}, f, indent=1)
    return 0 if not left and verdict == "survived" else 1


if __name__ == "__main__":
    sys.exit(main())
