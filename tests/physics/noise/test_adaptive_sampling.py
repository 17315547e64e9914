"""Adaptive receiver sampling (NoiseParameters.receiver_sampling = "adaptive", the default)
against every-step sampling, the reference path.

References:
- analytic limits: a source that does not move or change is sampled once per receiver and its
  SEL is L + 10 lg T exactly (to 1e-9 dB); a level that is linear in energy over time is
  integrated exactly by the interpolation between evaluations (the rectangle-rule sum of
  every-step sampling, to 1e-6 relative: the rounding of the float32 tables);
- the stated bound: between two evaluations of a receiver V dt / r summed over the steps stays
  <= sampling_angle (to first order: 2 % allowed for the change of r over one step);
- the accuracy guard: the recorded 250 KCAS take-off (tests/physics/noise/takeoff_track.py)
  replayed with adaptive sampling at the 0.1 s emission step against every receiver in every
  step at half that step (0.05 s): LA,max and SEL within 0.2 dB wherever the reference is
  above 60 dB(A) (receivers flagged near-field excluded: their levels are the far-field law's
  at far_field_distance, not a prediction), and the LA,max and SEL contour areas at
  65-90 dB(A) within 1 %.  The first 90 s (ground roll, rotation, climbs, level-off) on a
  400 m grid run in every test session; the complete footprint on the 200 m grid is marked
  slow.  The replay goes through NoiseModel.advance as the noise FMU does, so the guard
  covers the merged emission steps of the final segment;
- the stated bound of the merged emission steps: only in the final segment, V dt / r to the
  nearest receiver <= emission_step_angle (r taken at the step's end less V dt, as the rule
  takes it), and the merged steps cover the communication steps without a gap.
"""

import numpy as np
import pytest

from enoise.noise.model import NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import Observers, ReceiverGrid
from enoise.post.contour_geometry import contour_geometry
from .takeoff_track import load_track, replay, states_at

#: Agreement of adaptive and every-step sampling on the take-off [dB] (LA,max and SEL) and of
#: the contour areas [-], where the reference is above GUARD_LEVEL [dB(A)].
GUARD_DB = 0.2
GUARD_AREA = 0.01
GUARD_LEVEL = 60.0
CONTOUR_LEVELS = (65.0, 70.0, 75.0, 80.0, 85.0, 90.0)
OBSERVERS = Observers(x=(6500.0, 2500.0, 0.0, 10000.0), y=(0.0, 450.0, 450.0, 0.0))
#: The coarsest tables NoiseParameters accepts (emission angle every 2 deg, 64 distance nodes):
#: the structural tests below check properties that hold at any table resolution, at a
#: fraction of the default tables' cost; the accuracy guard runs the defaults.
COARSE_TABLES = {"n_theta": 91, "n_distance": 64}


def _flat_spectrum(level_db_at_1m):
    """Omnidirectional spectrum: every band the same mean-square pressure at 1 m."""
    p2 = (2e-5) ** 2 * 10.0 ** (level_db_at_1m / 10.0)

    def spectrum(theta):
        return np.full((np.asarray(theta).size, 24), p2)
    return spectrum


def _source(x=0.0, vx=0.0, h=300.0):
    return SourceState(x, 0.0, h, vx, 0.0, 0.0, 0.0, 0.0, 0.0, abs(vx) / 340.3, 101325.0,
                       288.15)


def _model(sampling, spacing=500.0, **kw):
    grid = ReceiverGrid(-3000.0, 3000.0, -2000.0, 2000.0, spacing, height=1.2)
    return NoiseModel(NoiseParameters(grid=grid, sources=("jet_mixing",),
                                      receiver_sampling=sampling, **kw))


def test_still_source_is_sampled_once_and_integrated_exactly():
    """A source that neither moves nor changes: each receiver evaluated in the first step and
    at the end of the run only; SEL = LA + 10 lg T (T = 20 s) to 1e-9 dB, as every-step
    sampling."""
    spectrum = _flat_spectrum(120.0)
    runs = {}
    for sampling in ("adaptive", "every_step"):
        m = _model(sampling)
        for k in range(1, 201):
            m.step_spectrum(0.1 * k, 0.1, _source(), spectrum)
        runs[sampling] = (m, m.result())
    m, r = runs["adaptive"]
    n = m.params.grid.count
    assert m.grid_evaluations == 2 * n
    np.testing.assert_allclose(r["SEL"], r["LA_max"] + 10.0 * np.log10(20.0), atol=1e-9)
    np.testing.assert_allclose(r["SEL"], runs["every_step"][1]["SEL"], atol=1e-9)
    np.testing.assert_allclose(r["LA_max"], runs["every_step"][1]["LA_max"], atol=1e-12)


def test_linear_energy_ramp_is_integrated_exactly():
    """A still source whose energy grows linearly in time (1 + k/10 per step): the sweep of
    the source level forces evaluations now and then; the interpolated exposure equals the
    every-step rectangle sum to 1e-6 relative (the rounding of the kernel's float32 tables)."""
    runs = {}
    for sampling in ("adaptive", "every_step"):
        m = _model(sampling, sampling_level=3.0)
        for k in range(1, 101):
            m.step_spectrum(0.1 * k, 0.1, _source(), _flat_spectrum(100.0 + 10.0 * np.log10(1.0 + k / 10.0)))
        runs[sampling] = (m, m.result())
    m, r = runs["adaptive"]
    assert m.params.grid.count < m.grid_evaluations < 0.5 * 100 * m.params.grid.count
    ref = runs["every_step"][1]
    np.testing.assert_allclose(10.0 ** (r["SEL"] / 10.0), 10.0 ** (ref["SEL"] / 10.0), rtol=1e-6)
    np.testing.assert_allclose(r["LA_max"], ref["LA_max"], atol=1e-5)


def test_evaluation_intervals_respect_the_angle_bound():
    """Straight level pass at 100 m/s, 300 m up: between two evaluations of a receiver,
    sum V dt / r <= sampling_angle (2 % allowed for the change of r within a step); the
    receivers far from the track are evaluated far less often than every step."""
    m = _model("adaptive", spacing=250.0)
    spectrum = _flat_spectrum(130.0)
    gx, gy = m.params.grid.points()
    swept = np.zeros(gx.size)
    worst = 0.0
    last = np.full(gx.size, -1)
    for k in range(1, 401):
        x = -2000.0 + 10.0 * k
        m.step_spectrum(0.1 * k, 0.1, _source(x=x, vx=100.0), spectrum)
        m.wait()   # the step's kernel calls run on a second thread
        r = np.sqrt((gx - x) ** 2 + gy**2 + (300.0 - 1.2) ** 2)
        evaluated = m._schedules["grid"].last_step == k - 1
        swept[~evaluated] += 10.0 / r[~evaluated]
        worst = max(worst, float(swept[evaluated & (last >= 0)].max(initial=0.0)))
        swept[evaluated] = 0.0
        last[evaluated] = k
    assert worst <= 1.02 * m.params.sampling_angle
    assert m.grid_evaluations < 0.35 * 400 * gx.size


def _receiver_bounds(sched, clock: int, r_min: float) -> np.ndarray:
    """Each receiver's sweep bound at step ``clock`` without prediction (the section comment
    "Adaptive receiver sampling" of enoise.noise.compiled), from the schedule's state."""
    a = sched.last_step
    remaining = sched.r_eval - (sched.path[clock] - sched.path[a])
    level = sched.level_nodes[clock, sched.level_node] - sched.level_nodes[a, sched.level_node]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = ((np.log(sched.r_eval / remaining) + sched.turn[clock] - sched.turn[a])
             * sched.inverse_step + np.where(a < clock, level, 0.0))
    return np.where(remaining > r_min, s, 2.0)


def test_tile_summary_bounds_every_receiver_of_the_tile():
    """The take-off's first 120 s (ground roll to level flight, the re-trim's jump included)
    on a 500 m grid: after every step, each tile's summary bound (largest bound, smallest
    remaining distance, largest 1/angle step at its reference step, grown to the present
    step) is at least the bound of each of its receivers, to 1e-12: a skipped tile holds no
    receiver the per-receiver test would evaluate.  Reference: the additive form of the sweep
    bound (ln(r / (r - x)) increasing and convex in x, decreasing in r).  COARSE_TABLES: the
    bound's form does not depend on the tables' resolution."""
    from enoise.noise.compiled import TILE
    from enoise.noise.kernel import R_MIN
    from . import takeoff_track

    grid = ReceiverGrid(-2000.0, 30000.0, -8000.0, 8000.0, 500.0, height=1.2)
    m = NoiseModel(NoiseParameters(grid=grid, observers=OBSERVERS, **COARSE_TABLES))
    track = takeoff_track.load_track()
    t = track["time"]
    checked = 0
    worst = -np.inf
    for i in range(2, t.size, 2):
        if t[i] > 120.0 + 1e-9:
            break
        source, jet, engine, airframe, phase, final = takeoff_track.states_at(track, i)
        m.step(float(t[i]), float(t[i] - t[i - 2]), source, jet, phase, final, engine, airframe)
        m.wait()
        sched = m._schedules["grid"]
        clock = sched.steps - 1
        own = _receiver_bounds(sched, clock, R_MIN)
        n = own.size
        pad = (-n) % TILE
        own_tiles = np.pad(own, (0, pad), constant_values=-np.inf).reshape(-1, TILE).max(axis=1)
        ready = sched.tile_step >= 0
        c = sched.tile_step[ready]
        q = sched.tile_r[ready] - (sched.path[clock] - sched.path[c])
        with np.errstate(divide="ignore", invalid="ignore"):
            tile = (sched.tile_s[ready] + (np.log(sched.tile_r[ready] / q) + sched.turn[clock]
                                           - sched.turn[c]) * sched.tile_inverse[ready]
                    + sched.level[clock] - sched.level[c])
        tile = np.where(q > R_MIN, tile, np.inf)
        worst = max(worst, float(np.max(own_tiles[ready] - tile)))
        checked += int(np.count_nonzero(ready))
    assert checked > 50000
    assert worst <= 1e-12


def test_angle_steps_of_a_parabolic_peak():
    """angle_steps on L = -a theta^2 (a = 1000 dB/rad^2): h = sqrt(8 e / (2 a)) exactly
    (the linear-interpolation remainder, Burden & Faires theorem 3.3), clipped at the largest
    step where the level is flat; the error of linear interpolation over h is <= e."""
    from enoise.noise.sampling import angle_steps

    theta = np.linspace(0.0, np.pi, 361)
    d = theta[1] - theta[0]
    a, e = 1000.0, 0.05
    steps = angle_steps(-a * (theta - 2.4) ** 2, d, np.radians(2.0), e)
    np.testing.assert_allclose(steps[5:-5], np.sqrt(8.0 * e / (2.0 * a)), rtol=1e-9)
    flat = angle_steps(np.zeros_like(theta), d, np.radians(2.0), e)
    np.testing.assert_allclose(flat, np.radians(2.0))
    h = float(steps[100])
    mid = -a * (h / 2.0) ** 2   # the parabola's vertex between two samples at -h/2, +h/2
    assert abs(0.0 - mid) <= e + 1e-12


def test_angle_steps_follow_the_smooth_part_and_the_level_change_every_part():
    """StepSweep.step on a directivity L = -a (theta - 2)^2 (a = 1000 dB/rad^2) with a 1 dB
    jump at 90 deg (a tone changing band), flat in band: with the parabola alone as
    ``smooth_power`` the steps are the parabola's, sqrt(8 e / (2 a)) (exact, as
    test_angle_steps_of_a_parabolic_peak), not the jump's tenths of a degree; the level change
    dL comes from the full power (the jump moved to 100 deg: 1 dB, exact), and dL(theta) is
    that 1 dB at the nodes within the window (the angle step 2 deg plus two nodes) of the
    nodes that changed (90.5-100 deg), 0 elsewhere."""
    from enoise.noise.bands import third_octave_bands
    from enoise.noise.iec61672_1 import a_weighting
    from enoise.noise.sampling import StepSweep

    theta = np.linspace(0.0, np.pi, 361)
    d = theta[1] - theta[0]
    a, e = 1000.0, 0.05
    f = third_octave_bands()[0]
    weighting = a_weighting(f)
    smooth_db = -a * (theta - 2.0) ** 2

    def power(level_db):
        return (10.0 ** (level_db / 10.0))[None, :, None] * np.ones((1, 1, f.size))

    axes = (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]))
    sweep = StepSweep(np.radians(2.0), 0.5, e)
    first = power(smooth_db + np.where(theta > np.radians(90.0), 1.0, 0.0))
    _, _, level_change, inverse, node_change = sweep.step(100.0, 0.1, axes, first, d,
                                                          weighting,
                                                          smooth_power=power(smooth_db))
    assert level_change == 0.0
    assert not np.any(node_change)
    near_peak = np.abs(theta - 2.0) < np.radians(20.0)
    np.testing.assert_allclose(1.0 / inverse[near_peak], np.sqrt(8.0 * e / (2.0 * a)),
                               rtol=1e-9)
    jumpy = StepSweep(np.radians(2.0), 0.5, e)
    _, _, _, inverse_jump, _ = jumpy.step(100.0, 0.1, axes, first, d, weighting)
    assert np.degrees(1.0 / inverse_jump.max()) < 0.5   # the jump's "curvature"
    second = power(smooth_db + np.where(theta > np.radians(100.0), 1.0, 0.0))
    _, _, level_change, _, node_change = sweep.step(100.0, 0.1, axes, second, d, weighting,
                                                    smooth_power=power(smooth_db))
    assert level_change == pytest.approx(1.0 / 0.5, rel=1e-9)
    window = sweep.node_window(d)
    assert window == 6
    changed = np.arange(181, 201)   # 90.5 .. 100 deg
    expected = np.zeros(theta.size)
    expected[changed[0] - window:changed[-1] + window + 1] = 1.0 / 0.5
    np.testing.assert_allclose(node_change, expected, rtol=1e-9, atol=1e-12)


def test_source_table_keeps_the_smooth_part_of_a_spectrum():
    """tabulate_source_terms: a spectrum function with ``smooth_spectrum`` gives that
    function's values as its smooth_power rows, the other terms their power rows (exact);
    without any, smooth_power is None."""
    from enoise.noise.kernel import tabulate_source_terms

    def jumpy(theta):
        return np.where(np.asarray(theta)[:, None] > 1.0, 2.0, 1.0) * np.ones((1, 24))

    jumpy.smooth_spectrum = lambda theta: np.ones((np.asarray(theta).size, 24))
    flat = _flat_spectrum(100.0)
    table = tabulate_source_terms([(0, None, jumpy), (1, None, flat)], 2, 24, 91)
    np.testing.assert_array_equal(table.smooth_power[0], 1.0)
    np.testing.assert_array_equal(table.smooth_power[1], table.power[1])
    assert table.power[0].max() == 2.0
    assert tabulate_source_terms([(0, None, flat)], 1, 24, 91).smooth_power is None


def test_a_level_change_at_some_angles_evaluates_only_the_receivers_that_see_them():
    """A still source (300 m up, inlet axis +x) whose level rises by 1.5 dB between 100 and
    120 deg of emission angle in its second step (sampling_level 1 dB): the receivers whose
    emission angle lies within the node window (sampling_angle plus two nodes) of that range
    are evaluated again, every other receiver is not (its bound stays 0: nothing moved, the
    level at its angles is unchanged), and the exposure of every receiver agrees with
    every-step sampling to 1e-6 relative (the kernel's float32 tables).  Reference: the
    stated bound, section "Adaptive receiver sampling" of enoise.noise.compiled."""
    from enoise.noise.geometry import emission_angle

    def spectrum(step):
        def fn(theta):
            theta = np.asarray(theta, dtype=float)
            raised = (theta >= np.radians(100.0)) & (theta <= np.radians(120.0)) & (step > 1)
            return np.where(raised, 10.0 ** 0.15, 1.0)[:, None] * np.full((1, 24), 4e-10 * 1e10)
        return fn

    runs = {}
    for sampling in ("adaptive", "every_step"):
        m = _model(sampling, spacing=100.0, n_theta=181)
        for k in (1, 2, 3):
            m.step_spectrum(0.1 * k, 0.1, _source(), spectrum(k))
        if sampling == "adaptive":
            m.wait()
            sched = m._schedules["grid"]
            evaluated = sched.last_step >= 1
        runs[sampling] = m.result()
    grid = m.params.grid
    gx, gy = grid.points()
    theta = np.degrees(emission_angle(np.array([0.0, 0.0, 300.0]), np.array([1.0, 0.0, 0.0]),
                                      gx, gy, np.full(gx.size, 1.2))[0])
    window = (m.params.sampling_angle * 180.0 / np.pi) + 2.0 * 180.0 / (181 - 1) + 1.0
    assert np.all(evaluated[(theta > 100.5) & (theta < 119.5)])
    assert not np.any(evaluated[(theta < 100.0 - window) | (theta > 120.0 + window)])
    assert evaluated.mean() < 0.5
    np.testing.assert_allclose(10.0 ** (runs["adaptive"]["SEL"] / 10.0),
                               10.0 ** (runs["every_step"]["SEL"] / 10.0), rtol=1e-6)


def test_jump_keeps_the_last_sample_before_it():
    """A still source whose attitude jumps by 20 deg after 30 steps (as at the take-off's
    re-trim) and whose level drops there by 10 dB, rising by 0.04 dB per step before (evaluated every 12 steps, not in step 30): with
    adaptive sampling every receiver's LA,max is the level just before the jump (the
    every-step value, 1e-5 dB) and its exposure agrees with every-step sampling within the
    trapezoid's error on an exponential ramp that changes by at most sampling_level = 0.5 dB
    between samples: (0.1 ln 10 x 0.5)^2 / 12 = 1.1e-3 relative."""
    runs = {}
    for sampling in ("adaptive", "every_step"):
        m = _model(sampling, sampling_level=0.5)
        for k in range(1, 61):
            jump = k > 30
            src = SourceState(0.0, 0.0, 300.0, 0.0, 0.0, 0.0, 0.0,
                              np.radians(-20.0 if jump else 0.0), 0.0, 0.0, 101325.0, 288.15)
            level = 110.0 + 0.04 * k if not jump else 100.0
            m.step_spectrum(0.1 * k, 0.1, src, _flat_spectrum(level))
        runs[sampling] = m.result()
    a, b = runs["adaptive"], runs["every_step"]
    np.testing.assert_allclose(a["LA_max"], b["LA_max"], atol=1e-5)
    bound = (0.1 * np.log(10.0) * 0.5) ** 2 / 12.0
    np.testing.assert_allclose(10.0 ** (a["SEL"] / 10.0), 10.0 ** (b["SEL"] / 10.0), rtol=bound)


def test_parameters_are_checked():
    """sampling_angle, sampling_level and receiver_sampling are refused outside their ranges,
    naming the parameter."""
    grid = ReceiverGrid(0.0, 1000.0, 0.0, 1000.0, 500.0)
    from enoise.errors import ModelRangeError

    for kw, name in (({"emission_step_angle": 0.2}, "emission_step_angle"),
                     ({"sampling_angle": 0.5}, "sampling_angle"),
                     ({"sampling_level": 0.0}, "sampling_level"),
                     ({"sampling_error": 2.0}, "sampling_error"),
                     ({"receiver_sampling": "sometimes"}, "receiver_sampling")):
        with pytest.raises(ModelRangeError, match=name):
            NoiseParameters(grid=grid, **kw)


def _guard(spacing: float, t_end: float | None):
    grid = ReceiverGrid(-2000.0, 30000.0, -8000.0, 8000.0, spacing, height=1.2)
    fast_model = replay(NoiseParameters(grid=grid, observers=OBSERVERS), every=2, t_end=t_end)
    ref_model = replay(NoiseParameters(grid=grid, observers=OBSERVERS,
                                       receiver_sampling="every_step"), every=1, t_end=t_end,
                       stop_on_complete=t_end is None)
    fast, ref = fast_model.result(), ref_model.result()
    valid = ~ref["near_field"]
    for key in ("LA_max", "SEL"):
        loud = (ref[key] > GUARD_LEVEL) & valid
        assert loud.sum() > 100
        worst = float(np.max(np.abs(fast[key] - ref[key])[loud]))
        assert worst <= GUARD_DB, f"{key}: {worst:.3f} dB"
        for level in CONTOUR_LEVELS:
            a_ref = contour_geometry(ref["x"], ref["y"], ref[key], level).area_km2
            a_fast = contour_geometry(fast["x"], fast["y"], fast[key], level).area_km2
            assert a_ref > 0.0
            assert abs(a_fast / a_ref - 1.0) <= GUARD_AREA, f"{key} {level}: {a_fast} vs {a_ref}"
    # the observers' levels (exact propagation, source from the table) agree as well
    np.testing.assert_allclose(fast["obs_LA_max"], ref["obs_LA_max"], atol=GUARD_DB)
    np.testing.assert_allclose(fast["obs_SEL"], ref["obs_SEL"], atol=GUARD_DB)
    return fast_model, ref_model


def test_takeoff_first_90s_within_the_guard():
    """Accuracy guard on the first 90 s of the take-off, 400 m grid (module docstring)."""
    fast, _ = _guard(400.0, 90.0)
    assert fast.grid_evaluations < 0.4 * fast.communication_steps * fast.params.grid.count


@pytest.mark.slow
def test_complete_takeoff_footprint_within_the_guard():
    """Accuracy guard on the complete take-off footprint, 200 m grid (module docstring)."""
    fast, ref = _guard(200.0, None)
    assert fast.footprint_complete
    assert fast.grid_evaluations < 0.2 * fast.communication_steps * fast.params.grid.count


def _model_with_a_failing_sixth_step():
    """(model, spectrum, grid SEL after five good steps) of an adaptive model whose sixth
    step (t = 0.6 s) is taken with its compiled inputs failing ("injected failure")."""
    from enoise.errors import ModelRangeError

    m = _model("adaptive")
    spectrum = _flat_spectrum(130.0)
    for k in range(1, 6):
        m.step_spectrum(0.1 * k, 0.1, _source(x=-2000.0 + 10.0 * k, vx=100.0), spectrum)
    m.wait()
    sel_before = m.grid_metrics.SEL.copy()

    def broken(*args):
        raise ModelRangeError("injected failure")

    m._compiled_inputs = broken
    m.step_spectrum(0.6, 0.1, _source(x=-1940.0, vx=100.0), spectrum)
    return m, spectrum, sel_before


def test_a_failure_on_the_kernel_thread_surfaces_once_and_keeps_the_results():
    """The kernel's part of a step runs on a second thread (NoiseModel, "Concurrency"): an
    error there is raised by the next join (here wait()), once; the results up to the failed
    step are still written, with the failed step's grid maximum left NaN."""
    from enoise.errors import ModelRangeError

    m, spectrum, sel_before = _model_with_a_failing_sixth_step()
    with pytest.raises(ModelRangeError, match="injected failure"):
        m.wait()
    m.wait()   # raised once
    r = m.result()
    assert np.all(np.isfinite(r["SEL"])) and np.all(r["SEL"] >= sel_before.reshape(r["SEL"].shape) - 1e-9)
    assert np.isnan(r["LA_step_max"][-1]) and np.all(np.isfinite(r["LA_step_max"][:-1]))


def test_the_steps_queued_after_a_failed_kernel_step_are_not_accumulated():
    """Two steps' kernel calls may be queued at once (model.KERNEL_QUEUE): when the first
    fails, the one queued behind it is not run, so the grid holds exactly the steps before
    the failure (the same SEL to the bit) and the error is raised by the join, once."""
    from enoise.errors import ModelRangeError
    from enoise.noise.model import KERNEL_QUEUE

    assert KERNEL_QUEUE >= 2
    m, spectrum, sel_before = _model_with_a_failing_sixth_step()
    del m._compiled_inputs   # the next step's calls are valid, but queued behind the failure
    m.step_spectrum(0.7, 0.1, _source(x=-1930.0, vx=100.0), spectrum)
    with pytest.raises(ModelRangeError, match="injected failure"):
        m.wait()
    m.wait()   # raised once
    np.testing.assert_array_equal(m.grid_metrics.SEL, sel_before)
    r = m.result()
    assert np.all(np.isnan(r["LA_step_max"][-2:])) and np.all(np.isfinite(r["LA_step_max"][:-2]))


def test_tables_built_on_the_table_thread_equal_the_tables_built_in_place():
    """The kernel's new tables are built on a table thread while the previous step's sweep
    runs (NoiseModel, "Concurrency"): the take-off's first 100 s (ground roll, climb, re-trim,
    level segment) replayed with every table built in place on the calling thread instead
    gives every result array equal to the bit.  Reference: the in-place build; tolerance:
    none.  COARSE_TABLES: where a table is built does not depend on its resolution."""
    from enoise.noise import model as noise_model

    grid = ReceiverGrid(-2000.0, 30000.0, -8000.0, 8000.0, 400.0, height=1.2)
    built = {"thread": 0, "in place": 0}
    results = {}
    build = noise_model.NoiseModel._build
    for where in ("thread", "in place"):
        def counted(self, fn, *args, where=where, **kwargs):
            built[where] += 1
            if where == "thread":
                return build(self, fn, *args, **kwargs)
            return noise_model._Built(value=fn(*args, **kwargs))
        noise_model.NoiseModel._build = counted
        try:
            results[where] = replay(NoiseParameters(grid=grid, **COARSE_TABLES), every=2,
                                    t_end=100.0).result()
        finally:
            noise_model.NoiseModel._build = build
    assert built["thread"] == built["in place"] > 100   # the climb builds new tables
    a, b = results["thread"], results["in place"]
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def _nearest_receiver_distance(params, x, y, h):
    """Independent of the model: distance [m] from (x, y, h) to the grid's rectangle at the
    receiver height and to the observers."""
    g = params.grid
    hr = params.receiver_height
    dx = max(g.x_min - x, 0.0, x - g.x_max)
    dy = max(g.y_min - y, 0.0, y - g.y_max)
    ox, oy = params.observers.points()
    r = np.hypot(np.hypot(dx, dy), h - hr)
    return min(r, float(np.min(np.hypot(np.hypot(ox - x, oy - y), h - hr)))) if ox.size else r


def test_merged_emission_steps_keep_the_stated_bound():
    """The recorded take-off to t = 130 s, 0.1 s communication steps: merged emission steps
    only in the final (level) segment, each within V dt / (r - V dt) <= emission_step_angle at
    its end, at most EMISSION_STEP_MAX; the steps cover every communication step (their
    lengths sum to the time run); the level segment at 1500 m steps every 0.2-0.3 s; with
    emission_step_angle = 0 every communication step is an emission step.  COARSE_TABLES: the
    merge depends on the geometry and the source inputs, not on the tables."""
    from enoise.noise.model import EMISSION_STEP_MAX

    grid = ReceiverGrid(-2000.0, 30000.0, -8000.0, 8000.0, 800.0, height=1.2)
    params = NoiseParameters(grid=grid, observers=OBSERVERS, **COARSE_TABLES)
    model = replay(params, every=2, t_end=130.0, stop_on_complete=False)
    t_steps = model.result()["t_emission"]
    track = load_track()
    t_track = track["time"]
    calls = np.arange(2, t_track.size, 2)
    calls = calls[t_track[calls] <= 130.0 + 1e-9]
    assert model.communication_steps == calls.size
    assert t_steps[-1] == pytest.approx(t_track[calls[-1]], abs=1e-9)   # the kept call flushed
    lengths = np.diff(t_steps)
    merged = lengths > 0.1 + 1e-6
    assert merged.sum() > 100
    for t_end, dt in zip(t_steps[1:][merged], lengths[merged]):
        i = int(np.argmin(np.abs(t_track - t_end)))
        source, *_, final = states_at(track, i)
        assert final and dt <= EMISSION_STEP_MAX + 1e-9
        speed = np.sqrt(source.vx ** 2 + source.vy ** 2 + source.vh ** 2)
        r = _nearest_receiver_distance(params, source.x, source.y, source.h) - speed * dt
        assert speed * dt / r <= params.emission_step_angle * 1.02 + 1e-12, t_end
    level = (t_steps[1:] > 80.0)
    assert 0.2 - 1e-6 <= np.median(lengths[level]) <= 0.3 + 1e-6
    every = replay(NoiseParameters(grid=grid, observers=OBSERVERS, emission_step_angle=0.0,
                                   **COARSE_TABLES), every=2, t_end=100.0, stop_on_complete=False)
    assert every.steps == every.communication_steps == int(np.sum(t_track[calls] <= 100.0 + 1e-9))


def test_a_kept_call_is_stepped_before_a_call_of_another_segment():
    """Three level-segment calls (final segment) where the first merges the next two; then a
    call marked outside the final segment: the kept call is stepped first at its own time,
    then the new call, so no interval moves into the other segment."""
    grid = ReceiverGrid(-2000.0, 30000.0, -8000.0, 8000.0, 2000.0, height=1.2)
    model = NoiseModel(NoiseParameters(grid=grid))
    track = load_track()
    rows = [int(round(t / 0.05)) for t in (150.0, 150.1, 150.2, 150.3)]
    for i in rows[:3]:
        source, jet, engine, airframe, phase, final = states_at(track, i)
        model.advance(float(track["time"][i]), 0.1, source, jet, phase, final, engine, airframe)
    assert model.steps == 1                      # the first call stepped, the next two kept
    source, jet, engine, airframe, phase, _ = states_at(track, rows[3])
    assert model.advance(float(track["time"][rows[3]]), 0.1, source, jet, phase, False, engine,
                         airframe)
    np.testing.assert_allclose(model.result()["t_emission"], [150.0, 150.2, 150.3], atol=1e-9)
