"""End-to-end benchmark of the main job, ``enoise run scenarios/takeoff.toml``.

Prints:
1. the wall time of the command itself (a subprocess, as a user runs it: interpreter start,
   scenario validation, FMU build if stale, the run, the result files);
2. the split of one in-process run of the same scenario: build/resolve of the three FMUs,
   FMU loading + initialisation, the time inside each FMU's fmi2DoStep (flight, engine,
   noise; measured by wrapping each instance's fmi2DoStep function), the master's own
   overhead (stepping loop minus the FMU steps: input/output exchange, recording, checks)
   and writing the result folder; a cold build of the three FMUs into an empty folder;
3. the real-time factor (simulated time / wall time of the run) and the figures of the
   take-off (end time, steps);
4. with ``--sources N``: instead, the simulate() wall time with jet mixing only and with all
   five noise sources (jet mixing, jet shock, fan, core, airframe), N runs each alternating,
   the medians and their ratio (target <= 1.15), with the noise and flight + engine
   fmi2DoStep totals and the load average of each run; ``--kernel`` sets the noise kernel
   (compiled, reference) of those runs.

Run:  python benchmarks/bench_takeoff.py [--scenario F]
      [--grid-spacing M] [--no-cli] [--no-cold-build] [--sources N]
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

# one BLAS thread, as the enoise command (orchestrator/cli.py), set before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def cli_run(scenario: Path, result_dir: Path) -> tuple[float, int, str]:
    """(wall time [s], exit code, last output line) of ``python -m orchestrator.cli run``."""
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "orchestrator.cli", "run", str(scenario), "--result-dir",
                        str(result_dir), "--no-progress"], cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    lines = (p.stdout + p.stderr).strip().splitlines()
    return wall, p.returncode, lines[-1] if lines else ""


def _install_step_timers(totals: dict[str, float], counts: dict[str, int]) -> None:
    """Wrap fmi2DoStep of every FMU2Slave created from now on with a timer keyed by instance."""
    from fmpy.fmi2 import FMU2Slave

    original_init = FMU2Slave.__init__

    def init(self, *args, **kwargs):
        original_init(self, *args, **kwargs)
        name = kwargs.get("instanceName") or getattr(self, "instanceName", "?")
        do_step = self._functions["fmi2DoStep"]
        perf = time.perf_counter

        def timed(component, t, h, flag):
            t0 = perf()
            status = do_step(component, ctypes.c_double(t), ctypes.c_double(h), flag)
            totals[name] += perf() - t0
            counts[name] += 1
            return status

        self._functions["fmi2DoStep"] = timed

    FMU2Slave.__init__ = init


def split_run(scenario: Path, result_dir: Path, grid_spacing: float | None,
              sources: str | None = None, kernel: str | None = None):
    import dataclasses

    from orchestrator.master import simulate
    from orchestrator.scenario import load_scenario_file

    totals: dict[str, float] = defaultdict(float)
    counts: dict[str, int] = defaultdict(int)
    t0 = time.perf_counter()
    sc = load_scenario_file(scenario)  # builds stale FMUs into build/fmus
    t_load = time.perf_counter() - t0
    system = sc.system
    override = {}
    if grid_spacing is not None:
        override["grid_spacing"] = grid_spacing
    if sources is not None:
        override["sources"] = sources
    if kernel is not None:
        override["kernel"] = kernel
    if override:
        comps = tuple(dataclasses.replace(c, parameters={**c.parameters, **override})
                      if c.name == "noise" else c for c in system.components)
        system = dataclasses.replace(system, components=comps)
    _install_step_timers(totals, counts)
    res = simulate(system, result_dir, progress=False)
    meta = res.metadata
    return t_load, res, meta, dict(totals), dict(counts)


def cold_build() -> float:
    from orchestrator.build import build_fmu

    with tempfile.TemporaryDirectory(prefix="bench-build-") as d:
        t0 = time.perf_counter()
        for name in ("F16Flight", "F100Engine", "JetNoise"):
            build_fmu(ROOT / "fmus" / f"{name}.py", Path(d))
        return time.perf_counter() - t0


#: The sources of the comparison: jet mixing alone and the default (all five).
JET_ONLY, ALL_SOURCES = "jet_mixing", "jet_mixing, jet_shock, fan, core, airframe"


def one_run(scenario: Path, grid_spacing: float | None, sources: str,
            kernel: str | None = None) -> dict:
    """One in-process run with the given sources: simulate() wall time [s], noise fmi2DoStep
    time per step [ms], status."""
    import os

    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-sources-") as tmp:
        from orchestrator.scenario import load_scenario_file

        load_scenario_file(scenario)  # FMU build (if stale) outside the CPU time below
        cpu0 = time.process_time()
        _, res, meta, totals, counts = split_run(scenario, Path(tmp), grid_spacing, sources,
                                                 kernel)
        cpu = time.process_time() - cpu0
    other = sum(v for k, v in totals.items() if k != "noise")
    return {"wall_s": meta["wall_time_s"], "status": res.status,
            "noise_ms": 1e3 * totals.get("noise", 0.0) / max(counts.get("noise", 1), 1),
            "noise_s": totals.get("noise", 0.0), "other_fmus_s": other,
            "noise_steps": counts.get("noise", 0), "cpu_s": cpu,
            "load": [round(load0, 2), round(os.getloadavg()[0], 2)]}


def sources_comparison(scenario: Path, grid_spacing: float | None, repeats: int,
                       kernel: str | None = None) -> int:
    """simulate() wall time of the scenario with jet mixing only and with all five sources,
    ``repeats`` runs each, alternating, each in its own process (pythonfmu FMUs are not loaded
    twice in one process), and the medians; returns 0 if every run is done."""
    import statistics

    walls: dict[str, list[float]] = {JET_ONLY: [], ALL_SOURCES: []}
    cpus: dict[str, list[float]] = {JET_ONLY: [], ALL_SOURCES: []}
    noise_ms: dict[str, list[float]] = {JET_ONLY: [], ALL_SOURCES: []}
    ok = True
    for r in range(repeats):
        for sources in (JET_ONLY, ALL_SOURCES):
            cmd = [sys.executable, str(Path(__file__).resolve()), "--scenario", str(scenario),
                   "--one-run", sources]
            if grid_spacing is not None:
                cmd += ["--grid-spacing", str(grid_spacing)]
            if kernel is not None:
                cmd += ["--kernel", kernel]
            p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
            lines = p.stdout.strip().splitlines()
            try:
                out = json.loads(lines[-1])
            except (IndexError, json.JSONDecodeError):
                print(f"  run {r + 1}: sources = {sources!r} failed: {(p.stdout + p.stderr)[-400:]}")
                ok = False
                continue
            ok &= out["status"] == "done"
            walls[sources].append(out["wall_s"])
            cpus[sources].append(out.get("cpu_s", float("nan")))
            noise_ms[sources].append(out["noise_ms"])
            extra = ""
            if "load" in out:
                extra = (f", process CPU {out['cpu_s']:.1f} s, "
                         f"noise total {out['noise_s']:.1f} s in {out['noise_steps']} steps, "
                         f"flight + engine fmi2DoStep {out['other_fmus_s']:.1f} s, load average "
                         f"{out['load'][0]:.1f} at start, {out['load'][1]:.1f} at end")
            print(f"  run {r + 1}: sources = {sources!r}: simulate() {out['wall_s']:.2f} s, "
                  f"noise {out['noise_ms']:.2f} ms/step, status {out['status']}{extra}", flush=True)
    if not (walls[JET_ONLY] and walls[ALL_SOURCES]):
        return 1
    med = {k: statistics.median(v) for k, v in walls.items()}
    med_noise = {k: statistics.median(v) for k, v in noise_ms.items()}
    print(f"median of {repeats}: jet mixing only {med[JET_ONLY]:.2f} s "
          f"(noise {med_noise[JET_ONLY]:.2f} ms/step); all five sources {med[ALL_SOURCES]:.2f} s "
          f"(noise {med_noise[ALL_SOURCES]:.2f} ms/step): all/jet-only = "
          f"{med[ALL_SOURCES] / med[JET_ONLY]:.3f} ({100 * (med[ALL_SOURCES] / med[JET_ONLY] - 1):+.1f} %; "
          f"target <= 1.15)")
    cpu = {k: statistics.median(v) for k, v in cpus.items()}
    print(f"  process CPU time (insensitive to other jobs on the machine): jet mixing only "
          f"{cpu[JET_ONLY]:.1f} s, all five sources {cpu[ALL_SOURCES]:.1f} s: all/jet-only = "
          f"{cpu[ALL_SOURCES] / cpu[JET_ONLY]:.3f}")
    return 0 if ok else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="end-to-end benchmark of enoise run scenarios/takeoff.toml")
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "takeoff.toml"))
    ap.add_argument("--grid-spacing", type=float, default=None,
                    help="override the noise grid spacing of the split run [m]")
    ap.add_argument("--no-cli", action="store_true", help="skip the subprocess run of the CLI")
    ap.add_argument("--no-cold-build", action="store_true", help="skip the cold build")
    ap.add_argument("--sources", type=int, default=0, metavar="N",
                    help="only compare jet mixing alone with all five noise sources: N runs each, medians")
    ap.add_argument("--kernel", default=None, choices=("compiled", "reference"),
                    help="noise kernel of the --sources runs (default: the scenario's)")
    ap.add_argument("--one-run", default=None, metavar="SOURCES", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    scenario = Path(a.scenario)
    if a.one_run is not None:
        out = one_run(scenario, a.grid_spacing, a.one_run, a.kernel)
        print(json.dumps(out))
        return 0 if out["status"] == "done" else 1
    if a.sources:
        return sources_comparison(scenario, a.grid_spacing, a.sources, a.kernel)
    with tempfile.TemporaryDirectory(prefix="bench-takeoff-") as tmp:
        tmp = Path(tmp)
        if not a.no_cli:
            wall, code, last = cli_run(scenario, tmp / "cli")
            meta = json.loads((tmp / "cli" / "metadata.json").read_text()) if (tmp / "cli" / "metadata.json").is_file() else {}
            end = meta.get("end_time") or 0.0
            print(f"enoise run {scenario.name}: {wall:.1f} s wall, exit {code}, simulated {end:.2f} s"
                  f" -> real-time factor {end / wall if wall else 0:.2f} (whole command)")
            print(f"  {last}")
        t_load, res, meta, totals, counts = split_run(scenario, tmp / "split", a.grid_spacing)
    wall = meta["wall_time_s"]
    loop = meta.get("loop_time_s") or 0.0
    end = meta["end_time"]
    print(f"in-process run: status {res.status}; simulated {end:.2f} s in {meta['steps_completed']} steps of "
          f"{meta['step']:g} s ({meta['scheme']})")
    print(f"  scenario load + FMU build/resolve : {t_load:8.2f} s")
    print(f"  FMU load + initialisation         : {wall - loop:8.2f} s   (incl. writing the result folder)")
    fmu_sum = 0.0
    for name in sorted(totals):
        fmu_sum += totals[name]
        print(f"  {name:>8} fmi2DoStep            : {totals[name]:8.2f} s   ({counts[name]} steps, "
              f"{1e3 * totals[name] / max(counts[name], 1):.2f} ms/step)")
    print(f"  master overhead (loop - FMU steps): {loop - fmu_sum:8.2f} s   "
          f"({1e6 * (loop - fmu_sum) / max(meta['steps_completed'], 1):.0f} us per communication step)")
    print(f"  simulate() wall time              : {wall:8.2f} s -> real-time factor {end / wall:.2f}")
    if not a.no_cold_build:
        print(f"cold build of the three FMUs        : {cold_build():8.2f} s")
    return 0 if res.status == "done" else 1


if __name__ == "__main__":
    # as the enoise command (orchestrator.cli.entry): the FMUs ran in this process, whose
    # interpreter shutdown pythonfmu FMUs can abort; every figure is printed by now
    exit_code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(exit_code or 0))
