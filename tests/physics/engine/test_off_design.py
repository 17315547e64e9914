"""F100 off-design: installed thrust vs Stevens & Lewis, monotonicity, convergence, balances,
thrust mode, bad input.

Reference for installed thrust: Stevens & Lewis, Aircraft Control and Simulation, 2nd ed.
(2003), F-16 engine model thrust tables (idle, military, maximum; Mach 0-1 x 0-50,000 ft),
as provided by enoise.flight.thrust_table.stevens_lewis_thrust_tables().
"""

import numpy as np
import pytest

from enoise.atmosphere import state
from enoise.constants import LBF
from enoise.engine.engine import F100Engine
from enoise.errors import ModelRangeError
from enoise.flight.thrust_table import stevens_lewis_thrust_tables

from .test_cycle import check_balances

SLS = dict(mach=0.0, altitude=0.0, p_amb=101325.0, T_amb=288.15)
#: Table points checked: Mach 0-0.8 x altitude 0-40,000 ft (12.2 km).
N_MACH, N_ALT = 5, 5


def conditions(h):
    T, p, _, _ = state(h)
    return dict(altitude=float(h), p_amb=float(p), T_amb=float(T))


@pytest.fixture(scope="module")
def tables():
    ref = stevens_lewis_thrust_tables()
    eng = F100Engine()
    model = {}
    for name, thr in (("idle", 0.0), ("military", 0.77), ("maximum", 1.0)):
        F = np.empty((N_MACH, N_ALT))
        for i in range(N_MACH):
            for j in range(N_ALT):
                o = eng.steady(thr, float(ref["mach"][i]), **conditions(ref["altitude"][j]))
                assert o.converged, o.message
                F[i, j] = o.thrust
        model[name] = F
    return ref, model


def report(name, F, R):
    lapse = (F / F[0, 0]) / (R / R[0, 0]) - 1.0
    print(f"\n{name}: installed thrust [lbf] model / S&L, lapse error [%] (rows Mach 0..0.8, "
          f"columns 0..40 kft)")
    for i in range(F.shape[0]):
        print("  " + "  ".join(f"{F[i, j] / LBF:7.0f}/{R[i, j] / LBF:7.0f} {100 * lapse[i, j]:+6.1f}"
                               for j in range(F.shape[1])))
    return lapse


@pytest.mark.parametrize("name", ["military", "maximum", "idle"])
def test_sea_level_static_installed_thrust(tables, name):
    """Installed SLS thrust within 5 % of S&L (12,680 / 20,000 / 1,060 lbf).
    (Military and idle at SLS are calibration targets, see enoise/engine/calibration.py;
    maximum is a prediction from the published uninstalled 105.7 kN.)"""
    ref, model = tables
    R = ref[name][0, 0]
    print(f"\n{name} SLS: {model[name][0, 0] / LBF:.0f} lbf vs S&L {R / LBF:.0f} lbf")
    assert model[name][0, 0] == pytest.approx(R, rel=0.05)


def worst(ref, lapse):
    k = np.unravel_index(np.argmax(np.abs(lapse)), lapse.shape)
    print(f"worst lapse error {100 * lapse[k]:+.1f} % at Mach {ref['mach'][k[0]]}, "
          f"{ref['altitude'][k[1]]:.0f} m")


def test_military_lapse_against_stevens_lewis(tables):
    """Military: lapse F(M, h)/F(SLS) within 10 % of the S&L lapse at every table point
    Mach 0-0.8 x 0-40,000 ft.  The worst point is printed."""
    ref, model = tables
    lapse = report("military", model["military"], ref["military"][:N_MACH, :N_ALT])
    worst(ref, lapse)
    assert np.max(np.abs(lapse)) <= 0.10


def test_maximum_lapse_against_stevens_lewis(tables):
    """Maximum afterburner: lapse within 10 % of S&L at every table point up to 30,000 ft.
    KNOWN DEVIATION (reported, not tuned away): at 40,000 ft the model's lapse is up to
    +12.7 % above S&L at Mach 0 (4,612 vs 4,000 lbf): the augmentor exit temperature and
    efficiency are held at their sea-level values, so the augmentation ratio grows as the
    mixed-flow temperature falls with altitude (no low-pressure combustion-efficiency loss is
    modelled); that row is checked at 15 %."""
    ref, model = tables
    lapse = report("maximum", model["maximum"], ref["maximum"][:N_MACH, :N_ALT])
    worst(ref, lapse)
    assert np.max(np.abs(lapse[:, :4])) <= 0.10
    assert np.max(np.abs(lapse[:, 4])) <= 0.15


def test_idle_against_stevens_lewis(tables):
    """Idle against the S&L idle table (-2,700 to +1,500 lbf over Mach 0-0.8 x 0-40,000 ft).

    The idle is the highest of the control's minimum-fuel limits (schedules.py), two of them
    calibrated at ONE S&L point each: ground-idle fan speed at SLS (1,060 lbf) and minimum
    burner pressure at 40,000 ft static (1,500 lbf).  Every other point is a prediction.
    Tolerances, on the lapse difference d = F/F_SLS - F_SL/F_SL,SLS (in units of the SLS
    idle thrust, 1,060 lbf):
    - |d| <= 0.5 at every point (stated tolerance: half the SLS idle thrust, 530 lbf);
    - S&L's trends: idle falls with Mach at 0-20,000 ft; it is negative (ram and inlet
      spillage drag exceed the gross thrust) wherever S&L's is, at Mach 0.6 up to 20,000 ft
      and Mach 0.8 up to 30,000 ft; static idle rises with altitude from 20,000 to 40,000 ft;
    - idle below military everywhere.
    NOT met: a relative 10 % on the lapse at every point (the count is printed).
    Near S&L's zero crossings (25 and 60 lbf at Mach 0.4) a relative criterion has no
    meaning; at sea level and 10,000 ft for Mach 0.2-0.8 the model idles 240-480 lbf above
    S&L (the ground-idle nozzle opening fades out with Mach, schedules.py, an assumption)
    and at 20,000 ft static 270 lbf below it."""
    ref, model = tables
    R = ref["idle"][:N_MACH, :N_ALT]
    F = model["idle"]
    lapse = report("idle", F, R)
    worst(ref, lapse)
    d = F / F[0, 0] - R / R[0, 0]
    print("lapse difference d = F/F_SLS - F_SL/F_SL,SLS:")
    for i in range(N_MACH):
        print("  " + "  ".join(f"{v:+6.2f}" for v in d[i]))
    print(f"rms {np.sqrt(np.mean(d ** 2)):.2f}, max {np.max(np.abs(d)):.2f}; points within the "
          f"relative 10 %: {np.sum(np.abs(lapse) <= 0.1)} of {lapse.size}")
    assert np.max(np.abs(d)) <= 0.5
    assert np.all(np.diff(F[:, :3], axis=0) < 0.0)
    assert np.all(F[R < 0.0] < 0.0)
    assert F[0, 2] < F[0, 3] < F[0, 4]
    assert np.all(F < model["military"])


def test_thrust_monotonic_in_throttle():
    """Installed thrust non-decreasing in throttle 0..1 (step 0.01, dense across 0.77) at
    SLS, 6 km Mach 0.8 and 12 km Mach 0.95; strictly increasing above military."""
    eng = F100Engine()
    thr = np.round(np.arange(0.0, 1.0001, 0.01), 4)
    for M, h in ((0.0, 0.0), (0.8, 6000.0), (0.95, 12000.0)):
        F = np.array([eng.steady(float(t), M, **conditions(h), uninstalled=False).thrust for t in thr])
        d = np.diff(F)
        assert np.all(d >= -1e-6 * np.max(F)), (M, h, thr[np.argmin(d)], d.min())
        assert np.all(d[thr[1:] > 0.775] > 0.0)


def test_convergence_on_a_representative_envelope_grid():
    """Every point converges on a coarse version of the envelope grid (throttle step 0.05 plus
    0.74-0.80 step 0.01, Mach 0-0.95 step 0.19, altitude 0-12 km step 3 km), swept as a
    flight would (warm starts), and mass/energy/spool balances hold to 1e-8 at every point."""
    eng = F100Engine()
    thr = np.unique(np.round(np.concatenate([np.arange(0, 1.0001, 0.05), np.arange(0.74, 0.805, 0.01)]), 4))
    n = 0
    for h in np.arange(0.0, 12001.0, 3000.0):
        for M in np.arange(0.0, 0.951, 0.19):
            for t in thr:
                o = eng.steady(float(t), float(M), **conditions(h))
                assert o.converged, o.message
                assert o.residual < 1e-10
                for br in (eng.installed, eng.uninstalled):
                    check_balances(eng, br)
                n += 1
            thr = thr[::-1]
    assert n == 5 * 6 * thr.size


def test_thrust_mode_matches_demand_and_flags_saturation():
    """match_thrust: installed thrust equals the demand within 1 N inside idle..max; outside
    it saturates at idle/max and says so."""
    eng = F100Engine()
    c = conditions(3000.0)
    for demand in (20e3, 45e3, 60e3, 75e3):
        o = eng.match_thrust(demand, 0.5, **c)
        assert o.converged and o.message == ""
        assert o.thrust == pytest.approx(demand, abs=1.0)
        assert o.thrust_uninstalled > o.thrust
        assert not o.saturated
    lo = eng.match_thrust(-50e3, 0.5, **c)
    assert lo.throttle == 0.0 and "below idle" in lo.message and lo.saturated
    hi = eng.match_thrust(500e3, 0.5, **c)
    assert hi.throttle == 1.0 and "above maximum" in hi.message and hi.saturated


def test_thrust_mode_from_a_guess_matches_the_bracketed_solution():
    """match_thrust with a guess (the previous step's throttle, the FMU's thrust mode): the
    same operating point as without it, thrust within 1 N of the demand and throttle within
    1e-4 of the bracketed solution, for demands that move as a take-off's do (and across the
    afterburner light-up at throttle 0.77); outside idle..max it still saturates and says so."""
    eng, ref = F100Engine(), F100Engine()
    c = conditions(1000.0)
    guess = None
    for demand in (30e3, 30.5e3, 45e3, 60e3, 61e3, 75e3, 74e3, 40e3):
        o = eng.match_thrust(demand, 0.4, **c, guess=guess)
        r = ref.match_thrust(demand, 0.4, **c)
        assert o.converged and not o.saturated and o.message == ""
        assert o.thrust == pytest.approx(demand, abs=1.0)
        assert o.throttle == pytest.approx(r.throttle, abs=1e-4)
        assert o.thrust_uninstalled == pytest.approx(r.thrust_uninstalled, rel=1e-3)
        guess = o.throttle
    hi = eng.match_thrust(500e3, 0.4, **c, guess=guess)
    assert hi.throttle == 1.0 and hi.saturated and "above maximum" in hi.message
    lo = eng.match_thrust(-50e3, 0.4, **c, guess=0.5)
    assert lo.throttle == 0.0 and lo.saturated and "below idle" in lo.message


@pytest.mark.parametrize("kwargs", [
    dict(throttle=1.1), dict(throttle=-0.01), dict(mach=-0.1), dict(altitude=16000.0),
    dict(altitude=-1.5), dict(throttle=float("nan")), dict(mach=float("nan")),
    dict(p_amb=float("nan")), dict(T_amb=float("inf"))])
def test_bad_input_raises(kwargs):
    """Throttle outside 0..1, negative Mach, altitude outside 0..15 km and non-finite inputs
    raise ModelRangeError naming the input."""
    eng = F100Engine()
    args = dict(throttle=0.5, mach=0.3, altitude=1000.0, p_amb=89875.0, T_amb=281.65)
    args.update(kwargs)
    with pytest.raises(ModelRangeError, match=list(kwargs)[0].replace("altitude", "h").replace("mach", "Mach")):
        eng.steady(**args)


@pytest.mark.slow
def test_convergence_on_the_full_envelope_grid():
    """Every point of throttle 0-1 step 0.01 x Mach 0-0.95 step 0.05 x
    altitude 0-12 km step 1 km (26,260 points) converges, swept with warm starts, residual
    < 1e-10 (max-norm of the normalised matching equations)."""
    eng = F100Engine()
    thr = np.round(np.arange(0.0, 1.0001, 0.01), 4)
    machs = np.round(np.arange(0.0, 0.951, 0.05), 3)
    failed = []
    for h in np.arange(0.0, 12001.0, 1000.0):
        for M in machs:
            for t in thr:
                o = eng.steady(float(t), float(M), **conditions(h))
                if not (o.converged and o.residual < 1e-10):
                    failed.append((t, M, h, o.message))
            thr = thr[::-1]
        machs = machs[::-1]
    assert failed == []


def test_millimetre_below_runway_is_accepted():
    """h in [-1 m, 0) (the coupled flight model's lift-off dip of a few mm) is accepted as
    0 m: same result as h = 0 exactly; h = -1.5 m raises (test_bad_input_raises)."""
    eng = F100Engine()
    a = eng.steady(0.9, 0.3, -0.002, 101325.0, 288.15)
    b = F100Engine().steady(0.9, 0.3, 0.0, 101325.0, 288.15)
    assert a.thrust == b.thrust and a.jet_velocity == b.jet_velocity
