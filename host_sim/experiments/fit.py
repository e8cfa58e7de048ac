#!/usr/bin/python3
"""Fits what the paper leaves unpublished to its Table 1 and Monte Carlo numbers
(docs/reproduction.md, "Fitting the unpublished choices").

    /usr/bin/python3 host_sim/experiments/fit.py [--full] [--batch PATH] [--work DIR] \
        [--doc docs/reproduction.md --figures docs/figures] [--threads T]

Stage 1 (Table 1): random search, then a coordinate refinement, over the choices the paper
does not publish, each run flown by formation-batch (the firmware nodes of the demo):

  wn     natural frequency of the closed-loop pair of the lead vehicle V1 (/TU)
  zeta   damping of every vehicle's pair (zeta = 1: the double pole of make_experiments.py)
  grade  each tier below V1 has wn times grade (V2, V4: wn g; V3, V5: wn g^2): the paper's
         "vehicles 2 and 4 less aggressive than the lead, 3 and 5 less than 2 and 4"
  a3     case 3's share of the velocity gain on the reference, kv = a3 V, cv = (1 - a3) V
  p4     case 4's share of the position gain on the reference, kp = p4 K, cp = (1 - p4) K
  v4     case 4's share of the velocity gain on the reference, kv = v4 V, cv = (1 - v4) V
  scale  size of the initial offsets from the slots (DU)
  spread initial heading spread (deg); the speed spread is 0.01 spread as a fraction (pattern 0: the
         headings and speed offsets of make_experiments.py times spread/8)
  pattern 0: the offsets of make_experiments.py scaled by scale/0.04; k >= 1: seeded
         random offsets in a disc of radius scale
  v0     the reference's speed at t = 0 (DU/TU; the paper's x_r = t^2/2 + t/2 has 0.5)

Every candidate keeps the paper's own constraints: equal closed-loop eigenvalues across the
four cases (each vehicle's pair is the same polynomial in every case), gains split as the
case requires, the 1.2 DU/TU^2 and 90 deg/TU limits. The objective is the sum of the
squared relative errors of the four convergence times and four minimum separations.

Stage 2 (Monte Carlo): with the fitted set, the observer pole factor (Luenberger), the
filter time constant (passive, k = 50) and the rate-free pole are swept, 100 runs each,
against the paper's 55/100 within 20 TU and 4.21 TU, 1.50 TU, and 11.41 TU.

Default: a reduced sweep (about two minutes here); --full: the big one (see
docs/reproduction.md for how long each takes). Results go to --work (default
build/host/fit) as JSON lines; with --doc the tables between the <!-- BEGIN fit-... -->
markers of docs/reproduction.md and the figures docs/figures/fig_fit_*.png are rewritten.
"""
import argparse
import json
import math
import os
import random
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import make_experiments as mx  # noqa: E402

PAPER_T = {1: 1.99, 2: 2.40, 3: 3.40, 4: 2.08}
PAPER_S = {1: 0.1165, 2: 0.1247, 3: 0.1097, 4: 0.1208}
PAPER_MC = {"luenberger_fast": 55, "luenberger_mean": 4.21, "passive_mean": 1.50, "rate_free_mean": 11.41}
TIER = {1: 0, 2: 1, 4: 1, 3: 2, 5: 2}

# The previous choice (make_experiments.py): double pole -1.5 for every vehicle, the halves.
PREVIOUS = {"wn": 1.5, "zeta": 1.0, "grade": 1.0, "a3": 0.5, "p4": 0.5, "v4": 0.5,
            "scale": 0.04, "spread": 8.0, "pattern": 0, "v0": 0.5}
# Search box of stage 1 (pattern is drawn separately).
BOX = {"wn": (0.8, 3.5), "zeta": (0.6, 1.6), "grade": (0.6, 1.0), "a3": (0.05, 0.95), "p4": (0.05, 0.95),
       "v4": (0.05, 0.95), "scale": (0.01, 0.08), "spread": (0.0, 20.0), "v0": (0.3, 1.0)}
NAMES = list(BOX)


def f(x):
    return repr(float(x))


def initial_conditions(p):
    """(x, y, psi_deg, v) per vehicle, absolute, for parameter set p."""
    out = {}
    if p["pattern"] == 0:
        k = p["scale"] / 0.04
        for vid, (ex, ey, psi, v) in mx.INITIAL.items():
            sx, sy = mx.SLOTS[vid]
            dv = (v - 0.5) * p["spread"] / 8.0
            out[vid] = (sx + k * ex, sy + k * ey, psi / 8.0 * p["spread"], p["v0"] + dv)
        return out
    rng = random.Random(int(p["pattern"]))
    for vid in sorted(mx.SLOTS):
        sx, sy = mx.SLOTS[vid]
        r = p["scale"] * math.sqrt(rng.random())
        a = rng.uniform(-math.pi, math.pi)
        psi = rng.uniform(-1.0, 1.0) * p["spread"]
        dv = rng.uniform(-1.0, 1.0) * 0.01 * p["spread"]
        out[vid] = (sx + r * math.cos(a), sy + r * math.sin(a), psi, p["v0"] * (1.0 + dv))
    return out


def gains(p, case, vid):
    wn = p["wn"] * p["grade"] ** TIER[vid]
    K, V = wn * wn, 2.0 * p["zeta"] * wn
    if case == 1:
        return K, V, 0.0, 0.0
    if case == 2:
        return 0.0, 0.0, K, V
    if case == 3:
        return K, p["a3"] * V, 0.0, (1.0 - p["a3"]) * V
    return p["p4"] * K, p["v4"] * V, (1.0 - p["p4"]) * K, (1.0 - p["v4"]) * V


def scenario(name, p, case, estimator, duration, law=None):
    ic = initial_conditions(p)
    s = ["# Generated by host_sim/experiments/fit.py", f'name = "{name}"', 'plant = "unicycle"', "",
         "[sim]", f"duration = {f(duration)}", 'mode = "lockstep"', "control_rate_hz = 100", "world_substeps = 1", "",
         "[reference]", 'type = "constant_acceleration"', "p0 = [0.0, 0.0]", f"v0 = [{f(p['v0'])}, 0.0]",
         "a = [1.0, 0.0]", ""]
    if law is None:
        s += ["[law]", 'type = "leader_follower"', f"case = {case}"]
    else:
        s += law
    s += [""] + estimator + ["", "[limits]", "a_max = 1.2", "omega_max_deg = 90.0", "v_min = 0.05", "",
                             "[metrics]", "tolerance = 0.10"]
    for vid in sorted(mx.SLOTS):
        sx, sy = mx.SLOTS[vid]
        x, y, psi, v = ic[vid]
        s += ["", "[[vehicles]]", f"id = {vid}", f"lead = {mx.LEADS[vid]}", f"slot = [{f(sx)}, {f(sy)}]",
              f"initial = {{ x = {f(x)}, y = {f(y)}, psi_deg = {f(psi)}, v = {f(v)} }}"]
        if law is None:
            kp, kv, cp, cv = gains(p, case, vid)
            s.append(f"gains = {{ kp = {f(kp)}, kv = {f(kv)}, cp = {f(cp)}, cv = {f(cv)} }}")
    return "\n".join(s) + "\n"


class Runner:
    def __init__(self, batch, work, threads):
        self.batch, self.work, self.threads = batch, work, threads
        os.makedirs(os.path.join(work, "scen"), exist_ok=True)

    def run(self, jobs, extra=(), chunk=400):
        """jobs: list of (name, toml text). Returns {name: [result, ...]} (runs in order)."""
        out = {}
        for i in range(0, len(jobs), chunk):
            files = []
            for name, text in jobs[i:i + chunk]:
                path = os.path.join(self.work, "scen", name + ".toml")
                with open(path, "w") as fh:
                    fh.write(text)
                files.append(path)
            res = subprocess.run([self.batch, *files, "--threads", str(self.threads), "--quiet", *extra],
                                 check=True, capture_output=True, text=True)
            for line in res.stdout.splitlines():
                if line.strip():
                    r = json.loads(line)
                    out.setdefault(r["scenario"], []).append(r)
        return out


def table1(runner, params, tag):
    """Flies the four cases for every parameter set; returns [(T[4], S[4], ok, tS[4])] with tS the
    times of the minimum separations."""
    jobs = []
    for j, p in enumerate(params):
        for case in (1, 2, 3, 4):
            jobs.append((f"{tag}-{j}-c{case}", scenario(f"{tag}-{j}-c{case}", p, case, ["[estimator]", 'type = "measured"'], 12.0)))
    res = runner.run(jobs, extra=("--settle", "4"))
    out = []
    for j in range(len(params)):
        T, S, ok, tS = [], [], True, []
        for case in (1, 2, 3, 4):
            r = res[f"{tag}-{j}-c{case}"][0]
            ok &= bool(r["converged"])
            T.append(r["convergence_time"] if r["converged"] else 12.0)
            S.append(r["min_separation"])
            tS.append(r["min_separation_time"])
        out.append((T, S, ok, tS))
    return out


def cost(T, S):
    return sum((T[c - 1] / PAPER_T[c] - 1) ** 2 + (S[c - 1] / PAPER_S[c] - 1) ** 2 for c in (1, 2, 3, 4))


def draw(rng, n_patterns):
    p = {k: rng.uniform(*BOX[k]) for k in NAMES}
    p["pattern"] = rng.randrange(0, n_patterns + 1)
    return p


def refine(runner, best, best_c, rounds, tag):
    """Coordinate search: each continuous choice stepped up and down, steps halved."""
    step = {k: (BOX[k][1] - BOX[k][0]) / 8.0 for k in NAMES}
    for rnd in range(rounds):
        cands = []
        for k in NAMES:
            for sgn in (-1, 1):
                q = dict(best)
                q[k] = min(max(best[k] + sgn * step[k], BOX[k][0]), BOX[k][1])
                cands.append(q)
        res = table1(runner, cands, f"{tag}{rnd}")
        improved = False
        for q, (T, S, ok, tS) in zip(cands, res):
            c = cost(T, S)
            if ok and min(tS) > 0 and c < best_c:
                best, best_c, improved = q, c, True
        if not improved:
            step = {k: v / 2.0 for k, v in step.items()}
    return best, best_c


def sensitivity(runner, p):
    """d(entry)/d(choice) by central differences of 5 % of each box."""
    rows = {}
    for k in NAMES:
        h = 0.05 * (BOX[k][1] - BOX[k][0])
        lo, hi = dict(p), dict(p)
        lo[k] = max(p[k] - h, BOX[k][0])
        hi[k] = min(p[k] + h, BOX[k][1])
        h2 = hi[k] - lo[k]
        (T0, S0, _, _), (T1, S1, _, _) = table1(runner, [lo, hi], f"sens-{k}")
        rows[k] = ([(b - a) / h2 for a, b in zip(T0, T1)], [(b - a) / h2 for a, b in zip(S0, S1)], h)
    return rows


def monte_carlo(runner, p, full):
    """Stage 2: the three studies with the fitted set, each with the choices the paper leaves open
    swept (the estimator's speed, and how "a variance of 0.10" is read: the variance of phi(0), as
    make_experiments.py reads it, or of the initial rate estimate, whose phi variance is then
    0.10 (k / tau^2)^2; for the observer, variance 0.10 or sigma 0.10)."""
    runs = 100
    lam = p["wn"]  # the lead's pair; the estimators are scaled on it as make_experiments.py on 1.5
    variants = []  # (study, choice, value, scenario name, estimator lines, law lines or None)
    for fac in ([2, 3, 5, 10, 20] if full else [3, 10]):
        for var, reading in ((0.1, "variance 0.10"), (0.01, "sigma 0.10")):
            est = ["[estimator]", 'type = "luenberger"', f"poles = [{f(-lam * fac)}, {f(-lam * fac)}]",
                   f"init_variance = {f(var)}", "init_seed = 1"]
            variants.append(("Luenberger, case 4", f"observer poles (x wn), {reading}", fac, est, None))
    for tau in ([5.0, 10.0, 15.0, 30.0, 60.0] if full else [10.0, 30.0]):
        for var, reading in ((0.1, "phi(0) variance 0.10"), (0.1 * (50.0 / tau ** 2) ** 2, "rate variance 0.10")):
            est = ["[estimator]", 'type = "passive"', f"tau = {f(tau)}", "k = 50.0", f"init_variance = {f(var)}",
                   "init_seed = 1"]
            variants.append(("passive, k = 50", f"tau (/TU), {reading}", tau, est, None))
    for rp in ([0.5, 0.75, 1.0, 1.5] if full else [0.5, 1.0]):
        tau1, k1, gamma = mx.rate_free_from_poles(-rp, -rp, -rp)
        law = ["[law]", 'type = "rate_free"', f"gamma = {f(gamma)}", f"tau1 = {f(tau1)}", f"k1 = {f(k1)}"]
        for var, reading in ((0.5, "phi(0) variance 0.50"), (0.5 * (50.0 / 15.0 ** 2) ** 2, "rate variance 0.50")):
            est = ["[estimator]", 'type = "passive"', "tau = 15.0", "k = 50.0", f"init_variance = {f(var)}",
                   "init_seed = 1"]
            variants.append(("rate-free", f"triple pole (/TU), {reading}", rp, est, law))
    jobs = [(f"mc-{i}", scenario(f"mc-{i}", p, 4, v[3], 1000.0, law=v[4])) for i, v in enumerate(variants)]
    res = runner.run(jobs, extra=("--runs", str(runs), "--seed", "1", "--max-duration", "1000", "--settle", "10"), chunk=1)
    out = []
    for i, (study, choice, value, _, _) in enumerate(variants):
        rs = res[f"mc-{i}"]
        conv = [r["convergence_time"] for r in rs if r["converged"]]
        fast = [c for c in conv if c <= 20.0]
        out.append({"study": study, "choice": choice, "value": value, "fast": len(fast),
                    "mean_fast": float(np.mean(fast)) if fast else float("nan"), "converged": len(conv),
                    "mean": float(np.mean(conv)) if conv else float("nan"),
                    "min_sep": min(r["min_separation"] for r in rs)})
    return out


def check(runner):
    """The fit's "previous" column is the previous experiment: the same runs, to the last digit."""
    ours = table1(runner, [PREVIOUS], "check")[0]
    files = [os.path.join(HERE, f"table1-case{c}.toml") for c in (1, 2, 3, 4)]
    res = subprocess.run([runner.batch, *files, "--quiet", "--settle", "4"], check=True, capture_output=True, text=True)
    theirs = [json.loads(line) for line in res.stdout.splitlines() if line.strip()]
    bad = 0
    for c, r in zip((1, 2, 3, 4), theirs):
        a, b = (ours[0][c - 1], ours[1][c - 1]), (r["convergence_time"], r["min_separation"])
        print(f"case {c}: fit.py {a[0]} TU {a[1]} DU, make_experiments.py {b[0]} TU {b[1]} DU")
        bad += a != b
    # A short search from the previous set must not end above it (refine() only accepts improvements).
    c0 = cost(ours[0], ours[1])
    best, c1 = refine(runner, dict(PREVIOUS), c0, 1, "checkr")
    print(f"cost previous {c0:.6f}, after one refinement round {c1:.6f}")
    if c1 > c0:
        bad += 1
    if bad:
        print("fit.py --check: FAILED")
        return 1
    print("fit.py --check: ok")
    return 0


def fmt_p(p):
    return ", ".join(f"{k} {p[k]:.3g}" for k in NAMES) + f", pattern {int(p['pattern'])}"


def replace_block(text, name, body):
    pat = re.compile(rf"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)
    if not pat.search(text):
        raise SystemExit(f"docs: no <!-- BEGIN {name} --> block")
    return pat.sub(lambda m: m.group(1) + body.rstrip("\n") + "\n" + m.group(2), text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--full", action="store_true", help="the big sweep (see docs/reproduction.md)")
    ap.add_argument("--batch", default=os.path.join(ROOT, "build/host/host_sim/batch/formation-batch"))
    ap.add_argument("--work", default=os.path.join(ROOT, "build/host/fit"))
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--seed", type=int, default=2024, help="seed of the random search")
    ap.add_argument("--check", action="store_true",
                    help="test mode: the previous set, flown through this script's scenarios, must give exactly "
                    "the results of make_experiments.py's Table 1 files, and a fitted set must not be worse")
    ap.add_argument("--doc")
    ap.add_argument("--figures")
    a = ap.parse_args()
    n_samples, n_patterns, rounds = (6000, 40, 12) if a.full else (600, 12, 6)
    runner = Runner(a.batch, a.work, a.threads)
    if a.check:
        return check(runner)
    rng = random.Random(a.seed)

    (Tp, Sp, okp, tSp), = table1(runner, [PREVIOUS], "prev")
    samples = [draw(rng, n_patterns) for _ in range(n_samples)]
    results = table1(runner, samples, "s")
    # The paper's four separations differ, so they are reached during the transient: a set whose
    # minimum separation is the distance at t = 0 in some case is not admitted (its unconstrained
    # best is reported beside the fit).
    free = [cost(T, S) if ok else math.inf for T, S, ok, _ in results]
    costs = [c if min(r[3]) > 0 else math.inf for c, r in zip(free, results)]
    free_best = int(np.argmin(free))
    order = np.argsort(costs)
    best, best_c = samples[order[0]], costs[order[0]]
    print(f"random search: {n_samples} sets, best cost {best_c:.4f}: {fmt_p(best)}", flush=True)
    best, best_c = refine(runner, best, best_c, rounds, "r")
    (Tb, Sb, _, tSb), = table1(runner, [best], "best")
    print(f"refined: cost {best_c:.4f}: {fmt_p(best)}", flush=True)
    # Can case 3 be the slowest at all? Among all converged samples.
    slow3 = [i for i, (T, S, ok, _) in enumerate(results) if ok and T[2] > max(T[0], T[1], T[3])]
    # The paper's whole order of the times (1 < 4 < 2 < 3), and sets whose separations differ by case
    # (the minimum reached during the transient, not at t = 0, in every case).
    order_paper = [i for i, (T, S, ok, _) in enumerate(results) if ok and T[0] < T[3] < T[1] < T[2]]
    transient = [i for i, (T, S, ok, tS) in enumerate(results) if ok and min(tS) > 0]
    Tf, Sf = results[free_best][0], results[free_best][1]
    n_ok = sum(1 for r in results if r[2])
    slow3_best = min(slow3, key=lambda i: costs[i]) if slow3 else None
    sens = sensitivity(runner, best)
    mc = monte_carlo(runner, best, a.full)

    record = {"samples": [(s, r) for s, r in zip(samples, results)], "order_paper": len(order_paper),
              "transient": len(transient), "best": best, "best_cost": best_c,
              "best_T": Tb, "best_S": Sb, "previous_T": Tp, "previous_S": Sp, "previous_cost": cost(Tp, Sp),
              "case3_slowest": len(slow3), "mc": mc, "full": a.full, "n": n_samples}
    with open(os.path.join(a.work, "fit.json"), "w") as fh:
        json.dump(record, fh)

    # Tables.
    t = ["| case | paper: convergence (TU) | previous | fitted | paper: min. separation (DU) | previous | fitted |",
         "| --- | --- | --- | --- | --- | --- | --- |"]
    for c in (1, 2, 3, 4):
        t.append(f"| {c} | {PAPER_T[c]:.2f} | {Tp[c-1]:.2f} | {Tb[c-1]:.2f} ({100*(Tb[c-1]/PAPER_T[c]-1):+.0f} %) | "
                 f"{PAPER_S[c]:.4f} | {Sp[c-1]:.4f} | {Sb[c-1]:.4f} ({100*(Sb[c-1]/PAPER_S[c]-1):+.0f} %) |")
    t.append("")
    t.append(f"Objective (sum of squared relative errors of the 8 entries): previous {cost(Tp, Sp):.4f}, "
             f"fitted {best_c:.4f}. Search: {n_samples} random sets ({n_patterns} random initial patterns "
             f"and the previous one), then a coordinate refinement ({rounds} rounds).")
    t.append("")
    t.append(f"Fitted set: {fmt_p(best)}.")
    t.append("")
    if slow3_best is not None:
        T, S, _, _ = results[slow3_best]
        t.append(f"Case 3 slowest of the four in {len(slow3)} of {sum(1 for r in results if r[2])} converged sets; "
                 f"the best of them (cost {costs[slow3_best]:.4f}): times {', '.join(f'{x:.2f}' for x in T)} TU, "
                 f"separations {', '.join(f'{x:.4f}' for x in S)} DU ({fmt_p(samples[slow3_best])}).")
    else:
        t.append("Case 3 was the slowest of the four in none of the sets flown.")
    t.append("")
    t.append(f"The paper's order of the four times (1 < 4 < 2 < 3) in {len(order_paper)} of {n_ok} converged sets"
             + (f" (best cost {min(costs[i] for i in order_paper):.4f})" if order_paper else "")
             + f"; the minimum separation reached after t = 0 in all four cases (admitted to the fit) in "
             + f"{len(transient)}. Fitted set: minimum separations at t = " + ", ".join(f"{x:.2f}" for x in tSb)
             + " TU. Without that condition the best set flown has cost " + f"{free[free_best]:.4f}: times "
             + ", ".join(f"{x:.2f}" for x in Tf) + " TU, separations " + ", ".join(f"{x:.4f}" for x in Sf)
             + f" DU ({fmt_p(samples[free_best])}): its separations are the distances at t = 0.")
    table = "\n".join(t) + "\n"

    st = ["| choice | step | dT1 | dT2 | dT3 | dT4 | dS1 | dS2 | dS3 | dS4 |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for k in NAMES:
        dT, dS, h = sens[k]
        st.append(f"| {k} | {h:.3g} | " + " | ".join(f"{x * h:+.3f}" for x in dT) + " | " +
                  " | ".join(f"{x * h:+.4f}" for x in dS) + " |")
    stable = ("Change of each entry for one step (5 % of the search range) of each choice at the fitted set "
              "(central difference; T in TU, S in DU):\n\n" + "\n".join(st) + "\n")

    m = ["| study | choice | value | within 20 TU | mean of those (TU) | converged | smallest separation (DU) | paper |",
         "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    paper = {"Luenberger, case 4": "55 within 20 TU, mean 4.21", "passive, k = 50": "mean 1.50",
             "rate-free": "100 stable, mean 11.41"}
    for r in mc:
        m.append(f"| {r['study']} | {r['choice']} | {r['value']:g} | {r['fast']} | {r['mean_fast']:.2f} | "
                 f"{r['converged']} | {r['min_sep']:.4f} | {paper[r['study']]} |")
    mtable = "\n".join(m) + "\n"
    print(table + "\n" + stable + "\n" + mtable)

    if a.figures:
        fig, axes = plt.subplots(2, 5, figsize=(15, 5.5), sharey=True)
        cs = np.array([c if math.isfinite(c) else np.nan for c in costs])
        for ax, k in zip(axes.flat, NAMES + ["pattern"]):
            xs = np.array([s[k] for s in samples])
            ax.scatter(xs, cs, s=4, alpha=0.4)
            ax.scatter([best[k]], [best_c], color="r", s=25, zorder=3)
            ax.scatter([PREVIOUS[k]], [cost(Tp, Sp)], color="k", marker="x", s=25, zorder=3)
            ax.set_xlabel(k)
            ax.set_yscale("log")
        axes[0, 0].set_ylabel("objective")
        axes[1, 0].set_ylabel("objective")
        fig.suptitle("Table 1 fit: objective of every set flown (red: fitted, x: previous)")
        fig.tight_layout()
        fig.savefig(os.path.join(a.figures, "fig_fit_sweep.png"), dpi=80)
        plt.close(fig)
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
        conv = [(T, S) for T, S, ok, _ in results if ok]
        for c in (1, 2, 3, 4):
            ax[0].scatter([T[c - 1] for T, S in conv], [S[c - 1] for T, S in conv], s=3, alpha=0.3, label=f"case {c}")
        ax[0].scatter([PAPER_T[c] for c in PAPER_T], [PAPER_S[c] for c in PAPER_S], color="k", marker="*", s=80, label="paper")
        ax[0].set_xlabel("convergence time (TU)")
        ax[0].set_ylabel("min. separation (DU)")
        ax[0].set_xlim(0, 8)
        ax[0].legend(fontsize=7)
        w = np.arange(4)
        ax[1].bar(w - 0.25, [PAPER_T[c] for c in (1, 2, 3, 4)], 0.25, label="paper")
        ax[1].bar(w, Tp, 0.25, label="previous")
        ax[1].bar(w + 0.25, Tb, 0.25, label="fitted")
        ax[1].set_xticks(w, [f"case {c}" for c in (1, 2, 3, 4)])
        ax[1].set_ylabel("convergence time (TU)")
        ax[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(a.figures, "fig_fit_table1.png"), dpi=80)
        plt.close(fig)
    if a.doc:
        with open(a.doc) as fh:
            text = fh.read()
        text = replace_block(text, "fit-table1", table)
        text = replace_block(text, "fit-sensitivity", stable)
        text = replace_block(text, "fit-montecarlo", mtable)
        with open(a.doc, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    sys.exit(main())
