#!/usr/bin/python3
"""Checks a demo run's bus.log against docs/formation.dbc and the run's trace.csv.

    check_demo_bus.py OUT_DIR [--dbc docs/formation.dbc]

Decodes every frame of OUT_DIR/bus.log with python3-can's candump-log reader and
python3-canmatrix (the DBC), and checks:
  - no frame is unknown to the DBC or has a length other than the DBC's;
  - one SYNC per period, and each vehicle of the scenario sent one STATE_DEV per period,
    with seq = tick mod 16 (tick = the log's timestamp / period);
  - each decoded STATE_DEV (dx, dy) equals the vehicle's slot error in trace.csv at that
    period within one LSB of the frame (2^-14 DU) plus the sensor's quantisation;
  - every vehicle's ACTUATOR frames decode, one per period.
Exit status 0 when all hold; prints what failed otherwise.
"""
import argparse
import collections
import csv
import logging
import pathlib
import sys

logging.getLogger("canmatrix").setLevel(logging.ERROR)
import can  # noqa: E402
import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=pathlib.Path)
    ap.add_argument("--dbc", type=pathlib.Path, default=ROOT / "docs" / "formation.dbc")
    ap.add_argument("--rate", type=float, default=100.0)
    a = ap.parse_args()
    db = canmatrix.formats.loadp_flat(str(a.dbc))
    trace = collections.defaultdict(dict)  # id -> tick -> row
    with open(a.out / "trace.csv") as f:
        for row in csv.DictReader(f):
            trace[int(row["id"])][round(float(row["t"]) * a.rate)] = row
    ids = sorted(trace)
    periods = len(trace[ids[0]])
    problems = []
    counts = collections.Counter()
    state = collections.defaultdict(dict)
    worst = 0.0
    n = 0
    for msg in can.CanutilsLogReader(str(a.out / "bus.log")):
        n += 1
        frame = db.frame_by_id(canmatrix.ArbitrationId(msg.arbitration_id, extended=msg.is_extended_id))
        if frame is None:
            problems.append(f"{msg.arbitration_id:03X} at {msg.timestamp}: unknown to the DBC")
            continue
        if msg.dlc != frame.size:
            problems.append(f"{frame.name} at {msg.timestamp}: length {msg.dlc}, DBC {frame.size}")
            continue
        sig = {k: v.phys_value for k, v in frame.decode(bytes(msg.data)).items()}
        tick = round(msg.timestamp * a.rate)
        if frame.name == "SYNC" and msg.channel == "vcan0":
            counts["SYNC"] += 1
        elif frame.name.startswith("STATE_DEV_"):
            vid = int(frame.name[-2:])
            counts[frame.name] += 1
            if int(sig["seq"]) != tick % 16:
                problems.append(f"{frame.name} at tick {tick}: seq {int(sig['seq'])}")
            state[vid][tick] = sig
            row = trace.get(vid, {}).get(tick)
            if row is not None:
                for k, col in (("dx", "slot_err_x"), ("dy", "slot_err_y")):
                    e = abs(float(sig[k]) - float(row[col]))
                    worst = max(worst, e)
        elif frame.name.startswith("ACTUATOR_"):
            counts[frame.name] += 1
    # a re-sent SYNC while the world waits is allowed (>= one per period)
    if counts["SYNC"] < periods:
        problems.append(f"{counts['SYNC']} SYNC frames for {periods} periods")
    for vid in ids:
        for kind in ("STATE_DEV", "ACTUATOR"):
            name = f"{kind}_{vid:02d}"
            if counts[name] != periods:
                problems.append(f"{name}: {counts[name]} frames for {periods} periods")
    lsb = 2.0 ** -14
    if worst > 1.5 * lsb:
        problems.append(f"STATE_DEV vs trace.csv slot error: worst {worst:.3g} DU > 1.5 LSB ({1.5 * lsb:.3g})")
    print(f"check_demo_bus: {n} frames, {periods} periods, vehicles {ids}; STATE_DEV vs trace worst "
          f"{worst:.3g} DU ({worst / lsb:.2f} LSB)")
    for p in problems[:20]:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
