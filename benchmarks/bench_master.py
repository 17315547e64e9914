"""Per-step master overhead on the demonstration system: our orchestrator vs a bare fmpy loop
vs Ecos (ecospy).

Run:  python benchmarks/bench_master.py [--steps 2000] [--repeats 7] [--profile]

What is timed (every measurement in a fresh child process, because loading pythonfmu FMUs
again and again in one process is fragile,
https://github.com/NTNU-IHB/PythonFMU/issues/213 and /228; medians over the repeats):

* ``floor``   - fmpy, only ``doStep`` of each FMU, no data exchange: the FMUs' own cost;
* ``bare``    - fmpy ``FMU2Slave`` loop written by hand, Jacobi: ``setReal`` the inputs,
  ``doStep``, ``getReal`` the connected and requested outputs into a preallocated array;
* ``ours``    - :func:`orchestrator.master.simulate` (Jacobi, and Gauss-Seidel for reference),
  timed between its first and last ``step_callback`` so that loading, instantiation and
  result writing are excluded;
* ``ecos``    - ecospy ``EcosSimulation.step(n)`` on the SSP of the same system (its C++
  loop, no recording), in a child process with libtbb on ``LD_LIBRARY_PATH``.

Figures are microseconds per FMU step (loop time / (steps x 3 FMUs)); "overhead" is that
minus the ``floor``: the data exchange (including pythonfmu's own get/set handling inside
the FMU, the same for every master) plus the master's bookkeeping. Ratios are against
``bare``. The machine is shared: medians and minima over the repeats are printed, and all
samples, so the spread is visible.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
if str(PROJECT) not in sys.path:
    sys.path.insert(0, str(PROJECT))

FMU_DIR = PROJECT / "build" / "fmus"
STEP = 0.01


def _system(n_steps: int, scheme: str):
    from orchestrator.demo import build_demo_fmus, demo_system

    fmus = build_demo_fmus(FMU_DIR)
    return demo_system(fmus, scheme=scheme, step=STEP, stop=n_steps * STEP)


# --- measurements (each runs in its own child process) --------------------------------


def measure_ours(n_steps: int, scheme: str) -> float:
    """Seconds for steps 2..n of simulate() (between the first and the last callback)."""
    from orchestrator.master import simulate

    stamps = {}

    def callback(n: int, t: float) -> None:
        if n == 1 or n == n_steps:
            stamps[n] = time.perf_counter()

    result = simulate(_system(n_steps, scheme), progress=False, step_callback=callback)
    if result.status != "done":
        raise RuntimeError(result.message)
    return (stamps[n_steps] - stamps[1]) / (n_steps - 1)


def _fmpy_instances(system):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    out = {}
    for c in system.components:
        md = read_model_description(str(c.fmu))
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(c.fmu)),
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=c.name)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        out[c.name] = (fmu, {v.name: v.valueReference for v in md.modelVariables})
    return out


def measure_bare(n_steps: int, floor_only: bool = False) -> float:
    """Seconds per communication step of a hand-written fmpy Jacobi loop (or, with
    ``floor_only``, of doStep calls alone)."""
    import numpy as np

    system = _system(n_steps, "jacobi")
    inst = _fmpy_instances(system)
    recorded = list(dict.fromkeys(
        [f"{c.source}.{c.source_variable}" for c in system.connections]
        + [q for q in system.settings.outputs]))
    col = {q: i for i, q in enumerate(recorded)}
    # per FMU: (fmu, input vrs, source columns, Real output vrs, their columns); Booleans by getBoolean
    plan = []
    for c in system.components:
        fmu, vrs = inst[c.name]
        cons = [k for k in system.connections if k.target == c.name]
        in_vrs = [vrs[k.target_variable] for k in cons]
        in_cols = [col[f"{k.source}.{k.source_variable}"] for k in cons]
        outs = [q for q in recorded if q.split(".", 1)[0] == c.name]
        real_outs = [q for q in outs if q != "observer.settled"]
        bool_outs = [q for q in outs if q == "observer.settled"]
        plan.append((fmu, in_vrs, in_cols, [vrs[q.split(".", 1)[1]] for q in real_outs],
                     [col[q] for q in real_outs], [vrs[q.split(".", 1)[1]] for q in bool_outs],
                     [col[q] for q in bool_outs]))
    row = np.zeros(len(recorded))
    rows = np.zeros((n_steps + 1, len(recorded)))
    for fmu, _, _, rv, rc, bv, bc in plan:  # post-initialisation outputs
        if rv:
            row[rc] = fmu.getReal(rv)
        if bv:
            row[bc] = fmu.getBoolean(bv)
    rows[0] = row
    t_start = None
    for n in range(n_steps):
        if n == 1:
            t_start = time.perf_counter()
        t = n * STEP
        if floor_only:
            for p in plan:
                p[0].doStep(t, STEP)
            continue
        for fmu, in_vrs, in_cols, *_ in plan:
            if in_vrs:
                fmu.setReal(in_vrs, list(row[in_cols]))
        for p in plan:
            p[0].doStep(t, STEP)
        for fmu, _, _, rv, rc, bv, bc in plan:
            if rv:
                row[rc] = fmu.getReal(rv)
            if bv:
                row[bc] = fmu.getBoolean(bv)
        rows[n + 1] = row
    elapsed = time.perf_counter() - t_start
    for fmu, *_ in plan:
        fmu.terminate()
        fmu.freeInstance()
    return elapsed / (n_steps - 1)


def measure_ecos(n_steps: int, one_cpu: bool = False) -> float:
    """Seconds per communication step of ecospy's step(n) on the exported SSP (child
    process with the Ecos environment). Ecos steps the FMUs with a TBB parallel for; with
    ``one_cpu`` the child is pinned to one CPU first, so TBB starts a single thread."""
    from orchestrator.ecos import ecos_environment
    from orchestrator.ssp import write_ssp

    with tempfile.TemporaryDirectory(prefix="bench-ecos-") as tmp:
        ssp = write_ssp(_system(n_steps, "jacobi"), Path(tmp) / "demo.ssp")
        pin = "os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})\n" if one_cpu else ""
        code = (
            "import json, os, sys, time\n"
            + pin
            + "from ecospy import EcosLib, EcosSimulation\n"
            "EcosLib.set_log_level('warn')\n"
            f"sim = EcosSimulation(step_size={STEP!r}, ssp_path={str(ssp)!r})\n"
            "sim.init(0.0)\n"
            "sim.step(1)\n"
            "t0 = time.perf_counter()\n"
            f"sim.step({n_steps - 1})\n"
            "dt = time.perf_counter() - t0\n"
            "sim.terminate(); sim.free()\n"
            f"print(json.dumps(dt / {n_steps - 1}))\n"
        )
        proc = subprocess.run([sys.executable, "-c", code], env=ecos_environment(),
                              capture_output=True, text=True, timeout=600)
        if proc.returncode != 0:
            raise RuntimeError(f"ecos run failed:\n{proc.stderr[-2000:]}")
        return float(proc.stdout.strip().splitlines()[-1])


def profile_ours(n_steps: int, scheme: str = "jacobi", top: int = 12) -> None:
    """Print where simulate() spends its time (cProfile, sorted by own time). The profiler
    inflates the cost of every Python call, so read the shares, not the absolute times."""
    import cProfile
    import pstats

    from orchestrator.master import simulate

    system = _system(n_steps, scheme)
    profiler = cProfile.Profile()
    profiler.enable()
    result = simulate(system, progress=False)
    profiler.disable()
    print(f"cProfile of simulate() ({scheme}, {n_steps} steps, status {result.status}):")
    pstats.Stats(profiler, stream=sys.stdout).strip_dirs().sort_stats("tottime").print_stats(top)


MEASURES = {
    "floor": lambda n: measure_bare(n, floor_only=True),
    "bare": lambda n: measure_bare(n),
    "ours": lambda n: measure_ours(n, "jacobi"),
    "ours_gs": lambda n: measure_ours(n, "gauss-seidel"),
    "ecos": measure_ecos,
    "ecos_1cpu": lambda n: measure_ecos(n, one_cpu=True),
}


def _child(kind: str, n_steps: int) -> float:
    proc = subprocess.run([sys.executable, __file__, "--one", kind, "--steps", str(n_steps)],
                          capture_output=True, text=True, timeout=900, cwd=PROJECT)
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} measurement failed:\n{proc.stderr[-3000:]}")
    return float(proc.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2000, help="communication steps per run")
    parser.add_argument("--repeats", type=int, default=7, help="runs per master (median)")
    parser.add_argument("--profile", action="store_true",
                        help="also print a cProfile of the orchestrator's run (where the time goes)")
    parser.add_argument("--one", choices=sorted(MEASURES) + ["profile"], help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one == "profile":
        profile_ours(args.steps)
        return 0
    if args.one:
        print(json.dumps(MEASURES[args.one](args.steps)))
        return 0

    from orchestrator.demo import build_demo_fmus

    fmus = build_demo_fmus(FMU_DIR)
    n_fmu = len(fmus)
    order = ["floor", "bare", "ours", "ours_gs", "ecos", "ecos_1cpu"]
    samples: dict[str, list[float]] = {k: [] for k in order}
    for _ in range(args.repeats):  # interleaved, so load changes hit every master alike
        for kind in order:
            samples[kind].append(_child(kind, args.steps) / n_fmu * 1e6)
    med = {k: statistics.median(v) for k, v in samples.items()}
    best = {k: min(v) for k, v in samples.items()}
    print(f"demonstration system: {n_fmu} FMUs (DemoPlant, DemoActuator, DemoObserver), "
          f"h = {STEP} s, {args.steps} steps, {args.repeats} repeats")
    labels = {"floor": "FMU doStep only (floor)", "bare": "bare fmpy loop (Jacobi)",
              "ours": "orchestrator (Jacobi)", "ours_gs": "orchestrator (Gauss-Seidel)",
              "ecos": "Ecos via ecospy (Jacobi)", "ecos_1cpu": "Ecos, pinned to one CPU"}
    for title, fig in (("median", med), ("minimum (least disturbed by other load)", best)):
        print(f"\n{title}: microseconds per FMU step")
        print(f"{'':30s}{'total':>9s}{'overhead':>10s}{'ratio':>8s}{'overhead ratio':>16s}")
        bare_over = fig["bare"] - fig["floor"]
        for k in order:
            over = fig[k] - fig["floor"]
            if k == "floor":
                print(f"{labels[k]:30s}{fig[k]:9.2f}")
                continue
            print(f"{labels[k]:30s}{fig[k]:9.2f}{over:10.2f}{fig[k] / fig['bare']:8.2f}"
                  f"{over / bare_over:16.2f}")
    print("\nall samples [us/FMU step]: " + "; ".join(
        f"{k}: " + ", ".join(f"{x:.2f}" for x in samples[k]) for k in order))
    ratio = med["ours"] / med["bare"]
    print(f"target (orchestrator within 1.5x of the bare fmpy loop, median total): "
          f"{ratio:.2f}x -> {'met' if ratio <= 1.5 else 'NOT met'}")
    if args.profile:
        proc = subprocess.run([sys.executable, __file__, "--one", "profile", "--steps", str(args.steps)],
                              capture_output=True, text=True, timeout=900, cwd=PROJECT)
        print("\n" + (proc.stdout if proc.returncode == 0 else proc.stderr[-3000:]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
