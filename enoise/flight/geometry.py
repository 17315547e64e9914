"""F-16 reference geometry, mass properties and engine angular momentum (SI).

Values of the Stevens & Lewis F-16 model (*Aircraft Control and Simulation*, 2nd ed., 2003,
sect. 3.5 and Table 3.5-1: S = 300 ft^2, b = 30 ft, cbar = 11.32 ft, x_cg,ref = 0.35 cbar,
Jxx = 9496, Jyy = 55814, Jzz = 63100, Jxz = 982 slug ft^2, engine angular momentum
h_eng = 160 slug ft^2/s), which are also those of NASA TP-1538 (Nguyen et al. 1979, Table I)
and of the University of Minnesota F-16 model.  The same numbers are in NASA's DAVE-ML
F16_inertia.dml (as reported by a public analysis of NASA TM-2015-218675's S-119 files).

The book's inertia belongs to its 20 500 lbf (9299 kg) aircraft.  The project default mass
is 11 190 kg; whether the inertia is scaled with mass is chosen in airframe.py
(documented there); the values here are the book's, converted exactly.
"""

from __future__ import annotations

from ..constants import FOOT, POUND_FORCE, SLUG  # noqa: F401  (foot [m], lbf [N], slug [kg])

#: slug ft^2 -> kg m^2.
SLUG_FT2 = SLUG * FOOT**2

#: Wing reference area S [m^2] (300 ft^2).
S = 300.0 * FOOT**2
#: Wing span b [m] (30 ft).
b = 30.0 * FOOT
#: Mean aerodynamic chord cbar [m] (11.32 ft).
cbar = 11.32 * FOOT
#: Reference centre-of-gravity position of the aerodynamic data [fraction of cbar].
xcg_ref = 0.35

#: Roll moment of inertia [kg m^2] (9496 slug ft^2).
Jxx = 9496.0 * SLUG_FT2
#: Pitch moment of inertia [kg m^2] (55814 slug ft^2).
Jyy = 55814.0 * SLUG_FT2
#: Yaw moment of inertia [kg m^2] (63100 slug ft^2).
Jzz = 63100.0 * SLUG_FT2
#: Product of inertia Jxz [kg m^2] (982 slug ft^2), S&L sign convention.
Jxz = 982.0 * SLUG_FT2
#: Engine rotor angular momentum along body x [kg m^2/s] (160 slug ft^2/s).
heng = 160.0 * SLUG_FT2
