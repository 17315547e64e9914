"""Source-receiver geometry (enoise.noise.geometry)."""

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import geometry


def test_body_x_axis():
    """Reference: first row of the 3-2-1 direction-cosine matrix (Stevens & Lewis ch. 1) with
    h = -down, hand values (tolerance 1e-15)."""
    np.testing.assert_allclose(geometry.body_x_axis(0.3, 0.0, 0.0), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(geometry.body_x_axis(0.0, 0.0, np.pi / 2), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(geometry.body_x_axis(0.1, np.radians(30), 0.0),
                               [np.cos(np.radians(30)), 0, 0.5], atol=1e-15)


def test_path_geometry():
    """Image source: the direct path is a 3-4-5 triangle (hs - hr = 3, d = 4), the image path
    hypot(4, 5.4) (hs + hr = 5.4), exact to 1e-12."""
    r1, r2, c = geometry.path_geometry(4.2, 1.2, np.array([4.0]))
    np.testing.assert_allclose(r1, [5.0], rtol=1e-12)
    np.testing.assert_allclose(r2, [np.hypot(4.0, 5.4)], rtol=1e-12)
    np.testing.assert_allclose(c, [5.4 / np.hypot(4.0, 5.4)], rtol=1e-12)
    with pytest.raises(ModelRangeError):
        geometry.path_geometry(-1.0, 1.2, np.array([1.0]))


def test_emission_angle():
    """Ahead = 0, behind = pi, below in level flight = pi/2 (tolerance 1e-12)."""
    axis = geometry.body_x_axis(0.0, 0.0, 0.0)
    th, r = geometry.emission_angle((0.0, 0.0, 100.0), axis,
                                    np.array([1000.0, -1000.0, 0.0]), np.zeros(3),
                                    np.array([100.0, 100.0, 0.0]))
    np.testing.assert_allclose(th, [0.0, np.pi, np.pi / 2], atol=1e-12)
    np.testing.assert_allclose(r, [1000.0, 1000.0, 100.0])


def test_doppler_compression():
    """dt_r/dt_e = 1 - M cos(theta): ahead 1 - M, behind 1 + M, abeam 1 (tolerance 1e-12)."""
    c = 340.0
    f = geometry.doppler_compression((0, 0, 0), (102.0, 0, 0), c,
                                     np.array([500.0, -500.0, 0.0]), np.array([0, 0, 300.0]),
                                     np.zeros(3))
    np.testing.assert_allclose(f, [0.7, 1.3, 1.0], atol=1e-12)
    with pytest.raises(ModelRangeError, match="speed of sound"):
        geometry.doppler_compression((0, 0, 0), (400.0, 0, 0), c, np.array([500.0]),
                                     np.zeros(1), np.zeros(1))


def test_reception_time_compression_matches_finite_difference():
    """1 - M cos(theta) equals d(t_e + r/c)/dt_e by central difference (rel. 1e-6)."""
    c = 340.0
    v = np.array([80.0, 5.0, 12.0])
    s0 = np.array([-300.0, 20.0, 150.0])
    rec = np.array([200.0, -400.0, 1.2])
    h = 1e-3
    t_r = [t + np.linalg.norm(rec - (s0 + v * t)) / c for t in (-h, h)]
    fd = (t_r[1] - t_r[0]) / (2 * h)
    f = geometry.doppler_compression(s0, v, c, rec[:1], rec[1:2], rec[2:])
    np.testing.assert_allclose(f, [fd], rtol=1e-6)


@pytest.mark.parametrize("bad", [dict(x=np.nan), dict(vh=np.inf), dict(psi=np.nan), dict(h=-0.51)])
def test_check_source_state(bad):
    """Non-finite state or a source below ground -> ModelRangeError."""
    state = dict(x=0.0, y=0.0, h=10.0, vx=0.0, vy=0.0, vh=0.0, phi=0.0, theta=0.0, psi=0.0)
    state.update(bad)
    with pytest.raises(ModelRangeError):
        geometry.check_source_state(**state)


def test_ground_contact_tolerance():
    """A reference point a few mm below the runway (ground-contact compression of the flight
    model) is on the ground, h = 0; below -0.5 m (here -0.6 m) it is an error (exact)."""
    geometry.check_source_state(0.0, 0.0, -0.002, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert geometry.ground_height(-0.002) == 0.0 and geometry.ground_height(3.0) == 3.0
    with pytest.raises(ModelRangeError, match="below ground"):
        geometry.check_source_state(0.0, 0.0, -0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
