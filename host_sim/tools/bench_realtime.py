#!/usr/bin/python3
"""Realtime mode of the multi-process demo: which control period it holds.

    /usr/bin/python3 host_sim/tools/bench_realtime.py [--build build/host] [--periods-ms 40,20,10,5]
                                                    [--vehicles 5,32] [--duration 3] [--uml|--native]

For 5 vehicles (host_sim/scenarios/paper-case4-realtime.toml) and 32 vehicles
(bench-32.toml switched to realtime), and each control period asked for (1 TU = 100
periods, so tu_seconds = period * 100), runs formation-demo in realtime mode and prints:
  * the world's view: per period and vehicle, the command came in its own period (on
    time), later (late: the newest command drove the plant) or never (missed);
  * the vehicles' view: timer expiries missed, periods started more than a quarter
    period after their expiry, the largest lateness;
  * whether the formation converged.
A period is "held" when no command was missed or late and no timer expiry was missed.
A benchmark, not a test: the figures depend on the machine and its load (quote them
with the machine), and go into docs/performance.md.
"""
import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]


def realtime_scenario(n, period_ms, duration, out):
    src = ROOT / "host_sim" / "scenarios" / ("paper-case4-realtime.toml" if n == 5 else f"bench-{n}.toml")
    text = src.read_text()
    text = re.sub(r'^mode = ".*"', 'mode = "realtime"', text, flags=re.M)
    text = re.sub(r"^tu_seconds = .*$", "", text, flags=re.M)
    text = re.sub(r"^duration = .*$", f"duration = {duration}\ntu_seconds = {period_ms * 100 / 1000.0}",
                  text, count=1, flags=re.M)
    p = pathlib.Path(out) / f"rt-{n}-{period_ms}.toml"
    p.write_text(text)
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=str(ROOT / "build" / "host"))
    ap.add_argument("--periods-ms", default="40,20,10,5")
    ap.add_argument("--vehicles", default="5,32")
    ap.add_argument("--duration", type=float, default=3.0, help="TU per run (100 periods each)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--uml", action="store_true")
    g.add_argument("--native", action="store_true")
    a = ap.parse_args()
    demo = pathlib.Path(a.build) / "host_sim" / "apps" / "formation-demo"
    if not demo.exists():
        sys.exit(f"bench_realtime: {demo} not built")
    print(f"{'vehicles':>8} {'period ms':>9} {'periods':>7} {'on time':>8} {'late':>5} {'missed':>6} "
          f"{'timer missed':>12} {'started late':>12} {'max lateness ms':>15} {'converged':>9} {'held':>4}  mode")
    for n in [int(x) for x in a.vehicles.split(",")]:
        for pms in [float(x) for x in a.periods_ms.split(",")]:
            with tempfile.TemporaryDirectory() as out:
                scen = realtime_scenario(n, pms, a.duration, out)
                cmd = [str(demo), str(scen), "--out", out + "/run", "--no-plots"]
                if a.uml:
                    cmd.append("--uml")
                if a.native:
                    cmd.append("--native")
                r = subprocess.run(cmd, capture_output=True, text=True)
                if r.returncode not in (0, 1):
                    print(f"{n:>8} {pms:>9g}  run failed (status {r.returncode}): {r.stdout[-300:]}{r.stderr[-300:]}")
                    continue
                s = json.load(open(out + "/run/summary.json"))
                on = sum(v["frames"]["actuator_rx"] for v in s["vehicles"])
                late = sum(v["frames"]["late"] for v in s["vehicles"])
                missed = sum(v["frames"]["missed"] for v in s["vehicles"])
                tmiss = tlate = 0
                maxlat = 0.0
                for log in pathlib.Path(out, "run", "logs").glob("vehicle-*.log"):
                    m = re.search(r"realtime: (\d+) periods, (\d+) timer expiries missed, (\d+) late .*"
                                  r"lateness max (\d+) us", log.read_text())
                    if m:
                        tmiss += int(m.group(2))
                        tlate += int(m.group(3))
                        maxlat = max(maxlat, int(m.group(4)) / 1000.0)
                periods = int(round(a.duration * 100)) + 1
                held = late == 0 and missed == 0 and tmiss == 0
                mode = "uml" if "User-Mode Linux" in r.stdout else "native"
                print(f"{n:>8} {pms:>9g} {periods:>7} {on:>8} {late:>5} {missed:>6} {tmiss:>12} {tlate:>12} "
                      f"{maxlat:>15.1f} {str(r.returncode == 0):>9} {'yes' if held else 'no':>4}  {mode}")
                sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
