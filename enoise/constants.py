"""Physical constants and unit conversion factors used across E-NoiSE (SI).

One place for every conversion factor and standard-atmosphere constant, each with its
source.  Unit conversions: B. N. Taylor and A. Thompson, "Guide for the Use of the
International System of Units (SI)", NIST Special Publication 811, 2008 edition, Appendix B.8
(factors marked exact there are exact here).  Atmosphere: ISO 2533:1975, Standard Atmosphere,
Table 1 (sea-level values and the constants of the air).
"""

# ------------------------------------------------------------------------ unit conversions

#: International foot [m] (NIST SP 811 B.8: 3.048 E-01, exact).
FOOT = 0.3048
#: Pound-force [N] (NIST SP 811 B.8: 4.448 221 615 260 5 E+00, exact).
POUND_FORCE = 4.4482216152605
#: Pound (avoirdupois) mass [kg] (NIST SP 811 B.8: 4.535 923 7 E-01, exact).
POUND_MASS = 0.45359237
#: Slug [kg]: 1 lbf s^2/ft (NIST SP 811 B.8: 1.459 390 E+01), from the two exact factors.
SLUG = POUND_FORCE / FOOT
#: International knot [m/s]: 1852 m per 3600 s, exact (NIST SP 811 B.8: 5.144 444 E-01).
KNOT = 1852.0 / 3600.0

#: Short names.
FT = FOOT
KT = KNOT
LBF = POUND_FORCE
LBM = POUND_MASS

# ------------------------------------------------------------------------ atmosphere (ISO 2533)

#: Standard acceleration of gravity g_n [m/s^2] (ISO 2533 Table 1; 3rd CGPM 1901; exact).
G0 = 9.80665
#: Specific gas constant of dry air R = R*/M [J/(kg K)] (ISO 2533 Table 1).
R_AIR = 287.05287
#: Ratio of specific heats of air kappa [-] (ISO 2533 Table 1).
GAMMA = 1.4
#: Sea-level temperature T_0 [K] (ISO 2533 Table 1).
T0 = 288.15
#: Sea-level pressure p_0 [Pa] (ISO 2533 Table 1).
P0 = 101325.0
