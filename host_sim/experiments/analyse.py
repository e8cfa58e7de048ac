#!/usr/bin/python3
"""Tables and figures of docs/reproduction.md from formation-batch results.

    /usr/bin/python3 host_sim/experiments/analyse.py --results DIR --doc docs/reproduction.md \
        --figures docs/figures [--bench FILE]

DIR holds the JSON lines and traces written by host_sim/experiments/reproduce.sh. The
tables replace the text between <!-- BEGIN name --> and <!-- END name --> markers of the
document; everything else in it is left alone. Figures are PNGs (small: 80 dpi).
Also computes the linearisation of the full nonlinear closed loop around the converged
formation (section "Why the Luenberger scheme misbehaves") with numpy.
"""
import argparse
import csv
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 80
PAPER_TABLE1 = {1: (1.99, 0.1165), 2: (2.40, 0.1247), 3: (3.40, 0.1097), 4: (2.08, 0.1208)}
LAMBDA = 1.5  # closed-loop double pole of the experiments (make_experiments.py)
TAU = 15.0


def load(results, name):
    path = os.path.join(results, name + ".jsonl")
    with open(path) as fh:
        return [json.loads(line) for line in fh if line.strip()]


def trace(results, scenario, run=0):
    path = os.path.join(results, "traces", f"{scenario}-run{run}.csv")
    rows = {}
    with open(path) as fh:
        for r in csv.DictReader(fh):
            vid = int(r["id"])
            d = rows.setdefault(vid, {k: [] for k in r})
            for k, v in r.items():
                d[k].append(float(v))
    return {vid: {k: np.array(v) for k, v in d.items()} for vid, d in rows.items()}


def stats(rs, fast_limit=20.0):
    conv = [r["convergence_time"] for r in rs if r["converged"]]
    fast = [c for c in conv if c <= fast_limit]
    n = len(rs)
    steps = sum(r["vehicle_steps"] for r in rs)
    return {
        "n": n,
        "converged": len(conv),
        "fast": len(fast),
        "mean_conv": float(np.mean(conv)) if conv else float("nan"),
        "mean_fast": float(np.mean(fast)) if fast else float("nan"),
        "median_conv": float(np.median(conv)) if conv else float("nan"),
        "max_conv": max(conv) if conv else float("nan"),
        "min_sep": min(r["min_separation"] for r in rs),
        "mean_min_sep": float(np.mean([r["min_separation"] for r in rs])),
        "vdot": max(r["max_abs_vdot"] for r in rs),
        "omega_deg": max(r["max_abs_omega_deg"] for r in rs),
        "limited": sum(r["accel_limited_steps"] + r["omega_limited_steps"] for r in rs) / max(1, steps),
        "limited_runs": sum(1 for r in rs if r["accel_limited_steps"] + r["omega_limited_steps"] > 0),
        "spacing_osc": float(np.mean([r["spacing_sign_changes"] for r in rs])),
        "omega_osc": float(np.mean([r["omega_sign_changes"] for r in rs])),
        "clamped": sum(r["state_clamped_steps"] for r in rs),
        "late": sum(r["late_commands"] for r in rs),
        "close": sum(1 for r in rs if r["min_separation"] < 0.05),
        "stops": {s: sum(1 for r in rs if r["stop"] == s) for s in ("settled", "duration", "diverged")},
    }


def replace_block(text, name, body):
    pat = re.compile(r"(<!-- BEGIN %s -->\n).*?(<!-- END %s -->)" % (re.escape(name), re.escape(name)), re.S)
    if not pat.search(text):
        raise SystemExit(f"analyse.py: marker {name} missing in the document")
    return pat.sub(lambda m: m.group(1) + body.rstrip("\n") + "\n" + m.group(2), text)


def fmt(x, d=2):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{d}f}"


# ------------------------------------------------------------------ tables

def table1(results):
    rs = load(results, "table1")
    lines = ["| case | gains | paper: convergence (TU) | ours | paper: min. separation (DU) | ours | max \\|v̇\\| (DU/TU²) | max \\|ω\\| (deg/TU) | limit active |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    gains = {1: "k_p, k_v ≠ 0; c_p = c_v = 0", 2: "k_p = k_v = 0; c_p, c_v ≠ 0", 3: "k_p, k_v, c_v ≠ 0; c_p = 0",
             4: "k_p, k_v, c_p, c_v ≠ 0"}
    ours = {}
    for r in rs:
        c = int(r["scenario"][-1])
        ours[c] = r
        lim = r["accel_limited_steps"] + r["omega_limited_steps"]
        lines.append(f"| {c} | {gains[c]} | {PAPER_TABLE1[c][0]:.2f} | {fmt(r['convergence_time'])} | "
                     f"{PAPER_TABLE1[c][1]:.4f} | {r['min_separation']:.4f} | {r['max_abs_vdot']:.3f} | "
                     f"{r['max_abs_omega_deg']:.1f} | {lim} periods |")
    return "\n".join(lines) + "\n", ours


def mc_table(results, t1):
    lu = stats(load(results, "luenberger"))
    k5 = stats(load(results, "passive-k5"))
    k50 = stats(load(results, "passive-k50"))
    rf = stats(load(results, "rate-free"))
    lu0 = load(results, "luenberger")[0]
    k5_0 = load(results, "passive-k5")[0]
    k50_0 = load(results, "passive-k50")[0]
    rf0 = load(results, "rate-free")[0]
    m4 = t1[4]
    L = ["| experiment | quantity | paper | ours |", "| --- | --- | --- | --- |"]
    L.append(f"| measured rates, case 4 (Table 1) | convergence / min. sep. | 2.08 TU / 0.1208 DU | "
             f"{fmt(m4['convergence_time'])} TU / {m4['min_separation']:.4f} DU |")
    L.append(f"| Luenberger, 100 runs | converged within 20 TU | 55 | {lu['fast']} |")
    L.append(f"| | their mean convergence time | 4.21 TU | {fmt(lu['mean_fast'])} TU (median {fmt(lu['median_conv'])}, max {fmt(lu['max_conv'])}) |")
    L.append(f"| | slower than 20 TU (some up to 1000 TU) | 45 | {lu['converged'] - lu['fast']} (not converged in 1000 TU: {lu['n'] - lu['converged']}) |")
    L.append(f"| | commands | \"highly oscillatory\" | ω sign changes per run {lu['omega_osc']:.1f} (measured: {m4['omega_sign_changes']}) |")
    L.append(f"| | limits | \"some cases violated\" | clamp active in {lu['limited_runs']} runs, {100 * lu['limited']:.2f} % of vehicle-periods |")
    L.append(f"| Luenberger, one run (run 0) | convergence / min. sep. | 4.44 TU / 0.1210 DU | {fmt(lu0['convergence_time'])} TU / {lu0['min_separation']:.4f} DU |")
    L.append(f"| passive, k = 5 | behaviour | converges, large oscillations, paths cross | "
             f"{k5['converged']}/{k5['n']} converge, mean {fmt(k5['mean_conv'])} TU; min. sep. {k5['min_sep']:.4f} DU "
             f"(mean {k5['mean_min_sep']:.4f}); spacing sign changes {k5['spacing_osc']:.1f} per run |")
    L.append(f"| passive, k = 5, one run | convergence / min. sep. | — | {fmt(k5_0['convergence_time'])} TU / {k5_0['min_separation']:.4f} DU |")
    L.append(f"| passive, k = 50, one run | convergence / min. sep. | 1.60 TU / 0.1396 DU | {fmt(k50_0['convergence_time'])} TU / {k50_0['min_separation']:.4f} DU |")
    L.append(f"| passive, k = 50, 100 runs | mean convergence time | 1.50 TU | {fmt(k50['mean_conv'])} TU ({k50['converged']}/{k50['n']} converged) |")
    L.append(f"| | oscillation | none | spacing sign changes {k50['spacing_osc']:.1f}, ω sign changes {k50['omega_osc']:.1f} per run |")
    L.append(f"| rate-free, one run | convergence / min. sep. | 10.79 TU / 0.0862 DU | {fmt(rf0['convergence_time'])} TU / {rf0['min_separation']:.4f} DU |")
    L.append(f"| rate-free, 100 runs | stable / mean convergence | 100 / 11.41 TU | {rf['converged']} / {fmt(rf['mean_conv'])} TU |")
    L.append(f"| | min. separation over the runs | — | {rf['min_sep']:.4f} DU (mean {rf['mean_min_sep']:.4f}) |")
    return "\n".join(L) + "\n", {"lu": lu, "k5": k5, "k50": k50, "rf": rf}


def limits_table(results):
    L = ["| study | runs | largest \\|v̇\\| (DU/TU²) | largest \\|ω\\| (deg/TU) | clamp active (runs / vehicle-periods) | runs with min. sep. < 0.05 DU | STATE_DEV clamped | late ACTUATOR | stops (settled / duration / diverged) |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name in ("table1", "luenberger", "passive-k5", "passive-k50", "rate-free", "ablation-obs1x", "ablation-obs2x",
                 "ablation-obs5x", "ablation-nolimits", "compare-luenberger-var05", "compare-passive-k50-var05"):
        s = stats(load(results, name))
        st = s["stops"]
        L.append(f"| {name} | {s['n']} | {s['vdot']:.3f} | {s['omega_deg']:.1f} | {s['limited_runs']} / {100 * s['limited']:.2f} % | "
                 f"{s['close']} | {s['clamped']} | {s['late']} | {st['settled']} / {st['duration']} / {st['diverged']} |")
    return "\n".join(L) + "\n"


def ablation_table(results):
    L = ["| Luenberger variant | observer poles | converged ≤ 20 TU | mean convergence (TU) | max (TU) | ω sign changes / run | spacing sign changes / run | largest \\|ω\\| (deg/TU) |",
         "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    rows = [("ablation-obs1x", "1 x (−1.5, −1.5)"), ("ablation-obs2x", "2 x (−3, −3)"), ("ablation-obs5x", "5 x (−7.5, −7.5)"),
            ("luenberger", "10 x (−15, −15), the experiment"), ("ablation-nolimits", "10 x, limits at the wire's range (8 rad/TU)")]
    for name, label in rows:
        s = stats(load(results, name))
        L.append(f"| {name} | {label} | {s['fast']}/{s['n']} | {fmt(s['mean_fast'])} | {fmt(s['max_conv'])} | "
                 f"{s['omega_osc']:.1f} | {s['spacing_osc']:.1f} | {s['omega_deg']:.0f} |")
    return "\n".join(L) + "\n"


def compare_table(results):
    """The same large perturbation (variance 0.50) for the three rate-free-capable schemes."""
    L = ["| scheme, initial perturbation variance 0.50 | converged (of 100) | within 20 TU | mean convergence (TU) | mean min. separation (DU) | smallest (DU) |",
         "| --- | --- | --- | --- | --- | --- |"]
    for name, label in (("compare-luenberger-var05", "Luenberger (rate estimates)"),
                        ("compare-passive-k50-var05", "passive filter k = 50 (φ(0))"),
                        ("rate-free", "rate-free (φ(0); β(0) = 0)")):
        s = stats(load(results, name))
        L.append(f"| {label} | {s['converged']} | {s['fast']} | {fmt(s['mean_conv'])} | {s['mean_min_sep']:.4f} | {s['min_sep']:.4f} |")
    return "\n".join(L) + "\n"


def settle_check(results):
    a = {r["run"]: r for r in load(results, "luenberger")}
    b = {r["run"]: r for r in load(results, "luenberger-nosettle")}
    same = sum(1 for k in b if a[k]["converged"] == b[k]["converged"] and
               abs(a[k]["convergence_time"] - b[k]["convergence_time"]) < 1e-9 and
               abs(a[k]["min_separation"] - b[k]["min_separation"]) < 1e-12)
    return f"Settle rule check: {same} of {len(b)} Luenberger runs report the same convergence time and minimum separation with `--settle 10` as when flown to 100 TU without early stop.\n"


# ------------------------------------------------------------------ figures

COLORS = {1: "k", 2: "tab:blue", 3: "tab:cyan", 4: "tab:red", 5: "tab:orange"}
PAIRS = [(2, 1), (3, 2), (4, 1), (5, 4)]


def spacing(tr, a, b):
    return np.hypot(tr[a]["x"] - tr[b]["x"], tr[a]["y"] - tr[b]["y"])


def fig_table1(results, figdir):
    fig, axes = plt.subplots(2, 4, figsize=(12, 5.2))
    for c in (1, 2, 3, 4):
        tr = trace(results, f"table1-case{c}")
        ax = axes[0, c - 1]
        for vid, d in tr.items():
            m = d["t"] <= 1.0 + 1e-9
            ax.plot(d["x"][m], d["y"][m], color=COLORS[vid], lw=1.2, label=f"V{vid}")
            ax.plot(d["x"][0], d["y"][0], "o", color=COLORS[vid], ms=3)
        ax.set_title(f"case {c}: (x, y), 0–1 TU", fontsize=9)
        ax.set_xlabel("x (DU)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax2 = axes[1, c - 1]
        for a, b in PAIRS:
            ax2.plot(tr[a]["t"], spacing(tr, a, b), lw=1, label=f"V{a}–V{b}")
        ax2.axhspan(0.1414 * 0.9, 0.1414 * 1.1, color="0.9")
        ax2.set_xlim(0, 5)
        ax2.set_xlabel("t (TU)", fontsize=8)
        ax2.tick_params(labelsize=7)
    axes[0, 0].set_ylabel("y (DU)", fontsize=8)
    axes[1, 0].set_ylabel("distance to lead (DU)", fontsize=8)
    axes[0, 0].legend(fontsize=6)
    axes[1, 0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "fig3_table1_cases.png"), dpi=DPI)
    plt.close(fig)


def fig_run(results, scenario, out, title, tmax=5.0):
    """Figs. 4-7 style: trajectories, spacing, commands, of run 0."""
    tr = trace(results, scenario)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.4))
    ax = axes[0, 0]
    for vid, d in tr.items():
        m = d["t"] <= tmax
        ax.plot(d["x"][m], d["y"][m], color=COLORS[vid], lw=1, label=f"V{vid}")
    ax.set_title(f"{title}: (x, y) over {tmax:g} TU", fontsize=9)
    ax.set_xlabel("x (DU)", fontsize=8)
    ax.set_ylabel("y (DU)", fontsize=8)
    ax.legend(fontsize=6)
    ax = axes[0, 1]
    for a, b in PAIRS:
        m = tr[a]["t"] <= tmax
        ax.plot(tr[a]["t"][m], spacing(tr, a, b)[m], lw=1, label=f"V{a}–V{b}")
    ax.axhspan(0.1414 * 0.9, 0.1414 * 1.1, color="0.9")
    ax.set_title("distance to the lead (band: ±10 %)", fontsize=9)
    ax.set_xlabel("t (TU)", fontsize=8)
    ax.legend(fontsize=6)
    ax = axes[1, 0]
    for vid, d in tr.items():
        m = d["t"] <= tmax
        ax.plot(d["t"][m], d["vdot"][m], color=COLORS[vid], lw=0.8)
    ax.axhline(1.2, color="0.5", ls="--", lw=0.8)
    ax.axhline(-1.2, color="0.5", ls="--", lw=0.8)
    ax.set_title("commanded v̇ (DU/TU²), limits dashed", fontsize=9)
    ax.set_xlabel("t (TU)", fontsize=8)
    ax = axes[1, 1]
    for vid, d in tr.items():
        m = d["t"] <= tmax
        ax.plot(d["t"][m], np.degrees(d["omega"][m]), color=COLORS[vid], lw=0.8)
    ax.axhline(90, color="0.5", ls="--", lw=0.8)
    ax.axhline(-90, color="0.5", ls="--", lw=0.8)
    ax.set_title("commanded ω (deg/TU), limits dashed", fontsize=9)
    ax.set_xlabel("t (TU)", fontsize=8)
    for a in axes.flat:
        a.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir_global, out), dpi=DPI)
    plt.close(fig)


def rate_angle(d):
    tx, ty = d["v"] * np.cos(d["psi"]), d["v"] * np.sin(d["psi"])
    ex, ey = d["xdot_est"], d["ydot_est"]
    ang = np.degrees(np.arctan2(tx * ey - ty * ex, tx * ex + ty * ey))
    ratio = np.hypot(ex, ey) / np.maximum(d["v"], 1e-9)
    return ang, ratio


def fig_rate_angle(results, figdir):
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for scen, label, col in (("luenberger-case4", "Luenberger 10 x", "tab:blue"),
                             ("ablation-luenberger-obs1x", "Luenberger 1 x", "tab:purple"),
                             ("passive-k50-case4", "passive k = 50", "tab:orange")):
        tr = trace(results, scen)
        for vid, ls in ((2, "-"), (3, "--")):
            d = tr[vid]
            ang, ratio = rate_angle(d)
            m = d["t"] <= 6
            axes[0].semilogy(d["t"][m], np.abs(ang[m]) + 1e-6, ls, color=col, lw=0.9, label=f"{label}, V{vid}")
            axes[1].plot(d["t"][m], ratio[m], ls, color=col, lw=0.9)
            axes[2].plot(d["t"][m], np.degrees(d["omega"][m]), ls, color=col, lw=0.9)
    axes[0].set_title("angle between true velocity and rate used (deg)", fontsize=9)
    axes[1].set_title("|rate used| / true speed", fontsize=9)
    axes[1].set_ylim(0, 3)
    axes[2].set_title("commanded ω (deg/TU)", fontsize=9)
    for a in axes:
        a.set_xlabel("t (TU)", fontsize=8)
        a.tick_params(labelsize=7)
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "fig_rate_angle.png"), dpi=DPI)
    plt.close(fig)


def fig_histograms(results, figdir, st):
    fig, ax = plt.subplots(1, 1, figsize=(7, 3.4))
    bins = np.linspace(0, 16, 65)
    for name, label in (("luenberger", "Luenberger"), ("passive-k5", "passive k = 5"), ("passive-k50", "passive k = 50"),
                        ("rate-free", "rate-free")):
        conv = [r["convergence_time"] for r in load(results, name) if r["converged"]]
        ax.hist(conv, bins=bins, histtype="step", lw=1.3, label=f"{label} (mean {np.mean(conv):.2f})")
    ax.set_xlabel("convergence time (TU), 100 runs each", fontsize=8)
    ax.legend(fontsize=7)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "fig_mc_histograms.png"), dpi=DPI)
    plt.close(fig)


# ------------------------------------------------------------------ linearisation

def closed_loop(kind, K, V, factor=10.0, tau=TAU, a_r=1.0):
    """f(E, t): error dynamics of one vehicle tracking the reference (x_r = t^2/2 + t/2,
    y_r = 0) with the full nonlinear plant (unicycle with v state), the flatness
    transform of Eq. (11) without limits, and the rate source `kind`. E = 0 is the
    converged motion at every t."""
    lam = factor * LAMBDA
    L1, L2e = 2 * lam, lam * lam  # observer error polynomial (s + lam)^2 (known-input form)

    def f(E, t):
        # E[0:4]: x - x_r, y, vx - v_r, vy: the flat coordinates (position and Cartesian
        # velocity). Heading and speed are functions of them (psi = atan2(vy, vx),
        # v = |(vx, vy)|), so this is the unicycle of Eq. (1) with v as a state, written
        # in coordinates in which measured rates give exactly the linear design.
        vr = 0.5 + a_r * t
        ex, y = E[0], E[1]
        vx, vy = vr + E[2], E[3]
        v = math.hypot(vx, vy)
        cp, sp = vx / v, vy / v
        if kind == "measured":
            vxh, vyh = vx, vy
        elif kind == "luenberger":
            vxh, vyh = vr + E[6], E[7]
        else:  # passive: v_hat = tau (x - z) + a_r / tau, error coordinate of z around its steady state
            zs_x = -(vr - a_r / tau) / tau  # steady z - x_r
            vxh = tau * (ex - (E[4] + zs_x)) + a_r / tau
            vyh = tau * (y - E[5])
        u = K * (-ex) + V * (vr - vxh) + a_r
        w = K * (-y) + V * (0 - vyh)
        vh = math.hypot(vxh, vyh)
        c, s = vxh / vh, vyh / vh
        vdot = c * u + s * w           # Eq. (11) with the rate estimate
        om = (c * w - s * u) / vh
        d = np.zeros_like(E)
        d[0] = vx - vr
        d[1] = vy
        d[2] = vdot * cp - v * om * sp - a_r   # realised acceleration R(psi) [vdot, v omega]
        d[3] = vdot * sp + v * om * cp
        if kind == "luenberger":
            # x_hat' = v_hat + L1 (x - x_hat),  v_hat' = u + L2' (x - x_hat)  (per axis)
            d[4] = (vxh - vr) + L1 * (ex - E[4])
            d[5] = vyh + L1 * (y - E[5])
            d[6] = (u - a_r) + L2e * (ex - E[4])
            d[7] = w + L2e * (y - E[5])
        elif kind == "passive":
            # E4 = z_x - x_r - zs_x, zs_x the steady offset of z (d zs_x / dt = -a_r / tau)
            zs_x = -(vr - a_r / tau) / tau
            d[4] = tau * (ex - (E[4] + zs_x)) - vr + a_r / tau
            d[5] = tau * (y - E[5])
        return d

    n = {"measured": 4, "luenberger": 8, "passive": 6}[kind]
    return f, n


def jacobian(f, n, t, h=1e-7):
    J = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        J[:, j] = (f(e, t) - f(-e, t)) / (2 * h)
    return J


def linearisation(figdir):
    K, V = LAMBDA ** 2, 2 * LAMBDA
    speeds = np.logspace(-1.5, 2.5, 200)
    fig, ax = plt.subplots(1, 1, figsize=(7, 3.8))
    out = {}
    cases = [("measured", 10, "measured rates"), ("passive", 10, "passive filter, τ = 15"),
             ("luenberger", 10, "Luenberger, observer 10 x"), ("luenberger", 5, "Luenberger, 5 x"),
             ("luenberger", 2, "Luenberger, 2 x"), ("luenberger", 1, "Luenberger, 1 x")]
    for kind, factor, label in cases:
        f, n = closed_loop(kind, K, V, factor)
        mx = []
        for vs in speeds:
            t = vs - 0.5  # v_r(t) = 0.5 + t; negative t only extends the frozen-time family
            ev = np.linalg.eigvals(jacobian(f, n, t))
            mx.append(ev.real.max())
        mx = np.array(mx)
        out[(kind, factor)] = (speeds, mx)
        ax.semilogx(speeds, mx, lw=1.2, label=label)
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0.5, color="0.6", ls=":", lw=0.8)
    ax.set_ylim(-3, 3)
    ax.set_xlabel("speed of the converged formation v_r (DU/TU); dotted: v_r(0) = 0.5", fontsize=8)
    ax.set_ylabel("largest real part of the eigenvalues (1/TU)", fontsize=8)
    ax.legend(fontsize=7)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "fig_linearisation.png"), dpi=DPI)
    plt.close(fig)
    # Speeds below which the frozen-time linearisation is unstable.
    lines = ["| rate source | unstable for v_r below (DU/TU) | eigenvalues at v_r = 0.5 | eigenvalues at v_r = 20 |",
             "| --- | --- | --- | --- |"]
    for kind, factor, label in cases:
        speeds_, mx = out[(kind, factor)]
        unstable = speeds_[mx > 1e-9]
        f, n = closed_loop(kind, K, V, factor)
        if unstable.size:
            # Refine the crossing between the last unstable and the next grid speed.
            lo = unstable.max()
            hi = speeds_[speeds_ > lo].min()
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if np.linalg.eigvals(jacobian(f, n, mid - 0.5)).real.max() > 1e-9:
                    lo = mid
                else:
                    hi = mid
            thr = f"{0.5 * (lo + hi):.3f}"
        else:
            thr = "never (down to 0.03)"
        e05 = np.sort_complex(np.linalg.eigvals(jacobian(f, n, 0.0)))
        e20 = np.sort_complex(np.linalg.eigvals(jacobian(f, n, 19.5)))
        fmt_e = lambda ev: ", ".join(f"{z.real:.2f}{z.imag:+.2f}j" if abs(z.imag) > 1e-6 else f"{z.real:.2f}" for z in ev)
        lines.append(f"| {label} | {thr} | {fmt_e(e05)} | {fmt_e(e20)} |")
    return "\n".join(lines) + "\n"


def main():
    global figdir_global
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--doc", required=True)
    ap.add_argument("--figures", required=True)
    ap.add_argument("--bench")
    a = ap.parse_args()
    os.makedirs(a.figures, exist_ok=True)
    figdir_global = a.figures
    with open(a.doc) as fh:
        doc = fh.read()
    t1_text, t1 = table1(a.results)
    doc = replace_block(doc, "table1", t1_text)
    mc_text, st = mc_table(a.results, t1)
    doc = replace_block(doc, "montecarlo", mc_text)
    doc = replace_block(doc, "limits", limits_table(a.results))
    doc = replace_block(doc, "ablation", ablation_table(a.results))
    doc = replace_block(doc, "settle", settle_check(a.results))
    doc = replace_block(doc, "compare", compare_table(a.results))
    doc = replace_block(doc, "linearisation", linearisation(a.figures))
    if a.bench and os.path.exists(a.bench):
        with open(a.bench) as fh:
            doc = replace_block(doc, "bench", "```\n" + fh.read().strip() + "\n```\n")
    fig_table1(a.results, a.figures)
    fig_run(a.results, "luenberger-case4", "fig4_luenberger.png", "Luenberger, case 4, run 0")
    fig_run(a.results, "passive-k5-case4", "fig6a_passive_k5.png", "passive k = 5, run 0")
    fig_run(a.results, "passive-k50-case4", "fig6b_passive_k50.png", "passive k = 50, run 0")
    fig_run(a.results, "rate-free", "fig7_rate_free.png", "rate-free, run 0", tmax=15.0)
    fig_rate_angle(a.results, a.figures)
    fig_histograms(a.results, a.figures, st)
    with open(a.doc, "w") as fh:
        fh.write(doc)
    print("analyse.py: tables written to", a.doc, "; figures in", a.figures)


figdir_global = "."

if __name__ == "__main__":
    sys.exit(main())
