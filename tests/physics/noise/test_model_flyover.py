"""Steady straight level fly-overs through NoiseModel with a fixed test source.

The source spectrum here is a test input (isotropic, 1 Pa^2 per band at 1 m, or a smooth
directive source), so the checks isolate propagation and metric accumulation from the jet
source model: equal source strength at both speeds, as the SEL speed law requires.
"""

import json

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise.model import JetState, NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import Observers, ReceiverGrid

H = 150.0
GRID = ReceiverGrid(-1000.0, 1000.0, -1500.0, 1500.0, 100.0)


def _ground_available():
    try:
        import enoise.noise.ground_reflection  # noqa: F401
        import enoise.noise.delany_bazley  # noqa: F401
    except ImportError:
        return False
    return True


GROUND_CASES = [False, True] if _ground_available() else [False]


def isotropic(n_bands):
    return lambda theta: np.ones((np.size(theta), n_bands))


def directive(f):
    def spectrum(theta):
        shape = np.exp(-((np.asarray(theta)[:, None] - np.radians(140.0)) / 0.4) ** 2)
        return np.ones((1, f.size)) * (0.05 + shape)
    return spectrum


def fly(model, speed, spectrum, dx=50.0, x_start=-4000.0, x_end=4000.0):
    """Level flight along y = 0 at height H; samples every dx metres of track."""
    dt = dx / speed
    n = int(round((x_end - x_start) / dx)) + 1
    for k in range(n):
        x = x_start + k * dx
        src = SourceState(x=x, y=0.0, h=H, vx=speed, vy=0.0, vh=0.0, phi=0.0, theta=0.0, psi=0.0,
                          Mach=speed / model.sound_speed, p_amb=101325.0, T_amb=288.15)
        model.step_spectrum(k * dt, dt, src, spectrum)
    return model


def _model(ground, **kw):
    return NoiseModel(NoiseParameters(grid=GRID, ground=ground, **kw))


@pytest.mark.parametrize("ground", GROUND_CASES)
def test_footprint_symmetric_and_monotonic(ground):
    """Level fly-over along y = 0: LA_max and SEL symmetric about the track to 0.01 dB;
    LA_max strictly falling with lateral distance |y| at every x (smooth footprint)."""
    m = _model(ground)
    fly(m, 100.0, isotropic(m.f.size))
    r = m.result()
    for key in ("LA_max", "SEL"):
        a = r[key]
        assert np.max(np.abs(a - a[::-1, :])) <= 0.01, key
        assert np.all(np.isfinite(a))
    half = r["LA_max"][r["y"] >= 0.0]  # rows from y = 0 outwards
    steps = np.diff(half, axis=0)
    assert np.all(steps < 0.0), f"LA_max not falling with lateral distance: max step {steps.max()}"


@pytest.mark.parametrize("ground", GROUND_CASES)
def test_sel_speed_law(ground):
    """SEL(V2) - SEL(V1) = 10 lg(V1/V2) +- 0.5 dB at equal source strength (exposure time ~ 1/V),
    V1 = 100 m/s, V2 = 200 m/s, same track samples."""
    sel = {}
    for v in (100.0, 200.0):
        m = _model(ground)
        fly(m, v, isotropic(m.f.size))
        sel[v] = m.result()["SEL"]
    delta = sel[200.0] - sel[100.0]
    expected = 10 * np.log10(100.0 / 200.0)
    assert np.max(np.abs(delta - expected)) <= 0.5, (delta.min(), delta.max())


def test_la_max_time_ordering_along_track():
    """Time of LA_max rises with x along the track (receivers at y = 0, directive source),
    and lies after the emission time of closest approach plus the propagation time H/c
    for a source radiating mostly aft (peak 140 deg)."""
    m = _model(False)
    fly(m, 100.0, directive(m.f))
    r = m.result()
    on_track = r["t_LA_max"][r["y"] == 0.0][0]
    assert np.all(np.diff(on_track) > 0.0)
    t_overhead = (r["x"] + 4000.0) / 100.0 + (H - 1.2) / m.sound_speed
    assert np.all(on_track > t_overhead)


def test_observers_match_grid_and_result_file(tmp_path):
    """An observer on a grid node agrees with the grid to 0.2 dB (exact vs tabulated kernel);
    the npz holds the keys README.md lists for noise.npz with shapes (ny, nx) and finite values."""
    p = NoiseParameters(grid=GRID, observers=Observers((0.0, 500.0), (0.0, -300.0)), ground=False)
    m = NoiseModel(p)
    fly(m, 100.0, directive(m.f), dx=100.0)
    r = m.result()
    j, i = np.where(r["y"] == -300.0)[0][0], np.where(r["x"] == 500.0)[0][0]
    assert abs(r["obs_LA_max"][1] - r["LA_max"][j, i]) <= 0.2
    assert abs(r["obs_SEL"][1] - r["SEL"][j, i]) <= 0.2
    path = m.write(tmp_path / "noise.npz")
    with np.load(path) as z:
        assert z["LA_max"].shape == (GRID.ny, GRID.nx) == z["SEL"].shape
        assert z["x"].shape == (GRID.nx,) and z["y"].shape == (GRID.ny,)
        assert z["f"].shape == (24,)
        assert z["obs_band_levels"].shape == (m.steps, 2, 24)
        assert all(np.all(np.isfinite(z[k])) for k in ("LA_max", "SEL", "t_LA_max", "Lden"))
        meta = json.loads(str(z["metadata"]))
    assert meta["steps"] == m.steps
    out = m.observer_levels(1e6)  # long after: everything has arrived
    assert np.all(out["LA"] == r["obs_LA"][-1])
    np.testing.assert_allclose(out["LA_max"], r["obs_LA_max"], atol=1e-12)
    np.testing.assert_allclose(out["SEL"], r["obs_SEL"], atol=1e-9)
    early = m.observer_levels(float(r["obs_t_reception"][0].min()) - 1e-3)  # nothing yet
    assert np.all(early["LA_max"] == -100.0) and np.all(early["SEL"] == -100.0)


def test_observer_levels_at_any_time_equal_the_per_observer_interpolation():
    """The observers' causal outputs at times before, at, between and after the samples'
    reception times (times within the flight: part of the sound not yet received) equal, to the bit, the
    per-observer definition: LA and OASPL by metrics.level_at_reception_time over the samples
    (numpy.interp between the bracketing samples), LA,max the largest received level and the
    level arriving, SEL from the exposure received. Reference: metrics.level_at_reception_time
    and metrics.level_from_energy; tolerance: none (identical floats)."""
    from enoise.noise import metrics

    p = NoiseParameters(grid=GRID, observers=Observers((0.0, 500.0, -800.0), (0.0, -300.0, 900.0)),
                        ground=False)
    m = NoiseModel(p)
    fly(m, 100.0, directive(m.f), dx=100.0)
    hist = m._obs_history
    n = hist.n
    tr = hist.t_reception[:n]
    times = np.concatenate([tr[::7].ravel(), tr[::5].ravel() + 0.013, [tr.min() - 1.0, tr.max() + 1.0]])
    for t in times:
        out = m.observer_levels(float(t))
        for k in range(3):
            received = tr[:, k] <= t
            la = metrics.level_at_reception_time(tr[:, k], hist.LA[:n, k], t)
            oaspl = metrics.level_at_reception_time(tr[:, k], hist.OASPL[:n, k], t)
            exposure = float(np.sum(hist.exposure_running_sum[:n, k][received][-1:]))
            assert out["LA"][k] == la and out["OASPL"][k] == oaspl, (t, k)
            la_max = max(float(np.max(hist.LA[:n, k][received], initial=-100.0)), la)
            assert out["LA_max"][k] == la_max, (t, k)
            assert out["SEL"][k] == metrics.level_from_energy(
                exposure / metrics.SEL_REFERENCE_DURATION), (t, k)


@pytest.mark.parametrize("kwargs, match", [
    (dict(f_min=20.0), "frequency range"),
    (dict(f_max=20000.0), "frequency range"),
    (dict(f_min=1000.0, f_max=500.0), "frequency range"),
    (dict(source_method="magic"), "source_method"),
    (dict(absorption="iso"), "absorption"),
    (dict(relative_humidity=float("nan")), "not finite"),
    (dict(n_day=0.0), "movement counts"),
])
def test_bad_parameters(kwargs, match):
    """Bad parameters -> ModelRangeError naming them."""
    with pytest.raises(ModelRangeError, match=match):
        NoiseParameters(grid=GRID, **kwargs)


@pytest.mark.parametrize("bad", [dict(x=np.nan), dict(h=-1.0), dict(Mach=np.inf),
                                 dict(T_amb=-3.0)])
def test_bad_source_state(bad):
    """Non-finite source state or source below ground -> ModelRangeError."""
    state = dict(x=0.0, y=0.0, h=100.0, vx=100.0, vy=0.0, vh=0.0, phi=0.0, theta=0.0, psi=0.0,
                 Mach=0.3, p_amb=101325.0, T_amb=288.15)
    state.update(bad)
    with pytest.raises(ModelRangeError):
        SourceState(**state)


def test_step_time_must_increase():
    """A repeated emission time or dt <= 0 raises instead of double-counting exposure."""
    m = _model(False)
    src = SourceState(0.0, 0.0, 100.0, 100.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 101325.0, 288.15)
    m.step_spectrum(0.0, 0.1, src, isotropic(m.f.size))
    with pytest.raises(ModelRangeError):
        m.step_spectrum(0.0, 0.1, src, isotropic(m.f.size))
    with pytest.raises(ModelRangeError):
        m.step_spectrum(1.0, 0.0, src, isotropic(m.f.size))


def test_jet_source_flyover_symmetric_and_monotonic():
    """With the Stone jet source (NoiseModel.step, military-power-like jet, Mach 0.29,
    grass ground, ISO 9613-1): footprint symmetric about the track to 0.01 dB and LA_max
    strictly falling with lateral distance, all values finite."""
    m = NoiseModel(NoiseParameters(grid=GRID, sources=("jet_mixing",)))
    jet = JetState(800.0, 1000.0, 800.0, 0.44, 0.4)
    speed, dx = 100.0, 100.0
    for k in range(81):
        src = SourceState(x=-4000.0 + k * dx, y=0.0, h=H, vx=speed, vy=0.0, vh=0.0, phi=0.0,
                          theta=0.0, psi=0.0, Mach=speed / m.sound_speed, p_amb=101325.0,
                          T_amb=288.15)
        m.step(k * dx / speed, dx / speed, src, jet)
    r = m.result()
    assert np.all(np.isfinite(r["LA_max"])) and np.all(np.isfinite(r["SEL"]))
    assert np.max(np.abs(r["LA_max"] - r["LA_max"][::-1, :])) <= 0.01
    assert np.max(np.abs(r["SEL"] - r["SEL"][::-1, :])) <= 0.01
    half = r["LA_max"][r["y"] >= 0.0]
    assert np.all(np.diff(half, axis=0) < 0.0)


def test_absorption_options():
    """absorption = none / iso9613_1 / sae_arp866a: finite grids; without absorption every
    receiver is at least as loud as with it (absorption only removes energy), and the two
    standards agree within 2 dB on LA_max over this 150 m fly-over footprint (absorption
    removes 2-9 dB of LA here; the standards' coefficients differ by up to about 20 %)."""
    out = {}
    for absorption in ("none", "iso9613_1", "sae_arp866a"):
        m = _model(False, absorption=absorption)
        fly(m, 100.0, isotropic(m.f.size), dx=100.0)
        out[absorption] = m.result()["LA_max"]
        assert np.all(np.isfinite(out[absorption]))
    assert np.all(out["none"] >= out["iso9613_1"]) and np.all(out["none"] >= out["sae_arp866a"])
    assert np.max(np.abs(out["iso9613_1"] - out["sae_arp866a"])) <= 2.0


def test_source_on_ground_within_contact_tolerance():
    """SourceState with h = -2 mm (flight-model ground contact) is stored as h = 0."""
    s = SourceState(0.0, 0.0, -0.002, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.03, 101325.0, 288.15)
    assert s.h == 0.0


def test_failed_step_leaves_results_unchanged():
    """A step whose source spectrum is NaN raises ModelRangeError and changes nothing: the
    grid stays finite and equal to the result before the failed step."""
    m = _model(False)
    src = SourceState(0.0, 0.0, 100.0, 100.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 101325.0, 288.15)
    m.step_spectrum(0.0, 0.1, src, isotropic(m.f.size))
    before = m.result()
    with pytest.raises(ModelRangeError):
        m.step_spectrum(0.1, 0.1, src, lambda th: np.full((np.size(th), m.f.size), np.nan))
    after = m.result()
    assert m.steps == 1
    for key in ("LA_max", "SEL", "t_LA_max"):
        np.testing.assert_array_equal(after[key], before[key])
