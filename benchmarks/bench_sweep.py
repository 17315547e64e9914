"""Wall time of a sweep of equal take-off cases: 1 and 2 local worker processes and a 2-worker
Dask LocalCluster, with the per-case overhead measured.

Run:  .venv/bin/python benchmarks/bench_sweep.py [--cases 4] [--repeats 3] [--stop 60]
      [--spacing 1000]

The cases are scenarios/takeoff.toml's procedure (closed thrust loop, F100 engine, noise on a
receiver grid) with the ground's flow resistivity varied (50, 100, 200, 400 kPa s/m2, then
repeated): the same flight, the same grid and the same number of steps, so every case does
the same work, and a fixed stop time (``--stop`` s, no stop condition) so that every case is
as long as the others.  The case count must be a multiple of 2: with 2 workers the best
speed-up of N equal cases is N / ceil(N / 2) (1.5 for 3 cases).

Each configuration is run ``--repeats`` times, the three interleaved (1 worker, 2 workers,
Dask; then again), and the medians are printed with every wall time, the speed-ups over 1
worker (target >= 1.8 for 2 workers on 2 free cores) and the per-case overhead of the
1-worker runs, split into
- process: starting the worker interpreter, its imports and sending the result back
  (the sweep's wall time per case minus the case's own wall time inside its process);
- setup: inside the case, validation, FMU extraction and loading, initialisation and the
  writing of the result folder (its wall time minus its stepping loop);
- stepping: the co-simulation loop itself.
The Dask figures include the LocalCluster's start-up and shut-down, as a user sees them
(``enoise run --dask``); the start-up of an empty cluster is measured on its own.  The load
average (1 min) is printed before and after: the figures mean something on a quiet machine
only.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: ground flow resistivities of the cases [Pa s/m2] (grass 200 kPa s/m2 is the scenario's)
RESISTIVITIES = (50e3, 100e3, 200e3, 400e3)


def systems(n: int, spacing: float, stop: float):
    """``n`` take-off cases of equal work (module docstring)."""
    from orchestrator.scenario import load_scenario_file

    base = load_scenario_file(ROOT / "scenarios" / "takeoff.toml").system
    out = []
    for k in range(n):
        comps = []
        for c in base.components:
            p = dict(c.parameters)
            if c.name == "noise":
                p.update(grid_spacing=spacing, flow_resistivity=RESISTIVITIES[k % len(RESISTIVITIES)],
                         footprint_times="")
            comps.append(dataclasses.replace(c, parameters=p))
        out.append(dataclasses.replace(base, components=tuple(comps), settings=dataclasses.replace(
            base.settings, stop=stop, stop_when=None, progress=None)))
    return out


def timed(label: str, fn):
    t0 = time.perf_counter()
    results = fn()
    wall = time.perf_counter() - t0
    status = [r.status for r in results]
    print(f"  {label:30s} {wall:8.1f} s   ({status.count('done')}/{len(status)} done)", flush=True)
    if status.count("done") != len(status):
        bad = [r.message for r in results if r.status != "done"]
        raise SystemExit(f"a case did not finish: {bad[0]}")
    return wall, results


def cluster_start_up() -> float:
    """Wall time [s] to start a 2-worker LocalCluster, connect a client, wait until both
    workers are up, and close it (no cases run)."""
    from dask.distributed import Client

    from orchestrator.distributed import local_cluster

    t0 = time.perf_counter()
    with local_cluster(2) as cluster, Client(cluster) as client:
        client.wait_for_workers(2)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=4, help="cases of the sweep, a multiple of 2 (default 4)")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each configuration (default 3)")
    ap.add_argument("--stop", type=float, default=60.0, help="stop time of every case [s] (default 60)")
    ap.add_argument("--spacing", type=float, default=1000.0, help="receiver grid spacing [m] (default 1000)")
    ap.add_argument("--no-dask", dest="dask", action="store_false", help="skip the Dask LocalCluster")
    args = ap.parse_args()
    if args.cases < 2 or args.cases % 2:
        ap.error(f"--cases {args.cases}: a multiple of 2 (equal cases on 2 workers)")
    if args.repeats < 1:
        ap.error(f"--repeats {args.repeats}: at least 1")
    from orchestrator.master import run_cases

    cases = systems(args.cases, args.spacing, args.stop)
    load0 = os.getloadavg()[0]
    print(f"{args.cases} equal take-off cases of {args.stop:g} s, grid spacing {args.spacing:g} m, "
          f"{args.repeats} repeat(s), {os.cpu_count()} CPUs, load average before {load0:.2f}", flush=True)
    configs = [("local processes, 1 worker", dict(workers=1)),
               ("local processes, 2 workers", dict(workers=2))]
    if args.dask:
        configs.append(("Dask LocalCluster, 2 workers", dict(workers=2, cluster="local")))
    walls = {label: [] for label, _ in configs}
    one_worker_runs = []
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        for rep in range(args.repeats):
            print(f"repeat {rep + 1}", flush=True)
            for k, (label, kw) in enumerate(configs):
                dirs = [Path(tmp) / f"r{rep}c{k}" / f"case{i}" for i in range(len(cases))]
                wall, results = timed(label, lambda: run_cases(cases, dirs, progress=False, **kw))
                walls[label].append(wall)
                if kw == {"workers": 1}:
                    one_worker_runs.append((wall, results))
    start_up = cluster_start_up() if args.dask else None
    load1 = os.getloadavg()[0]

    med = {label: statistics.median(w) for label, w in walls.items()}
    t1 = med["local processes, 1 worker"]
    print(f"median wall times over {args.repeats} repeat(s):")
    for label, w in walls.items():
        print(f"  {label:30s} {med[label]:8.1f} s   (" + ", ".join(f"{x:.1f}" for x in w) + ")")
    print(f"speed-up 2 local workers / 1 worker       {t1 / med['local processes, 2 workers']:6.2f}"
          f"  (target >= 1.8; best possible {args.cases / -(-args.cases // 2):.2f})")
    if args.dask:
        td = med["Dask LocalCluster, 2 workers"]
        print(f"speed-up Dask 2 workers / 1 local worker  {t1 / td:6.2f}  (cluster start-up included)")
        print(f"Dask LocalCluster start-up and close      {start_up:6.1f} s")
    n = len(cases)
    process = statistics.median(w / n - sum(r.wall_time for r in rs) / n for w, rs in one_worker_runs)
    inside = [r for _, rs in one_worker_runs for r in rs]
    loop = statistics.median(float(r.metadata.get("loop_time_s") or 0.0) for r in inside)
    setup = statistics.median(r.wall_time for r in inside) - loop
    print("per case (1 worker, medians):")
    print(f"  process: interpreter start, imports, result transfer {process:6.2f} s")
    print(f"  setup: validation, FMU extraction and loading, writing {setup:6.2f} s")
    print(f"  stepping                                               {loop:6.2f} s")
    print(f"  overhead share of a case                               {100 * (process + setup) / (process + setup + loop):5.1f} %")
    print(f"load average before {load0:.2f}, after {load1:.2f} (1 min; {os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
