"""Master (orchestrator/master.py) on the demonstration system (fmus/demo/), real FMUs via fmpy.

Reference: the closed-form closed-loop solution enoise.demo_system.analytic_solution (eq. 4),
and the exact per-step solutions (eq. 5, 6) for step-level checks.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from enoise.demo_system import DemoParameters, actuator_step, analytic_solution, equilibrium
from enoise.errors import ScenarioError
from orchestrator.demo import demo_system
from orchestrator.master import run_cases, simulate
from orchestrator.system import Connection

P = DemoParameters()


def _simulate_isolated(system, result_dir, isolated: bool = True):
    """simulate() in a worker process (run_cases) when the FMU will raise: pythonfmu turns the
    exception into fmi2Fatal and that instance must stay allocated; keep such instances out of
    the long-lived pytest process."""
    if not isolated:
        return simulate(system, result_dir=result_dir, progress=False)
    return run_cases([system], [result_dir])[0]


def _max_error(result) -> float:
    exact = analytic_solution(result.time, P)
    return float(np.max(np.abs(result["plant.x"] - exact[:, 0])))


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_first_order_convergence(demo_fmus, scheme):
    """Both schemes are first order (zero-order hold coupling, exact sub-models): the max
    position error against the analytic solution (eq. 4) over 0..4 s halves as h halves.
    Observed order log2(e_h / e_h/2) must lie in [0.9, 1.1]; the error at h = 0.01 s must be
    below 2 % of the equilibrium position (a gross coupling bug gives O(1) errors)."""
    errors = []
    for h in (0.02, 0.01, 0.005):
        r = simulate(demo_system(demo_fmus, scheme=scheme, step=h, stop=4.0), progress=False)
        assert r.status == "done", r.message
        assert r.time[-1] == pytest.approx(4.0, abs=1e-12)
        errors.append(_max_error(r))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(scheme, "errors", errors, "orders", orders)
    assert np.all((orders > 0.9) & (orders < 1.1)), (errors, orders)
    assert errors[1] < 0.02 * equilibrium(P)[0]


def test_gauss_seidel_beats_jacobi_and_order_is_stated(demo_fmus):
    """Gauss-Seidel uses the plant's new position in the actuator within a step, so its error
    constant is smaller than Jacobi's (both first order); the automatic loop cut is stated."""
    gs = simulate(demo_system(demo_fmus, "gauss-seidel", 0.01, 4.0), progress=False)
    ja = simulate(demo_system(demo_fmus, "jacobi", 0.01, 4.0), progress=False)
    assert _max_error(gs) < _max_error(ja)
    assert gs.metadata["order"] == ["plant", "actuator", "observer"]
    assert gs.metadata["automatic_cut"] == ["actuator.force -> plant.force"]
    assert any("cut automatically" in line for line in gs.log)


def test_declared_cut_sets_the_order(demo_fmus):
    """A declared Settings.cut edge replaces the automatic choice: cutting plant.x -> actuator.x
    makes the actuator step first, and the result stays within 2 % of x_eq of the exact
    solution eq. (4) (the order of the schemes is measured in test_first_order_convergence)."""
    cut = (Connection("plant", "x", "actuator", "x"),)
    r = simulate(demo_system(demo_fmus, step=0.01, stop=2.0, cut=cut), progress=False)
    assert r.metadata["order"] == ["actuator", "plant", "observer"]
    assert r.metadata["automatic_cut"] == []
    assert _max_error(r) < 0.02 * equilibrium(P)[0]


def test_time_grid_is_not_accumulated(demo_fmus):
    """t_n = start + n h exactly (no accumulated rounding): with h = 0.1 s, 30 steps,
    time equals 0.1 * arange(31) bit for bit."""
    r = simulate(demo_system(demo_fmus, step=0.1, stop=3.0), progress=False)
    assert np.array_equal(r.time, 0.0 + 0.1 * np.arange(31))


def test_jacobi_copies_post_init_outputs_before_first_step(demo_fmus):
    """Jacobi: the actuator's first step must see the plant's post-initialisation position
    x0 = 0.5 m (not its input's start value 0): force(h) = eq. (5) with x = 0.5, to 1e-12."""
    h = 0.01
    r = simulate(demo_system(demo_fmus, "jacobi", h, 0.1, parameters={"plant": {"x0": 0.5}}), progress=False)
    expected = actuator_step(0.0, 0.5, h, P.gain, P.time_constant, P.x_ref)
    assert r["actuator.force"][1] == pytest.approx(expected, rel=1e-12)
    assert r["plant.x"][0] == 0.5
    p = DemoParameters(x0=0.5)
    assert abs(r["plant.x"][-1] - analytic_solution([0.1], p)[0, 0]) < 0.01


def test_multi_rate(demo_fmus):
    """Actuator at step multiple 2: it steps with 2h and its output, which belongs to
    t_n + 2h, is published at that point and held in between (force at odd rows equals the
    previous row); the run stays first order against eq. (4) (orders in [0.9, 1.1])."""
    errors = []
    for h in (0.01, 0.005, 0.0025):
        r = simulate(demo_system(demo_fmus, step=h, stop=2.0, step_multiples={"actuator": 2}), progress=False)
        assert r.status == "done", r.message
        f = r["actuator.force"]
        assert np.array_equal(f[2::2][:-1], f[3::2][: len(f[2::2]) - 1])  # held on odd rows
        assert not np.array_equal(f[1::2], f[2::2][: len(f[1::2])])  # and changes at even ones
        errors.append(_max_error(r))
    # first actuator step (n = 0, after the plant in Gauss-Seidel order, so with x(h)) covers
    # 2h: its force at row 2 must equal eq. (5) with step 2h; row 1 still holds F0 = 0.
    r = simulate(demo_system(demo_fmus, step=0.01, stop=0.04, step_multiples={"actuator": 2}), progress=False)
    x_h = r["plant.x"][1]
    assert r["actuator.force"][2] == pytest.approx(actuator_step(0.0, x_h, 0.02, P.gain, P.time_constant, P.x_ref), rel=1e-12)
    assert r["actuator.force"][1] == 0.0
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 0.9) & (orders < 1.1)), (errors, orders)


def test_step_multiple_must_divide_the_run(demo_fmus):
    """A step multiple that does not divide the number of steps is bad input (ScenarioError)."""
    with pytest.raises(ScenarioError, match="does not divide"):
        simulate(demo_system(demo_fmus, step=0.01, stop=0.05, step_multiples={"actuator": 2}), progress=False)


def test_stop_condition(demo_fmus, tmp_path):
    """stop_when observer.settled: the run ends at the first communication point where the
    observer reports settled (|x - x_eq| <= 0.02 m, |v| <= 0.02 m/s), before the stop time;
    the analytic solution (eq. 4) enters the same band within 0.1 s of that time."""
    h = 0.005
    sysm = demo_system(demo_fmus, step=h, stop=20.0, stop_when="observer.settled")
    r = simulate(sysm, result_dir=tmp_path / "run", progress=False)
    assert r.status == "done"
    assert r.time[-1] < 20.0
    settled = r["observer.settled"]
    assert settled[-1] == 1.0 and np.all(settled[:-1] == 0.0)
    assert "became true" in r.message
    t = np.arange(0.0, 20.0, h / 10)
    ex = analytic_solution(t, P)
    x_eq = equilibrium(P)[0]
    inside = (np.abs(ex[:, 0] - x_eq) <= 0.02) & (np.abs(ex[:, 1]) <= 0.02)
    t_settle = t[np.argmax(inside)]
    assert abs(r.time[-1] - t_settle) < 0.1, (r.time[-1], t_settle)
    meta = json.loads((tmp_path / "run" / "metadata.json").read_text())
    assert meta["status"] == "done" and meta["end_time"] == pytest.approx(r.time[-1])


@pytest.mark.parametrize(
    "fault, status_text",
    [("error", "fmi2Fatal"), ("discard", "fmi2Discard"), ("nan", "non-finite output force=nan")],
)
def test_fmu_failure_stops_run_and_keeps_results(demo_fmus, tmp_path, fault, status_text):
    """An FMU error (exception in do_step), discard (do_step False) or NaN output at t = 0.5 s
    stops the run: status failed, message names instance, time, status and last inputs;
    rows up to the last completed communication point are kept and written."""
    h = 0.01
    sysm = demo_system(demo_fmus, step=h, stop=2.0,
                       parameters={"actuator": {"fault": fault, "fault_time": 0.5}})
    r = _simulate_isolated(sysm, tmp_path / "run", isolated=fault == "error")
    assert r.status == "failed"
    assert "actuator" in r.message and status_text in r.message
    assert "t = 0.5" in r.message or "t = 0.51" in r.message
    assert "last inputs: x=" in r.message
    if fault == "error":
        assert "injected fault 'error'" in r.message  # the FMU's own log message
    # results up to the failing step (GS: plant already stepped to 0.51 before the actuator failed,
    # but the row at 0.51 is incomplete and is not recorded)
    assert r.time[-1] == pytest.approx(0.5)
    assert np.all(np.isfinite(r["plant.x"]))
    meta = json.loads((tmp_path / "run" / "metadata.json").read_text())
    assert meta["status"] == "failed" and status_text.split()[0] in meta["message"]
    data = np.load(tmp_path / "run" / "timeseries.npz")
    assert len(data["time"]) == len(r.time)


def test_parameter_out_of_range_fails_in_initialisation(demo_fmus):
    """mass = -1 kg is rejected by the plant in exit_initialization_mode: failed, message
    names the instance, the FMI call and the parameter with its value and range."""
    r = _simulate_isolated(demo_system(demo_fmus, parameters={"plant": {"mass": -1.0}}), None)
    assert r.status == "failed"
    assert "plant" in r.message and "fmi2ExitInitializationMode" in r.message
    assert "mass = -1.0" in r.message and "(0, inf)" in r.message


def test_interrupt_keeps_results(demo_fmus, tmp_path):
    """A KeyboardInterrupt during the loop (injected from the step callback at step 30)
    ends the run as interrupted with rows 0..30 kept and written; FMUs are terminated
    (the observer writes its file)."""

    def cb(n, t):
        if n == 30:
            raise KeyboardInterrupt

    sysm = demo_system(demo_fmus, step=0.01, stop=2.0,
                       parameters={"observer": {"result_path": "observer.npz"}})
    r = simulate(sysm, result_dir=tmp_path / "run", progress=False, step_callback=cb)
    assert r.status == "interrupted"
    assert len(r.time) == 31 and r.time[-1] == pytest.approx(0.30)
    meta = json.loads((tmp_path / "run" / "metadata.json").read_text())
    assert meta["status"] == "interrupted"
    obs = np.load(tmp_path / "run" / "observer.npz")
    assert len(obs["time"]) == 30


def test_result_folder_contents(demo_fmus, tmp_path):
    """timeseries.csv and .npz hold the same numbers (17 digits), metadata.json names the FMUs
    with their sha256, the scheme, step and status; the observer's relative result_path is
    written inside the result folder and its samples equal the recorded plant.x (GS)."""
    import hashlib

    sysm = demo_system(demo_fmus, step=0.01, stop=1.0,
                       parameters={"observer": {"result_path": "sub/observer.npz"}})
    r = simulate(sysm, result_dir=tmp_path / "run", progress=False)
    run = tmp_path / "run"
    assert sorted(p.name for p in run.iterdir()) == ["metadata.json", "sub", "timeseries.csv", "timeseries.npz"]
    from enoise.results import read_csv

    csv = read_csv(run / "timeseries.csv")
    npz = np.load(run / "timeseries.npz")
    assert set(csv) == set(npz.files) == {"time", *r.values}
    for k in csv:
        np.testing.assert_array_equal(csv[k], npz[k])
    meta = json.loads((run / "metadata.json").read_text())
    assert meta["scheme"] == "gauss-seidel" and meta["step"] == 0.01 and meta["status"] == "done"
    sha = hashlib.sha256(demo_fmus["DemoPlant"].read_bytes()).hexdigest()
    assert meta["fmus"]["plant"]["sha256"] == sha
    assert meta["variables"]["plant.x"]["unit"] == "m"
    assert meta["package"]["name"] == "enoise" and meta["package"]["version"]
    obs = np.load(run / "sub" / "observer.npz")
    np.testing.assert_array_equal(obs["x"], r["plant.x"][1:])


def test_invalid_system_reports_every_problem(demo_fmus, tmp_path):
    """Bad input is found before any FMU is instantiated and reported all at once: unknown
    parameter, wrong parameter type, unknown connection variable, escaping output path,
    non-Boolean stop condition, fractional step count, connection between different units,
    an input fed twice."""
    from orchestrator.system import Settings, System

    base = demo_system(demo_fmus, parameters={
        "plant": {"masss": 1.0, "stiffness": "stiff"},
        "observer": {"result_path": "../../escape.npz"},
    })
    conns = base.connections + (Connection("plant", "nope", "observer", "x"),
                                Connection("plant", "v", "actuator", "x"))
    bad = System(base.components, conns, Settings(stop=1.0, step=0.3, stop_when="plant.x"))
    with pytest.raises(ScenarioError) as info:
        simulate(bad, result_dir=tmp_path / "run", progress=False)
    text = "\n".join(info.value.problems)
    for needle in ("'masss'", "plant.stiffness = 'stiff': 'plant.stiffness' is a Real, expected integer or number",
                   "'plant' has no output 'nope'", "outside the result folder",
                   "settings.stop_when = 'plant.x': must name a Boolean output", "not a whole number of steps",
                   "incompatible units m/s -> m", "input actuator.x is fed by two connections"):
        assert needle in text, (needle, text)
    assert not (tmp_path / "run").exists()


def test_suffixed_parameter_converted_to_si(demo_fmus):
    """x0_ft = 1 is converted to x0 = 0.3048 m (international foot, exact)."""
    r = simulate(demo_system(demo_fmus, stop=0.1, parameters={"plant": {"x0_ft": 1.0}}), progress=False)
    assert r["plant.x"][0] == pytest.approx(0.3048, rel=1e-15)
    assert math.isclose(r["plant.x"][0], 0.3048)


def test_long_run_record_grows(demo_fmus):
    """5000 steps (more than the initial 4096-row record): every row is kept and the run
    matches eq. (4) to 1e-3 m (first-order error at h = 1 ms is about 4e-4 m)."""
    r = simulate(demo_system(demo_fmus, step=0.001, stop=5.0), progress=False)
    assert len(r.time) == 5001 and r.time[-1] == pytest.approx(5.0)
    assert _max_error(r) < 1e-3


def test_gauss_seidel_order_follows_the_graph():
    """Dependency order comes from the connections, not the declaration order: the E-NoiSE
    chain flight -> engine -> noise with the thrust loop cut at engine.thrust -> flight.thrust
    (the built-in system's declared cut) gives flight, engine, noise and no automatic cut."""
    from orchestrator.master import gauss_seidel_order

    conns = [Connection("flight", "throttle", "engine", "throttle"),
             Connection("engine", "thrust", "flight", "thrust"),
             Connection("engine", "jet_velocity", "noise", "jet_velocity"),
             Connection("flight", "x", "noise", "x")]
    order, auto, _ = gauss_seidel_order(["noise", "engine", "flight"], conns, cut=[conns[1]])
    assert order == ["flight", "engine", "noise"] and auto == []
    order, auto, log = gauss_seidel_order(["noise", "engine", "flight"], conns)
    assert order == ["engine", "flight", "noise"] and auto == [conns[0]]
    assert "loop among {engine, flight}" in log[0] and "flight.throttle -> engine.throttle" in log[0]
    # a consumer of the loop (noise) declared first and fed once is never where the loop is cut
    conns2 = [Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u"), Connection("b", "z", "c", "u")]
    order, auto, _ = gauss_seidel_order(["c", "b", "a"], conns2)
    assert order == ["b", "c", "a"] and auto == [conns2[0]]


def test_two_different_fmus_with_one_identifier_rejected(demo_fmus, tmp_path):
    """Two different pythonfmu FMUs with the same model identifier would share one Python
    module in the process: rejected before instantiation. The same FMU file used
    by two instances is fine."""
    import dataclasses
    import shutil
    import zipfile

    other = tmp_path / "DemoObserver.fmu"
    with zipfile.ZipFile(demo_fmus["DemoObserver"]) as src, zipfile.ZipFile(other, "w") as dst:
        for item in src.infolist():
            dst.writestr(item, src.read(item.filename))
        dst.writestr("resources/extra.txt", "different file")
    base = demo_system(demo_fmus, stop=0.1)
    twin = dataclasses.replace(base.components[2], name="observer2", fmu=other)
    bad = dataclasses.replace(base, components=base.components + (twin,))
    with pytest.raises(ScenarioError, match="same model identifier 'DemoObserver'"):
        simulate(bad, progress=False)
    shutil.copy(demo_fmus["DemoObserver"], other)
    same = dataclasses.replace(base, components=base.components + (dataclasses.replace(twin, fmu=other),),
                               connections=base.connections + (Connection("plant", "x", "observer2", "x"),))
    r = simulate(same, progress=False)
    assert r.status == "done", r.message
