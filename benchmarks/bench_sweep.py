"""Wall time of a sweep of take-off cases: local worker processes (1 and 2) against a
2-worker Dask LocalCluster.

Run:  python benchmarks/bench_sweep.py [--cases 8] [--spacing 500]

The cases are scenarios/takeoff.toml's procedure with the second-segment KCAS and the climb
throttle varied (250/300/350/275 KCAS at throttle 0.74, 250 KCAS at 0.40/0.60/0.50/0.70: the
reference study's two parametric sets and four between them), on a coarse receiver grid
(``--spacing`` m) and with the procedure's own end (10 s of level flight), so that the
figures time the orchestration of whole coupled cases rather than the noise grid.  Printed:
the wall time of each configuration, the speed-up of 2 local workers and of the Dask cluster
over 1 local worker (target >= 1.8 for 2 workers on 2 free cores), and the Dask scheduler's
extra wall time per case against 2 local workers (cluster start-up included, as a user sees
it).  The machine may be shared: the load average at the start is printed.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from enoise.constants import KNOT as KT  # noqa: E402

CASES = [(250, 0.74), (300, 0.74), (350, 0.74), (275, 0.74),
         (250, 0.40), (250, 0.60), (250, 0.50), (250, 0.70)]


def systems(n: int, spacing: float):
    from orchestrator.scenario import load_scenario_file

    base = load_scenario_file(ROOT / "scenarios" / "takeoff.toml").system
    out = []
    for kcas, th in (CASES * (n // len(CASES) + 1))[:n]:
        comps = []
        for c in base.components:
            p = dict(c.parameters)
            if c.name == "flight":
                p.update(V_cas_climb=kcas * KT, throttle_climb=th, level_duration=10.0)
            if c.name == "noise":
                p.update(grid_spacing=spacing)
            comps.append(dataclasses.replace(c, parameters=p))
        out.append(dataclasses.replace(base, components=tuple(comps),
                                       settings=dataclasses.replace(base.settings, stop_when="flight.finished")))
    return out


def timed(label, fn):
    t0 = time.perf_counter()
    results = fn()
    wall = time.perf_counter() - t0
    status = [r.status for r in results]
    print(f"{label:32s} {wall:8.1f} s   ({status.count('done')}/{len(status)} done)", flush=True)
    return wall, results


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=8)
    ap.add_argument("--spacing", type=float, default=500.0)
    args = ap.parse_args()
    from orchestrator.master import run_cases

    cases = systems(args.cases, args.spacing)
    print(f"{args.cases} take-off cases, grid spacing {args.spacing:g} m, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}", flush=True)
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        tmp = Path(tmp)
        dirs = lambda tag: [tmp / tag / f"case{i}" for i in range(len(cases))]  # noqa: E731
        t1, r1 = timed("local processes, 1 worker", lambda: run_cases(cases, dirs("l1"), workers=1))
        t2, r2 = timed("local processes, 2 workers", lambda: run_cases(cases, dirs("l2"), workers=2))
        td, rd = timed("Dask LocalCluster, 2 workers", lambda: run_cases(cases, dirs("d2"), workers=2, cluster="local"))
    per_case = sum(r.wall_time for r in r1) / len(r1)
    print(f"mean case wall time (inside its process)  {per_case:8.1f} s")
    print(f"speed-up 2 local workers / 1 worker       {t1 / t2:8.2f}  (target >= 1.8)")
    print(f"speed-up Dask 2 workers / 1 local worker  {t1 / td:8.2f}")
    print(f"Dask overhead per case vs 2 local workers {(td - t2) / len(cases):8.2f} s "
          "(cluster start-up included)")


if __name__ == "__main__":
    main()
