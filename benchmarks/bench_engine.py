"""Benchmark of the F100 engine model: warm-started and cold-start off-design solve times,
points per second over the envelope grid, the share of converged grid points, and the cost of
one transient step.

Grid: throttle 0..1 step 0.01 x Mach 0..0.95 step 0.05 x altitude 0..12 km
step 1 km (26,260 points), swept as a serpentine (throttle up/down, then Mach, then altitude)
so that every solve is warm-started from its neighbour, as in a simulation.  Each grid point
is a full F100Engine.steady call: the installed and the uninstalled engine (two matches),
afterburner, nozzle and jet.  "Warm-started solve" is one SteadySolver.solve of the installed
engine (the Newton-Broyden match, including the control-mode check).

Transient step: F100Engine.advance over 0.025 s (the F16Flight's 40 Hz rate) along a
take-off-like input ramp (throttle 0.74, Mach 0.2 -> 0.5, 0 -> 1,000 m), median and 95th
percentile of 400 steps.

First use: the compiled kernels (enoise/engine/_jit.py) are loaded from the on-disk cache or,
when the sources changed, compiled; the first F100Engine and steady call is timed separately
before the grid ("first operating point").

    python benchmarks/bench_engine.py            # full grid (about a minute or two)
    python benchmarks/bench_engine.py --coarse   # throttle step 0.05, 1 km -> 3 km
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from enoise.atmosphere import state  # noqa: E402
from enoise.engine.engine import F100Engine  # noqa: E402


def grid(coarse: bool):
    thr = np.round(np.arange(0.0, 1.0 + 1e-9, 0.05 if coarse else 0.01), 4)
    machs = np.round(np.arange(0.0, 0.951, 0.05), 3)
    alts = np.arange(0.0, 12001.0, 3000.0 if coarse else 1000.0)
    return thr, machs, alts


def run(coarse: bool = False):
    thr, machs, alts = grid(coarse)
    t0 = time.perf_counter()
    F100Engine().steady(0.77, 0.0, 0.0, 101325.0, 288.15)
    first = time.perf_counter() - t0
    eng = F100Engine()
    solver = eng.installed.solver
    warm, evals, fails = [], [], []
    n = 0
    t0 = time.perf_counter()
    for h in alts:
        T, p, _, _ = state(h)
        for M in machs:
            for t in thr:
                o = eng.steady(float(t), float(M), float(h), float(p), float(T))
                n += 1
                warm.append(solver.last_solve_time)
                evals.append(solver.last_evaluations)
                if not o.converged:
                    fails.append((float(t), float(M), float(h), o.message))
            thr = thr[::-1]
        machs = machs[::-1]
    wall = time.perf_counter() - t0
    # cold starts: a fresh solver (design-point initial guess, no Jacobian) per point
    cold = []
    rng = np.random.default_rng(1)
    for _ in range(20):
        t, M, h = float(rng.uniform(0, 1)), float(rng.uniform(0, 0.95)), float(rng.uniform(0, 12000))
        T, p, _, _ = state(h)
        e2 = F100Engine()
        Tt2, Pt2, V0, bleed, pext = e2.installed.boundary(M, float(p), float(T))
        e2._altitude = h
        nc1, a8, _ = e2._demand(t, Tt2, M, h)
        oc = e2._condition(Tt2, Pt2, float(p), nc1, a8, bleed, pext)
        e2.installed.solver.solve(oc)
        cold.append(e2.installed.solver.last_solve_time)
    warm = np.array(warm)
    print(f"first operating point (engine set-up, kernels loaded or compiled): {first:.2f} s")
    print(f"grid: {thr.size} throttles x {machs.size} Mach x {alts.size} altitudes = {n} points")
    print(f"converged: {n - len(fails)}/{n} = {100.0 * (n - len(fails)) / n:.2f} %")
    print(f"warm-started solve (installed engine match): median {1e3 * np.median(warm):.4f} ms, "
          f"mean {1e3 * warm.mean():.3f} ms, 95th percentile {1e3 * np.percentile(warm, 95):.3f} ms, "
          f"median residual evaluations {np.median(evals):.0f}")
    print(f"cold-start solve (from the design point): median {1e3 * np.median(cold):.2f} ms, "
          f"max {1e3 * np.max(cold):.2f} ms")
    print(f"full operating points (installed + uninstalled + jet): {n / wall:.0f} points/s "
          f"({1e3 * wall / n:.2f} ms per point, {wall:.1f} s total)")
    for f in fails[:20]:
        print("  not converged:", f)
    steps = transient_step_times()
    step = float(np.median(steps))
    print(f"transient step (advance, 0.025 s, installed engine dynamics + uninstalled steady "
          f"reference): median {1e3 * step:.3f} ms, 95th percentile "
          f"{1e3 * np.percentile(steps, 95):.3f} ms")
    return dict(n=n, failed=len(fails), warm_median=float(np.median(warm)), points_per_s=n / wall,
                transient_step=step, first=first)


def transient_step_times(n_steps: int = 400) -> np.ndarray:
    """Wall times [s] of F100Engine.advance(0.025 s) along a take-off-like input ramp."""
    eng = F100Engine()
    T, p, _, _ = state(0.0)
    eng.start_transient(0.74, 0.2, 0.0, float(p), float(T))
    times = []
    for k in range(n_steps):
        h = 1000.0 * k / n_steps
        T, p, _, _ = state(h)
        t0 = time.perf_counter()
        eng.advance(0.025, 0.74, 0.2 + 0.3 * k / n_steps, h, float(p), float(T))
        times.append(time.perf_counter() - t0)
    return np.array(times)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--coarse", action="store_true", help="coarse grid (quick check)")
    run(ap.parse_args().coarse)
