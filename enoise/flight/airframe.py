"""F-16 mass properties for the 6-DOF model.

The geometry and the book inertia come from :mod:`enoise.flight.geometry` (Stevens & Lewis,
*Aircraft Control and Simulation*, 2nd ed., Table 3.5-1: W = 20 500 lbf, Jxx = 9496,
Jyy = 55 814, Jzz = 63 100, Jxz = 982 slug ft^2, engine angular momentum 160 slug ft^2/s,
S = 300 ft^2, b = 30 ft, cbar = 11.32 ft, reference c.g. 0.35 cbar).

Inertia treatment (documented choice)
-------------------------------------
The project's default mass is 11 190 kg (the NLR E-NoiSE study's take-off mass),
heavier than the book's 20 500 lbf
(9 298.6 kg). With ``inertia="scaled"`` (default) every moment and product of inertia is
multiplied by ``mass / BOOK_MASS``, i.e. the radii of gyration of the book are kept. This is
the usual first-order correction when extra mass (internal fuel, stores) is distributed like
the empty airframe; it makes the pitch and roll responses per unit control independent of the
mass choice. ``inertia="book"`` keeps the book inertia unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..constants import G0, LBF  # noqa: F401  (pound-force [N], standard gravity [m/s^2])
from ..errors import ModelRangeError

#: Book weight 20 500 lbf as a mass [kg] (Stevens & Lewis Table 3.5-1).
BOOK_MASS = 20500.0 * LBF / G0
#: Project default mass [kg] (the NLR E-NoiSE study's take-off mass).
DEFAULT_MASS = 11190.0
#: Default c.g. position [fraction of cbar]. 0.30 cbar is the position used in the
#: University of Minnesota F-16 model's trim examples (stable static margin); the aero
#: tables are referenced to geometry.xcg_ref (0.35).
DEFAULT_XCG = 0.30


@dataclass(frozen=True)
class Airframe:
    """Mass properties and reference geometry of the rigid aircraft.

    Parameters
    ----------
    mass : float
        Aircraft mass m [kg], > 0.
    S, b, cbar : float
        Wing reference area [m^2], span [m], mean aerodynamic chord [m].
    Jxx, Jyy, Jzz, Jxz : float
        Body-axis moments and product of inertia [kg m^2] (Jxz with the Stevens & Lewis sign,
        J = [[Jxx, 0, -Jxz], [0, Jyy, 0], [-Jxz, 0, Jzz]]).
    heng : float
        Engine rotor angular momentum along body x [kg m^2/s].
    xcg : float
        C.g. position [fraction of cbar], 0.1..0.5.
    """

    mass: float
    S: float
    b: float
    cbar: float
    Jxx: float
    Jyy: float
    Jzz: float
    Jxz: float
    heng: float
    xcg: float = DEFAULT_XCG

    def __post_init__(self):
        if not (np.isfinite(self.mass) and self.mass > 0.0):
            raise ModelRangeError(f"mass = {self.mass} kg: must be a finite positive number")
        for name in ("S", "b", "cbar", "Jxx", "Jyy", "Jzz"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ModelRangeError(f"{name} = {value}: must be finite and positive")
        if not (np.isfinite(self.xcg) and 0.1 <= self.xcg <= 0.5):
            raise ModelRangeError(f"xcg = {self.xcg} outside 0.1..0.5 cbar")
        if self.Jxx * self.Jzz - self.Jxz**2 <= 0.0:
            raise ModelRangeError("inertia matrix is not positive definite")

    @property
    def inertia(self) -> np.ndarray:
        """Inertia matrix J [kg m^2] in body axes (x forward, y right, z down)."""
        return np.array(
            [[self.Jxx, 0.0, -self.Jxz], [0.0, self.Jyy, 0.0], [-self.Jxz, 0.0, self.Jzz]]
        )


def f16_airframe(
    mass: float = DEFAULT_MASS,
    inertia: Literal["scaled", "book"] = "scaled",
    xcg: float = DEFAULT_XCG,
) -> Airframe:
    """The F-16 airframe at a given mass (see the module docstring for the inertia choice).

    Parameters
    ----------
    mass : float
        Mass [kg], > 0 (11 190 kg default).
    inertia : {"scaled", "book"}
        "scaled": book inertia times mass / BOOK_MASS; "book": book inertia.
    xcg : float
        C.g. position [fraction of cbar].
    """
    from . import geometry

    if not (np.isfinite(mass) and mass > 0.0):
        raise ModelRangeError(f"mass = {mass} kg: must be a finite positive number")
    if inertia == "scaled":
        k = mass / BOOK_MASS
    elif inertia == "book":
        k = 1.0
    else:
        raise ModelRangeError(f"inertia = {inertia!r}: allowed 'scaled' or 'book'")
    return Airframe(
        mass=float(mass),
        S=float(geometry.S),
        b=float(geometry.b),
        cbar=float(geometry.cbar),
        Jxx=k * float(geometry.Jxx),
        Jyy=k * float(geometry.Jyy),
        Jzz=k * float(geometry.Jzz),
        Jxz=k * float(geometry.Jxz),
        heng=float(geometry.heng),
        xcg=float(xcg),
    )
