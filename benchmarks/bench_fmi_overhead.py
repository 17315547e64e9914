"""FMI overhead: the orchestrated run against the same models stepped from one Python loop.

Two ways of running one scenario, each in its own process, alternating, ``--repeats`` times:

1. **orchestrated**: ``orchestrator.master.simulate`` (the built FMUs loaded through fmpy,
   pythonfmu's binary, the guard layer, the master's exchange, checks and recording, the
   result folder);
2. **direct**: the FMU scripts' classes (``fmus/<Name>.py``) created as plain Python
   objects and driven by their implementation methods (``exit_initialization_mode``,
   ``do_step``, ``terminate`` without the guard layer): no FMI call, no fmpy, no
   pythonfmu binary, no recording.  The schedule is the master's: the same Gauss-Seidel
   order and initialisation (each instance initialised with the outputs of those before it,
   then every connection copied once), the same step multiples (an instance with multiple m
   steps over m h when n is a multiple of m; its outputs become visible at its
   communication point), the same stop conditions.

The two must give the same outputs: the script checks the final state of every instance's
outputs and the noise result grids (LA_max, SEL) are equal to the bit, then prints the
wall times of each, their medians and the ratio orchestrated / direct (target <= 1.10), and
the load average before and after.

Run:  python benchmarks/bench_fmi_overhead.py [--scenario F] [--grid-spacing M]
      [--level-duration S] [--repeats N]
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# one BLAS thread, as the enoise command (orchestrator/cli.py), set before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def load_system(scenario: Path, grid_spacing: float | None, level_duration: float | None):
    """The scenario's system with the benchmark's grid spacing and level duration."""
    from orchestrator.scenario import load_scenario_file

    system = load_scenario_file(scenario).system
    overrides = {"noise": {}, "flight": {}}
    if grid_spacing is not None:
        overrides["noise"]["grid_spacing"] = grid_spacing
    if level_duration is not None:
        overrides["flight"]["level_duration"] = level_duration
    comps = tuple(dataclasses.replace(c, parameters={**c.parameters, **overrides.get(c.name, {})})
                  for c in system.components)
    return dataclasses.replace(system, components=comps)


def _outputs(system, slaves) -> dict[str, float]:
    """Every connected or stop-condition output, by "instance.variable"."""
    from orchestrator.system import stop_conditions

    names = {f"{c.source}.{c.source_variable}" for c in system.connections}
    names |= set(stop_conditions(system.settings))
    return {n: float(getattr(slaves[n.split(".")[0]], n.split(".", 1)[1])) for n in sorted(names)}


def run_direct(system, result_dir: Path) -> dict:
    """The direct loop (module docstring); returns wall time, end time and outputs."""
    from orchestrator.stepping import schedule
    from orchestrator.system import stop_conditions

    wall0 = time.perf_counter()
    order = schedule(system)[0]
    s = system.settings
    slaves, multiple = {}, {}
    for comp in system.components:
        name = Path(comp.fmu).stem
        cls = getattr(importlib.import_module(f"fmus.{name}"), name)
        slave = cls(instance_name=comp.name, resources=str(result_dir))
        for key, value in comp.parameters.items():
            if key == "result_path" and value:
                value = str(result_dir / Path(str(value)).name)
            setattr(slave, key, value)
        slaves[comp.name], multiple[comp.name] = slave, comp.step_multiple
    feeds = {name: [c for c in system.connections if c.target == name] for name in slaves}

    def set_inputs(name, visible):
        for c in feeds[name]:
            setattr(slaves[name], c.target_variable, visible[c.source][c.source_variable])

    def outputs_of(name):
        return {c.source_variable: getattr(slaves[name], c.source_variable)
                for c in system.connections if c.source == name}

    visible: dict[str, dict] = {}
    for name in order:                                   # Gauss-Seidel initialisation
        slave = slaves[name]
        for c in feeds[name]:
            if c.source in visible:
                setattr(slave, c.target_variable, visible[c.source][c.source_variable])
        impl = getattr(slave, "_impl_exit_initialization_mode", None)
        if impl is not None:
            impl()
        visible[name] = outputs_of(name)
    for name in order:
        set_inputs(name, visible)
    stops = [tuple(n.split(".", 1)) for n in stop_conditions(s)]
    h = float(s.step)
    n_steps = int(round((float(s.stop) - float(s.start)) / h))
    t_end = float(s.stop)
    for n in range(n_steps):
        t = float(s.start) + n * h
        for name in order:
            m = multiple[name]
            if n % m == 0:
                set_inputs(name, visible)
                slaves[name]._impl_do_step(t, m * h)
                if m == 1:
                    visible[name] = outputs_of(name)
        for name in order:
            if multiple[name] > 1 and (n + 1) % multiple[name] == 0:
                visible[name] = outputs_of(name)
        if any(bool(getattr(slaves[i], v)) for i, v in stops
               if multiple[i] == 1 or (n + 1) % multiple[i] == 0):
            t_end = t + h
            break
    outputs = _outputs(system, slaves)
    for slave in slaves.values():
        impl = getattr(slave, "_impl_terminate", None)
        if impl is not None:
            impl()
    return {"wall_s": time.perf_counter() - wall0, "t_end": t_end, "outputs": outputs}


def run_orchestrated(system, result_dir: Path) -> dict:
    """The master's run of the system (simulate); wall time, end time and outputs."""
    from orchestrator.master import simulate
    from orchestrator.system import stop_conditions

    names = sorted({f"{c.source}.{c.source_variable}" for c in system.connections}
                   | set(stop_conditions(system.settings)))
    settings = dataclasses.replace(system.settings,
                                   outputs=tuple(dict.fromkeys((*system.settings.outputs, *names))))
    system = dataclasses.replace(system, settings=settings)
    wall0 = time.perf_counter()
    res = simulate(system, result_dir, progress=False)
    wall = time.perf_counter() - wall0
    data = np.load(result_dir / "timeseries.npz")
    outputs = {n: float(data[n][-1]) for n in names}
    return {"wall_s": wall, "t_end": float(data["time"][-1]), "outputs": outputs,
            "status": res.status}


def one(mode: str, args) -> dict:
    system = load_system(args.scenario, args.grid_spacing, args.level_duration)
    out_dir = Path(tempfile.mkdtemp(prefix=f"bench-fmi-{mode}-"))
    result = (run_direct if mode == "direct" else run_orchestrated)(system, out_dir)
    noise = sorted(out_dir.rglob("noise.npz"))
    result["noise_npz"] = str(noise[0]) if noise else ""
    return result


def _same_results(a: dict, b: dict) -> list[str]:
    problems = [f"end time {a['t_end']} vs {b['t_end']}"] if a["t_end"] != b["t_end"] else []
    for name in a["outputs"]:
        if a["outputs"][name] != b["outputs"][name]:
            problems.append(f"{name}: {a['outputs'][name]!r} vs {b['outputs'][name]!r}")
    if a["noise_npz"] and b["noise_npz"]:
        na, nb = np.load(a["noise_npz"]), np.load(b["noise_npz"])
        for key in ("LA_max", "SEL"):
            if not np.array_equal(na[key], nb[key]):
                problems.append(f"noise {key} grids differ (max {np.nanmax(abs(na[key] - nb[key])):.3g} dB)")
    return problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "takeoff.toml")
    ap.add_argument("--grid-spacing", type=float, default=250.0)
    ap.add_argument("--level-duration", type=float, default=10.0,
                    help="level flight flown after the re-trim [s] (default 10: the climb)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--one", choices=("direct", "orchestrated"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(one(args.one, args)))
        return 0
    load0 = os.getloadavg()[0]
    print(f"scenario {args.scenario.name}, grid {args.grid_spacing:g} m, level duration "
          f"{args.level_duration:g} s, {args.repeats} repeats; load average {load0:.2f}")
    walls: dict[str, list[float]] = {"orchestrated": [], "direct": []}
    last: dict[str, dict] = {}
    base = [sys.executable, str(Path(__file__).resolve()), "--scenario", str(args.scenario),
            "--grid-spacing", str(args.grid_spacing), "--level-duration", str(args.level_duration)]
    for r in range(args.repeats):
        for mode in ("orchestrated", "direct"):
            p = subprocess.run(base + ["--one", mode], cwd=ROOT, capture_output=True, text=True)
            try:
                out = json.loads(p.stdout.strip().splitlines()[-1])
            except (IndexError, json.JSONDecodeError):
                print(f"  {mode} run {r + 1} failed: {(p.stdout + p.stderr)[-600:]}")
                return 1
            walls[mode].append(out["wall_s"])
            last[mode] = out
            print(f"  run {r + 1} {mode:12s}: {out['wall_s']:7.2f} s, t_end {out['t_end']:.2f} s",
                  flush=True)
    problems = _same_results(last["orchestrated"], last["direct"])
    if problems:
        print("RESULTS DIFFER:\n  " + "\n  ".join(problems[:20]))
    else:
        print(f"results identical to the bit: {len(last['direct']['outputs'])} outputs at the "
              "end, the noise LA_max and SEL grids")
    med = {k: statistics.median(v) for k, v in walls.items()}
    ratio = med["orchestrated"] / med["direct"]
    print(f"median orchestrated {med['orchestrated']:.2f} s, direct {med['direct']:.2f} s: "
          f"FMI overhead ratio {ratio:.3f} (target <= 1.10: {'met' if ratio <= 1.10 else 'NOT met'}); "
          f"load average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
