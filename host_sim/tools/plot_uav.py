#!/usr/bin/python3
"""Plots one UAV run directory (trace.csv, summary.json of formation-uav or of the
multi-process demo, ./scripts/demo.sh host_sim/scenarios/uav-formation.toml) like the paper's
Figs. 8-13 (Sec. VI.B):

  fig8_uav_formation.png   plan view (north = x, east = y) of the five aircraft, start
                           circles, end squares, the formation at a few instants;
                           below it the altitude deviation from trim
  fig9_uav_separation.png  distance of each trailing vehicle from its lead, the desired
                           100 sqrt(2) m dashed, the 10 % band shaded, convergence time
  fig10_uav_body_velocity.png   u, v, w perturbations from trim (m/s)
  fig11_uav_body_rates.png      p, q, r (deg/s)
  fig12_uav_euler.png           phi, theta - theta*, psi (deg)
  fig13_uav_controls.png        elevator, aileron, rudder (deg) and throttle, as
                                deviations from trim

Usage: /usr/bin/python3 host_sim/tools/plot_uav.py RUN_DIR [--out DIR]
Needs Debian's python3-matplotlib (the Agg backend; no display).
"""
import argparse
import csv
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LEADS = {2: 1, 3: 2, 4: 1, 5: 4}  # the paper's two platoons (Fig. 2)
DEG = 180.0 / math.pi


def read(run):
    by = {}
    with open(os.path.join(run, "trace.csv"), newline="") as f:
        for r in csv.DictReader(f):
            # the multi-process world leaves the autopilot's command columns empty
            by.setdefault(int(r["vehicle"]), []).append({k: float(v) if v != "" else math.nan for k, v in r.items()})
    summary = {}
    p = os.path.join(run, "summary.json")
    if os.path.exists(p):
        with open(p) as f:
            summary = json.load(f)
    return by, summary


def col(rows, key, scale=1.0, offset=0.0):
    return [(r[key] - offset) * scale for r in rows]


def panels(by, keys, labels, title, path, scale=1.0):
    fig, axes = plt.subplots(len(keys), 1, figsize=(8, 2.3 * len(keys)), sharex=True)
    for ax, key, lab in zip(axes, keys, labels):
        for vid, rows in sorted(by.items()):
            ax.plot(col(rows, "t"), col(rows, key, scale), label=f"V{vid}", lw=1)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(ncol=5, fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--out", default=None, help="output directory (default: the run directory)")
    a = ap.parse_args()
    out = a.out or a.run
    os.makedirs(out, exist_ok=True)
    by, summary = read(a.run)
    tag = f"{summary.get('scenario', '')} ({summary.get('plant', '')}, {summary.get('autopilot', '')} autopilot)"

    # Fig. 8: formation in plan view + altitude
    fig, (ax, axh) = plt.subplots(2, 1, figsize=(8, 8), gridspec_kw={"height_ratios": [3, 1]})
    for vid, rows in sorted(by.items()):
        x, y = col(rows, "east"), col(rows, "north")
        line, = ax.plot(x, y, lw=1, label=f"V{vid}")
        ax.plot(x[0], y[0], "o", color=line.get_color())
        ax.plot(x[-1], y[-1], "s", color=line.get_color())
        axh.plot(col(rows, "t"), col(rows, "dh"), lw=1, color=line.get_color())
    n = len(next(iter(by.values())))
    for frac in (0.0, 0.1, 0.25, 1.0):  # the formation's shape at a few instants
        i = min(n - 1, int(frac * (n - 1)))
        pts = {vid: (rows[i]["east"], rows[i]["north"]) for vid, rows in by.items()}
        for f, l in LEADS.items():
            if f in pts and l in pts:
                ax.plot([pts[f][0], pts[l][0]], [pts[f][1], pts[l][1]], "k:", lw=0.7)
    ax.set_xlabel("east y (m)")
    ax.set_ylabel("north x (m)")
    ax.set_title("Fig. 8: UAV formation — " + tag)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    axh.set_xlabel("t (s)")
    axh.set_ylabel("h - h* (m)")
    axh.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig8_uav_formation.png"), dpi=110)
    plt.close(fig)

    # Fig. 9: separation of each pair
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for f, l in sorted(LEADS.items()):
        if f not in by or l not in by:
            continue
        rf, rl = by[f], by[l]
        t = col(rf, "t")
        dist = [math.hypot(a["north"] - b["north"], a["east"] - b["east"]) for a, b in zip(rf, rl)]
        ax.plot(t, dist, lw=1, label=f"V{l}-V{f}")
    dd = 100.0 * math.sqrt(2.0)
    ax.axhline(dd, ls="--", color="k", lw=0.8, label="desired 141.4 m")
    ax.axhspan(0.9 * dd, 1.1 * dd, color="0.9")
    if summary.get("convergence_time_s") is not None:
        ax.axvline(summary["convergence_time_s"], color="r", lw=0.8,
                   label=f"converged {summary['convergence_time_s']:.1f} s")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance from lead (m)")
    ax.set_title("Fig. 9: separation between vehicle pairs — min " +
                 f"{summary.get('min_separation_m', float('nan')):.1f} m")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig9_uav_separation.png"), dpi=110)
    plt.close(fig)

    panels(by, ["du", "dv", "dw"], ["u - u* (m/s)", "v (m/s)", "w - w* (m/s)"],
           "Fig. 10: body-fixed velocity perturbations", os.path.join(out, "fig10_uav_body_velocity.png"))
    panels(by, ["p", "q", "r"], ["p (deg/s)", "q (deg/s)", "r (deg/s)"],
           "Fig. 11: body-fixed angular-velocity perturbations", os.path.join(out, "fig11_uav_body_rates.png"),
           scale=DEG)
    panels(by, ["phi", "dtheta", "psi"], ["phi (deg)", "theta - theta* (deg)", "psi (deg)"],
           "Fig. 12: Euler angles", os.path.join(out, "fig12_uav_euler.png"), scale=DEG)

    # Fig. 13: control deflections from trim
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, key, lab, sc in zip(axes, ["de", "da", "dr", "dt"],
                                ["elevator (deg)", "aileron (deg)", "rudder (deg)", "throttle (-)"],
                                [DEG, DEG, DEG, 1.0]):
        for vid, rows in sorted(by.items()):
            ax.plot(col(rows, "t"), col(rows, key, sc), lw=1, label=f"V{vid}")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].set_title("Fig. 13: control-surface deflections and throttle (absolute)")
    axes[0].legend(ncol=5, fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig13_uav_controls.png"), dpi=110)
    plt.close(fig)
    print("plot_uav.py: wrote fig8..fig13 to", out)


if __name__ == "__main__":
    main()
