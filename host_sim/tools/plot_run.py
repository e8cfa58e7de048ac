#!/usr/bin/python3
"""Plots one run directory: trace.csv -> trajectories.png and spacing.png.

trajectories.png (like the paper's Figs. 3, 4, 6, 7): the (x, y) path of every vehicle,
a circle at its start and a square at its end, the reference path dashed, the desired
slots at the end time as crosses.
spacing.png (like Fig. 5): the distance of every trailing vehicle from its lead over time,
the desired separation as a dashed line and the +-tolerance convergence band shaded;
the convergence time from summary.json (if present) as a vertical line. After a vehicle
is lost the survivors are plotted as the formation re-formed (summary.json's judged_lead
and judged_separation, trace.csv's lead_dist against the new lead): a lost vehicle's
own curve ends where it died, its followers' continue against their new lead.

Usage: /usr/bin/python3 host_sim/tools/plot_run.py RUN_DIR [--title TEXT]
Needs Debian's python3-matplotlib (the Agg backend; no display).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_trace(path):
    cols = {}
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_run.py: {path} has no rows")
    by_id = {}
    for r in rows:
        by_id.setdefault(int(r["id"]), []).append(r)
    for vid, rs in by_id.items():
        cols[vid] = {k: [float(r[k]) for r in rs] for k in rs[0].keys() if k != "id"}
    return cols


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    trace = os.path.join(a.run_dir, "trace.csv")
    if not os.path.exists(trace):
        print(f"plot_run.py: no {trace}", file=sys.stderr)
        return 2
    data = read_trace(trace)
    summary = {}
    sp = os.path.join(a.run_dir, "summary.json")
    if os.path.exists(sp):
        with open(sp) as f:
            summary = json.load(f)
    title = a.title or summary.get("scenario", os.path.basename(os.path.normpath(a.run_dir)))
    leads = {v["id"]: v["lead"] for v in summary.get("vehicles", [])}
    desired = {v["id"]: v["desired_separation"] for v in summary.get("vehicles", [])}
    judged = {v["id"]: (v.get("judged_lead", v["lead"]), v.get("judged_separation", v["desired_separation"]))
              for v in summary.get("vehicles", [])}
    tol = summary.get("tolerance", 0.10)
    ids = sorted(data)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    color = {vid: colors[i % len(colors)] for i, vid in enumerate(ids)}

    # ---- trajectories.png: the whole run on top, the convergence phase zoomed below
    ct = summary.get("convergence_time")
    tmax = max(max(data[vid]["t"]) for vid in ids)
    zoom = min(tmax, max(1.0, 1.25 * ct) if ct is not None else min(tmax, 2.0))
    fig, axes = plt.subplots(2, 1, figsize=(10, 8), dpi=120)
    for ax, until in ((axes[0], tmax), (axes[1], zoom)):
        first = data[ids[0]]
        n0 = sum(1 for t in first["t"] if t <= until + 1e-9)
        ax.plot(first["ref_x"][:n0], first["ref_y"][:n0], "k--", lw=1, label="reference")
        lost = False
        for vid in ids:
            d = data[vid]
            n = sum(1 for t in d["t"] if t <= until + 1e-9)
            ax.plot(d["x"][:n], d["y"][:n], color=color[vid], lw=1.4, label=f"V{vid}")
            ax.plot(d["x"][0], d["y"][0], "o", color=color[vid], mfc="none", ms=7)
            ax.plot(d["x"][n - 1], d["y"][n - 1], "s", color=color[vid], ms=6)
            dead = [i for i, al in enumerate(d["alive"][:n]) if al < 0.5]
            if dead:
                lost = True
                ax.plot(d["x"][dead[0]], d["y"][dead[0]], "x", color="red", ms=10, mew=2)
            # Desired slot at the window's end: reference + slot = position - slot error.
            ax.plot(d["x"][n - 1] - d["slot_err_x"][n - 1], d["y"][n - 1] - d["slot_err_y"][n - 1], "+",
                    color=color[vid], ms=12, mew=1)
        ax.plot([], [], "o", color="gray", mfc="none", label="start")
        ax.plot([], [], "s", color="gray", label="end of window")
        ax.plot([], [], "+", color="gray", ms=10, label="desired slot")
        if lost:
            ax.plot([], [], "x", color="red", ms=10, mew=2, label="vehicle lost")
        ax.set_xlabel("x (DU)")
        ax.set_ylabel("y (DU)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
        ax.set_title(f"t = 0 .. {until:.2f} TU", fontsize=9)
    sub = []
    if summary:
        sub.append(f"convergence {ct:.2f} TU" if ct is not None else "not converged")
        if summary.get("min_separation") is not None:
            sub.append(f"min separation {summary['min_separation']:.4f} DU")
    fig.suptitle(title + ("\n" + ", ".join(sub) if sub else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(a.run_dir, "trajectories.png"))
    plt.close(fig)

    # ---- spacing.png
    fig, ax = plt.subplots(figsize=(10, 4.8), dpi=120)
    followers = [vid for vid in ids if leads.get(vid, "reference") != "reference"] or ids
    dvals = sorted({round(desired.get(vid, 0.0), 9) for vid in followers if desired.get(vid)} |
                   {round(judged[vid][1], 9) for vid in followers if vid in judged and judged[vid][1]})
    for vid in followers:
        d = data[vid]
        lead = leads.get(vid, "?")
        jl = judged.get(vid, (lead, None))[0]
        n = len(d["t"])
        alive_n = next((i for i, al in enumerate(d["alive"]) if al < 0.5), n)
        label = f"V{lead}-V{vid}" if jl == lead else (
            f"V{lead}-V{vid} (V{vid} lost)" if jl is None else f"V{lead}-V{vid}, then V{jl}-V{vid} (re-formed)")
        ax.plot(d["t"][:alive_n], d["lead_dist"][:alive_n], color=color[vid], lw=1.3, label=label)
    for i, dv in enumerate(dvals):
        ax.axhline(dv, color="k", ls="--", lw=1, label="desired separation" if i == 0 else None)
        ax.axhspan(dv * (1 - tol), dv * (1 + tol), color="gray", alpha=0.15,
                   label=f"+-{tol * 100:.0f} % band" if i == 0 else None)
    if ct is not None:
        ax.axvline(ct, color="green", ls=":", lw=1.2, label=f"converged {ct:.2f} TU")
    ax.set_xlim(0, tmax)
    ax.set_xlabel("t (TU)")
    ax.set_ylabel("distance to lead (DU)")
    ax.set_title(title + ": vehicle spacing", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    fig.tight_layout()
    fig.savefig(os.path.join(a.run_dir, "spacing.png"))
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
