"""Benchmark of the noise hot path: prints figures, asserts nothing.

1. One emission step on an 80 000-receiver grid x 24 bands (50 Hz - 10 kHz), ISO 9613-1
   absorption and Delany-Bazley ground (8 sub-frequencies per band) on, Stone jet source:
   - ours: NoiseModel.step (source table over emission angle, propagation table for the
     source height, tabulated float32 kernel, metric update, 8 exact observers), and the
     kernel call (grid_levels) alone;
   - direct: kernel.exact_levels, a direct numpy transcription of the exact model (source
     function at every receiver's angle, ground_effect_factor at every receiver x band).
   Receiver x band evaluations per second = 80 000 * 24 / median wall time.
2. The noise loop of a full take-off.  Always: a synthetic straight trajectory (ground roll at 3 m/s^2 to 90 m/s, then a
   straight 8 deg climb at constant speed to 1500 m) with a constant military-power-like jet
   (Vj = 800 m/s, Tt = 1000 K, A = 0.4 m^2), emission step 0.5 s, on the same grid.
   With ``--coupled scenarios/takeoff.toml``: the scenario's flight + engine FMUs are run by
   the project's master (noise component removed), and the recorded trajectory and jet are
   replayed through NoiseModel at the scenario's noise step; only the noise loop is timed.
   If the engine run fails, the flight FMU alone (thrust_source = table) gives the
   trajectory and the constant benchmark jet is used; the output says which.

3. All five sources (``--sources``, default on): the several-source kernel with its metric
   updates, compiled (enoise.noise.compiled.source_step, one thread) against the numpy
   reference (kernel.grid_source_levels + metrics updates), on the take-off scenario's grid at
   100 m (51 681 receivers) and 50 m (205 761), in million receiver x band evaluations per
   second; and NoiseModel.step in ms per step for jet mixing only and all five sources with
   kernel = "compiled" and "reference" (interleaved repeats, medians); the load average is
   printed with the figures.
4. The compile cache (``--compile-cache``): wall time of a fresh process's first call of the
   compiled kernel with an empty cache folder (compilation) and with the cache filled (load).

Run:  python benchmarks/bench_noise.py [--repeats N] [--coupled scenarios/takeoff.toml]
      [--no-sources] [--no-takeoff] [--compile-cache]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from enoise.noise import kernel  # noqa: E402
from enoise.noise.geometry import body_x_axis  # noqa: E402
from enoise.noise.model import JetState, NoiseModel, NoiseParameters, SourceState  # noqa: E402
from enoise.noise.receivers import Observers, ReceiverGrid  # noqa: E402

GRID = ReceiverGrid(-2000.0, 17950.0, -5000.0, 4950.0, 50.0)  # 400 x 200 = 80 000
OBSERVERS = Observers((-1000.0, 2000.0, 6500.0, 6500.0, 10000.0, 10000.0, 15000.0, 0.0),
                      (0.0, 450.0, 0.0, -450.0, 0.0, 1000.0, 0.0, -2000.0))
JET = JetState(jet_velocity=800.0, jet_T_total=1000.0, jet_T_static=800.0,
               jet_density=101325.0 / (287.05 * 800.0), jet_area=0.4)


_BEST: dict[int, float] = {}


def _median_time(fn, repeats: int) -> float:
    """Median wall time of ``repeats`` calls [s]; the best is kept in _BEST[id(fn)]."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    _BEST[id(fn)] = float(min(times))
    return float(np.median(times))


def one_step(repeats: int) -> None:
    params = NoiseParameters(grid=GRID, observers=OBSERVERS, sources=("jet_mixing",))
    model = NoiseModel(params)
    n_eval = GRID.count * model.f.size
    src = SourceState(x=3000.0, y=0.0, h=300.0, vx=99.0, vy=0.0, vh=14.0, phi=0.0,
                      theta=np.radians(10.0), psi=0.0, Mach=0.3, p_amb=97700.0, T_amb=286.2)
    counter = iter(range(10**9))

    def step():
        # a new height each call, so the propagation table is rebuilt as in a climb
        k = next(counter)
        model.step(0.1 * k, 0.1, SourceState(**{**src.__dict__, "h": src.h + 1e-3 * k}), JET)

    step()  # warm-up
    t_model = _median_time(step, repeats)
    t_model_best = _BEST[id(step)]

    spectrum = model.source_spectrum(src, JET)
    axis = body_x_axis(src.phi, src.theta, src.psi)
    st = kernel.tabulate_spectrum(spectrum, model.f.size, params.n_theta)
    d_max = float(np.max(np.hypot(model._corners[0] - src.x, model._corners[1] - src.y)))
    t_tables = _median_time(lambda: (kernel.tabulate_spectrum(spectrum, model.f.size, params.n_theta),
                                     kernel.tabulate_propagation(src.h, 1.2, d_max, model.propagation,
                                                                 params.n_distance)), repeats)
    pt = kernel.tabulate_propagation(src.h, 1.2, d_max, model.propagation, params.n_distance)
    gx, gy = GRID.points()
    gx32, gy32 = gx.astype(np.float32), gy.astype(np.float32)
    t_kernel = _median_time(lambda: kernel.grid_levels(gx32, gy32, 1.2, src.position, axis,
                                                       src.velocity, model.sound_speed, st, pt),
                            repeats)
    fast = kernel.grid_levels(gx32, gy32, 1.2, src.position, axis, src.velocity,
                              model.sound_speed, st, pt)
    direct_repeats = max(1, min(3, repeats))
    t_direct = _median_time(lambda: kernel.exact_levels(gx, gy, 1.2, src.position, axis,
                                                        src.velocity, spectrum, model.propagation),
                            direct_repeats)
    exact = kernel.exact_levels(gx, gy, 1.2, src.position, axis, src.velocity, spectrum,
                                model.propagation)
    from dataclasses import replace

    single = replace(model.propagation, n_sub=1)
    t_direct1 = _median_time(lambda: kernel.exact_levels(gx, gy, 1.2, src.position, axis,
                                                         src.velocity, spectrum, single),
                             direct_repeats)
    worst = float(np.max(np.abs(fast.LA - exact.LA)))
    print(f"grid {GRID.nx} x {GRID.ny} = {GRID.count} receivers x {model.f.size} bands "
          f"= {n_eval} evaluations per emission step; absorption ISO 9613-1, ground on "
          f"(sigma 200 kPa s/m2, {params.n_sub} sub-frequencies), Stone source, 2-core machine")
    print(f"  ours, full NoiseModel.step (tables + kernel + metrics + 8 observers): "
          f"{t_model * 1e3:8.1f} ms  -> {n_eval / t_model / 1e6:7.1f} million evaluations/s "
          f"(median of {repeats}; best {n_eval / t_model_best / 1e6:.1f} million/s)")
    print(f"     of which tables (source {params.n_theta} angles, propagation "
          f"{params.n_distance} distances): {t_tables * 1e3:6.1f} ms; kernel grid_levels alone: "
          f"{t_kernel * 1e3:6.1f} ms -> {n_eval / t_kernel / 1e6:7.1f} million/s")
    print(f"  direct numpy transcription of the exact model (exact_levels): "
          f"{t_direct * 1e3:8.1f} ms  -> {n_eval / t_direct / 1e6:7.1f} million evaluations/s "
          f"(median of {direct_repeats})")
    print(f"  direct with 1 frequency per band (no band average, not the model we use): "
          f"{t_direct1 * 1e3:8.1f} ms  -> {n_eval / t_direct1 / 1e6:7.1f} million evaluations/s")
    print(f"  speed-up ours/direct: {t_direct / t_model:5.1f}x; worst |LA ours - exact| over the "
          f"grid: {worst:.4f} dB")


def takeoff(repeats: int) -> None:
    dt = 0.5
    accel, v_climb, gamma, h_top = 3.0, 90.0, np.radians(8.0), 1500.0
    t_roll = v_climb / accel
    x_roll = 0.5 * accel * t_roll**2
    t_end = t_roll + h_top / (v_climb * np.sin(gamma))
    times = dt * np.arange(int(np.floor(t_end / dt)) + 1)

    def state(t):
        if t <= t_roll:
            v, x, h, th, vh = accel * t, 0.5 * accel * t * t, 0.0, 0.0, 0.0
            vx = v
        else:
            s = v_climb * (t - t_roll)
            x, h = x_roll + s * np.cos(gamma), s * np.sin(gamma)
            vx, vh, th = v_climb * np.cos(gamma), v_climb * np.sin(gamma), gamma
        return SourceState(x=x, y=0.0, h=h, vx=vx, vy=0.0, vh=vh, phi=0.0, theta=th, psi=0.0,
                           Mach=float(np.hypot(vx, vh)) / 340.3, p_amb=101325.0 - 12.0 * h,
                           T_amb=288.15 - 0.0065 * h)

    walls = []
    for _ in range(repeats):
        model = NoiseModel(NoiseParameters(grid=GRID, observers=OBSERVERS, sources=("jet_mixing",)))
        t0 = time.perf_counter()
        for t in times:
            model.step(float(t), dt, state(float(t)), JET)
        walls.append(time.perf_counter() - t0)
    wall = float(np.median(walls))
    r = model.result()
    print(f"take-off noise loop (SYNTHETIC trajectory, not the coupled take-off: ground roll "
          f"{t_roll:.0f} s + 8 deg climb to {h_top:.0f} m, constant jet), {times.size} emission "
          f"steps of {dt} s on {GRID.count} receivers:")
    print(f"  {wall:7.2f} s wall (median of {repeats}), {wall / times.size * 1e3:6.1f} ms per step; "
          f"LA_max range {r['LA_max'].min():.1f}..{r['LA_max'].max():.1f} dB, "
          f"SEL range {r['SEL'].min():.1f}..{r['SEL'].max():.1f} dB")


_FLIGHT_VARS = ("x", "y", "h", "vx", "vy", "vh", "phi", "theta", "psi", "Mach", "p_amb", "T_amb")
_JET_VARS = ("jet_velocity", "jet_T_total", "jet_T_static", "jet_density", "jet_area")


def _run_recorded(system, with_engine: bool):
    """Run ``system`` without its noise component; return (RunResult, wall s)."""
    from dataclasses import replace

    from orchestrator.master import simulate

    keep = ("flight", "engine") if with_engine else ("flight",)
    components = tuple(
        c if with_engine or c.name != "flight"
        else replace(c, parameters={**c.parameters, "thrust_source": "table"})
        for c in system.components if c.name in keep)
    connections = tuple(c for c in system.connections
                        if c.source in keep and c.target in keep)
    outputs = tuple(f"flight.{v}" for v in _FLIGHT_VARS)
    if with_engine:
        outputs += tuple(f"engine.{v}" for v in _JET_VARS)
    cut = tuple(c for c in system.settings.cut if c in connections)
    system = replace(system, components=components, connections=connections,
                     settings=replace(system.settings, outputs=outputs, cut=cut))
    t0 = time.perf_counter()
    run = simulate(system, progress=False)
    return run, time.perf_counter() - t0


def coupled_takeoff(scenario: Path):
    """Recorded take-off of the scenario: flight + engine FMUs run by the project's master
    (noise component removed); if that run fails, the flight FMU alone with its built-in
    Stevens & Lewis thrust (thrust_source = table) and the constant benchmark jet.
    Returns (t, flight dict, jet dict or None, noise step multiple, label) or a reason."""
    try:
        from orchestrator.scenario import load_scenario

        system = load_scenario(scenario)
    except Exception as exc:  # FMUs missing or not buildable: say why, use the synthetic one
        return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    noise = next((c for c in system.components if c.name == "noise"), None)
    multiple = noise.step_multiple if noise is not None else 1
    run, wall = _run_recorded(system, with_engine=True)
    label = "COUPLED F16Flight + F100Engine trajectory and jet"
    jet = None
    if run.status == "done":
        jet = {v: np.asarray(run.values[f"engine.{v}"], dtype=float) for v in _JET_VARS}
    else:
        print(f"coupled flight + engine run {run.status}: {run.message.splitlines()[0][:300]}")
        run, wall = _run_recorded(system, with_engine=False)
        if run.status != "done":
            return f"flight-only run {run.status}: {run.message.splitlines()[0][:300]}"
        label = ("F16Flight take-off trajectory (thrust_source = table, engine FMU run failed) "
                 "with the constant benchmark jet")
    flight = {v: np.asarray(run.values[f"flight.{v}"], dtype=float) for v in _FLIGHT_VARS}
    print(f"recorded take-off ({scenario.name}): {run.time.size} samples, "
          f"{run.time[-1]:.1f} s simulated in {wall:.1f} s wall (not counted below)")
    return np.asarray(run.time, dtype=float), flight, jet, multiple, label


def takeoff_coupled(scenario: Path, repeats: int) -> bool:
    """Noise loop over a recorded take-off; False if it could not be run."""
    got = coupled_takeoff(scenario)
    if isinstance(got, str):
        print(f"recorded take-off not available ({got}); only the synthetic one above")
        return False
    t, flight, jet, multiple, label = got
    idx = np.arange(multiple, t.size, multiple)  # noise emission samples, every multiple-th
    dt = float(t[multiple] - t[0])
    walls = []
    for _ in range(repeats):
        model = NoiseModel(NoiseParameters(grid=GRID, observers=OBSERVERS, sources=("jet_mixing",)))
        t0 = time.perf_counter()
        for k in idx:
            src = SourceState(**{v: float(flight[v][k]) for v in _FLIGHT_VARS})
            jet_k = JET if jet is None else JetState(**{v: float(jet[v][k]) for v in _JET_VARS})
            model.step(float(t[k]), dt, src, jet_k)
        walls.append(time.perf_counter() - t0)
    wall = float(np.median(walls))
    r = model.result()
    print(f"take-off noise loop ({label}, replayed through NoiseModel), {idx.size} emission "
          f"steps of {dt:.3g} s on {GRID.count} receivers:")
    print(f"  {wall:7.2f} s wall (median of {repeats}), {wall / idx.size * 1e3:6.1f} ms per step; "
          f"LA_max range {r['LA_max'].min():.1f}..{r['LA_max'].max():.1f} dB")
    return True


ENGINE_STATE = dict(fan_mass_flow=91.77, fan_stage_temperature_rise=42.82,
                    fan_tip_relative_Mach=1.556, fan_tip_tangential_Mach=1.492,
                    fan_design_tip_relative_Mach=1.58, fan_shaft_speed=1073.7,
                    combustor_mass_flow=44.22, combustor_T_in=798.7, combustor_T_out=1677.3,
                    combustor_pressure=2.186e6, turbine_design_temperature_drop=665.2,
                    nozzle_design_Mach=1.21, jet_fully_expanded_Mach=1.21)
ALL_SOURCES = "jet_mixing, jet_shock, fan, core, airframe"


def _load() -> str:
    import os

    return "load average %.2f %.2f %.2f" % os.getloadavg()


def _interleaved(fns: dict, repeats: int) -> dict:
    """Median wall time [s] of each function, the functions called in turn ``repeats`` times."""
    times = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) for k, v in times.items()}


def sources_kernel(repeats: int) -> None:
    """Figures of item 3 of the module docstring."""
    import numba

    from enoise.noise import compiled, metrics
    from enoise.noise.geometry import body_z_axis
    from enoise.noise.sources import AirframeState, EngineNoiseState, source_terms

    engine, airframe = EngineNoiseState(**ENGINE_STATE), AirframeState(flap=0.35, gear=1.0)
    src = SourceState(x=3000.0, y=0.0, h=300.0, vx=150.0, vy=0.0, vh=10.0, phi=0.05,
                      theta=0.12, psi=0.0, Mach=0.44, p_amb=99000.0, T_amb=286.0)
    print(f"all five sources (jet shock silent: fully expanded jet, as in the take-offs), "
          f"{_load()}, numba {numba.__version__}:")
    for spacing in (100.0, 50.0):
        grid = ReceiverGrid(-2000.0, 30000.0, -8000.0, 8000.0, spacing)
        params = NoiseParameters(grid=grid, sources=ALL_SOURCES)
        model = NoiseModel(params)
        terms = source_terms(params.sources, model.f, src, JET, engine, airframe)
        st = kernel.tabulate_source_terms(terms, 5, model.f.size, params.n_theta)
        pt = model._propagation_table(src)
        ax = body_x_axis(src.phi, src.theta, src.psi)
        az = body_z_axis(src.phi, src.theta, src.psi)
        gx, gy = model._grid_x, model._grid_y
        n = gx.size
        n_eval = n * model.f.size
        inputs = kernel.compiled_inputs(1.2, src.position, ax, az, src.velocity,
                                        model.sound_speed, st, pt, params.far_field_distance)
        total, phase = metrics.GridMetrics(n), metrics.GridMetrics(n)
        rows, per_source = metrics.energy_rows(5, n)
        near = np.zeros(n, dtype=bool)
        c = model.sound_speed

        def fused():
            compiled.source_step(gx, gy, *inputs.args(), 1.0, 0.1, 1.0 / c, 1e-10, total.rows,
                                 phase.rows, rows, near, np.empty(0))

        def reference():
            lv = kernel.grid_source_levels(gx, gy, 1.2, src.position, ax, az, src.velocity, c,
                                           st, pt, block=params.block,
                                           far_field_distance=params.far_field_distance)
            total.update(1.0, 0.1, lv.LA, lv.r1, lv.doppler, c)
            phase.update(1.0, 0.1, lv.LA, lv.r1, lv.doppler, c)
            for k, acc in enumerate(per_source):
                acc.update(1.0, 0.1, lv.energy[k], lv.r1, lv.doppler, c)

        fused()
        med = _interleaved({"reference": reference, "compiled": fused}, repeats)
        print(f"  {grid.nx} x {grid.ny} = {n} receivers ({spacing:g} m) x {model.f.size} bands, "
              f"{len(inputs.term_source)} active terms, kernel + metric updates (total, phase, "
              f"5 sources), median of {repeats}:")
        for k, v in med.items():
            print(f"    {k:20s}: {v * 1e3:7.1f} ms -> {n_eval / v / 1e6:7.1f} million "
                  f"evaluations/s ({med['reference'] / v:4.2f}x reference)")
        steps = {}
        for kern in ("reference", "compiled"):
            for sources in ("jet_mixing", ALL_SOURCES):
                m = NoiseModel(NoiseParameters(grid=grid, sources=sources, kernel=kern,
                                               observers=OBSERVERS, receiver_lines=(1000.0,)))
                counter = iter(range(10**9))

                def step(m=m, counter=counter):
                    k = next(counter)
                    m.step(0.1 * k, 0.1, SourceState(**{**src.__dict__, "h": src.h + 1e-2 * k}),
                           JET, engine=engine, airframe=airframe)
                step()
                steps[(kern, sources)] = step
        med = _interleaved(steps, repeats)
        print(f"  NoiseModel.step (source and propagation tables, kernel, metrics, 8 exact "
              f"observers, 1 receiver line), ms per step, median of {repeats}:")
        for kern in ("reference", "compiled"):
            jet, allsrc = med[(kern, "jet_mixing")], med[(kern, ALL_SOURCES)]
            print(f"    kernel = {kern:9s}: jet mixing only {jet * 1e3:7.1f}, all five sources "
                  f"{allsrc * 1e3:7.1f} (all/jet {allsrc / jet:4.2f}, +{(allsrc - jet) * 1e3:.1f} ms)")


_CACHE_CHILD = """
import time
t0 = time.perf_counter()
import numpy as np
from enoise.noise import compiled, metrics
n = 1000
x = np.linspace(0.0, 1000.0, n, dtype=np.float32)
table = np.zeros((4, 1), dtype=np.float32)
geo = np.array([0, 0, -100.0, 1, 0, 0, 0, 0, -1, 0.3, 0, 0, 30, 0, 1 / np.pi, 0.02, 1, 1.0])
t1 = time.perf_counter()
compiled.source_step(x, x, geo, table, 2, 2, np.zeros(1, np.int64), np.full(1, 2.0), False, 1,
                     0.0, 0.1, 1 / 340.0, 1e-10, metrics.GridMetrics(n).rows,
                     metrics.GridMetrics(n).rows, np.zeros((3, 1, n)), np.zeros(n, bool),
                     np.empty(0))
print(t1 - t0, time.perf_counter() - t1)
"""


def compile_cache() -> None:
    """Figures of item 4 of the module docstring."""
    import os
    import subprocess
    import tempfile

    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory(prefix="bench-numba-cache-") as tmp:
        env = {**os.environ, "ENOISE_NUMBA_CACHE_DIR": tmp, "PYTHONPATH": str(root)}
        rows = []
        for label in ("empty cache (compile)", "cache filled (load)", "cache filled (load)"):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-c", _CACHE_CHILD], env=env, cwd=tmp,
                               capture_output=True, text=True)
            wall = time.perf_counter() - t0
            if r.returncode:
                print(f"compile-cache child failed: {r.stderr[-500:]}")
                return
            imp, call = (float(v) for v in r.stdout.split())
            rows.append((label, wall, imp, call))
    print(f"compile cache of enoise.noise.compiled ({_load()}):")
    for label, wall, imp, call in rows:
        print(f"  {label:22s}: first source_step call {call:6.2f} s (import numpy + numba + "
              f"module {imp:5.2f} s; process {wall:5.2f} s)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7, help="repeats of the one-step timings")
    ap.add_argument("--takeoff-repeats", type=int, default=1, help="repeats of the take-off loop")
    ap.add_argument("--coupled", type=Path, default=None, metavar="SCENARIO",
                    help="also replay a coupled take-off of this scenario (e.g. "
                         "scenarios/takeoff.toml) through the noise loop")
    ap.add_argument("--no-sources", action="store_true", help="skip the all-sources figures")
    ap.add_argument("--no-takeoff", action="store_true", help="skip the synthetic take-off loop")
    ap.add_argument("--no-one-step", action="store_true", help="skip the jet-only one-step figures")
    ap.add_argument("--compile-cache", action="store_true",
                    help="also time compilation and cache load of the compiled kernel")
    args = ap.parse_args(argv)
    if not args.no_one_step:
        one_step(args.repeats)
    if not args.no_sources:
        sources_kernel(args.repeats)
    if args.compile_cache:
        compile_cache()
    if not args.no_takeoff:
        takeoff(args.takeoff_repeats)
    if args.coupled is not None:
        takeoff_coupled(args.coupled, args.takeoff_repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
