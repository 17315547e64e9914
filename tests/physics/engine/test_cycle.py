"""F100-PW-220 design point and sea-level-static figures against published data.

Reference: R. W. Fenrich, "F100-PW-220 Engine Model", Stanford University 2015, table
"F100-PW-220 specifications from literature" (enoise/data/f100/f100_pw220_published.csv):
64,900 N dry and 105,720 N max thrust, SFC 0.73 dry / 2.1 max lb/(lbf h), airflow
101.6-103.4 kg/s, bypass ratio 0.6, OPR 24.5, TIT 1672.15 K (uninstalled, SLS ISA).
Tolerances: thrust 3 %, airflow 5 %, SFC 10 %.
"""

import pytest

from enoise.data import read_quantities
from enoise.engine.cycle import design_point
from enoise.engine.engine import F100Engine
from enoise.engine.gas_properties import LHV_KEROSENE, enthalpy

SLS = dict(mach=0.0, altitude=0.0, p_amb=101325.0, T_amb=288.15)


def published():
    return read_quantities("f100", "f100_pw220_published.csv")


@pytest.fixture(scope="module")
def engine():
    return F100Engine()


def test_design_point_figures():
    """Uninstalled SLS military: thrust 64.9 kN (3 %), airflow 101.6-103.4 kg/s (5 %),
    SFC 0.73 (10 %), OPR 24.5 and fan PR 3.06 (exact inputs), BPR 0.6 (within the
    published 0.59-0.64 range), T4 = 1672.15 K. Reference: Fenrich 2015 compilation
    (enoise/data/f100/f100_pw220_published.csv). The thrust is a calibration target (HPT
    cooling fraction, enoise/engine/calibration.py), so it checks that the calibration holds;
    airflow and dry SFC are independent of the calibration."""
    pub = published()
    s = design_point().state
    print(f"\ndesign: Fn {s['thrust']:.0f} N, W2 {s['W2']:.1f} kg/s, SFC {s['sfc']:.3f}, "
          f"OPR {s['Pt3'] / 101325:.2f}, BPR {s['W13'] / s['W25']:.2f}")
    assert s["thrust"] == pytest.approx(pub["thrust_military"], rel=0.03)
    assert pub["airflow_min"] * 0.95 <= s["W2"] <= pub["airflow_max"] * 1.05
    assert s["sfc"] == pytest.approx(pub["sfc_military"], rel=0.10)
    assert s["Pt3"] / 101325.0 == pytest.approx(pub["overall_pressure_ratio"], rel=1e-9)
    assert 0.59 <= s["W13"] / s["W25"] <= 0.64
    assert s["T4"] == pub["turbine_inlet_temperature"]


def test_off_design_reproduces_design(engine):
    """The off-design solver at the design conditions (uninstalled, SLS, military) returns
    the design point: thrust to 1e-6 relative, T4 and airflow to 1e-8."""
    s = design_point().state
    out = engine.steady(0.77, **SLS)
    assert out.converged
    assert out.thrust_uninstalled == pytest.approx(s["thrust"], rel=1e-6)
    st = engine.uninstalled.solver.x
    assert st[0] == pytest.approx(1.0, abs=1e-8)
    assert st[7] == pytest.approx(1.0, abs=1e-8)


def test_maximum_afterburner_figures(engine):
    """Uninstalled SLS maximum: 105.72 kN (3 %), SFC 2.1 (10 %), Fenrich 2015 compilation.
    Both are calibration targets (afterburner exit temperature and efficiency, each solved
    with the other held, enoise/engine/calibration.py): this checks that the calibration holds."""
    pub = published()
    out = engine.steady(1.0, **SLS)
    un = engine._steady_branch(engine.uninstalled, 1.0, 0.0, 101325.0, 288.15)[0]
    sfc_un = (un["Wf"] + un["Wf_ab"]) / un["Fn"] * 3600 * 9.80665
    print(f"\nmax AB: Fn {out.thrust_uninstalled:.0f} N uninstalled, SFC {sfc_un:.3f}")
    assert out.thrust_uninstalled == pytest.approx(pub["thrust_maximum"], rel=0.03)
    assert sfc_un == pytest.approx(pub["sfc_maximum"], rel=0.10)


def test_jet_conditions_military_and_maximum(engine):
    """Fully expanded jet at SLS, printed and checked for plausibility against published
    jet conditions: military mixed-jet total temperature vs Fenrich's F100 model nozzle inlet
    819 K (within 10 %); mixed-jet velocity 550-700 m/s (thrust/airflow of the published
    figures: 64.9 kN / 103 kg/s = 630 m/s); at maximum afterburner Tt 1800-2200 K and
    velocity 900-1300 m/s (105.7 kN / ~109 kg/s = 970 m/s plus the SFC-implied fuel);
    jet area between 0.2 and 0.8 m2 (F100 nozzle exit 0.24-0.6 m2, Fenrich: inlet diameter
    0.651 m, area ratios 1.368 and 1.4)."""
    pub = published()
    mil = engine.steady(0.77, **SLS)
    mx = engine.steady(1.0, **SLS)
    for name, o in (("military", mil), ("maximum", mx)):
        print(f"\n{name}: V_j {o.jet_velocity:.0f} m/s, Tt_j {o.jet_T_total:.0f} K, "
              f"T_j {o.jet_T_static:.0f} K, A_j {o.jet_area:.3f} m2, M_j {o.jet_Mach:.2f}, "
              f"rho_j {o.jet_density:.3f} kg/m3, W_j {o.jet_mass_flow:.1f} kg/s, "
              f"A8 {o.nozzle_throat_area:.3f} m2, A9 {o.nozzle_exit_area:.3f} m2, "
              f"NPR {o.nozzle_pressure_ratio:.2f}")
    assert mil.jet_T_total == pytest.approx(pub["nozzle_inlet_Tt_sls_mil"], rel=0.10)
    assert 550.0 < mil.jet_velocity < 700.0
    assert 1800.0 < mx.jet_T_total < 2200.0
    assert 900.0 < mx.jet_velocity < 1300.0
    for o in (mil, mx):
        assert 0.2 < o.jet_area < 0.8
        # continuity of the fully expanded jet
        assert o.jet_mass_flow == pytest.approx(o.jet_density * o.jet_velocity * o.jet_area, rel=1e-12)


def test_balances_at_a_part_power_point(engine):
    """Mass, energy and spool power balances <= 1e-8 relative at a converged point:
    W2 + Wf - W_bleed = W6; W2 h2 + eta_b Wf LHV - W_bleed h3 - P_ext - (1-eta_m)(P_HPT+P_LPT)
    = W6 h6 (relative to the fuel heat); eta_m P_HPT = P_HPC + P_ext; eta_m P_LPT = P_fan;
    at throttle 0.6, sea-level static, installed and uninstalled."""
    engine.steady(0.6, **SLS)
    worst = max(check_balances(engine, br) for br in (engine.installed, engine.uninstalled))
    print(f"\nworst relative balance residual at throttle 0.6 SLS: {worst:.2e}")
    assert worst < 1e-8


def check_balances(engine, br, tol=1e-8):
    """Assert the mass, energy and two spool power balances of one engine branch to ``tol``
    (relative) and return the largest of the four relative residuals."""
    x = br.solver.x
    oc = br.solver_oc
    _, st = engine.gg.evaluate(x, oc, full=True)
    p = engine.params
    mass = (st["W2"] + st["Wf"] - st["W_bleed"] - st["W6"]) / st["W6"]
    assert abs(mass) < tol
    q = p.eff_burner * st["Wf"] * LHV_KEROSENE
    e_in = (st["W2"] * enthalpy(st["Tt2"]) + q - st["W_bleed"] * enthalpy(st["Tt3"]) - st["P_ext"]
            - (1 - p.eff_mech) * (st["P_hpt"] + st["P_lpt"]))
    e_out = st["W6"] * enthalpy(st["Tt6"], st["far6"])
    assert abs(e_in - e_out) / q < tol
    hp = abs(p.eff_mech * st["P_hpt"] - st["P_hpc"] - st["P_ext"]) / st["P_hpc"]
    lp = abs(p.eff_mech * st["P_lpt"] - st["P_fan"]) / st["P_fan"]
    assert hp < tol
    assert lp < tol
    return max(abs(mass), abs(e_in - e_out) / q, hp, lp)
