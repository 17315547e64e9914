"""Benchmark of the F-16 flight model: real-time factor of the take-off (library model alone and
F16Flight FMU alone through fmpy) and the cost of one derivative evaluation.

Run:  python benchmarks/bench_flight.py [--aero hifi|lofi]
      [--dt 0.1] [--no-fmu]

Real-time factor = simulated time / wall-clock time of the default take-off (theta 10 deg,
throttle 0.74, 250 KCAS, 1500 m; table thrust) until ``finished``. Target >= 100 (the flight
model then takes at most 1 s of wall-clock time per 100 s flown). The machine may be
shared, so the figures are medians of ``--repeat`` runs (default 5), given both as
wall-clock time and as CPU time of this process (time.process_time, less
sensitive to other users' load), with the 1-minute load average before and after.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from enoise.flight.simulation import F16Model, F16Parameters  # noqa: E402


def takeoff_model(aero: str, dt: float, dt_internal: float
                  ) -> tuple[float, float, float, int, float]:
    """(simulated time, wall time, CPU time, derivative evaluations, final x) of the library
    take-off."""
    m = F16Model(F16Parameters(aero_model=aero, procedure="takeoff", thrust_source="table",
                               dt_internal=dt_internal))
    calls = [0]
    evaluate = m._evaluate

    def counted(*a, **k):
        calls[0] += 1
        return evaluate(*a, **k)

    m._evaluate = counted
    n = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while not m.finished:
        m.step(n * dt, dt)
        m.outputs()
        n += 1
    return (n * dt, time.perf_counter() - t0, time.process_time() - c0, calls[0],
            m.outputs()["x"])


def takeoff_fmu(fmu_path: Path, aero: str, dt: float, dt_internal: float
                ) -> tuple[float, float, float]:
    """(simulated time, wall time, CPU time) of the take-off through fmpy's FMU2Slave, reading
    all contract outputs every step as a master would."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    var = {v.name: v for v in md.modelVariables}
    unzip = extract(str(fmu_path), unzipdir=tempfile.mkdtemp(prefix="bench_f16_"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="f16")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setString([var["aero_model"].valueReference], [aero])
    fmu.setString([var["thrust_source"].valueReference], ["table"])
    fmu.setReal([var["dt_internal"].valueReference], [dt_internal])
    fmu.exitInitializationMode()
    reals = [v.valueReference for v in md.modelVariables
             if v.causality == "output" and v.type == "Real"]
    finished = var["finished"].valueReference
    n = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while True:
        fmu.doStep(currentCommunicationPoint=n * dt, communicationStepSize=dt)
        n += 1
        fmu.getReal(reals)
        if fmu.getBoolean([finished])[0]:
            break
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    fmu.terminate()
    fmu.freeInstance()
    return n * dt, wall, cpu


def derivative_cost(aero: str, n: int = 2000, repeat: int = 5) -> tuple[float, float]:
    """(µs per model derivative evaluation, µs per aero-coefficient call) in level flight at
    1500 m, 130 m/s; CPU-time medians of ``repeat`` batches of n calls."""
    m = F16Model(F16Parameters(aero_model=aero, procedure="level", h0=1500.0, V_t0=130.0))
    x = m.x.copy()
    ratio = m._cas_ratio(x)
    tr = m.trim
    aero_fn = m.vehicle.aero
    t_eval, t_aero = [], []
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(n):
            m._evaluate(x, m.mode, m.thrust_input, ratio)
        t_eval.append((time.process_time() - t0) / n * 1e6)
        t0 = time.process_time()
        for _ in range(n):
            aero_fn(tr.alpha, tr.beta, tr.elevator, tr.aileron, tr.rudder, 0.0, 0.0, 0.0, tr.V_t,
                    tr.lef, 0.0, 0.0, m.airframe.xcg)
        t_aero.append((time.process_time() - t0) / n * 1e6)
    return statistics.median(t_eval), statistics.median(t_aero)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aero", default="hifi", choices=("hifi", "lofi"))
    ap.add_argument("--dt", type=float, default=0.1, help="communication step [s]")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--dt-internal", type=float, default=F16Parameters().dt_internal,
                    help="internal RK4 step [s] (model default 0.025, 40 Hz)")
    ap.add_argument("--no-fmu", action="store_true")
    args = ap.parse_args(argv)

    dt_int = args.dt_internal
    print(f"F-16 take-off benchmark: aero {args.aero}, communication step {args.dt} s, "
          f"internal RK4 step {dt_int} s; medians of {args.repeat} runs; load average "
          f"{os.getloadavg()[0]:.2f}")
    runs = [takeoff_model(args.aero, args.dt, dt_int) for _ in range(args.repeat)]
    sim, calls, x_end = runs[0][0], runs[0][3], runs[0][4]
    wall = statistics.median(r[1] for r in runs)
    cpu = statistics.median(r[2] for r in runs)
    print(f"  model alone : {sim:7.1f} s simulated in {wall:6.2f} s wall / {cpu:6.2f} s CPU -> "
          f"real-time factor {sim / wall:6.1f}x wall, {sim / cpu:6.1f}x CPU  ({calls} derivative "
          f"evaluations, {cpu / calls * 1e6:.0f} µs CPU each incl. step overhead); x at finish "
          f"{x_end:.1f} m")
    if not args.no_fmu:
        from orchestrator.build import build_fmu

        path = build_fmu(ROOT / "fmus" / "F16Flight.py", ROOT / "build" / "fmus")
        runs = [takeoff_fmu(path, args.aero, args.dt, dt_int) for _ in range(args.repeat)]
        sim = runs[0][0]
        wall = statistics.median(r[1] for r in runs)
        cpu = statistics.median(r[2] for r in runs)
        print(f"  FMU alone   : {sim:7.1f} s simulated in {wall:6.2f} s wall / {cpu:6.2f} s CPU "
              f"-> real-time factor {sim / wall:6.1f}x wall, {sim / cpu:6.1f}x CPU")
    t_eval, t_aero = derivative_cost(args.aero)
    print(f"  one derivative evaluation: {t_eval:6.1f} µs CPU (of which the aero coefficients "
          f"{t_aero:6.1f} µs)")
    print(f"  load average after: {os.getloadavg()[0]:.2f}")
    print("  target: real-time factor >= 100x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
