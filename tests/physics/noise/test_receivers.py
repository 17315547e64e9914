"""Receiver grid and observers: layout and bad-input errors."""

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise.receivers import MAX_RECEIVERS, Observers, ReceiverGrid


def test_grid_layout():
    """Reference: the definition x_i = x_min + i*spacing up to x_max (exact, 0 tolerance)."""
    g = ReceiverGrid(-100.0, 100.0, 0.0, 50.0, 25.0)
    assert g.nx == 9 and g.ny == 3 and g.shape == (3, 9) and g.count == 27
    np.testing.assert_array_equal(g.x, np.arange(-100.0, 100.0 + 1, 25.0))
    px, py = g.points()
    assert px.shape == (27,)
    # row-major (ny, nx): k = j*nx + i
    assert px[9 * 2 + 4] == 0.0 and py[9 * 2 + 4] == 50.0
    assert g.height == 1.2


def test_grid_partial_last_line():
    """A max bound not on the lattice is not exceeded (exact)."""
    g = ReceiverGrid(0.0, 10.0, 0.0, 10.0, 3.0)
    assert g.x[-1] == 9.0 and g.nx == 4


@pytest.mark.parametrize("kwargs, match", [
    (dict(spacing=0.0), "grid_spacing"),
    (dict(spacing=-5.0), "grid_spacing"),
    (dict(spacing=float("nan")), "not finite"),
    (dict(x_max=-100.0), "empty grid"),
    (dict(y_max=-200.0), "inverted grid"),
    (dict(x_min=float("inf")), "not finite"),
    (dict(spacing=0.5), "more than the maximum"),
    (dict(height=-1.0), "receiver_height"),
])
def test_grid_bad_input(kwargs, match):
    """Bad grid parameters raise ModelRangeError naming the problem."""
    base = dict(x_min=-100.0, x_max=1000.0, y_min=-100.0, y_max=100.0, spacing=10.0)
    base.update(kwargs)
    with pytest.raises(ModelRangeError, match=match):
        ReceiverGrid(**base)


def test_max_receivers_boundary():
    """Exactly MAX_RECEIVERS receivers is accepted, one more row is not (exact count)."""
    ReceiverGrid(0.0, 499.0, 0.0, MAX_RECEIVERS / 500 - 1, 1.0)
    with pytest.raises(ModelRangeError):
        ReceiverGrid(0.0, 499.0, 0.0, MAX_RECEIVERS / 500, 1.0)


def test_observers():
    """Observers: equal lengths, at most 8, finite."""
    o = Observers((0.0, 100.0), (0.0, -450.0))
    assert o.count == 2
    with pytest.raises(ModelRangeError, match="observers"):
        Observers((0.0, 1.0), (0.0,))
    with pytest.raises(ModelRangeError, match="more than the maximum"):
        Observers(tuple(range(9)), tuple(range(9)))
    with pytest.raises(ModelRangeError, match="obs2_y"):
        Observers((0.0, 1.0), (0.0, float("nan")))
