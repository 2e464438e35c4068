#!/usr/bin/env python3
"""Peer comparison: scipy.integrate.solve_bvp on the steady bucklebot arch (MODEL.md section 5).

Run through `bash benches/peers/steady_vs_scipy.sh`, which builds and runs our timing program
(`peer_timing`) and passes its JSON here. This script times scipy on the same cases in the same
run, computes every reference itself and prints one table.

The problem (first mode): theta'' = -F cos(psi) sin(theta) on s in [0, 1], theta(0) = psi,
theta(1) = -psi, theta'(0) = theta'(1) = -F lam cos(psi) sin(psi) / 2; width w = int cos(theta).

scipy formulation (the one a scipy user would write for the symmetric arch; it is also what our
solver discretizes, so both solve the same system):
  * half beam s in [0, 1/2] (the first mode is antisymmetric about s = 1/2, theta(1/2) = 0),
    state y = (theta, theta'), one unknown parameter p = psi;
  * boundary conditions theta(0) = psi, theta'(0) = -F lam cos(psi) sin(psi) / 2, theta(1/2) = 0;
  * analytic fun_jac and bc_jac (faster than finite differences in our trials);
  * initial mesh: MESH0 = 41 equispaced nodes (the fastest of 6, 11, 21, 41 in our trials),
    max_nodes = 100000, tol = bc_tol = 1e-6 or 1e-10;
  * initial guess theta = psi0 cos(pi s), theta' = -pi psi0 sin(pi s), with psi0 the same tilt
    our cold start begins from (psi of the lam = 0 elastica at F pi^2 / f_c(lam); exact at
    lam = 0). Building the guess is not timed; computing w from the solution is not timed.
  * sweeps: the same 1000 forces in the same order, each solve warm-started from the previous
    solution (its mesh and values), psi predicted by secant extrapolation and the shape scaled
    to it (the predictor our continuation uses); the first solve from the guess above.

Accuracy: err = max(|psi - psi_ref|, |w - w_ref|) with
  * lam = 0: the exact elliptic solution, F cos(psi) = 4 K(k)^2, k = sin(psi/2),
    w = 2 E(k)/K(k) - 1 (scipy.special.ellipk/ellipe take the parameter m = k^2);
  * lam != 0: no closed form; shooting on the half beam with DOP853 (rtol 1e-13, atol 1e-14)
    and brentq on psi (theta(1/2) = 0), validated against the elliptic solution at lam = 0.
    For the lam != 0 sweep, err is taken over every 10th force (100 shootings), for both solvers.
"""

import argparse
import json
import os
import platform
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_bvp, solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

MESH0 = 41
TOLS = (1e-6, 1e-10)
GL_X, GL_W = np.polynomial.legendre.leggauss(5)


# --------------------------------------------------------------------------------------------
# The problem for solve_bvp.

def problem(force, lam):
    """fun, bc, fun_jac, bc_jac of the half beam with unknown parameter psi."""

    def fun(s, y, p):
        return np.vstack((y[1], -force * np.cos(p[0]) * np.sin(y[0])))

    def bc(ya, yb, p):
        psi = p[0]
        return np.array([ya[0] - psi, ya[1] + 0.5 * force * lam * np.cos(psi) * np.sin(psi), yb[0]])

    def fun_jac(s, y, p):
        n = y.shape[1]
        dfdy = np.zeros((2, 2, n))
        dfdy[0, 1] = 1.0
        dfdy[1, 0] = -force * np.cos(p[0]) * np.cos(y[0])
        dfdp = np.zeros((2, 1, n))
        dfdp[1, 0] = force * np.sin(p[0]) * np.sin(y[0])
        return dfdy, dfdp

    dya = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    dyb = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])

    def bc_jac(ya, yb, p):
        dp = np.array([[-1.0], [0.5 * force * lam * np.cos(2.0 * p[0])], [0.0]])
        return dya, dyb, dp

    return fun, bc, fun_jac, bc_jac


def initial_guess(psi0):
    x = np.linspace(0.0, 0.5, MESH0)
    y = np.vstack((psi0 * np.cos(np.pi * x), -np.pi * psi0 * np.sin(np.pi * x)))
    return x, y, np.array([psi0])


def solve(force, lam, x, y, p, tol):
    fun, bc, fun_jac, bc_jac = problem(force, lam)
    return solve_bvp(fun, bc, x, y, p=p, fun_jac=fun_jac, bc_jac=bc_jac, tol=tol, bc_tol=tol,
                     max_nodes=100000)


def width_of(sol):
    """w = 2 int_0^1/2 cos(theta) ds, 5-point Gauss-Legendre on each mesh interval of sol."""
    a, b = sol.x[:-1], sol.x[1:]
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    s = (mid[:, None] + half[:, None] * GL_X[None, :]).ravel()
    theta = sol.sol(s)[0].reshape(mid.size, GL_X.size)
    return 2.0 * float(np.sum(half[:, None] * GL_W[None, :] * np.cos(theta)))


def check(sol, force, critical_force):
    if sol.status != 0:
        raise RuntimeError(f"solve_bvp failed at F = {force}: {sol.message}")
    if force > 1.001 * critical_force and not sol.p[0] > 1e-6:
        raise RuntimeError(f"solve_bvp fell onto the straight beam at F = {force}")


# --------------------------------------------------------------------------------------------
# References.

def exact_pinned(force):
    """(psi, w) of the lam = 0 first mode: F cos(psi) = 4 K(k)^2, k = sin(psi/2)."""
    if force <= np.pi ** 2:
        return 0.0, 1.0
    g = lambda psi: 4.0 * ellipk(np.sin(0.5 * psi) ** 2) ** 2 - force * np.cos(psi)
    psi = brentq(g, 1e-12, 0.5 * np.pi - 1e-15, xtol=1e-16, rtol=8.9e-16, maxiter=200)
    m = np.sin(0.5 * psi) ** 2
    return psi, 2.0 * ellipe(m) / ellipk(m) - 1.0


def shoot(force, lam, psi):
    """theta(1/2) and w for the initial tilt psi (DOP853 on the half beam)."""

    def rhs(s, y):
        return [y[1], -force * np.cos(psi) * np.sin(y[0]), np.cos(y[0])]

    y0 = [psi, -0.5 * force * lam * np.cos(psi) * np.sin(psi), 0.0]
    r = solve_ivp(rhs, (0.0, 0.5), y0, method="DOP853", rtol=1e-13, atol=1e-14)
    return r.y[0, -1], 2.0 * r.y[2, -1]


def shooting_reference(force, lam, psi_hint):
    """(psi, w) by shooting, the root of theta(1/2; psi) nearest psi_hint (first mode)."""
    f = lambda psi: shoot(force, lam, psi)[0]
    width = 1e-3
    while True:
        lo, hi = max(psi_hint - width, 1e-9), min(psi_hint + width, 0.5 * np.pi - 1e-12)
        if f(lo) * f(hi) < 0.0:
            break
        if lo <= 1e-9 and hi >= 0.5 * np.pi - 1e-12:
            raise RuntimeError(f"no shooting bracket at F = {force}, lam = {lam}")
        width *= 4.0
    psi = brentq(f, lo, hi, xtol=1e-16, rtol=8.9e-16, maxiter=200)
    return psi, shoot(force, lam, psi)[1]


def reference(force, lam, psi_hint):
    return exact_pinned(force) if lam == 0.0 else shooting_reference(force, lam, psi_hint)


def error(psi, w, ref):
    return max(abs(psi - ref[0]), abs(w - ref[1]))


# --------------------------------------------------------------------------------------------
# Timing.

def median_solve_time(force, lam, psi0, tol, reps):
    x, y, p = initial_guess(psi0)
    times, sol = [], None
    for _ in range(reps):
        t = time.perf_counter()
        sol = solve(force, lam, x, y, p, tol)
        times.append(time.perf_counter() - t)
    return float(np.median(times)), sol


def scipy_sweep(forces, lam, psi0, tol, critical_force):
    """Total wall time of one warm-started sweep, and (psi, w) at each force.

    Each solve starts from the previous solution (its mesh and values), with psi predicted by
    secant extrapolation of the last two solutions and the shape scaled to that psi: the same
    predictor our continuation uses (on q = psi^2). Without the predictor solve_bvp falls onto
    the straight beam (psi = 0 solves its equations at every F) once the steps are large.
    """
    x, y, p = initial_guess(psi0)
    sols, prev = [], None
    t = time.perf_counter()
    for i, force in enumerate(forces):
        sol = solve(force, lam, x, y, p, tol)
        sols.append(sol)
        if i + 1 < len(forces) and sol.status == 0 and sol.p[0] > 0.0:
            psi = sol.p[0]
            pred = psi if prev is None else psi + (psi - prev[1]) / (force - prev[0]) * (forces[i + 1] - force)
            pred = min(max(pred, 0.5 * psi), 0.5 * np.pi - 1e-6)
            prev = (force, psi)
            x, y, p = sol.x, sol.y * (pred / psi), np.array([pred])
    elapsed = time.perf_counter() - t
    for force, sol in zip(forces, sols):
        check(sol, force, critical_force)
    return elapsed, [float(s.p[0]) for s in sols], [width_of(s) for s in sols]


def fmt_time(t):
    if t < 1e-3:
        return f"{t * 1e6:8.2f} µs"
    if t < 1.0:
        return f"{t * 1e3:8.2f} ms"
    return f"{t:8.2f} s "


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ours", help="JSON printed by peer_timing")
    ap.add_argument("--reps", type=int, default=7, help="scipy repetitions per single solve")
    ap.add_argument("--sweep-reps", type=int, default=1, help="scipy repetitions per sweep")
    ap.add_argument("--json-out", help="also write all measured numbers to this file")
    args = ap.parse_args()
    with open(args.ours) as fh:
        ours = json.load(fh)
    configs = {c["name"]: c for c in ours["configs"]}
    default, light = configs["default"], configs["light"]

    print(f"# steady arch: bucklebot vs scipy.integrate.solve_bvp "
          f"(numpy {np.__version__}, scipy {scipy.__version__}, Python {platform.python_version()})")
    print(f"# machine: {os.cpu_count()} cpus, {cpu_model()}")
    print(f"# ours: {ours['solver']}; default = degree {default['degree']}, Newton tol {default['tol']:g}; "
          f"light = degree {light['degree']}, tol {light['tol']:g}; median of {ours['batches']} batches")
    print(f"# scipy: half beam + unknown psi, analytic Jacobians, {MESH0}-node initial mesh, "
          f"median of {args.reps} solves; sweeps warm-started, {args.sweep_reps} run(s)")
    print("# err = max(|dpsi|, |dw|) vs exact elliptic solution (lam = 0) or DOP853 shooting (lam > 0)")

    # One untimed solve so that first-call costs (imports, caches) are not timed.
    solve(100.0, 0.0, *initial_guess(1.4), 1e-6)
    # Validate the shooting reference against the closed form.
    shoot_check = max(error(*shooting_reference(f, 0.0, exact_pinned(f)[0]), exact_pinned(f))
                      for f in (12.0, 100.0, 1000.0))
    print(f"# shooting reference vs elliptic at lam = 0 (F = 12, 100, 1000): max diff {shoot_check:.1e}")

    results = {"solves": [], "sweeps": [], "shooting_check": shoot_check,
               "numpy": np.__version__, "scipy": scipy.__version__}
    head = (f"{'case':<22}|{'ours':>12} {'err':>8} |" + "".join(
        f"{'scipy ' + format(t, 'g'):>12} {'err':>8} {'ratio':>7} |" for t in TOLS)
        + f"{'light':>12} {'err':>8} {'ratio@1e-6':>10}")
    print()
    print("## per solve (median wall time of one cold solve)")
    print(head)
    print("-" * len(head))
    light_solves = {(s["force"], s["lambda"]): s for s in light["solves"]}
    for s in default["solves"]:
        force, lam = s["force"], s["lambda"]
        ref = reference(force, lam, s["psi"])
        row = {"force": force, "lambda": lam, "ours_s": s["median_s"],
               "ours_err": error(s["psi"], s["width"], ref)}
        line = f"{'F=%g lam=%g' % (force, lam):<22}|{fmt_time(s['median_s'])} {row['ours_err']:8.1e} |"
        for tol in TOLS:
            t, sol = median_solve_time(force, lam, s["psi_guess"], tol, args.reps)
            check(sol, force, s["critical_force"])
            e = error(float(sol.p[0]), width_of(sol), ref)
            row[f"scipy_{tol:g}_s"], row[f"scipy_{tol:g}_err"] = t, e
            row[f"scipy_{tol:g}_nodes"] = int(sol.x.size)
            line += f"{fmt_time(t)} {e:8.1e} {t / s['median_s']:6.0f}× |"
        ls = light_solves[(force, lam)]
        row["light_s"], row["light_err"] = ls["median_s"], error(ls["psi"], ls["width"], ref)
        line += (f"{fmt_time(ls['median_s'])} {row['light_err']:8.1e} "
                 f"{row['scipy_1e-06_s'] / ls['median_s']:9.0f}×")
        print(line, flush=True)
        results["solves"].append(row)

    print()
    print("## per sweep (1000 forces log-spaced 10 → 1000, continuation / warm starts)")
    print(head)
    print("-" * len(head))
    light_sweeps = {s["lambda"]: s for s in light["sweeps"]}
    for s in default["sweeps"]:
        lam, forces = s["lambda"], s["forces"]
        idx = range(len(forces)) if lam == 0.0 else range(0, len(forces), 10)
        refs = {i: reference(forces[i], lam, s["psi"][i]) for i in idx}
        sweep_err = lambda psi, w: max(error(psi[i], w[i], refs[i]) for i in idx)
        row = {"lambda": lam, "points": len(forces), "err_points": len(idx),
               "ours_s": s["median_s"], "ours_err": sweep_err(s["psi"], s["width"])}
        line = f"{'lam=%g (%d pts)' % (lam, len(forces)):<22}|{fmt_time(s['median_s'])} {row['ours_err']:8.1e} |"
        for tol in TOLS:
            runs = [scipy_sweep(forces, lam, s["psi_guess_first"], tol, s["critical_force"])
                    for _ in range(args.sweep_reps)]
            t = float(np.median([r[0] for r in runs]))
            e = sweep_err(runs[0][1], runs[0][2])
            row[f"scipy_{tol:g}_s"], row[f"scipy_{tol:g}_err"] = t, e
            line += f"{fmt_time(t)} {e:8.1e} {t / s['median_s']:6.0f}× |"
        ls = light_sweeps[lam]
        row["light_s"], row["light_err"] = ls["median_s"], sweep_err(ls["psi"], ls["width"])
        line += (f"{fmt_time(ls['median_s'])} {row['light_err']:8.1e} "
                 f"{row['scipy_1e-06_s'] / ls['median_s']:9.0f}×")
        print(line, flush=True)
        results["sweeps"].append(row)

    print()
    summary = {}
    for kind in ("solves", "sweeps"):
        rows = results[kind]
        for ours_key, tols in (("ours", TOLS), ("light", (1e-6,))):
            for tol in tols:
                ratios = [r[f"scipy_{tol:g}_s"] / r[f"{ours_key}_s"] for r in rows]
                wins = sum(r[f"{ours_key}_err"] <= r[f"scipy_{tol:g}_err"] for r in rows)
                worst_ours = max(r[f"{ours_key}_err"] for r in rows)
                worst_scipy = max(r[f"scipy_{tol:g}_err"] for r in rows)
                name = "ours(default)" if ours_key == "ours" else "ours(light)"
                summary[f"{kind}_{ours_key}_vs_{tol:g}"] = {
                    "min": min(ratios), "median": float(np.median(ratios)), "max": max(ratios),
                    "as_accurate": f"{wins}/{len(rows)}"}
                print(f"# {kind}: scipy(tol {tol:g}) / {name}: min {min(ratios):.0f}×, "
                      f"median {np.median(ratios):.0f}×, max {max(ratios):.0f}×; "
                      f"ours as accurate or better in {wins}/{len(rows)} cases "
                      f"(worst err ours {worst_ours:.1e}, scipy {worst_scipy:.1e})")
    results["summary"] = summary
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump(results, fh, indent=1)


def cpu_model():
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


if __name__ == "__main__":
    sys.exit(main())
