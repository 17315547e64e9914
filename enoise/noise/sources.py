"""The noise sources of a run: names, the engine and airframe states they need, their terms.

Five sources, summed incoherently on the same propagation (:mod:`enoise.noise.kernel`,
"several sources"):

==============  =========================================================================
``jet_mixing``  :func:`enoise.noise.jet_source.jet_mixing_spectrum` (Stone or SAE ARP876)
``jet_shock``   :func:`enoise.noise.shock_associated_noise.shock_associated_spectrum`
``fan``         :func:`enoise.noise.heidmann_fan.heidmann_fan_spectrum` (inlet + discharge)
``core``        :func:`enoise.noise.core_combustion.core_combustion_spectrum`
``airframe``    :func:`enoise.noise.fink_airframe.fink_airframe_spectrum` (F-16 geometry)
==============  =========================================================================

Every source returns band mean-square pressure at 1 m in the convention of the jet-mixing
source (observed band centres, emission angle theta from the inlet axis, flight effects
included).  The airframe source also depends on the azimuth phi about the flight axis; Fink's
directivities are quadratic in cos(phi) (wing and tail cos^2 phi, fin and gear strut
sin^2 phi, flap (a + b cos phi)^2), so it is given to the kernel exactly as its spectra at
phi = 180, 90 and 0 deg, combined per receiver with the receiver's own phi.

The shock source in a take-off: the F100 nozzle model (:mod:`enoise.engine.nozzle`) opens the
exit area A9 to the ideal (fully expanding) area as long as A9/A8 stays below its 1.4 limit, so
the fully expanded Mach number equals the design Mach number of A9/A8 and the shock-associated
noise vanishes (beta = |M_j^2 - M_d^2|^(1/2) ~ 1e-7 from the nozzle iteration, spectra below the
kernel's level floor); it radiates only where the nozzle is at its area limit (high nozzle
pressure ratios, e.g. full afterburner at Mach 1.2, 9 km; tests/physics/engine/test_noise_states.py).
No public A9/A8 schedule of the real F100 convergent-divergent nozzle (whose exit area may
follow the throat mechanically) was found, so none is modelled.

Engine states come from the engine's outputs (:class:`EngineNoiseState`, SI; for the F100 from
:mod:`enoise.engine.noise_states`): the shock method takes the fully expanded jet Mach number
from the nozzle pressure ratio (isentropic) and the nozzle design Mach number of A9/A8, not
the engine's ``jet_Mach`` (which includes the velocity-coefficient loss).  Fan blade and vane
counts, rotor-stator spacing and inlet guide vanes are the noise model's fan geometry
(:class:`FanGeometry`, default the F100 data of enoise/data/f100/f100_fan_acoustic_geometry.csv).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, fields

import numpy as np

from ..errors import ModelRangeError

#: Source names, in the order kept in the results.
SOURCE_NAMES = ("jet_mixing", "jet_shock", "fan", "core", "airframe")
#: Sources that need the engine noise state.
ENGINE_SOURCES = ("jet_shock", "fan", "core")


def parse_sources(value) -> tuple[str, ...]:
    """Source names from a comma- or space-separated string or a sequence of names.

    Raises ModelRangeError naming an unknown or repeated name and the allowed names, or an
    empty selection.
    """
    items = (re.split(r"[,\s]+", value.strip()) if isinstance(value, str) else list(value))
    names = tuple(str(v).strip() for v in items if str(v).strip())
    allowed = ", ".join(SOURCE_NAMES)
    unknown = [n for n in names if n not in SOURCE_NAMES]
    if unknown:
        raise ModelRangeError(f"sources: unknown source name(s) {', '.join(map(repr, unknown))}; "
                              f"allowed: {allowed}")
    if not names:
        raise ModelRangeError(f"sources: no source selected; allowed: {allowed}")
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ModelRangeError(f"sources: {', '.join(repeated)} named more than once")
    return names


@dataclass(frozen=True)
class EngineNoiseState:
    """Engine states of the fan, combustor and nozzle noise methods (F100Engine outputs, SI).

    Attributes
    ----------
    fan_mass_flow : float
        Fan airflow W2 [kg/s].
    fan_stage_temperature_rise : float
        Total-temperature rise of one equivalent fan stage [K].
    fan_tip_relative_Mach, fan_tip_tangential_Mach : float
        Rotor tip relative (helical) and tangential Mach numbers [-].
    fan_design_tip_relative_Mach : float
        Rotor tip relative Mach number at the engine design point [-].
    fan_shaft_speed : float
        Fan (LP) shaft speed [rad/s].
    combustor_mass_flow : float
        Combustor inlet mass flow W3 [kg/s].
    combustor_T_in, combustor_T_out : float
        Combustor inlet and exit total temperatures [K].
    combustor_pressure : float
        Combustor inlet total pressure [Pa].
    turbine_design_temperature_drop : float
        Turbine total-temperature drop at the engine design point [K].
    nozzle_design_Mach : float
        Design Mach number of the nozzle's exit-to-throat area ratio A9/A8 [-] (1: convergent).
    jet_fully_expanded_Mach : float
        Isentropic fully expanded jet Mach number from the nozzle pressure ratio [-].
    """

    fan_mass_flow: float
    fan_stage_temperature_rise: float
    fan_tip_relative_Mach: float
    fan_tip_tangential_Mach: float
    fan_design_tip_relative_Mach: float
    fan_shaft_speed: float
    combustor_mass_flow: float
    combustor_T_in: float
    combustor_T_out: float
    combustor_pressure: float
    turbine_design_temperature_drop: float
    nozzle_design_Mach: float
    jet_fully_expanded_Mach: float

    def __post_init__(self):
        bad = [f"{f.name} = {getattr(self, f.name)}" for f in fields(self)
               if not np.isfinite(getattr(self, f.name))]
        if bad:
            raise ModelRangeError("non-finite engine noise state: " + ", ".join(bad))


@dataclass(frozen=True)
class AirframeState:
    """Airframe configuration of Fink's method (F16Flight outputs): ``flap`` trailing-edge flap
    deflection [rad], ``gear`` landing-gear position 0 (up) .. 1 (down)."""

    flap: float
    gear: float

    def __post_init__(self):
        if not (np.isfinite(self.flap) and np.isfinite(self.gear)):
            raise ModelRangeError(f"non-finite airframe state: flap = {self.flap}, gear = {self.gear}")


@dataclass(frozen=True)
class FanGeometry:
    """Fan geometry of Heidmann's method: first-stage rotor blades and stator vanes, rotor-stator
    spacing [% of rotor chord], inlet guide vanes (default: the F100 data file, whose header
    names which values are published and which assumed)."""

    blade_count: int
    vane_count: int
    rotor_stator_spacing: float
    inlet_guide_vanes: bool

    @classmethod
    def f100(cls) -> "FanGeometry":
        from ..engine.noise_states import fan_geometry

        g = fan_geometry()
        return cls(int(g["blade_count"]), int(g["vane_count"]), float(g["rotor_stator_spacing"]),
                   bool(g["inlet_guide_vanes"]))


def _fan_state(engine: EngineNoiseState, geometry: FanGeometry):
    from .heidmann_fan import FanState

    return FanState(mass_flow=engine.fan_mass_flow,
                    temperature_rise=engine.fan_stage_temperature_rise,
                    shaft_frequency=engine.fan_shaft_speed / (2.0 * math.pi),
                    tip_relative_mach=engine.fan_tip_relative_Mach,
                    tip_tangential_mach=engine.fan_tip_tangential_Mach,
                    design_tip_relative_mach=engine.fan_design_tip_relative_Mach,
                    blade_count=geometry.blade_count, vane_count=geometry.vane_count,
                    rotor_stator_spacing=geometry.rotor_stator_spacing,
                    inlet_guide_vanes=geometry.inlet_guide_vanes)


def _combustor_state(engine: EngineNoiseState):
    from .core_combustion import CombustorState

    return CombustorState(mass_flow=engine.combustor_mass_flow, Tt_in=engine.combustor_T_in,
                          Tt_out=engine.combustor_T_out, Pt_in=engine.combustor_pressure,
                          turbine_temperature_drop_design=engine.turbine_design_temperature_drop)


def _need(names, engine, airframe):
    missing = []
    if engine is None and any(n in ENGINE_SOURCES for n in names):
        missing.append("the engine noise state (fan, combustor, nozzle design Mach) for "
                       + ", ".join(n for n in names if n in ENGINE_SOURCES))
    if airframe is None and "airframe" in names:
        missing.append("the airframe state (flap, gear) for airframe")
    if missing:
        raise ModelRangeError("sources need " + " and ".join(missing))


def _kept_for_angles(compute):
    """``compute(theta)`` as a function of the emission angles that evaluates it once for
    the same angles in a row (one method call serves several terms)."""
    last = {}

    def kept(theta):
        theta = np.asarray(theta, dtype=float)
        if not ("theta" in last and np.array_equal(last["theta"], theta)):
            last["value"] = compute(theta)
            last["theta"] = theta.copy()
        return last["value"]
    return kept


def source_terms(names, f, source, jet, engine: EngineNoiseState | None,
                 airframe: AirframeState | None, *, jet_method: str = "stone",
                 fan_geometry: FanGeometry | None = None):
    """Kernel terms ``(source index, cos(phi) node or None, spectrum function)`` of the
    selected sources for one emission step (:func:`enoise.noise.kernel.tabulate_source_terms`).

    Parameters
    ----------
    names : tuple of str
        Selected sources (:func:`parse_sources`), index = position.
    f : ndarray (n_bands,)
        Band centre frequencies [Hz].
    source : enoise.noise.model.SourceState
        Flight Mach number and ambient state at the aircraft.
    jet : enoise.noise.model.JetState
        Fully expanded jet.
    engine, airframe : EngineNoiseState, AirframeState or None
        Needed by jet_shock/fan/core and by airframe.
    jet_method : {"stone", "sae_arp876"}
        Jet-mixing method.
    fan_geometry : FanGeometry, optional
        Default :meth:`FanGeometry.f100`.
    """
    _need(names, engine, airframe)
    terms = []
    m0, t0, p0 = source.Mach, source.T_amb, source.p_amb
    for k, name in enumerate(names):
        if name == "jet_mixing":
            from .jet_source import jet_mixing_spectrum

            def fn(theta):
                return jet_mixing_spectrum(f, theta, jet.jet_velocity, jet.jet_T_total,
                                           jet.jet_T_static, jet.jet_density, jet.jet_area,
                                           m0, t0, p0, method=jet_method)
            terms.append((k, None, fn))
        elif name == "jet_shock":
            from .shock_associated_noise import shock_associated_spectrum

            def fn(theta):
                return shock_associated_spectrum(f, theta, jet.jet_velocity, jet.jet_T_total,
                                                 engine.jet_fully_expanded_Mach, jet.jet_area,
                                                 engine.nozzle_design_Mach, m0, t0, p0)
            terms.append((k, None, fn))
        elif name == "fan":
            from .heidmann_fan import heidmann_fan_spectra

            state = _fan_state(engine, fan_geometry or FanGeometry.f100())

            parts = _kept_for_angles(   # (spectrum, its continuous part)
                lambda theta, state=state: heidmann_fan_spectra(f, theta, state, m0, t0, p0))

            def fn(theta, parts=parts):
                return parts(theta)[0]

            def continuous(theta, parts=parts):
                return parts(theta)[1]
            fn.smooth_spectrum = continuous   # the tones change band with emission angle
            terms.append((k, None, fn))
        elif name == "core":
            from .core_combustion import core_combustion_spectrum

            state = _combustor_state(engine)

            def fn(theta, state=state):
                return core_combustion_spectrum(f, theta, state, m0, t0, p0)
            terms.append((k, None, fn))
        elif name == "airframe":
            from .fink_airframe import f16_geometry, fink_airframe_spectra

            geometry = f16_geometry()
            nodes = (-1.0, 0.0, 1.0)
            phis = tuple(math.acos(c) for c in nodes)
            spectra = _kept_for_angles(   # the three azimuth nodes' spectra in one call
                lambda theta, phis=phis: fink_airframe_spectra(f, theta, geometry, m0, t0, p0,
                                                               airframe.flap, airframe.gear,
                                                               phis))

            for i, c in enumerate(nodes):
                def fn(theta, i=i):
                    return spectra(theta)[i]
                terms.append((k, c, fn))
        else:
            parse_sources(names)  # raises naming the allowed names
    return terms


def method_inputs(name: str, source, jet, engine: EngineNoiseState | None,
                  airframe: AirframeState | None) -> np.ndarray:
    """Every state input of one source's method (SI): what its spectrum depends on besides
    the bands, the emission angle and fixed data (flight Mach number and ambient state, and
    the jet, fan, combustor, nozzle or airframe state the method reads)."""
    _need((name,), engine, airframe)
    flight = [source.Mach, source.T_amb, source.p_amb]
    jet_state = [jet.jet_velocity, jet.jet_T_total, jet.jet_T_static, jet.jet_density,
                 jet.jet_area]
    if name == "jet_mixing":
        values = flight + jet_state
    elif name == "jet_shock":
        values = flight + jet_state + [engine.jet_fully_expanded_Mach, engine.nozzle_design_Mach]
    elif name == "fan":
        values = flight + [engine.fan_mass_flow, engine.fan_stage_temperature_rise,
                           engine.fan_shaft_speed, engine.fan_tip_relative_Mach,
                           engine.fan_tip_tangential_Mach, engine.fan_design_tip_relative_Mach]
    elif name == "core":
        values = flight + [engine.combustor_mass_flow, engine.combustor_T_in,
                           engine.combustor_T_out, engine.combustor_pressure,
                           engine.turbine_design_temperature_drop]
    elif name == "airframe":
        values = flight + [airframe.flap, airframe.gear]
    else:
        parse_sources((name,))  # raises naming the allowed names
    return np.array(values, dtype=float)


def source_warnings(names, f, theta, source, jet, engine, airframe, *, jet_method="stone",
                    fan_geometry: FanGeometry | None = None) -> list[str]:
    """Soft validity-limit messages of the selected sources for this state (each method's
    ``*_warnings``); raises ModelRangeError where a method's hard limit is crossed."""
    _need(names, engine, airframe)
    m0, t0, p0 = source.Mach, source.T_amb, source.p_amb
    out: list[str] = []
    for name in names:
        if name == "jet_mixing":
            from .jet_source import jet_source_warnings

            out += jet_source_warnings(f, theta, jet.jet_velocity, jet.jet_T_total,
                                       jet.jet_T_static, jet.jet_density, jet.jet_area, m0, t0, p0,
                                       method=jet_method)
        elif name == "jet_shock":
            from .shock_associated_noise import shock_associated_warnings

            out += shock_associated_warnings(f, theta, jet.jet_velocity, jet.jet_T_total,
                                             engine.jet_fully_expanded_Mach, jet.jet_area,
                                             engine.nozzle_design_Mach, m0, t0, p0)
        elif name == "fan":
            from .heidmann_fan import heidmann_fan_warnings

            out += heidmann_fan_warnings(f, theta, _fan_state(engine, fan_geometry or FanGeometry.f100()),
                                         m0, t0, p0)
        elif name == "core":
            from .core_combustion import core_combustion_warnings

            out += core_combustion_warnings(f, theta, _combustor_state(engine), m0, t0, p0)
        elif name == "airframe":
            from .fink_airframe import f16_geometry, fink_airframe_warnings

            out += fink_airframe_warnings(f, theta, f16_geometry(), m0, t0, p0, airframe.flap,
                                          airframe.gear)
    return out
