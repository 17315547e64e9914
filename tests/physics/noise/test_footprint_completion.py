"""Footprint completion (enoise.noise.footprint_completion) and the per-segment outputs of
NoiseModel (phases, receiver lines, instantaneous footprints).

References: the analytical exposure of a straight receding pass of an omnidirectional source
in free field, int_0^inf dt / (r0^2 + V^2 t^2) = pi / (2 r0 V); great-circle geometry of the
emission angle; and the definitions of LA,max (maximum) and SEL (energy sum), which make the
per-phase grids combine exactly into the totals.
"""

import numpy as np
import pytest

from enoise.noise import footprint_completion as fc
from enoise.noise.kernel import Propagation, tabulate_propagation, tabulate_spectrum
from enoise.noise.model import NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import ReceiverGrid

C = 340.294


def free_field(n_bands=1):
    f = np.array([1000.0] * n_bands)
    return Propagation(f=f, alpha=np.zeros(n_bands), impedance=None, sound_speed=C,
                       weighting=np.zeros(n_bands), n_sub=1)


def test_tail_exposure_bounds_the_analytical_pass_within_15_percent():
    """Omnidirectional source, 1 Pa^2 at 1 m, free field, no absorption, heights 300 / 1.2 m,
    V = 140 m/s: the exposure still to come from a receiver at horizontal distance d0 is
    pi / (2 r0 V) / p_ref^2 (r0^2 = d0^2 + dh^2) times the reception-time factor, which the
    bound must not undercut and may exceed by the Riemann sum's and the receding factor's
    margin (1 + V/c = 1.41, times at most 1.15: the node at or below d0, nodes 3 % apart at
    8 km, and the upper Riemann sum; the table reaches 200 km, so the closing
    term beyond it, with its ground-factor bound of 4, adds little)."""
    prop = free_field()
    table = tabulate_propagation(300.0, 1.2, 200000.0, prop, 256)
    spec = tabulate_spectrum(lambda th: np.ones((np.size(th), 1)), 1, 361)
    V = 140.0
    bound = fc.tail_bound(spec.level, spec, table, V, C, prop.alpha, prop.weighting, (300.0, 1.2))
    d0 = np.array([0.0, 500.0, 2000.0, 8000.0])
    la_ub, tail = bound.at(np.zeros_like(d0), d0)
    r0 = np.hypot(d0, 298.8)
    exact = np.pi / (2.0 * r0 * V) / (2e-5) ** 2
    ratio = tail / exact
    assert np.all(ratio >= 1.0), ratio
    assert np.all(ratio <= (1.0 + V / C) * 1.15), ratio
    # the level bound: the source at the nearest future distance, d0 itself (node at or below)
    la_exact = 10.0 * np.log10(1.0 / r0 ** 2 / (2e-5) ** 2)
    assert np.all(la_ub >= la_exact - 1e-6) and np.all(la_ub <= la_exact + 0.5)


def test_future_angle_bound_holds_along_a_straight_receding_path():
    """The emission angle to receivers behind a straight path never falls below
    min(theta_now, theta_inf) (one extremum of a . u on a great-circle arc < 90 deg):
    checked on 400 receivers over 1000 future positions, inlet axis 5 deg above the path."""
    rng = np.random.default_rng(1)
    rx = rng.uniform(-20000.0, 0.0, 400)
    ry = rng.uniform(-8000.0, 8000.0, 400)
    a = np.array([np.cos(np.radians(5.0)), 0.0, np.sin(np.radians(5.0))])
    v = np.array([140.0, 0.0, 0.0])
    s0 = np.array([0.0, 0.0, 1500.0])
    lo = fc.future_angle_bound(rx, ry, 1.2, s0, a, v)
    for t in np.linspace(0.0, 2000.0, 1000):
        s = s0 + v * t
        d = np.stack([rx - s[0], ry - s[1], np.full_like(rx, 1.2 - s[2])])
        theta = np.arccos(np.clip(a @ d / np.linalg.norm(d, axis=0), -1.0, 1.0))
        assert np.all(theta >= lo - 1e-12)


def test_receding_needs_every_corner_behind():
    cx, cy = np.array([0.0, 1000.0, 0.0, 1000.0]), np.array([0.0, 0.0, 500.0, 500.0])
    assert fc.receding(cx, cy, 1000.0, 0.0, 100.0, 0.0)
    assert not fc.receding(cx, cy, 999.0, 0.0, 100.0, 0.0)
    assert not fc.receding(cx, cy, 2000.0, 0.0, 0.0, 0.0)


GRID = ReceiverGrid(-2000.0, 4000.0, -2000.0, 2000.0, 250.0)


def directive(n_bands):
    """A jet-like directive source: peak near 150 deg from the inlet, 1e3 Pa^2 at 1 m."""
    def spectrum(theta):
        shape = np.exp(-((np.asarray(theta)[:, None] - np.radians(150.0)) / 0.35) ** 2)
        return 1e3 * (0.02 + shape) * np.ones((1, n_bands))
    return spectrum


def fly_level(model, t_end, x0=-6000.0, V=140.0, h=300.0, dt=0.1, phase_of=lambda x: 1,
              final_from=-1e9):
    """Straight level flight along y = 0; returns the emission time of completion or None."""
    spectrum = directive(model.f.size)
    done = None
    for k in range(int(round(t_end / dt))):
        t = (k + 1) * dt
        x = x0 + V * t
        src = SourceState(x=x, y=0.0, h=h, vx=V, vy=0.0, vh=0.0, phi=0.0, theta=0.0, psi=0.0,
                          Mach=V / model.sound_speed, p_amb=101325.0, T_amb=288.15)
        model.step_spectrum(t, dt, src, spectrum, phase_of(x), x >= final_from)
        if model.footprint_complete and done is None:
            done = (t, x)
    return done


def test_completion_is_never_early():
    """Straight level pass over a 6 x 4 km grid: the footprint turns complete after the
    aircraft has left the grid, and flying 120 s more changes no LA,max at or above the
    lowest level of interest (65 dB(A)) and no SEL there by 0.1 dB or more (the proven bound
    of the module), nor lifts any receiver from below 65 dB to 65 dB or more."""
    p = NoiseParameters(grid=GRID, f_min=100.0, f_max=5000.0, n_sub=2)
    ref = NoiseModel(p)
    done = fly_level(ref, 160.0)
    assert done is not None and done[1] > GRID.x_max, done
    t_done = done[0]
    stopped = NoiseModel(p)
    fly_level(stopped, t_done)
    la0, sel0 = stopped.grid_metrics.LA_max, stopped.grid_metrics.SEL
    la1, sel1 = ref.grid_metrics.LA_max, ref.grid_metrics.SEL
    above = np.maximum(sel0, sel1) >= 65.0
    assert np.max(np.abs(sel1 - sel0)[above]) < 0.1
    assert np.all((la1 == la0) | (np.maximum(la0, la1) < 65.0))
    assert not np.any((sel0 < 65.0) & (sel1 >= 65.0 + 0.1))
    # and it is not absurdly late: within 15 km of the grid's far edge
    assert done[1] < GRID.x_max + 15000.0


def test_completion_joins_the_kernel_only_when_the_witnesses_pass():
    """The completion test tests its witnesses first on their accumulators after the last
    joined step and joins the steps still running only when none of them fails there:
    the same completion time and grids, to the bit, as joining before every test (the
    witnesses incomplete on older accumulators are incomplete now or complete one test
    later, never complete early: LA_max and exposure only grow), with fewer joins."""
    p = NoiseParameters(grid=GRID, f_min=100.0, f_max=5000.0, n_sub=2)
    joins = {"stale first": 0, "join first": 0}

    def run(key):
        model = NoiseModel(p)
        wait = model.wait

        def counted():
            import inspect
            if inspect.stack()[1].function == "_check_completion":
                joins[key] += 1
            wait()
        model.wait = counted
        if key == "join first":   # the witnesses' values never kept: every test joins first
            model._joined = lambda result: result[0]
        done = fly_level(model, 160.0)
        return done, model.grid_metrics.LA_max.copy(), model.grid_metrics.SEL.copy()

    stale, joined = run("stale first"), run("join first")
    assert stale[0] == joined[0] and stale[0] is not None
    np.testing.assert_array_equal(stale[1], joined[1])
    np.testing.assert_array_equal(stale[2], joined[2])
    assert joins["stale first"] < joins["join first"]


def test_completion_waits_for_the_final_segment():
    """No completion outside the final segment, however far the aircraft has flown."""
    model = NoiseModel(NoiseParameters(grid=GRID, f_min=100.0, f_max=5000.0, n_sub=2))
    assert fly_level(model, 160.0, final_from=1e9) is None
    assert model.progress(20000.0, 0.0, 140.0, 0.0) == 1.0 or not model.footprint_complete


def _phased_run(sampling: str):
    p = NoiseParameters(grid=GRID, f_min=100.0, f_max=5000.0, n_sub=2, receiver_lines=(500.0,),
                        footprint_times=(20.0,), phase_names=("approach", "overhead", "away"),
                        receiver_sampling=sampling)
    model = NoiseModel(p)
    fly_level(model, 80.0, phase_of=lambda x: 1 if x < -1000.0 else (2 if x < 3000.0 else 3))
    return model.result()


def test_a_receiver_line_gives_its_grid_row():
    """Every receiver in every step: a receiver line on a grid row gives that row (float32
    kernel, 1e-4 dB).  Adaptive sampling tests receivers in tiles (compiled.TILE_SYNC), which
    groups a line's receivers differently from the row's, so the two are sampled at different
    steps: each within the interpolation budget sampling_error (0.1 dB) of the every-step
    result."""
    exact = _phased_run("every_step")
    row = int(np.argmin(np.abs(exact["y"] - 500.0)))
    for key in ("LA_max", "SEL"):
        np.testing.assert_allclose(exact[f"line_{key}"][0], exact[key][row], atol=1e-4)
    adaptive = _phased_run("adaptive")
    for key in ("LA_max", "SEL"):
        np.testing.assert_allclose(adaptive[f"line_{key}"][0], exact[key][row], atol=0.1)
        np.testing.assert_allclose(adaptive[key][row], exact[key][row], atol=0.1)


def test_phases_lines_and_footprints_combine_into_the_totals():
    """Per-phase LA,max combine by maximum and SEL by energy sum into the totals (1e-9 dB);
    a receiver line's phases combine likewise into the line; the instantaneous
    footprint at t = 20 s is the step LA of the first emission step at or after 20 s."""
    r = _phased_run("adaptive")
    assert list(r["phase_numbers"]) == [1, 2, 3]
    assert list(r["phase_names"]) == ["approach", "overhead", "away"]
    np.testing.assert_allclose(r["phase_LA_max"].max(axis=0), r["LA_max"], atol=1e-9)
    sel = 10.0 * np.log10(np.sum(10.0 ** (r["phase_SEL"] / 10.0), axis=0))
    np.testing.assert_allclose(sel, r["SEL"], atol=1e-9)
    np.testing.assert_allclose(r["line_phase_LA_max"].max(axis=0), r["line_LA_max"], atol=1e-9)
    line_sel = 10.0 * np.log10(np.sum(10.0 ** (r["line_phase_SEL"] / 10.0), axis=0))
    np.testing.assert_allclose(line_sel, r["line_SEL"], atol=1e-9)
    assert r["footprint_t"][0] == pytest.approx(20.0) and r["footprint_LA"].shape == (1,) + GRID.shape
    k = int(np.argmin(np.abs(r["t_emission"] - 20.0)))
    assert r["footprint_source"][0][0] == pytest.approx(r["source_x"][k])
    assert np.max(r["footprint_LA"][0]) == pytest.approx(r["LA_step_max"][k], abs=1e-4)


@pytest.mark.parametrize("bad, match", [({"receiver_lines": (5000.0,)}, "receiver line"),
                                        ({"lowest_level": -5.0}, "lowest_level"),
                                        ({"footprint_times": (float("nan"),)}, "footprint")])
def test_bad_segment_parameters_are_refused(bad, match):
    from enoise.errors import ModelRangeError

    with pytest.raises(ModelRangeError, match=match):
        NoiseParameters(grid=GRID, **bad)


def test_bounds_of_a_whole_grid_equal_those_of_a_few_receivers():
    """TailBound.at sums the bands per receiver for a few receivers and looks the sums up on
    the (angle node, distance node) pairs for many (a whole grid): the same bounds, within
    1e-12 relative, for receivers evaluated both ways (reference: the per-receiver sum)."""
    prop = free_field()
    table = tabulate_propagation(300.0, 1.2, 40000.0, prop, 256)
    spec = tabulate_spectrum(lambda th: (1.0 + np.cos(th) ** 2)[:, None] * np.ones((1, 1)), 1,
                             361)
    bound = fc.tail_bound(spec.level, spec, table, 140.0, C, prop.alpha, prop.weighting,
                          (300.0, 1.2))
    rng = np.random.default_rng(3)
    theta = rng.uniform(0.0, np.pi, 50000)
    d = rng.uniform(0.0, 35000.0, 50000)
    la_grid, tail_grid = bound.at(theta, d)            # many: node-pair look-up
    la_few, tail_few = bound.at(theta[:100], d[:100])  # few: per-receiver sums
    np.testing.assert_allclose(la_grid[:100], la_few, rtol=0.0, atol=1e-10)
    np.testing.assert_allclose(tail_grid[:100], tail_few, rtol=1e-12)
