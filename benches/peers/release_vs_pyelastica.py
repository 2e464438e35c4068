"""PyElastica peer: the noise-free release of a bucklebot (Fig. 2a) to its settled shape.

Usage (through release_vs_pyelastica.sh, which builds our side and passes its JSON):

    python release_vs_pyelastica.py OURS.json [--elements N ...] [--dt DT] [--filter ORDER] [--json-out FILE]

The same physical system as `bucklebot_sim::release` at (𝓕, λ) = (40, 0.3), in SI units with the
paper's microbot (Materials and Methods): F = 20 mN, V_f = 154 mm/s (γ = F/V_f), M = 7.5 g,
L = 45 mm, so ℓ = L/λ = 150 mm and B = F ℓ²/𝓕.

PyElastica formulation (one Cosserat rod, the standard way to put rigid parts into PyElastica):

* The rod is [microbot 0 | beam | microbot 1]: each microbot is a straight rod segment of length
  L, clamped to the beam by continuity of the rod (the model's collar: the beam leaves the
  microbot's front along its axis, MODEL.md §4). Its bending stiffness is 10⁴ B (its radius is
  10 times the beam's), so it bends by a few 1e-5 rad under the collar moment; the bend
  stiffness of the Voronoi point at each collar is the series (harmonic) value of the half
  elements on both sides, the exact compliance of that joint.
* Each microbot carries its propulsive force F along its own axis, towards the beam, and the
  viscous drag −γ v of its body, both spread over its nodes with trapezoidal weights (total F and
  γ; the rotational drag is then γ L²/12 up to the trapezoid's error), and its mass M.
* The beam: E I = B; its mass is that of the polyester shim (ρ = 1390 kg/m³, 0.191 mm × 10 mm
  cross-section; 0.4 g, 𝓜 ≈ 0.05); no drag (the model's beam is quasi-static and feels no drag in
  the steady state). Its axial and shear stiffness follow from a circular cross-section of
  radius r_b = 1 mm (E π r_b⁴/4 = B): the settled beam's shear and axial strains (printed, a few
  1e-4) are what sets PyElastica's error in w. The beam has no damping of its own (its vibrations
  decay through the microbots' drag): PyElastica's LaplaceDissipationFilter makes this rod blow
  up (try --filter 4 --dt 1e-6), as it mixes the velocities of the heavy microbot nodes and the
  light beam nodes. Inertia changes the transient only: the settled shape is that of the model
  (MODEL.md §5), which the steady solver gives to round-off.
* Start: the model's release state (`release_state`): microbots tilted by ±0.02 rad, the beam's
  θ linear from 0.02 to −0.02, at rest. Position Verlet at the largest stable step of
  4e-5 s · 2^(−j/2) (a 0.5 s trial that stays finite and stretches no element by 1 %).

What is compared: ψ (the angle between microbot 0's axis and the chord from collar 0 to collar
1, the model's bending angle of the symmetric steady state) and the width w (the chord over ℓ)
at the end of the same physical duration as our run, against the exact steady state, and the
wall time to get there. Ratio = PyElastica's wall time / ours at an accuracy at least as good.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import logging

logging.disable(logging.WARNING)

import elastica as ea  # noqa: E402
import numba  # noqa: E402  (a dependency of PyElastica)

# The paper's microbot (SI).
FORCE = 0.020
FREE_SPEED = 0.154
DRAG = FORCE / FREE_SPEED
MASS = 7.5e-3
MICROBOT_LENGTH = 0.045
# The beam: polyester shim, 0.191 mm × 10 mm (its mass only; E I is set from 𝓕).
SHIM_DENSITY = 1390.0
SHIM_AREA = 0.191e-3 * 10e-3
BEAM_RADIUS = 1.0e-3
MICROBOT_RADIUS_FACTOR = 10.0
TILT = 0.02
FILTER = 0


@numba.njit(cache=True)
def _microbot_loads(f, t, v, k, n, force, drag):
    """Propulsion (force/k per element along ±tangent, half to each node) and drag (trapezoid)."""
    per = 0.5 * force / k
    for j in range(k):
        # Microbot 0: elements 0..k-1 (heading +tangent); microbot 1: n-k..n-1 (−tangent).
        e1 = n - k + j
        for a in range(3):
            f[a, j] += per * t[a, j]
            f[a, j + 1] += per * t[a, j]
            f[a, e1] -= per * t[a, e1]
            f[a, e1 + 1] -= per * t[a, e1]
    for i in range(k + 1):
        w = 1.0 / k
        if i == 0 or i == k:
            w = 0.5 / k
        i1 = n - k + i
        for a in range(3):
            f[a, i] -= drag * w * v[a, i]
            f[a, i1] -= drag * w * v[a, i1]


class Microbots(ea.NoForces):
    """Propulsion F along each microbot's axis (towards the beam) and drag −γ v of its body."""

    def __init__(self, k: int, n_elems: int):
        super().__init__()
        self.k = k
        self.n = n_elems

    def apply_forces(self, system, time=0.0):
        _microbot_loads(
            system.external_forces, system.tangents, system.velocity_collection,
            self.k, self.n, FORCE, DRAG,
        )


class Release(ea.BaseSystemCollection, ea.Forcing, ea.Damping):
    pass


def build(force_number: float, lam: float, n_beam: int, k: int):
    length = MICROBOT_LENGTH / lam
    bending = FORCE * length**2 / force_number
    youngs = bending / (math.pi * BEAM_RADIUS**4 / 4.0)
    n = n_beam + 2 * k
    ds_b = length / n_beam
    ds_m = MICROBOT_LENGTH / k
    # Element angles: microbot 0 at +tilt, the beam linear from +tilt to −tilt (midpoints),
    # microbot 1 (from its collar backwards) at −tilt.
    angles = np.concatenate(
        [
            np.full(k, TILT),
            TILT - 2.0 * TILT * (np.arange(n_beam) + 0.5) / n_beam,
            np.full(k, -TILT),
        ]
    )
    lengths = np.concatenate([np.full(k, ds_m), np.full(n_beam, ds_b), np.full(k, ds_m)])
    pos = np.zeros((3, n + 1))
    pos[0, 1:] = np.cumsum(lengths * np.cos(angles))
    pos[1, 1:] = np.cumsum(lengths * np.sin(angles))
    radius = np.concatenate(
        [
            np.full(k, MICROBOT_RADIUS_FACTOR * BEAM_RADIUS),
            np.full(n_beam, BEAM_RADIUS),
            np.full(k, MICROBOT_RADIUS_FACTOR * BEAM_RADIUS),
        ]
    )
    m_density = MASS / (math.pi * (MICROBOT_RADIUS_FACTOR * BEAM_RADIUS) ** 2 * MICROBOT_LENGTH)
    b_density = SHIM_DENSITY * SHIM_AREA / (math.pi * BEAM_RADIUS**2)
    density = np.concatenate([np.full(k, m_density), np.full(n_beam, b_density), np.full(k, m_density)])
    rod = ea.CosseratRod.straight_rod(
        n,
        pos[:, 0],
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        float(np.sum(lengths)),
        radius,
        density,
        youngs_modulus=youngs,
        position=pos,
    )
    # The collars: series compliance of the two half elements.
    b_m = youngs * math.pi * (MICROBOT_RADIUS_FACTOR * BEAM_RADIUS) ** 4 / 4.0
    collar = 0.5 * (ds_m + ds_b) / (0.5 * ds_m / b_m + 0.5 * ds_b / bending)
    for j in (k - 1, n - k - 1):  # Voronoi point between elements j and j + 1
        for a in (0, 1):
            rod.bend_matrix[a, a, j] = collar
    sim = Release()
    sim.append(rod)
    sim.add_forcing_to(rod).using(Microbots, k=k, n_elems=n)
    if FILTER:
        sim.dampen(rod).using(ea.LaplaceDissipationFilter, filter_order=FILTER)
    sim.finalize()
    return sim, rod, length


def observables(rod, k: int, length: float):
    n = rod.n_elems
    x = rod.position_collection
    c0, c1 = x[:2, k], x[:2, n - k]
    chord = c1 - c0
    t0 = rod.tangents[:2, 0]
    psi = math.atan2(chord[0] * t0[1] - chord[1] * t0[0], chord @ t0)
    return psi, float(np.linalg.norm(chord)) / length


def run(force_number, lam, n_beam, k, dt, duration_s, settle, psi_ss, unit_s):
    """One timed release; ψ and w are also sampled over the last ℓ/V_f (their mean and spread
    show what vibration is left), and the largest shear and axial strain of the beam at the end."""
    sim, rod, length = build(force_number, lam, n_beam, k)
    stepper = ea.PositionVerlet()
    steps = int(math.ceil(duration_s / dt))
    dt = duration_s / steps
    sample_every = max(1, steps // 2000)
    t = np.float64(0.0)
    settled_at = None
    tail_psi, tail_w = [], []
    blew_up_at = None
    start = time.perf_counter()
    for i in range(steps):
        t = stepper.step(sim, t, dt)
        if (i + 1) % sample_every == 0:
            psi, w = observables(rod, k, length)
            if not math.isfinite(psi) or np.max(np.abs(rod.sigma[2])) > 1.0:
                blew_up_at = float(t)  # non-finite, or an element stretched by 100 %
                break
            if abs(psi - psi_ss) > settle * psi_ss:
                settled_at = None
            elif settled_at is None:
                settled_at = float(t)
            if t > duration_s - unit_s:
                tail_psi.append(psi)
                tail_w.append(w)
    wall = time.perf_counter() - start
    psi, width = observables(rod, k, length)
    sigma = rod.sigma[:, k : rod.n_elems - k]  # the beam's shear (0, 1) and axial (2) strains
    return {
        "beam_elements": n_beam,
        "microbot_elements": k,
        "dt_s": dt,
        "steps": steps,
        "wall_s": wall,
        "psi": psi,
        "width": width,
        "time_to_settle_s": settled_at,
        "finite": blew_up_at is None and bool(np.all(np.isfinite(rod.position_collection))),
        "blew_up_at_s": blew_up_at,
        "last_unit_psi_mean": float(np.mean(tail_psi)) if tail_psi else None,
        "last_unit_psi_std": float(np.std(tail_psi)) if tail_psi else None,
        "last_unit_width_mean": float(np.mean(tail_w)) if tail_w else None,
        "max_shear_strain": float(np.max(np.abs(sigma[:2]))),
        "max_axial_strain": float(np.max(np.abs(sigma[2]))),
    }


def stable(force_number, lam, n_beam, k, dt) -> bool:
    """A short run (0.5 s) stays finite and its elements stretch less than 1 %."""
    sim, rod, length = build(force_number, lam, n_beam, k)
    stepper = ea.PositionVerlet()
    t = np.float64(0.0)
    for _ in range(int(math.ceil(0.5 / dt))):
        t = stepper.step(sim, t, dt)
    x = rod.position_collection
    if not np.all(np.isfinite(x)):
        return False
    strain = np.linalg.norm(np.diff(x, axis=1), axis=0) / rod.rest_lengths - 1.0
    return bool(np.max(np.abs(strain)) < 1e-2)


def largest_stable_dt(force_number, lam, n_beam, k, start) -> float:
    """The largest step of start·2^(−j/2), j = 0, 1, …, that passes `stable`."""
    dt = start
    while not stable(force_number, lam, n_beam, k, dt):
        dt /= math.sqrt(2.0)
        if dt < 1e-9:
            raise RuntimeError(f"no stable step found for {n_beam} elements")
    return dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ours", help="JSON from release_timing")
    ap.add_argument("--elements", type=int, nargs="*", default=[25, 50, 100],
                    help="beam elements (microbot elements = elements/5, at least 4)")
    ap.add_argument("--dt", type=float, default=None,
                    help="a fixed step (s) for every resolution instead of the search for the largest stable one")
    ap.add_argument("--filter", type=int, default=0,
                    help="add PyElastica's LaplaceDissipationFilter of this order (0: none, the default)")
    ap.add_argument("--json-out", default=None)
    args = ap.parse_args(argv)
    global FILTER
    FILTER = args.filter
    with open(args.ours) as fh:
        ours = json.load(fh)
    force_number, lam = ours["force"], ours["lambda"]
    length = MICROBOT_LENGTH / lam
    unit_s = length / FREE_SPEED  # ℓ/V_f in seconds
    duration_s = ours["duration"] * unit_s
    psi_ss, w_ss = ours["psi_steady"], ours["width_steady"]
    results = []
    for n_beam in args.elements:
        k = max(4, n_beam // 5)
        if args.dt is None:
            dt = largest_stable_dt(force_number, lam, n_beam, k, 4e-5)
        else:
            dt = args.dt
        while True:
            r = run(force_number, lam, n_beam, k, dt, duration_s, ours["settle"], psi_ss, unit_s)
            if r["finite"] or args.dt is not None:
                break
            dt /= math.sqrt(2.0)
        r["psi_error"] = abs(r["psi"] - psi_ss)
        r["width_error"] = abs(r["width"] - w_ss)
        results.append(r)
        print(
            f"pyelastica: {n_beam:4d}+2×{k} elements dt {dt:.2e} s: {r['steps']} steps, "
            f"{r['wall_s']:8.2f} s wall, ψ error {r['psi_error']:.2e}, w error {r['width_error']:.2e}",
            file=sys.stderr,
        )
        if r["blew_up_at_s"] is not None:
            print(f"  blew up at t = {r['blew_up_at_s']:.3f} s", file=sys.stderr)
        elif r["last_unit_psi_mean"] is not None:
            print(
                f"  over the last ℓ/V_f: ψ − ψ_ss = {r['last_unit_psi_mean'] - psi_ss:.1e} ± "
                f"{r['last_unit_psi_std']:.1e}, w − w_ss = {r['last_unit_width_mean'] - w_ss:.1e}; "
                f"beam strain at the end: shear {r['max_shear_strain']:.1e}, axial {r['max_axial_strain']:.1e}",
                file=sys.stderr,
            )
    print()
    print(f"Release of a bucklebot, 𝓕 = {force_number:g}, λ = {lam:g}, "
          f"{ours['duration']:g} ℓ/V_f = {duration_s:.2f} s of physical time")
    print(f"exact steady state: ψ = {psi_ss:.10f}, w = {w_ss:.10f}")
    print()
    print("| solver | resolution | step | wall time | ψ error | w error | settled (1 %) at |")
    print("|---|---|---|---|---|---|---|")
    for c in ours["configs"]:
        print(f"| ours ({c['name']}) | degree {c['degree']} | ≤ {c['dt']:g} ℓ/V_f, {c['steps']} steps "
              f"| {c['median_s'] * 1e3:.2f} ms | {abs(c['psi'] - psi_ss):.1e} | {abs(c['width'] - w_ss):.1e} "
              f"| {c['time_to_steady'] * unit_s if c['time_to_steady'] is not None else float('nan'):.2f} s |")
    for r in results:
        st = r["time_to_settle_s"]
        print(f"| PyElastica | {r['beam_elements']} + 2 × {r['microbot_elements']} elements | {r['dt_s']:.1e} s, "
              f"{r['steps']} steps | {r['wall_s']:.1f} s | {r['psi_error']:.1e} | {r['width_error']:.1e} "
              f"| {st if st is not None else float('nan'):.2f} s |")
    print()
    print("Ratio (PyElastica wall time / ours) where ours is at least as accurate in ψ and w:")
    for r in results:
        if not r["finite"]:
            print(f"  {r['beam_elements']} elements: blew up at t = {r['blew_up_at_s']} s, no ratio")
            continue
        best = [c for c in ours["configs"]
                if abs(c["psi"] - psi_ss) <= r["psi_error"] and abs(c["width"] - w_ss) <= r["width_error"]]
        if not best:
            print(f"  {r['beam_elements']} elements: no configuration of ours as accurate")
            continue
        c = min(best, key=lambda c: c["median_s"])
        print(f"  {r['beam_elements']} elements (ψ error {r['psi_error']:.1e}): "
              f"{r['wall_s'] / c['median_s']:.0f}× against ours ({c['name']})")
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump({"ours": ours, "pyelastica": results}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
