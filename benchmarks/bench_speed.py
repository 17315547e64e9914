"""Speed of the complete take-off footprint: every figure of the speed target in one run.

The case: the default 250 KCAS take-off (``scenarios/takeoff.toml``: the study's procedure to
level flight, closed loop with the transient F100, all five noise sources, 24 bands 50 Hz -
10 kHz, ISO 9613-1 absorption, ground reflection), run until its footprint is complete, on the
shipped grid x -2..30 km, y -8..8 km at 50 m (641 x 321) and at 100 m (321 x 161).

Prints, each with the load average before and after:
1. ``enoise run`` end to end (a subprocess as a user runs it, FMUs already built, report
   included): wall time median of ``--repeats`` runs and peak memory (max RSS), at 50 m
   against the target (<= 20 s, <= 2 GB), and at 100 m;
2. the split of one in-process run at 50 m: FMU load, fmi2DoStep of flight, engine and
   noise, the master's own overhead (benchmarks/bench_takeoff.py);
3. the reference path on the same case (``receiver_sampling = "every_step"``: every receiver
   in every emission step), one run, and its ratio to the adaptive path's median;
4. grid receiver evaluations of the 50 m run, as a share of every receiver in every step,
   and per second of noise fmi2DoStep time (x 24 bands: receiver x band evaluations);
5. the engine's warm steady solve and transient step (0.025 s) medians
   (benchmarks/bench_engine.py, coarse grid);
6. the FMI overhead ratio (benchmarks/bench_fmi_overhead.py, medians of ``--repeats``).

Run:  python benchmarks/bench_speed.py [--repeats 3] [--skip-reference] [--skip-fmi]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

# one BLAS thread, as the enoise command (orchestrator/cli.py), set before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: The speed target (end-to-end wall time [s], peak memory [bytes]) at 50 m.
TARGET_WALL_S = 20.0
TARGET_MEMORY = 2 * 1024**3

#: Runs one command and prints its own peak RSS of the children [kB] last.
_RUNNER = ("import resource, subprocess, sys; p = subprocess.run(sys.argv[1:]); "
           "print(p.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def scenario_text(spacing: float, sampling: str | None = None) -> str:
    """scenarios/takeoff.toml with the grid spacing (and the receiver sampling) replaced."""
    text = (ROOT / "scenarios" / "takeoff.toml").read_text()
    text, n = re.subn(r"(?m)^grid_spacing = .*$", f"grid_spacing = {spacing}", text)
    if n != 1:
        raise SystemExit("scenarios/takeoff.toml: no single grid_spacing line")
    if sampling is not None:
        text = text.replace("[noise]\n", f'[noise]\nreceiver_sampling = "{sampling}"\n', 1)
    return text


def cli_run(spacing: float, sampling: str | None = None) -> dict:
    """One ``enoise run`` of the case: wall time [s], peak RSS [bytes], end time, metadata."""
    import time

    with tempfile.TemporaryDirectory(prefix="bench-speed-") as tmp:
        scenario = Path(tmp) / "takeoff.toml"
        scenario.write_text(scenario_text(spacing, sampling))
        result = Path(tmp) / "result"
        load0 = _load()
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", _RUNNER, sys.executable, "-m",
                            "orchestrator.cli", "run", str(scenario), "--result-dir",
                            str(result), "--no-progress"], cwd=ROOT, capture_output=True,
                           text=True)
        wall = time.perf_counter() - t0
        code, rss_kb = (int(v) for v in p.stdout.strip().splitlines()[-1].split())
        if code != 0:
            raise SystemExit(f"enoise run failed ({code}): {p.stderr[-800:]}")
        meta = json.loads((result / "metadata.json").read_text())
        import numpy as np

        with np.load(result / "noise.npz") as noise:
            noise_meta = json.loads(str(noise["metadata"]))
    return {"wall_s": wall, "rss": rss_kb * 1024, "end_time": meta.get("end_time"),
            "simulate_s": meta.get("wall_time_s"), "noise": noise_meta,
            "load": (load0, _load())}


def end_to_end(spacing: float, repeats: int, sampling: str | None = None) -> list[dict]:
    runs = []
    for k in range(repeats):
        r = cli_run(spacing, sampling)
        runs.append(r)
        print(f"  {spacing:g} m run {k + 1}: {r['wall_s']:6.1f} s wall (simulate "
              f"{r['simulate_s']:.1f} s), peak {r['rss'] / 2**20:.0f} MB, complete at t = "
              f"{r['end_time']} s, load {r['load'][0]} -> {r['load'][1]}", flush=True)
    return runs


def split(spacing: float) -> dict:
    """One in-process run with the per-FMU fmi2DoStep totals (bench_takeoff.split_run)."""
    from benchmarks.bench_takeoff import split_run

    with tempfile.TemporaryDirectory(prefix="bench-speed-split-") as tmp:
        scenario = Path(tmp) / "takeoff.toml"
        scenario.write_text(scenario_text(spacing))
        t_load, res, meta, totals, counts = split_run(scenario, Path(tmp) / "r", None)
    return {"totals": totals, "counts": counts, "wall_s": meta["wall_time_s"],
            "loop_s": meta.get("loop_time_s"), "end_time": meta.get("end_time")}


def _tail_number(pattern: str, text: str) -> float | None:
    m = re.findall(pattern, text)
    return float(m[-1]) if m else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-reference", action="store_true")
    ap.add_argument("--skip-fmi", action="store_true")
    args = ap.parse_args(argv)
    print(f"bench_speed: {os.cpu_count()} CPUs, load average {_load()}", flush=True)

    print("1. enoise run, complete take-off footprint, end to end:", flush=True)
    fine = end_to_end(50.0, args.repeats)
    coarse = end_to_end(100.0, args.repeats)
    med50 = statistics.median(r["wall_s"] for r in fine)
    rss50 = max(r["rss"] for r in fine)
    med100 = statistics.median(r["wall_s"] for r in coarse)
    met = med50 <= TARGET_WALL_S and rss50 <= TARGET_MEMORY
    print(f"  50 m (641 x 321): median {med50:.1f} s, peak {rss50 / 2**20:.0f} MB -> target "
          f"<= {TARGET_WALL_S:g} s and <= 2 GB {'MET' if met else 'NOT MET'}")
    print(f"  100 m (321 x 161): median {med100:.1f} s, peak "
          f"{max(r['rss'] for r in coarse) / 2**20:.0f} MB")

    print("2. split of one in-process run at 50 m:", flush=True)
    s = split(50.0)
    for name, total in sorted(s["totals"].items()):
        n = s["counts"][name]
        print(f"  {name:7s} fmi2DoStep {total:7.2f} s ({n} steps, {1e3 * total / n:.2f} ms/step)")
    master = (s["loop_s"] or s["wall_s"]) - sum(s["totals"].values())
    print(f"  master overhead {master:.2f} s; simulate() {s['wall_s']:.2f} s, end t = "
          f"{s['end_time']} s; load {_load()}")

    noise = fine[len(fine) // 2]["noise"]
    if not args.skip_reference:
        print("3. reference path (every receiver in every step), one run at 50 m:", flush=True)
        ref = end_to_end(50.0, 1, "every_step")[0]
        print(f"  reference {ref['wall_s']:.1f} s / adaptive median {med50:.1f} s = "
              f"{ref['wall_s'] / med50:.2f} times faster")

    evals = noise["grid_evaluations"]
    noise_s = s["totals"].get("noise", float("nan"))
    print(f"4. grid receiver evaluations at 50 m: {evals / 1e6:.1f} M = "
          f"{100 * noise['grid_evaluation_share']:.1f} % of every receiver in every 0.1 s step "
          f"({noise['steps']} emission steps for {noise['communication_steps']} noise "
          f"communication steps); "
          f"{evals / noise_s / 1e6:.1f} M receivers/s, {24 * evals / noise_s / 1e6:.0f} M "
          f"receiver x band evaluations/s of noise fmi2DoStep time (fixed costs included); "
          f"source table kept in {noise['source_table_reuses']} of {noise['steps']} steps")

    print("5. engine (bench_engine, coarse grid):", flush=True)
    import numpy as np

    from benchmarks.bench_engine import run as engine_run
    from benchmarks.bench_engine import transient_step_times

    e = engine_run(coarse=True)
    steps = transient_step_times()
    print(f"  warm solve median {1e3 * e['warm_median']:.3f} ms; transient step median "
          f"{1e3 * float(np.median(steps)):.3f} ms; converged {e['n'] - e['failed']}/{e['n']}")

    if not args.skip_fmi:
        print("6. FMI overhead (bench_fmi_overhead):", flush=True)
        p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_fmi_overhead.py"),
                            "--repeats", str(args.repeats)], cwd=ROOT, capture_output=True,
                           text=True)
        ratio = _tail_number(r"FMI overhead ratio ([0-9.]+)", p.stdout)
        print("  " + "\n  ".join(p.stdout.strip().splitlines()[-2:]))
        if ratio is None:
            print("  FMI overhead benchmark failed: " + (p.stdout + p.stderr)[-400:])
    print(f"load average at the end {_load()}")
    return 0


if __name__ == "__main__":
    # as the enoise command (orchestrator.cli.entry): the FMUs ran in this process, whose
    # interpreter shutdown pythonfmu FMUs can abort; every figure is printed by now
    exit_code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(exit_code or 0))
