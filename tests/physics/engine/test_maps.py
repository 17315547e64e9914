"""Generic NPSS turbine maps (hpt1269, lpt2269 from pyCycle) and their scaling (maps.TurbineMap)."""

import numpy as np
import pytest

from enoise.engine.cycle import design_point
from enoise.engine.maps import TurbineMap, load_turbine_map_table
from enoise.engine.off_design import I_CORE_MIXER, I_NC1, GasGenerator, operating_condition
from enoise.errors import ModelRangeError

HPT = "hpt_map_1269.csv"
LPT = "lpt_map_2269.csv"


def table_value(name, Np, PR):
    speeds, prs, wp, eff = load_turbine_map_table(name)
    i = int(np.flatnonzero(speeds == Np)[0])
    j = int(np.flatnonzero(np.isclose(prs, PR))[0])
    return float(wp[i, j]), float(eff[i, j])


# (map, NpMap, PRmap, WpMap, effMap) read by eye from the pyCycle source files
# pycycle/maps/hpt1269.py (commit 89d4948c) and pycycle/maps/lpt2269.py (commit 3aca51ed),
# alphaMap = 1.0 slice: first and last node, the design node (100, 6.0), and interior nodes.
SPOT_POINTS = [
    (HPT, 60.0, 3.00, 30.446, 0.8460),
    (HPT, 110.0, 8.00, 30.029, 0.9161),
    (HPT, 100.0, 6.00, 30.150, 0.9288),
    (HPT, 90.0, 4.25, 30.311, 0.9232),
    (HPT, 70.0, 7.50, 30.530, 0.8414),
    (LPT, 60.0, 3.00, 153.812, 0.8388),
    (LPT, 120.0, 8.00, 141.569, 0.9360),
    (LPT, 100.0, 6.00, 149.898, 0.9276),
    (LPT, 80.0, 3.25, 152.982, 0.9152),
    (LPT, 110.0, 5.00, 146.339, 0.9492),
]


@pytest.mark.parametrize("name, Np, PR, wp, eff", SPOT_POINTS)
def test_csv_reproduces_the_source_tables(name, Np, PR, wp, eff):
    """The CSV round-trips the pyCycle tables at spot points checked by eye against the source
    files (list above; exact to the 3 / 4 printed decimals)."""
    w, e = table_value(name, Np, PR)
    assert w == pytest.approx(wp, abs=5e-4)
    assert e == pytest.approx(eff, abs=5e-5)


def test_table_shapes_match_the_source():
    """Source grids: HPT NpMap 60..110 step 10 (6 lines), LPT 60..120 (7 lines); both PRmap
    3.0..7.5 step 0.25 and 8.0 (20 points)."""
    for name, n in ((HPT, 6), (LPT, 7)):
        speeds, prs, wp, eff = load_turbine_map_table(name)
        assert speeds.tolist() == [60.0 + 10.0 * k for k in range(n)]
        assert prs.tolist() == [3.0 + 0.25 * k for k in range(19)] + [8.0]
        assert wp.shape == eff.shape == (n, 20)


@pytest.fixture(scope="module")
def design():
    return design_point()


def test_map_reproduces_its_design_point_unscaled():
    """Scale factors 1 (design values = the map's design node): lookup at Np = 1, PR = 6.0
    returns the tabulated node (pyCycle design point NpMap = 100, PRmap = 6.0) to 1e-12."""
    for name in (HPT, LPT):
        wp, eff = table_value(name, 100.0, 6.0)
        m = TurbineMap(name, wp, 6.0, eff)
        w, e = m.lookup(1.0, 6.0)
        assert w == pytest.approx(wp, rel=1e-12) and e == pytest.approx(eff, rel=1e-12)
        assert m.scale == pytest.approx((0.01, 1.0, 1.0, 1.0), rel=1e-15)


def test_scaled_lookup_at_design_equals_design_state(design):
    """Scaled maps: at the design corrected speed (1) and design PR, flow capacity and
    efficiency equal the design cycle's W sqrt(Tt)/Pt and eta (F100Parameters) to 1e-12."""
    s, p = design.state, design.p
    w, e = design.hpt.lookup(1.0, s["pr_hpt"])
    assert w * s["Pt3"] * (1 - p.dp_burner) / s["Tt41"] ** 0.5 == pytest.approx(s["W41"], rel=1e-12)
    assert e == pytest.approx(p.eff_hpt, rel=1e-12)
    w, e = design.lpt.lookup(1.0, s["pr_lpt"])
    assert e == pytest.approx(p.eff_lpt, rel=1e-12)
    assert w == pytest.approx(design.lpt.Wp_design, rel=1e-12)


def test_off_design_residuals_vanish_at_the_design_point(design):
    """The matching equations with the turbine maps are satisfied at the design state
    (max |residual| <= 1e-9): the maps are scaled to the design point."""
    gg = GasGenerator(design)
    oc = operating_condition(288.15, 101325.0, 101325.0, 1.0, 1.0, design.p.T4)
    r = gg.evaluate(gg.x_design, oc)
    assert max(abs(v) for v in (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[I_NC1], r[I_CORE_MIXER])) <= 1e-9


def test_efficiency_falls_off_design(design):
    """Map behaviour (pyCycle tables): efficiency below its design value at part speed
    (Np = 0.7, 0.8 at the design PR) and above the design PR (PR_map 7.0, 8.0 at Np = 1);
    e.g. HPT table 0.8529 at (70, 6.0) vs 0.9288 design."""
    for m in (design.hpt, design.lpt):
        e_d = m.eff_design
        s_pr = m.scale[1]
        pr = m.PR_design
        for Np in (0.7, 0.8):
            assert m.lookup(Np, pr)[1] < e_d - 0.005
        for pr_map in (7.0, 8.0):
            assert m.lookup(1.0, 1.0 + s_pr * (pr_map - 1.0))[1] < e_d - 0.005


def test_flow_capacity_constant_when_choked(design):
    """Analytical limit: with choked nozzle guide vanes W sqrt(Tt)/Pt does not depend on the
    downstream pressure.  The maps are choked for PR_map >= 6.5 at every speed line, so the
    interpolated flow capacity is constant in PR there (dWp/dPR = 0 to 1e-12 relative) and it
    does not exceed the choked value at lower PR (unchoked side): exactly on the speed lines,
    within 2e-4 relative between them (the cubic across speed lines: at LPT Np = 0.65 the
    unchoked value is 1.1e-4 above the choked one)."""
    for m in (design.hpt, design.lpt):
        s_pr = m.scale[1]
        for Np in (0.65, 0.83, 0.97, 1.0, 1.05):
            prs = [1.0 + s_pr * (v - 1.0) for v in np.linspace(6.5, 8.0, 7)]
            w = np.array([m.lookup(Np, pr)[0] for pr in prs])
            assert np.ptp(w) <= 1e-12 * w[0]
            w_low = m.lookup(Np, 1.0 + s_pr * 2.0)[0]    # PR_map = 3.0
            on_line = round(Np, 6) in (0.7, 1.0)
            assert w_low <= w[0] * (1.0 + (1e-12 if on_line else 2e-4))
    # at the design speed the unchoked flow at PR_map 3.0 is visibly lower (table 29.856 vs 30.150)
    assert design.hpt.lookup(1.0, 1.0 + design.hpt.scale[1] * 2.0)[0] < 0.995 * design.hpt.Wp_design


@pytest.mark.parametrize("which, axis", [("hpt", "PR"), ("hpt", "Np"), ("lpt", "PR"), ("lpt", "Np")])
def test_c1_continuity_across_a_node(design, which, axis):
    """C1: at an interior node (Np = 0.9 at PR_map 4.5; PR_map 4.5 at Np = 0.95), one-sided
    finite-difference slopes (step 1e-6) left and right agree within 1e-4 relative to the
    larger slope magnitude plus 1e-12 absolute (truncation O(h) of the one-sided differences);
    the value is continuous (reproduces the node)."""
    m = getattr(design, which)
    s_pr = m.scale[1]
    h = 1e-6
    if axis == "PR":
        Np, x0 = 0.95, 1.0 + s_pr * 3.5
        f = lambda x: np.array(m.lookup(Np, x))  # noqa: E731
    else:
        pr, x0 = 1.0 + s_pr * 3.5, 0.9
        f = lambda x: np.array(m.lookup(x, pr))  # noqa: E731
    left = (f(x0) - f(x0 - h)) / h
    right = (f(x0 + h) - f(x0)) / h
    assert np.all(np.abs(left - right) <= 1e-4 * np.maximum(np.abs(left), np.abs(right)) + 1e-12)


def test_c1_continuity_at_the_table_edge(design):
    """The linear continuation beyond the lowest tabulated PR and speed matches the edge slope
    (same finite-difference test as across a node, at the edge PR_map = 3.0 and Np = 0.6)."""
    m = design.lpt
    h = 1e-6
    p0 = m.pr_range[0]
    for f, x0 in ((lambda x: np.array(m.lookup(0.75, x)), p0),
                  (lambda x: np.array(m.lookup(x, 1.0 + m.scale[1] * 3.5)), 0.6)):
        left = (f(x0) - f(x0 - h)) / h
        right = (f(x0 + h) - f(x0)) / h
        assert np.all(np.abs(left - right) <= 1e-4 * np.maximum(np.abs(left), np.abs(right)) + 1e-12)


def test_lookup_checked_raises_outside_the_map(design):
    """Converged points outside the map raise ModelRangeError: speed outside the tabulated
    0.6..1.1 (HPT) / 0.6..1.2 (LPT), PR above the table, and, for the LPT, PR below the stated
    extension PR_map = 2.0 (F100Parameters.lpt_pr_map_min); inside, lookup_checked = lookup."""
    for m in (design.hpt, design.lpt):
        pr = m.PR_design
        assert m.lookup_checked(1.0, pr) == m.lookup(1.0, pr)
        for Np, PR in ((0.55, pr), (m.speed_range[1] + 0.01, pr), (1.0, m.pr_range[1] * 1.01)):
            with pytest.raises(ModelRangeError):
                m.lookup_checked(Np, PR)
    s_pr = design.lpt.scale[1]
    design.lpt.lookup_checked(1.0, 1.0 + s_pr * 1.5)            # in the stated extension
    with pytest.raises(ModelRangeError):
        design.lpt.lookup_checked(1.0, 1.0 + s_pr * 0.9)
    with pytest.raises(ModelRangeError):                         # HPT: no extension
        design.hpt.lookup_checked(1.0, 1.0 + design.hpt.scale[1] * 1.9)


def test_low_pressure_ratio_continuation_is_reported():
    """At sea-level static idle the LPT expands over 1.371, below its scaled map's lowest
    tabulated ratio 1.489 (map PR 3.0): the operating point carries a note saying so
    (the accepted continuation, F100Parameters.lpt_pr_map_min); at military it does not."""
    from enoise.engine.engine import F100Engine

    eng = F100Engine()
    idle = eng.steady(0.0, 0.0, 0.0, 101325.0, 288.15)
    assert idle.converged and len(idle.notes) == 1 and "LPT expansion ratio 1.371" in idle.notes[0]
    assert eng.steady(0.77, 0.0, 0.0, 101325.0, 288.15).notes == ()
