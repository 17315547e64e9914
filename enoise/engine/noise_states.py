"""Engine states that the noise-source methods need, derived from a solved F100 operating point.

The cycle (:class:`enoise.engine.F100Engine`) keeps its station values in
``EngineOutput.stations``; these helpers turn them into the inputs of
:mod:`enoise.noise.shock_associated_noise` (nozzle design Mach number),
:mod:`enoise.noise.heidmann_fan` (:class:`~enoise.noise.heidmann_fan.FanState`) and
:mod:`enoise.noise.core_combustion` (:class:`~enoise.noise.core_combustion.CombustorState`).
Existing engine outputs are unchanged. Fan data (diameter, stages, blade and vane counts)
are in enoise/data/f100/f100_fan_acoustic_geometry.csv with their sources.
"""

from __future__ import annotations

import math
from functools import lru_cache

from ..constants import GAMMA, R_AIR
from ..data import read_quantities
from ..errors import ModelRangeError
from ..noise.core_combustion import CombustorState
from ..noise.heidmann_fan import FanState
from ._jit import kernel
from .cycle import P_SLS, T_SLS, DesignPoint
from .gas_properties import R_s, gamma_s
from .mixer import flow_function_s, mach_from_flow_s
from .nozzle import supersonic_mach_from_area_ratio_s


@lru_cache(maxsize=1)
def fan_geometry() -> dict:
    """F100 fan data of enoise/data/f100/f100_fan_acoustic_geometry.csv as {quantity: value}."""
    return read_quantities("f100", "f100_fan_acoustic_geometry.csv")


def _stations(output):
    st = getattr(output, "stations", None)
    if not st or not getattr(output, "converged", False):
        raise ModelRangeError("noise states: the engine operating point did not converge "
                              "(no station values)")
    return st


def nozzle_design_mach(output) -> float:
    """Design Mach number of the variable C-D nozzle from its exit-to-throat ratio A9/A8 [-]
    (isentropic area-Mach relation with gamma at the nozzle entry: the nozzle model's own
    supersonic root, :func:`enoise.engine.nozzle.supersonic_mach_from_area_ratio_s`,
    compiled; 1 for A9/A8 <= 1)."""
    st = _stations(output)
    g = gamma_s(st["Tt7"], st["far7"])
    area_ratio = st["nozzle_exit_area"] / st["A8"]
    return 1.0 if area_ratio <= 1.0 else float(_design_mach_compiled(area_ratio, g))


def fully_expanded_mach(output) -> float:
    """Fully expanded jet Mach number of the shock-noise method from the nozzle pressure ratio,
    M_j = (2/(gamma-1) (NPR^((gamma-1)/gamma) - 1))^(1/2) [-], isentropic with the nozzle-entry
    gamma: the definition the shock-cell theory uses (Tam & Tanna 1982), consistent with
    :func:`nozzle_design_mach`, so that a nozzle at its ideal A9/A8 gives M_j = M_d. (The
    engine's ``jet_Mach`` includes the velocity-coefficient loss and is about 0.03 lower.)"""
    st = _stations(output)
    g = gamma_s(st["Tt7"], st["far7"])
    npr = st["nozzle_pressure_ratio"]
    if npr <= 1.0:
        return 0.0
    return math.sqrt(2.0 / (g - 1.0) * (npr ** ((g - 1.0) / g) - 1.0))


def fan_face_axial_mach(W, Tt, Pt, area, gamma=GAMMA, R=R_AIR) -> float:
    """Subsonic axial Mach number from the flow function W sqrt(Tt)/(Pt A) (isentropic; the
    mixer's compiled inversion :func:`enoise.engine.mixer.mach_from_flow_s`, Walsh & Fletcher
    2004, chapter 3)."""
    target = W * math.sqrt(Tt) / (Pt * area)
    choking = flow_function_s(1.0, gamma, R)
    if target >= choking:
        raise ModelRangeError(f"noise states: fan-face flow function {target:.4g} at or above "
                              f"choking ({choking:.4g}): no subsonic axial Mach number")
    return float(_mach_from_flow_compiled(target, gamma, R))


_mach_from_flow_compiled = kernel(mach_from_flow_s)
_design_mach_compiled = kernel(supersonic_mach_from_area_ratio_s)


def _tip_machs(W, Tt, Pt, n1_rpm, geometry):
    d = geometry["fan_tip_diameter"]
    area = 0.25 * math.pi * d * d * (1.0 - geometry["hub_tip_ratio"] ** 2)
    g, R = gamma_s(Tt, 0.0), R_s(0.0)
    m_ax = fan_face_axial_mach(W, Tt, Pt, area, g, R)
    t_static = Tt / (1.0 + 0.5 * (g - 1.0) * m_ax * m_ax)
    m_t = math.pi * d * n1_rpm / 60.0 / math.sqrt(g * R * t_static)
    return math.hypot(m_t, m_ax), m_t


@lru_cache(maxsize=8)
def _design_tip_relative_mach(W2: float, n1_design_rpm: float) -> float:
    """Relative tip Mach number at the design point (SLS, design airflow W2 [kg/s] and speed
    [rpm]): the same for every operating point of a design, so computed once."""
    return _tip_machs(W2, T_SLS, P_SLS, n1_design_rpm, fan_geometry())[0]


def fan_state(output, design: DesignPoint) -> FanState:
    """Heidmann :class:`FanState` of an F100 operating point (one equivalent stage).

    Shaft speed N1 (% of design) x F100Parameters.N1_design_rpm; tip tangential Mach
    pi D N/c at the fan-face static temperature; axial Mach from W2, Tt2, Pt2 and the annulus
    area; relative tip Mach (M_t^2 + M_ax^2)^0.5; design value at the design point (SLS,
    100 % N1, design airflow); stage temperature rise (Tt13 - Tt2)/n_stages.
    """
    st = _stations(output)
    geo = fan_geometry()
    rpm = output.N1 / 100.0 * design.p.N1_design_rpm
    mtr, mt = _tip_machs(st["W2"], st["Tt2"], st["Pt2"], rpm, geo)
    mtr_d = _design_tip_relative_mach(float(design.state["W2"]), float(design.p.N1_design_rpm))
    return FanState(mass_flow=st["W2"], temperature_rise=(st["Tt13"] - st["Tt2"]) / geo["fan_stages"],
                    shaft_frequency=rpm / 60.0, tip_relative_mach=mtr, tip_tangential_mach=mt,
                    design_tip_relative_mach=mtr_d, blade_count=int(geo["blade_count"]),
                    vane_count=int(geo["vane_count"]), rotor_stator_spacing=geo["rotor_stator_spacing"],
                    inlet_guide_vanes=bool(geo["inlet_guide_vanes"]))


def combustor_state(output, design: DesignPoint) -> CombustorState:
    """GE combustion-noise :class:`CombustorState`: W3, Tt3, T4, Pt3 of the operating point and
    the design-point turbine temperature drop T4 - Tt5 (HPT entry to LPT exit, design state)."""
    st = _stations(output)
    return CombustorState(mass_flow=st["W3"], Tt_in=st["Tt3"], Tt_out=st["T4"], Pt_in=st["Pt3"],
                          turbine_temperature_drop_design=design.state["T4"] - design.state["Tt5"])


def fan_corrected_flow(output) -> float:
    """Fan corrected airflow W2 sqrt(Tt2/288.15 K)/(Pt2/101325 Pa) [kg/s] (the usual
    reference-day correction, e.g. Walsh & Fletcher 2004, Chapter 4)."""
    st = _stations(output)
    return st["W2"] * math.sqrt(st["Tt2"] / T_SLS) / (st["Pt2"] / P_SLS)


def noise_outputs(output, design: DesignPoint) -> dict[str, float]:
    """The engine outputs of the noise sources (SI), by the F100Engine FMU's output names:
    fan (mass and corrected flow, stage temperature rise, tip relative / tangential / design
    tip relative Mach number, shaft speed [rad/s]), combustor (mass flow, inlet and exit total
    temperatures, inlet total pressure, design turbine temperature drop), nozzle design Mach
    number of A9/A8 and the isentropic fully expanded jet Mach number."""
    fan = fan_state(output, design)
    comb = combustor_state(output, design)
    return {
        "fan_mass_flow": fan.mass_flow,
        "fan_corrected_flow": fan_corrected_flow(output),
        "fan_stage_temperature_rise": fan.temperature_rise,
        "fan_tip_relative_Mach": fan.tip_relative_mach,
        "fan_tip_tangential_Mach": fan.tip_tangential_mach,
        "fan_design_tip_relative_Mach": fan.design_tip_relative_mach,
        "fan_shaft_speed": 2.0 * math.pi * fan.shaft_frequency,
        "combustor_mass_flow": comb.mass_flow,
        "combustor_T_in": comb.Tt_in,
        "combustor_T_out": comb.Tt_out,
        "combustor_pressure": comb.Pt_in,
        "turbine_design_temperature_drop": comb.turbine_temperature_drop_design,
        "nozzle_design_Mach": nozzle_design_mach(output),
        "jet_fully_expanded_Mach": fully_expanded_mach(output),
    }
