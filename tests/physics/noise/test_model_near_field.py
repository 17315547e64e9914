"""NoiseModel near-field flag and silent jet source.

References: the far-field clamp of enoise.noise.kernel (receivers closer than
far_field_distance are evaluated at it and flagged), and the silent-source rule of
enoise.noise.jet_source (Vj <= Va: zero jet-mixing noise, relative-velocity models).
"""

import json

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise.model import FAR_FIELD_DISTANCE, JetState, NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import Observers, ReceiverGrid

GRID = ReceiverGrid(-100.0, 300.0, -100.0, 100.0, 10.0)
OBS = Observers((50.0, 50.0), (1.0, 200.0), 1.2)
JET = JetState(jet_velocity=800.0, jet_T_total=1000.0, jet_T_static=720.0, jet_density=0.47,
               jet_area=0.4)
C_AMB = 340.294


def _source(x, speed=60.0, mach=None, h=0.0):
    return SourceState(x=x, y=0.0, h=h, vx=speed, vy=0.0, vh=0.0, phi=0.0, theta=0.0, psi=0.0,
                       Mach=speed / C_AMB if mach is None else mach, p_amb=101325.0,
                       T_amb=288.15)


def _roll(model, n=9, dx=30.0, speed=60.0, jet=JET):
    for k in range(n):
        model.step(k * dx / speed + 0.1, dx / speed, _source(k * dx, speed), jet)
    return model


def test_ground_roll_flags_centreline_receivers():
    """Ground roll along y = 0 from x = 0 to 240 m: exactly the grid receivers within 30 m of
    some source sample (direct distance, hs = 0, hr = 1.2 m) are flagged near_field, the
    observer on the centreline at (50, 1) is flagged and the one at (50, 200) is not; the
    metadata counts them; no level is NaN and LA_max is far below the unclamped 1 m
    value: every LA_max is at most the loudest level on the 30 m sphere around a source sample
    (exact model, any direction) + 0.2 dB (the kernel's tabulation tolerance)."""
    m = _roll(NoiseModel(NoiseParameters(grid=GRID, observers=OBS, sources=("jet_mixing",))))
    r = m.result()
    xs = np.arange(9) * 30.0
    gx, gy = np.meshgrid(r["x"], r["y"])
    dist = np.min(np.sqrt((gx[..., None] - xs) ** 2 + gy[..., None] ** 2 + 1.2**2), axis=-1)
    np.testing.assert_array_equal(r["near_field"], dist < FAR_FIELD_DISTANCE)
    assert r["near_field"].shape == (GRID.ny, GRID.nx) and r["near_field"].dtype == bool
    np.testing.assert_array_equal(r["obs_near_field"], [True, False])
    meta = json.loads(str(r["metadata"]))
    assert meta["near_field_receivers"] == int(r["near_field"].sum()) > 0
    assert meta["near_field_observers"] == 1
    assert meta["far_field_distance_m"] == FAR_FIELD_DISTANCE
    assert meta["silent_source_steps"] == 0
    for key in ("LA_max", "SEL", "obs_LA_max", "obs_SEL"):
        assert np.all(np.isfinite(r[key])), key
    from enoise.noise.kernel import exact_levels
    from enoise.noise.geometry import body_x_axis

    az = np.radians(np.arange(0.0, 360.0, 0.5))
    d30 = np.sqrt(FAR_FIELD_DISTANCE**2 - 1.2**2)
    src = _source(0.0)
    ring = exact_levels(d30 * np.cos(az), d30 * np.sin(az), 1.2, src.position, body_x_axis(0, 0, 0),
                        src.velocity, m.source_spectrum(src, JET), m.propagation,
                        far_field_distance=FAR_FIELD_DISTANCE)
    assert r["LA_max"].max() <= ring.LA.max() + 0.2
    unclamped = _roll(NoiseModel(NoiseParameters(grid=GRID, observers=OBS, sources=("jet_mixing",),
                                                 far_field_distance=1.0))).result()
    assert unclamped["LA_max"].max() > r["LA_max"].max() + 10.0
    assert not unclamped["near_field"][dist >= 1.0].any()


def test_far_field_distance_validated():
    """far_field_distance outside 1..1000 m or non-finite is rejected (ModelRangeError)."""
    for bad in (0.5, 2000.0, float("nan")):
        with pytest.raises(ModelRangeError, match="far_field_distance"):
            NoiseParameters(grid=GRID, far_field_distance=bad)


def test_silent_source_steps_counted_not_raised():
    """A jet not faster than the flight (Vj = 150 m/s at Va = 0.5 c = 170 m/s, and Vj = 0) is
    a silent source: the steps run, are counted in silent_source_steps, leave the
    accumulators at the -100 dB floor (no NaN, no -inf), and a later audible step still
    counts normally (LA_max equal to that of a run with only the audible step, exact)."""
    params = NoiseParameters(grid=GRID, observers=OBS, sources=("jet_mixing",))
    m = NoiseModel(params)
    slow = JetState(jet_velocity=150.0, jet_T_total=600.0, jet_T_static=590.0, jet_density=0.6,
                    jet_area=0.4)
    m.step(0.5, 0.5, _source(170.0, mach=0.5, h=200.0), slow)
    m.step(1.0, 0.5, _source(170.0, mach=0.5, h=200.0), JetState(0.0, 288.15, 288.15, 1.225, 0.4))
    r = m.result()
    assert json.loads(str(r["metadata"]))["silent_source_steps"] == 2
    assert np.all(r["LA_max"] == -100.0) and np.all(r["SEL"] < -99.0)  # floor energy only
    assert np.all(np.isfinite(r["obs_OASPL"])) and np.all(r["obs_LA"] == -100.0)
    loud = _source(170.0, mach=0.3, h=200.0)
    m.step(1.5, 0.5, loud, JET)
    ref = NoiseModel(params)
    ref.step(1.5, 0.5, loud, JET)
    np.testing.assert_array_equal(m.result()["LA_max"], ref.result()["LA_max"])
    assert m.silent_source_steps == 2 and ref.silent_source_steps == 0


def test_negative_jet_velocity_still_raises():
    """Genuinely invalid jet input (negative velocity) raises ModelRangeError (bad input is
    an error, never a silent source)."""
    m = NoiseModel(NoiseParameters(grid=GRID, sources=("jet_mixing",)))
    with pytest.raises(ModelRangeError, match="jet_velocity"):
        m.step(0.5, 0.5, _source(0.0), JetState(-5.0, 600.0, 590.0, 0.6, 0.4))
    assert m.steps == 0 and m.silent_source_steps == 0
