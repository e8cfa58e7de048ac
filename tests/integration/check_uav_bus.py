#!/usr/bin/python3
"""The UAV demo's bus.log against docs/formation.dbc and the run's trace.csv:

  check_uav_bus.py RUN_DIR PERIODS

1. every frame of bus.log has a DBC message of its id and length, and decodes;
2. per aircraft, PERIODS (or more: re-sends) of each AIR_* sensor frame and exactly
   PERIODS AIR_CTRL frames (one per period), and STATE_DEV frames from every aircraft;
3. at every traced instant, the AIR_ALT altitude sent at that time equals trace.csv's h
   within one LSB (2^-10 m) and the AIR_CTRL surfaces and throttle received equal the
   trace's controls within one LSB (the world applies exactly what it decoded).
"""
import collections
import csv
import logging
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "host_sim" / "tools"))
logging.getLogger("canmatrix").setLevel(logging.ERROR)
import decode_log  # noqa: E402


def main():
    run, periods = pathlib.Path(sys.argv[1]), int(sys.argv[2])
    db = decode_log.load_dbc(ROOT / "docs" / "formation.dbc")
    fails = []
    counts = collections.Counter()
    sent = {}  # (t, vehicle) -> {signal: value} for AIR_ALT and AIR_CTRL
    for msg, frame, sigs, problem in decode_log.decode_log(db, run / "bus.log"):
        if problem:
            fails.append(f"{msg.arbitration_id:03X} at {msg.timestamp}: {problem}")
            continue
        counts[frame.name] += 1
        kind, _, vid = frame.name.rpartition("_")
        if kind in ("AIR_ALT", "AIR_CTRL"):
            key = (round(msg.timestamp, 6), int(vid), kind)
            sent.setdefault(key, {k: v.phys_value for k, v in sigs.items()})
    n = 0
    with open(run / "trace.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    vehicles = sorted({int(r["vehicle"]) for r in rows})
    for v in vehicles:
        for k in ("AIR_ATT", "AIR_RATE", "AIR_VEL", "AIR_ALT"):
            if counts[f"{k}_{v:02d}"] < periods:
                fails.append(f"{k}_{v:02d}: {counts[f'{k}_{v:02d}']} frames, want >= {periods}")
        if counts[f"AIR_CTRL_{v:02d}"] != periods:
            fails.append(f"AIR_CTRL_{v:02d}: {counts[f'AIR_CTRL_{v:02d}']} frames, want {periods}")
        if counts[f"STATE_DEV_{v:02d}"] < periods:
            fails.append(f"STATE_DEV_{v:02d}: {counts[f'STATE_DEV_{v:02d}']} frames, want >= {periods}")
    for r in rows:
        t, v = round(float(r["t"]), 6), int(r["vehicle"])
        alt, ctl = sent.get((t, v, "AIR_ALT")), sent.get((t, v, "AIR_CTRL"))
        if alt is None or ctl is None:
            fails.append(f"t={t} V{v}: no AIR_ALT / AIR_CTRL in bus.log")
            continue
        if abs(float(alt["h"]) - float(r["h"])) > 2 ** -10:
            fails.append(f"t={t} V{v}: AIR_ALT h {alt['h']} vs trace {r['h']}")
        for s, c in (("de", "de"), ("da", "da"), ("dr", "dr"), ("throttle", "dt")):
            lsb = 2 ** -12 if s == "throttle" else 2 ** -14
            if abs(float(ctl[s]) - float(r[c])) > lsb:
                fails.append(f"t={t} V{v}: AIR_CTRL {s} {ctl[s]} vs trace {r[c]}")
        n += 1
    for x in fails[:20]:
        print("FAIL:", x)
    print(f"check_uav_bus: {sum(counts.values())} frames decoded, {n} trace rows matched, {len(fails)} problems")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
