"""F100 compiled kernels (enoise/engine/_jit.py): the numba-compiled residuals and
Newton-Broyden solver against the same source run by the Python interpreter, against the
generic Python solver off_design.newton and against numpy's linear solver; determinism;
compilation without a writable cache folder.

References: the interpreted source of each kernel (``kernel.py_func``, the register_jitable
callees then run as Python), off_design.newton with numpy.linalg.solve (an independent
implementation of the same iteration), numpy.linalg.solve (LAPACK dgesv).
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from enoise.atmosphere import state
from enoise.engine import off_design as od
from enoise.engine import transient as tr
from enoise.engine.engine import F100Engine

ROOT = Path(__file__).resolve().parents[3]

#: Operating points (throttle, Mach, altitude [m]) across the envelope: idle, part power,
#: military, maximum, sea level to 12 km.
POINTS = [(0.0, 0.0, 0.0), (0.3, 0.4, 3000.0), (0.6, 0.8, 9000.0), (0.77, 0.0, 0.0),
          (1.0, 0.9, 12000.0), (0.05, 0.6, 11000.0)]


@pytest.fixture(scope="module")
def engine():
    return F100Engine()


def _condition(eng, throttle, mach, h):
    T, p, _, _ = state(h)
    o = eng.steady(throttle, mach, h, float(p), float(T))
    assert o.converged, o.message
    br = eng.installed
    return br.solver.x.copy(), br.solver_oc, br.solver.control


def test_compiled_residuals_equal_interpreted_source(engine):
    """evaluate_kernel compiled and the same source interpreted by Python agree to 1e-13
    relative (IEEE arithmetic in the same order, no fast-math) on all 84 residuals and
    station values, at converged points and at perturbed (non-converged) iterates, in the
    steady and the transient form."""
    data = engine.gg.kernel_data
    worst = 0.0
    for pt in POINTS:
        x, oc, _ = _condition(engine, *pt)
        oa = np.array(oc)
        for dx in (0.0, 0.01, -0.02):
            xp = x * (1.0 + dx)
            for transient, n1, n2 in ((False, 0.0, 0.0), (True, 0.95, 0.97)):
                a = np.full(od.N_RESIDUALS + od.N_STATIONS, np.nan)
                b = a.copy()
                od.evaluate_kernel(xp, oa, transient, n1, n2, data, a)
                od.evaluate_kernel.py_func(xp, oa, transient, n1, n2, data, b)
                assert np.all(np.isfinite(b))
                rel = np.abs(a - b) / np.maximum(np.abs(b), 1e-300)
                worst = max(worst, float(rel.max()))
    print(f"\nworst relative difference compiled / interpreted: {worst:.2e}")
    assert worst < 1e-13


def test_compiled_freestream_total_equals_interpreted_source():
    """inlet.freestream_total_compiled (what the engine's boundary conditions call) against
    the interpreted freestream_total: Tt0, Pt0, V0 identical floats from Mach 0 to 2 and
    -60 to +50 C. Reference: the Python source; tolerance: none."""
    from enoise.engine.inlet import freestream_total, freestream_total_compiled

    for mach in np.linspace(0.0, 2.0, 21):
        for T0 in (213.15, 250.0, 288.15, 323.15):
            for p0 in (19330.0, 101325.0):
                assert freestream_total_compiled(T0, p0, mach) == freestream_total(T0, p0, mach)

def test_compiled_newton_matches_python_newton(engine):
    """newton_kernel and off_design.newton (numpy.linalg.solve) from the design point without
    a Jacobian converge to the same match: unknowns within 1e-8 (the residual tolerance 1e-10
    times the Jacobian's conditioning), both to max |residual| < 1e-10."""
    gg = engine.gg
    for pt in POINTS:
        x_ref, oc, control = _condition(engine, *pt)
        fun = lambda x: gg.steady_residual(x, oc, control)  # noqa: E731
        xa, _, ok_a, res_a, _ = od.newton(fun, gg.x_design, None, max_step=od._MAX_STEP,
                                          lower=od._LOWER, upper=od._UPPER)
        xb, _, ok_b, res_b, _ = od.solve_system(gg, control, gg.x_design, None, oc,
                                                max_step=od._MAX_STEP, lower=od._LOWER,
                                                upper=od._UPPER)
        if not ok_a:   # points the direct cold solve misses (the solver continues from design)
            continue
        assert ok_b and res_a < 1e-10 and res_b < 1e-10
        np.testing.assert_allclose(xb, xa, rtol=0.0, atol=1e-8)
        np.testing.assert_allclose(xb, x_ref, rtol=0.0, atol=1e-8)


def test_solve_with_stations_equals_solve_then_evaluate(engine):
    """solve_system_with_stations (one compiled call) against solve_system followed by
    GasGenerator.evaluate(full=True) at its solution, steady at every operating point and
    the transient gas path at 95 % of the spool speeds: the same unknowns, residuals and
    stations, identical floats. Reference: the two-call form; tolerance: none."""
    gg = engine.gg
    for pt in POINTS:
        x_ref, oc, control = _condition(engine, *pt)
        kw = dict(max_step=od._MAX_STEP, lower=od._LOWER, upper=od._UPPER)
        x, J, ok, res, n = od.solve_system(gg, control, x_ref, None, oc, **kw)
        x2, J2, ok2, res2, n2, r2, st2 = od.solve_system_with_stations(gg, control, x_ref, None,
                                                                        oc, **kw)
        r, st = gg.evaluate(x, oc, full=True)
        assert np.array_equal(x, x2) and (ok, res, n) == (ok2, res2, n2)
        assert r == r2 and st == st2
        x6 = np.array([x_ref[1], x_ref[3], x_ref[4], x_ref[5], x_ref[6], x_ref[7], x_ref[8]])
        n1, n2, wf = 0.95, 0.95, st["Wf"]
        kw = dict(max_step=tr._MAX_STEP6, lower=tr._LOWER6, upper=tr._UPPER6)
        y, _, ok, res, n = od.solve_system(gg, od.SYSTEM_TRANSIENT, x6, None, oc, n1, n2, wf, **kw)
        y2, _, ok2, res2, n_2, r2, st2 = od.solve_system_with_stations(
            gg, od.SYSTEM_TRANSIENT, x6, None, oc, n1, n2, wf, **kw)
        x8 = (0.0, y[0], 0.0, y[1], y[2], y[3], y[4], y[5], y[6])
        r, st = gg.evaluate(x8, oc, (n1, n2), full=True)
        assert np.array_equal(y, y2) and (ok, res, n) == (ok2, res2, n_2)
        assert r == r2 and st == st2


def test_linear_solver_against_numpy():
    """_solve_linear (partial pivoting) solves 9x9 systems like numpy.linalg.solve to 1e-12
    relative (condition numbers < 1e3 here) and flags an exactly singular matrix."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        A = rng.normal(size=(9, 9)) + 4.0 * np.eye(9)
        b = rng.normal(size=9)
        x, ok = od._solve_linear(A, b)
        assert ok
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-12, atol=1e-13)
    A = np.ones((3, 3))
    _, ok = od._solve_linear(A, np.ones(3))
    assert not ok


def test_transient_bit_identical_run_to_run():
    """Two fresh engines through the same throttle transient (0.3 -> 1.0 -> 0.1, 4 s in 0.025 s
    steps at sea level) give bit-identical outputs."""
    T, p, _, _ = state(0.0)
    runs = []
    for _ in range(2):
        eng = F100Engine()
        eng.start_transient(0.3, 0.0, 0.0, float(p), float(T))
        out = []
        for k in range(160):
            thr = 1.0 if k < 80 else 0.1
            o = eng.advance(0.025, thr, 0.0, 0.0, float(p), float(T))
            assert o.converged, o.message
            out.append((o.thrust, o.fuel_flow, o.N1, o.N2, o.T4, o.jet_velocity))
        runs.append(np.array(out))
    assert np.array_equal(runs[0], runs[1])


_CHILD = """
import sys
sys.path.insert(0, sys.argv[1])
from enoise.engine import _jit
from enoise.engine.engine import F100Engine
o = F100Engine().steady(0.6, 0.5, 2000.0, 79495.2, 275.15)
print(_jit._CACHE_DIR, repr(o.thrust), repr(o.fuel_flow))
"""


@pytest.mark.slow
def test_kernels_compile_without_writable_cache(tmp_path):
    """With no writable cache folder (here the cache path lies under a regular file, which no
    user can create folders in; as for an FMU run where nothing may be written) the kernels
    compile in memory, nothing is written, and the operating point is bit-identical to the
    cached kernels' (same machine code)."""
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    env = dict(os.environ, ENOISE_NUMBA_CACHE_DIR=str(blocker / "cache"))
    a = subprocess.run([sys.executable, "-c", _CHILD, str(ROOT)], env=env, capture_output=True,
                       text=True, timeout=900)
    assert a.returncode == 0, a.stderr
    b = subprocess.run([sys.executable, "-c", _CHILD, str(ROOT)], capture_output=True, text=True,
                       timeout=900)
    assert b.returncode == 0, b.stderr
    ca, *va = a.stdout.split()
    cb, *vb = b.stdout.split()
    assert ca == "None" and cb != "None"
    assert va == vb
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"] and blocker.is_file()
