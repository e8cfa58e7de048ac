#!/usr/bin/python3
"""Lockstep speed of the multi-process demo: simulated time per wall-clock second.

    /usr/bin/python3 host_sim/tools/bench_lockstep.py [--build build/host] [--repeat 3] [--uml|--native]

Runs formation-demo (no plots) on host_sim/scenarios/bench-5.toml and bench-32.toml
(5 and 32 vehicles at 100 Hz, 5 TU, 1 TU = 1 s) and prints, per scenario, the world
process's own wall time for the run (from its result line: the period loop, without
process start-up and the User-Mode Linux boot) and the whole command's, as simulated
seconds per wall second ("x real time"). A benchmark, not a test: figures go into
docs/performance.md; wall time on a shared machine varies, so compare ratios of one run.
"""
import argparse
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=str(ROOT / "build" / "host"))
    ap.add_argument("--repeat", type=int, default=3)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--uml", action="store_true", help="always inside User-Mode Linux")
    g.add_argument("--native", action="store_true", help="never inside User-Mode Linux")
    a = ap.parse_args()
    demo = pathlib.Path(a.build) / "host_sim" / "apps" / "formation-demo"
    if not demo.exists():
        sys.exit(f"bench_lockstep: {demo} not built")
    print(f"{'scenario':10} {'vehicles':>8} {'sim s':>6} {'world wall s':>13} {'x real time':>12} "
          f"{'command wall s':>15} {'x (incl. start)':>16}  mode")
    for n in (5, 32):
        scen = ROOT / "host_sim" / "scenarios" / f"bench-{n}.toml"
        worlds, totals, mode = [], [], "?"
        for _ in range(a.repeat):
            with tempfile.TemporaryDirectory() as out:
                cmd = [str(demo), str(scen), "--out", out, "--no-plots"]
                if a.uml:
                    cmd.append("--uml")
                if a.native:
                    cmd.append("--native")
                t0 = time.monotonic()
                r = subprocess.run(cmd, capture_output=True, text=True)
                totals.append(time.monotonic() - t0)
                m = re.search(r"result: .* wall ([0-9.]+) s", r.stdout)
                if r.returncode not in (0, 1) or not m:
                    sys.exit(f"bench_lockstep: bench-{n} failed (status {r.returncode}):\n{r.stdout}{r.stderr}")
                worlds.append(float(m.group(1)))
                mode = "uml" if "User-Mode Linux" in r.stdout else "native"
        sim = 5.0
        w, t = statistics.median(worlds), statistics.median(totals)
        print(f"bench-{n:<4} {n:>8} {sim:>6.1f} {w:>13.2f} {sim / w:>12.2f} {t:>15.2f} {sim / t:>16.2f}  {mode}"
              f"  (median of {a.repeat}; world {min(worlds):.2f}..{max(worlds):.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
