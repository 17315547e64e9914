"""Source-receiver geometry of straight rays over a flat ground.

Frame (as enoise.flight.equations_of_motion): earth frame, origin at brake release, ``x``
along the take-off
direction, ``y`` to the right, ``h`` up.  Attitude ``phi, theta, psi`` are the 3-2-1
Euler angles of the body (x forward, y right, z down) relative to the local frame
north = x, east = y, down = -h.

Functions here take arrays and return arrays; all lengths in m, angles in rad.

References
----------
(Equation numbers of the books were not checked against printed copies; the formulas
are elementary and each is tested in tests/physics/noise/test_geometry.py.)

- Direction-cosine matrix of the 3-2-1 Euler sequence (Stevens, Lewis & Johnson,
  *Aircraft Control and Simulation*, 3rd ed. 2016, ch. 1): its first row is the body x
  axis in the local NED frame ``[cos(theta) cos(psi), cos(theta) sin(psi), -sin(theta)]``.
- Image-source geometry of a point source over a plane (Attenborough, Li & Horoshenkov,
  *Predicting Outdoor Sound*, 2007, ch. 2; the same as enoise.noise.ground_reflection):
  ``r1 = sqrt(d^2 + (hs - hr)^2)``, ``r2 = sqrt(d^2 + (hs + hr)^2)``, angle of
  incidence from the ground normal ``cos(theta_i) = (hs + hr) / r2``.
- Reception time of a moving source: ``t_r = t_e + r(t_e) / c``, hence
  ``dt_r / dt_e = 1 + (dr/dt_e) / c = 1 - M cos(theta_v)`` with ``M = |v| / c`` and
  ``theta_v`` the angle between the source velocity and the ray to the receiver
  (retarded time of a moving source, e.g. Dowling & Ffowcs Williams, *Sound and Sources
  of Sound*, 1983, ch. 9; checked against a finite difference in the tests).
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelRangeError


def body_x_axis(phi, theta, psi) -> np.ndarray:
    """Unit vector of the body x axis (engine inlet axis) in the (x, y, h) earth frame.

    Parameters
    ----------
    phi, theta, psi : float
        3-2-1 Euler angles [rad] (roll, pitch, heading from x towards y).

    Returns
    -------
    ndarray, shape (3,)
        ``(cos theta cos psi, cos theta sin psi, sin theta)``; roll does not move the
        x axis (first row of the 3-2-1 direction-cosine matrix, with ``h = -down``).
    """
    del phi  # the body x axis does not depend on roll
    ct = np.cos(theta)
    return np.array([ct * np.cos(psi), ct * np.sin(psi), np.sin(theta)], dtype=float)


def body_z_axis(phi, theta, psi) -> np.ndarray:
    """Unit vector of the body z axis (down through the cockpit floor) in the (x, y, h) frame.

    Third column of the 3-2-1 body-to-local direction-cosine matrix (Stevens & Lewis,
    *Aircraft Control and Simulation*, 2nd ed., eq. 1.3-20) with ``h = -down``:
    ``(cos phi sin theta cos psi + sin phi sin psi, cos phi sin theta sin psi - sin phi cos psi,
    -cos phi cos theta)``; (0, 0, -1) in wings-level, level flight.
    """
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array([cf * st * cp + sf * sp, cf * st * sp - sf * cp, -cf * ct], dtype=float)


def azimuth_cosine(source_position, inlet_axis, down_axis, receiver_x, receiver_y, receiver_h):
    """Cosine of the azimuth phi of each receiver about the inlet (flight) axis [-].

    ``cos phi = n . z_b / |n - (n . a) a|`` with n the unit vector from the source to the
    receiver, a the inlet axis and z_b the body z axis (perpendicular to a): phi = 0 in the
    aircraft's plane of symmetry below it (flyover), pi/2 to the side (Fink's airframe-noise
    azimuth, Zorumski 1982 sec. 8.8).  On the axis itself (sin theta < 1e-9) it is 1.
    """
    sx, sy, sh = (float(v) for v in source_position)
    a = np.asarray(inlet_axis, dtype=float)
    z = np.asarray(down_axis, dtype=float)
    dx = np.asarray(receiver_x, dtype=float) - sx
    dy = np.asarray(receiver_y, dtype=float) - sy
    dh = np.asarray(receiver_h, dtype=float) - sh
    r = np.sqrt(dx * dx + dy * dy + dh * dh)
    safe = np.where(r > 0.0, r, 1.0)
    along = (a[0] * dx + a[1] * dy + a[2] * dh) / safe
    down = (z[0] * dx + z[1] * dy + z[2] * dh) / safe
    sin_theta = np.sqrt(np.maximum(1.0 - along * along, 0.0))
    return np.where(sin_theta > 1e-9, np.clip(down / np.maximum(sin_theta, 1e-9), -1.0, 1.0), 1.0)


#: Penetration of the runway plane accepted as "on the ground" [m]: a flight model's ground
#: contact (tyre/strut compression) lets the reference point dip a little below h = 0; such
#: a source is evaluated at h = 0 (``ground_height``).  Deeper is a source below ground.
GROUND_TOLERANCE = 0.5


def ground_height(h: float) -> float:
    """Source height used for propagation [m]: ``h``, or 0 for -GROUND_TOLERANCE <= h < 0."""
    return 0.0 if -GROUND_TOLERANCE <= h < 0.0 else float(h)


def check_source_state(x, y, h, vx, vy, vh, phi, theta, psi) -> None:
    """Raise ModelRangeError for a non-finite source state or a source below ground.

    Parameters
    ----------
    x, y, h : float
        Source position [m]; ``h >= -GROUND_TOLERANCE`` (height above the runway plane;
        see :func:`ground_height`).
    vx, vy, vh : float
        Earth-frame velocity [m/s].
    phi, theta, psi : float
        Attitude [rad].
    """
    names = ("x", "y", "h", "vx", "vy", "vh", "phi", "theta", "psi")
    values = (x, y, h, vx, vy, vh, phi, theta, psi)
    bad = [f"{n} = {v}" for n, v in zip(names, values) if not np.isfinite(v)]
    if bad:
        raise ModelRangeError("non-finite source state: " + ", ".join(bad))
    if h < -GROUND_TOLERANCE:
        raise ModelRangeError(
            f"source below ground: h = {h} m < -{GROUND_TOLERANCE} m (ground-contact tolerance)")


def path_geometry(source_height: float, receiver_height, horizontal_distance):
    """Direct and ground-reflected path lengths and the angle of incidence.

    Parameters
    ----------
    source_height : float
        hs [m], >= 0.
    receiver_height : float or ndarray
        hr [m], >= 0.
    horizontal_distance : ndarray
        d [m], >= 0.

    Returns
    -------
    r1, r2, cos_incidence : ndarray
        Direct path [m], reflected (image-source) path [m] and cosine of the angle of
        incidence measured from the ground normal [-] (image source, see module docstring).
    """
    d = np.asarray(horizontal_distance, dtype=float)
    hs = float(source_height)
    hr = np.asarray(receiver_height, dtype=float)
    if hs < 0.0 or np.any(hr < 0.0):
        raise ModelRangeError(f"path_geometry: heights must be >= 0 (hs = {hs} m)")
    r1 = np.sqrt(d * d + (hs - hr) ** 2)
    r2 = np.sqrt(d * d + (hs + hr) ** 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_inc = np.where(r2 > 0.0, (hs + hr) / np.where(r2 > 0.0, r2, 1.0), 1.0)
    return r1, r2, cos_inc


def emission_angle(source_position, inlet_axis, receiver_x, receiver_y, receiver_h):
    """Emission angle from the inlet axis and the direct distance, per receiver.

    Parameters
    ----------
    source_position : array_like, shape (3,)
        (x, y, h) of the source [m].
    inlet_axis : array_like, shape (3,)
        Unit vector of the inlet (flight) direction, e.g. :func:`body_x_axis`.
    receiver_x, receiver_y, receiver_h : ndarray
        Receiver coordinates [m] (broadcastable).

    Returns
    -------
    theta, r1 : ndarray
        ``theta = arccos(a . (R - S) / |R - S|)`` in 0..pi [rad] (0 = straight ahead of
        the inlet, pi = down the jet), and ``r1 = |R - S|`` [m].
    """
    sx, sy, sh = (float(v) for v in source_position)
    ax, ay, ah = (float(v) for v in inlet_axis)
    dx = np.asarray(receiver_x, dtype=float) - sx
    dy = np.asarray(receiver_y, dtype=float) - sy
    dh = np.asarray(receiver_h, dtype=float) - sh
    r1 = np.sqrt(dx * dx + dy * dy + dh * dh)
    safe = np.where(r1 > 0.0, r1, 1.0)
    cos_theta = np.clip((ax * dx + ay * dy + ah * dh) / safe, -1.0, 1.0)
    return np.arccos(cos_theta), r1


def doppler_compression(source_position, velocity, sound_speed, receiver_x, receiver_y, receiver_h):
    """Reception-time compression ``dt_r / dt_e = 1 - M cos(theta_v)`` per receiver.

    Parameters
    ----------
    source_position : array_like, shape (3,)
        (x, y, h) of the source [m].
    velocity : array_like, shape (3,)
        (vx, vy, vh) earth-frame velocity of the source [m/s].
    sound_speed : float
        c [m/s] of the (uniform, still) propagation medium.
    receiver_x, receiver_y, receiver_h : ndarray
        Receiver coordinates [m].

    Returns
    -------
    ndarray
        ``1 - v . (R - S) / (|R - S| c)`` [-]; must be > 0 (subsonic approach).

    Raises
    ------
    ModelRangeError
        If the source approaches some receiver at or above the speed of sound.
    """
    sx, sy, sh = (float(v) for v in source_position)
    vx, vy, vh = (float(v) for v in velocity)
    dx = np.asarray(receiver_x, dtype=float) - sx
    dy = np.asarray(receiver_y, dtype=float) - sy
    dh = np.asarray(receiver_h, dtype=float) - sh
    r1 = np.sqrt(dx * dx + dy * dy + dh * dh)
    safe = np.where(r1 > 0.0, r1, 1.0)
    factor = 1.0 - (vx * dx + vy * dy + vh * dh) / (safe * float(sound_speed))
    if np.any(factor <= 0.0):
        raise ModelRangeError(
            "source approaches a receiver at or above the speed of sound "
            f"(min 1 - M cos = {float(np.min(factor)):.3g}); supersonic fly-over not modelled")
    return factor
