"""NoiseModel: aircraft noise on a receiver grid and at observers, step by step.

One object holds the frozen parameters, the band and propagation data that do not change
during a run, and the accumulators.  Each call of :meth:`NoiseModel.step` is one emission
time step: it takes the source state (position, velocity, attitude, flight Mach number,
ambient state at the aircraft, the F16Flight outputs) and the jet state (the F100Engine
outputs), evaluates the jet-mixing source spectrum on an emission-angle grid
(:func:`enoise.noise.jet_source.jet_mixing_spectrum`), propagates it to every grid receiver
with the tabulated kernel (:func:`enoise.noise.kernel.grid_levels`) and to every observer
with the exact model (:func:`enoise.noise.kernel.exact_levels`), and accumulates LA,max, its
reception time and SEL (:mod:`enoise.noise.metrics`).

Propagation medium: a uniform, still atmosphere at the ground state (``T_ground``,
``p_ground``, ``relative_humidity``), sound speed ``c = sqrt(gamma R T_ground)``
(ICAO Doc 7488/3 eq. 50); straight rays.  The source spectrum uses the ambient state at
the aircraft (``T_amb``, ``p_amb``) and the flight Mach number ``Mach``.

Sources.  The sources of ``sources`` (jet mixing, jet shock, fan, core, airframe;
:mod:`enoise.noise.sources`) are summed incoherently on the same propagation with the
several-source kernel (:func:`enoise.noise.kernel.grid_source_levels`; observers
:func:`enoise.noise.kernel.exact_source_levels`); each source's LA,max and SEL on the grid and
at the observers are kept beside the total.

Far field and silent source.  The jet-mixing spectra are far-field laws: grid receivers
and observers closer than ``far_field_distance`` (default 30 m) to the source in a step
are evaluated at that distance and flagged (result keys ``near_field``,
``obs_near_field``; :mod:`enoise.noise.kernel`).  A step whose jet velocity is not above
the flight velocity is a silent source (zero mean-square pressure, levels at the -100 dB
floor; :func:`enoise.noise.jet_source.is_silent`), counted in the metadata
``silent_source_steps``.

Time convention: ``step(t, dt, ...)`` is the sample of the source at emission time ``t``
and carries the emission-time weight ``dt`` in SEL.

Emission step.  :meth:`NoiseModel.advance` takes one communication step of a co-simulation:
with adaptive receiver sampling it merges successive ones of the final steady segment into
one emission step while, over the merged step, the geometry changes by at most
``emission_step_angle`` [rad] (the nearest receiver's emission angle and ln distance by at
most V dt / r, plus the turn of the body axes; the ground-interference phase
k 2 h_s h_r / d changes by the same relative amount), every input of the source methods of
each call kept for it stays within EMISSION_STEP_RTOL of the last step's (the call that ends
the merged step gives its state to the step) and no instantaneous footprint falls due; at
most EMISSION_STEP_MAX.  Only there: SEL sums each step's sample times its length (the interval
ending at it), whose error is of first order in the step where the step length changes
during a receiver's event; in the steady segment each receiver's event lies within steps
of about the same length (measured on the climb of the default take-off: merging there
raised the largest SEL difference to every receiver in every 0.05 s step from 0.043 to
0.125 dB).  The level segment of the default take-off at 1500 m then steps every 0.3 s
instead of every 0.1 s.  The accuracy against every receiver in every 0.05 s step is checked
in tests/physics/noise/test_adaptive_sampling.py.

Per flight segment.  Each step carries the flight's ``phase`` number; LA,max and SEL are
also accumulated per phase (grid, observers, receiver lines), with the phase names of
``phase_names``.  Receiver lines (``receiver_lines``: lines y = const along the grid's x
lines) are evaluated like the grid.  Instantaneous footprints: the grid LA of the first step
at or after each of ``footprint_times`` is kept.

Footprint completion: in the flight's final, steady segment (``final_segment`` of a step)
:attr:`NoiseModel.footprint_complete` turns true once no sound still to be emitted can change
any receiver's LA,max or SEL by more than the tolerance above the lowest level of interest
(the proven bound of :mod:`enoise.noise.footprint_completion`).
"""

from __future__ import annotations

import collections
import functools
import json
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Literal

import numpy as np

from ..atmosphere import GAMMA, R_AIR
from ..errors import ModelRangeError
from . import footprint_completion, metrics
from .geometry import (body_x_axis, body_z_axis, check_source_state, emission_angle,
                       ground_height)
from .kernel import (KERNELS, LEVEL_FLOOR_DB, P_REF, R_MIN, Propagation, SourceTerms,
                     SpectrumFunction,
                     check_compiled_coverage, compiled_inputs, exact_source_levels,
                     grid_source_levels, stack_source_terms, table_source_levels,
                     tabulate_propagation, tabulate_source_terms, term_table)
from .receivers import Observers, ReceiverGrid
from .sources import (SOURCE_NAMES, AirframeState, EngineNoiseState, FanGeometry, method_inputs,
                      parse_sources, source_terms)

SOURCE_METHODS = ("stone", "sae_arp876")
ABSORPTION_METHODS = ("iso9613_1", "sae_arp866a", "none")
#: Frequency range of the model [Hz]: the band range of the jet-mixing tables (ISO 9613-1
#: itself holds for 4e-4 <= f/p <= 10 Hz/Pa, about 41 Hz - 1 MHz at sea level).
F_MIN_LIMIT = 50.0
F_MAX_LIMIT = 10000.0
#: Default far-field distance [m].  Stone's method and SAE ARP876 are correlations of
#: far-field data extrapolated to 1 m; far-field jet-noise spectra are usually measured
#: between 35 and 100 nozzle diameters D from the exit and extrapolated along radials
#: (ASME NCAD2008-48396 abstract, asmedigitalcollection.asme.org/NCAD/proceedings-abstract/
#: NCAD2008/48396/129/332565, read through the project's search tool), and the mixing-noise
#: source region extends many D downstream of the nozzle (an assumption here, no source cited), so a
#: point source at the nozzle is meaningless closer.  The F100's fully expanded jet has
#: A ~ 0.4-0.6 m^2, D = (4A/pi)^0.5 ~ 0.7-0.9 m: 30 m is 35-43 D, the near end of that range.
FAR_FIELD_DISTANCE = 30.0
#: Largest accepted far_field_distance [m] (beyond this the grid near the track is void).
FAR_FIELD_DISTANCE_MAX = 1000.0
#: A step whose common sweep increment (body-axes turn and source-level change) exceeds this
#: is a jump: receivers are first caught up at the previous step (compiled.adaptive_step).
JUMP_SWEEP = 0.25
#: Steps whose adaptive kernel calls may be queued or running at once on the kernel thread
#: (Concurrency, in NoiseModel): with two, the kernel goes on with a step while this thread
#: prepares the next one even when the step before took it longer.
KERNEL_QUEUE = 2
#: Receivers that failed the last footprint-completion test and are tested first in the next.
COMPLETION_WITNESSES = 256
#: Receiver sampling modes (NoiseParameters.receiver_sampling).
RECEIVER_SAMPLINGS = ("adaptive", "every_step")
#: Default largest change of emission angle between two evaluations of a receiver [rad]
#: (4 deg; the accuracy against every-step sampling at half the emission step is checked in
#: tests/physics/noise/test_adaptive_sampling.py).
SAMPLING_ANGLE = float(np.radians(4.0))
#: Default largest change of the source's A-weighted level at 1 m between two evaluations [dB].
SAMPLING_LEVEL = 1.0
#: Default budget of the directivity's interpolation error between evaluations [dB].
SAMPLING_ERROR = 0.1
#: Adaptive sampling keeps the source table while every input of the source methods stays
#: within this relative change of the values it was built with.  The steepest law among the
#: methods is jet mixing, about V_j^8 (Stone's velocity exponent, Stone 1974 NASA TM X-71618):
#: 80 lg(1 + 1e-4) = 0.0035 dB.
SOURCE_REUSE_RTOL = 1e-4
#: Adaptive sampling keeps the propagation table while the source height stays within this
#: relative change (of at least HEIGHT_REUSE_FLOOR [m]) of the table's.  Spreading and
#: absorption change by at most 20 lg(1 + 1e-3) = 0.009 dB plus alpha * 1e-3 h; the
#: ground-interference phase k (r2 - r1) ~ k 2 hs hr / d changes by the same relative 1e-3,
#: 0.03 rad where a third-octave band still holds less than one fringe (phase < about 27 rad).
HEIGHT_REUSE_RTOL = 1e-3
HEIGHT_REUSE_FLOOR = 10.0
#: Default largest change of the geometry over a merged emission step [rad] (NoiseModel.advance:
#: V dt / r_nearest + the body axes' turn): 0.03 rad is 1.7 deg of emission angle and
#: 20 lg(1.03) = 0.26 dB of spherical spreading at the nearest receiver.
EMISSION_STEP_ANGLE = 0.03
#: A merged emission step keeps every input of the source methods within this relative change
#: of the last step's: 80 lg(1 + 2e-3) = 0.07 dB for the steepest law among the methods (jet
#: mixing, about V_j^8; SOURCE_REUSE_RTOL).
EMISSION_STEP_RTOL = 2e-3
#: ... or within this absolute change (SI units): flap [rad] and gear position decaying
#: towards 0 after their retraction change by a large fraction of a negligible value.
EMISSION_STEP_ATOL = 1e-6
#: Longest merged emission step [s].
EMISSION_STEP_MAX = 1.0


def _within(values: np.ndarray, reference, rtol: float, atol: float = 0.0) -> bool:
    """Every value within rtol |reference| + atol of the reference's (same shape; NaN never):
    the keep rules of the source tables, warnings and merged emission steps."""
    return (reference is not None and values.shape == reference.shape
            and bool(np.all(np.abs(values - reference) <= rtol * np.abs(reference) + atol)))


@dataclass(frozen=True)
class NoiseParameters:
    """Parameters of a noise run (SI units).

    Parameters
    ----------
    grid : ReceiverGrid
        Receiver grid (its ``height`` is the receiver height of grid and observers).
    observers : Observers
        Up to 8 observer points.
    f_min, f_max : float
        Band range [Hz], 50 <= f_min < f_max <= 10 000: the 1/3-octave bands from the one
        that contains f_min to the one that contains f_max (bands.third_octave_bands).
    flow_resistivity : float
        Delany-Bazley effective flow resistivity of the ground [Pa s/m^2] (200e3 grass;
        ``inf`` = acoustically hard ground).
    T_ground, p_ground, relative_humidity : float
        Propagation atmosphere: temperature [K], pressure [Pa], relative humidity [%].
    source_method : {"stone", "sae_arp876"}
        Jet-mixing method of :func:`enoise.noise.jet_source.jet_mixing_spectrum`.
    sources : tuple of str (or a comma-separated string)
        Noise sources summed (:data:`enoise.noise.sources.SOURCE_NAMES`, default all five:
        jet_mixing, jet_shock, fan, core, airframe); per-source LA,max and SEL are kept beside
        the total.
    fan_geometry : FanGeometry
        Fan blades, vanes, rotor-stator spacing, inlet guide vanes of the fan source (default
        the F100's).
    absorption : {"iso9613_1", "sae_arp866a", "none"}
        Atmospheric absorption method.
    ground : bool
        Ground reflection on (True) or free field (False).
    n_day, n_evening, n_night : float
        Movements per period for LA,den (END), >= 0, not all 0.
    n_sub : int
        Sub-frequencies per band in the band-averaged ground effect (1..64).
    n_theta : int
        Emission-angle nodes of the source table over 0..180 deg (>= 91).
    n_distance : int
        Distance nodes of the propagation table (>= 64).
    block : int
        Receivers per kernel block of the reference kernel (64..65536).
    kernel : {"compiled", "reference"}
        Grid and receiver-line kernel: "compiled" (default) the fused numba kernel
        :func:`enoise.noise.compiled.source_step` (levels and accumulator updates in one pass
        per receiver), "reference" the numpy kernel
        :func:`enoise.noise.kernel.grid_source_levels` and the updates of
        :mod:`enoise.noise.metrics`; they agree to well below 1e-3 dB
        (tests/physics/noise/test_compiled.py).
    receiver_sampling : {"adaptive", "every_step"}
        Which grid receivers the compiled kernel evaluates in a step: "adaptive" (default)
        those whose geometry or source may have changed by more than ``sampling_angle`` /
        ``sampling_level`` since their last evaluation, the steps in between filled by linear
        interpolation in time of their energies (:func:`enoise.noise.compiled.adaptive_step`);
        "every_step" every receiver in every step (the reference path; always so with
        ``kernel = "reference"``).
    sampling_angle : float
        Largest change of emission angle (and of ln distance, and turn of the body axes)
        between two evaluations of a receiver [rad], 1e-3..0.2 (default 4 deg).
    sampling_level : float
        Largest change of the source's A-weighted level at 1 m, at the emission angles the
        receiver sees, between two evaluations of a receiver [dB], 0.01..3 (default 1).
    sampling_error : float
        Budget of the error of linear interpolation of the source's directivity between two
        evaluations of a receiver [dB], 0.001..1 (default 0.1): sets each receiver's angle
        step below ``sampling_angle`` where the directivity is sharp
        (:func:`enoise.noise.sampling.angle_steps`).
    emission_step_angle : float
        Adaptive receiver sampling: largest change of the geometry over which
        :meth:`NoiseModel.advance` merges communication steps into one emission step [rad],
        0..0.1 (default 0.03; 0: every communication step is an emission step).
    far_field_distance : float
        R [m], 1..1000 (default 30, see FAR_FIELD_DISTANCE): receivers closer than R to
        the source in a step are evaluated at R and flagged near-field.
    phase_names : tuple of str
        Name of flight phase k at index k - 1 (phase numbers without a name are called
        "phase k"); default the take-off phases of :mod:`enoise.flight.procedures`.
    receiver_lines : tuple of float
        y [m] of receiver lines along the grid's x lines (each inside the grid's y range).
    footprint_times : tuple of float
        Emission times [s] of the instantaneous LA footprints kept.
    lowest_level : float
        Lowest level of interest [dB(A)] of the footprint-completion test (65).
    sel_tolerance : float
        SEL tolerance [dB] of the footprint-completion test (0.1).
    """

    grid: ReceiverGrid
    observers: Observers = field(default_factory=Observers)
    f_min: float = 50.0
    f_max: float = 10000.0
    flow_resistivity: float = 200e3
    T_ground: float = 288.15
    p_ground: float = 101325.0
    relative_humidity: float = 70.0
    source_method: Literal["stone", "sae_arp876"] = "stone"
    sources: tuple[str, ...] = SOURCE_NAMES
    fan_geometry: FanGeometry = field(default_factory=FanGeometry.f100)
    absorption: Literal["iso9613_1", "sae_arp866a", "none"] = "iso9613_1"
    ground: bool = True
    n_day: float = 1.0
    n_evening: float = 0.0
    n_night: float = 0.0
    n_sub: int = 8
    n_theta: int = 361
    n_distance: int = 256
    block: int = 2048
    kernel: Literal["compiled", "reference"] = "compiled"
    receiver_sampling: Literal["adaptive", "every_step"] = "adaptive"
    sampling_angle: float = SAMPLING_ANGLE
    sampling_level: float = SAMPLING_LEVEL
    sampling_error: float = SAMPLING_ERROR
    emission_step_angle: float = EMISSION_STEP_ANGLE
    far_field_distance: float = FAR_FIELD_DISTANCE
    phase_names: tuple[str, ...] = ("ground roll", "rotation", "first climb", "clean-up",
                                    "second climb", "level-off", "level")
    receiver_lines: tuple[float, ...] = ()
    footprint_times: tuple[float, ...] = ()
    lowest_level: float = footprint_completion.LOWEST_LEVEL_OF_INTEREST
    sel_tolerance: float = footprint_completion.SEL_TOLERANCE

    def __post_init__(self):
        problems = []
        try:
            object.__setattr__(self, "sources", parse_sources(self.sources))
        except ModelRangeError as exc:
            problems.append(str(exc))
        object.__setattr__(self, "phase_names", tuple(str(v) for v in self.phase_names))
        object.__setattr__(self, "receiver_lines",
                           tuple(float(v) for v in self.receiver_lines))
        object.__setattr__(self, "footprint_times",
                           tuple(float(v) for v in self.footprint_times))
        for y in self.receiver_lines:
            if not (np.isfinite(y) and self.grid.y_min <= y <= self.grid.y_max):
                problems.append(f"receiver line y = {y} m outside the grid's y range "
                                f"{self.grid.y_min:g}..{self.grid.y_max:g} m")
        if len(self.receiver_lines) > 16:
            problems.append(f"{len(self.receiver_lines)} receiver lines: at most 16")
        if len(self.footprint_times) > 16:
            problems.append(f"{len(self.footprint_times)} footprint times: at most 16")
        if not all(np.isfinite(v) for v in self.footprint_times):
            problems.append(f"footprint_times {self.footprint_times}: must be finite")
        if not (np.isfinite(self.lowest_level) and 0.0 <= self.lowest_level <= 150.0):
            problems.append(f"lowest_level = {self.lowest_level} dB outside 0..150 dB")
        if not (np.isfinite(self.sel_tolerance) and 0.0 < self.sel_tolerance <= 3.0):
            problems.append(f"sel_tolerance = {self.sel_tolerance} dB outside 0..3 dB")
        if not (np.isfinite(self.far_field_distance)
                and R_MIN <= self.far_field_distance <= FAR_FIELD_DISTANCE_MAX):
            problems.append(f"far_field_distance = {self.far_field_distance} m outside "
                            f"{R_MIN}..{FAR_FIELD_DISTANCE_MAX} m")
        if np.isnan(self.flow_resistivity):
            problems.append("flow_resistivity is NaN")
        for name in ("f_min", "f_max", "T_ground", "p_ground",
                     "relative_humidity", "n_day", "n_evening", "n_night"):
            if not np.isfinite(getattr(self, name)):
                problems.append(f"{name} = {getattr(self, name)} is not finite")
        if not problems:
            if not (F_MIN_LIMIT <= self.f_min < self.f_max <= F_MAX_LIMIT):
                problems.append(
                    f"frequency range f_min = {self.f_min} Hz, f_max = {self.f_max} Hz outside "
                    f"the method's range {F_MIN_LIMIT}..{F_MAX_LIMIT} Hz (need f_min < f_max)")
            if not self.flow_resistivity > 0.0:
                problems.append(f"flow_resistivity = {self.flow_resistivity} Pa s/m2 must be > 0")
            if self.T_ground <= 0.0 or self.p_ground <= 0.0:
                problems.append(f"T_ground = {self.T_ground} K and p_ground = {self.p_ground} Pa "
                                "must be > 0")
            if not (0.0 <= self.relative_humidity <= 100.0):
                problems.append(f"relative_humidity = {self.relative_humidity} % outside 0..100 %")
            if min(self.n_day, self.n_evening, self.n_night) < 0.0 or (
                    self.n_day + self.n_evening + self.n_night) <= 0.0:
                problems.append("movement counts n_day, n_evening, n_night must be >= 0, not all 0 "
                                f"(got {self.n_day}, {self.n_evening}, {self.n_night})")
        if self.source_method not in SOURCE_METHODS:
            problems.append(f"source_method = {self.source_method!r} not one of {SOURCE_METHODS}")
        if self.absorption not in ABSORPTION_METHODS:
            problems.append(f"absorption = {self.absorption!r} not one of {ABSORPTION_METHODS}")
        if not (1 <= self.n_sub <= 64):
            problems.append(f"n_sub = {self.n_sub} outside 1..64")
        if self.n_theta < 91:
            problems.append(f"n_theta = {self.n_theta} < 91")
        if self.n_distance < 64:
            problems.append(f"n_distance = {self.n_distance} < 64")
        if not (64 <= self.block <= 65536):
            problems.append(f"block = {self.block} outside 64..65536")
        if self.kernel not in KERNELS:
            problems.append(f"kernel = {self.kernel!r} not one of {KERNELS}")
        if self.receiver_sampling not in RECEIVER_SAMPLINGS:
            problems.append(f"receiver_sampling = {self.receiver_sampling!r} not one of "
                            f"{RECEIVER_SAMPLINGS}")
        if not (np.isfinite(self.sampling_angle) and 1e-3 <= self.sampling_angle <= 0.2):
            problems.append(f"sampling_angle = {self.sampling_angle} rad outside 0.001..0.2 rad")
        if not (np.isfinite(self.sampling_level) and 0.01 <= self.sampling_level <= 3.0):
            problems.append(f"sampling_level = {self.sampling_level} dB outside 0.01..3 dB")
        if not (np.isfinite(self.sampling_error) and 1e-3 <= self.sampling_error <= 1.0):
            problems.append(f"sampling_error = {self.sampling_error} dB outside 0.001..1 dB")
        if not (np.isfinite(self.emission_step_angle) and 0.0 <= self.emission_step_angle <= 0.1):
            problems.append(f"emission_step_angle = {self.emission_step_angle} rad outside "
                            f"0..0.1 rad")
        if problems:
            raise ModelRangeError("; ".join(problems))

    @property
    def receiver_height(self) -> float:
        """Receiver height [m] (grid and observers)."""
        return self.grid.height


@dataclass(frozen=True)
class SourceState:
    """Aircraft state at an emission time (F16Flight outputs, SI).

    x, y, h [m] (h within the ground-contact tolerance below 0 is stored as 0, see
    geometry.ground_height); vx, vy, vh [m/s] earth-frame velocity; phi, theta, psi [rad];
    Mach [-] flight Mach number; p_amb [Pa], T_amb [K] at the aircraft.
    """

    x: float
    y: float
    h: float
    vx: float
    vy: float
    vh: float
    phi: float
    theta: float
    psi: float
    Mach: float
    p_amb: float
    T_amb: float

    def __post_init__(self):
        check_source_state(self.x, self.y, self.h, self.vx, self.vy, self.vh,
                           self.phi, self.theta, self.psi)
        object.__setattr__(self, "h", ground_height(self.h))
        for name in ("Mach", "p_amb", "T_amb"):
            v = getattr(self, name)
            if not np.isfinite(v):
                raise ModelRangeError(f"non-finite source state: {name} = {v}")
        if self.Mach < 0.0 or self.p_amb <= 0.0 or self.T_amb <= 0.0:
            raise ModelRangeError(
                f"source state out of range: Mach = {self.Mach}, p_amb = {self.p_amb} Pa, "
                f"T_amb = {self.T_amb} K")

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.h], dtype=float)

    @property
    def velocity(self) -> np.ndarray:
        return np.array([self.vx, self.vy, self.vh], dtype=float)


@dataclass(frozen=True)
class JetState:
    """Fully expanded jet (F100Engine outputs, SI).

    jet_velocity [m/s], jet_T_total [K], jet_T_static [K], jet_density [kg/m3],
    jet_area [m2].
    """

    jet_velocity: float
    jet_T_total: float
    jet_T_static: float
    jet_density: float
    jet_area: float

    def __post_init__(self):
        bad = [f"{f.name} = {getattr(self, f.name)}" for f in fields(self)
               if not np.isfinite(getattr(self, f.name))]
        if bad:
            raise ModelRangeError("non-finite jet state: " + ", ".join(bad))


def _absorption(params: NoiseParameters, f: np.ndarray) -> np.ndarray:
    if params.absorption == "none":
        return np.zeros_like(f)
    if params.absorption == "iso9613_1":
        from .iso9613_1 import absorption_coefficient

        return np.asarray(absorption_coefficient(f, params.T_ground, params.p_ground,
                                                 params.relative_humidity), dtype=float)
    from .sae_arp866a import absorption_coefficient

    return np.asarray(absorption_coefficient(f, params.T_ground, params.relative_humidity),
                      dtype=float)


def build_propagation(params: NoiseParameters, f: np.ndarray) -> Propagation:
    """Per-band propagation data of a run (absorption, impedance, c, A-weighting)."""
    from .iec61672_1 import a_weighting

    impedance = None
    if params.ground:
        from .delany_bazley import normalized_impedance

        sigma = params.flow_resistivity
        normalized_impedance(f, sigma)  # validates sigma against the model's limits now
        known: dict[bytes, np.ndarray] = {}

        def impedance(f_sub):
            """Z at the sub-band frequencies, computed once per frequency set (every table and
            observer evaluation asks for the same sub-band frequencies)."""
            f_sub = np.asarray(f_sub, dtype=float)
            key = f_sub.tobytes() + bytes(str(f_sub.shape), "ascii")
            z = known.get(key)
            if z is None:
                z = known[key] = np.asarray(normalized_impedance(f_sub, sigma))
                z.setflags(write=False)
            return z
    return Propagation(f=f, alpha=_absorption(params, f), impedance=impedance,
                       sound_speed=float(np.sqrt(GAMMA * R_AIR * params.T_ground)),
                       weighting=np.asarray(a_weighting(f), dtype=float), n_sub=params.n_sub)


class _Presampled:
    """A spectrum function evaluated once at two angle sets (the source table's and the
    observers', which the exact model computes the same way, :func:`enoise.noise.geometry.
    emission_angle`): a call with exactly one of them returns those rows, any other angles
    call the function.  One call of each source method per step instead of two."""

    def __init__(self, fn: SpectrumFunction, theta_a: np.ndarray, theta_b: np.ndarray):
        self.fn = fn
        self.theta = (theta_a, theta_b)
        self.p2 = None

    def __call__(self, theta):
        theta = np.asarray(theta, dtype=float)
        for k, ref in enumerate(self.theta):
            if theta.shape == ref.shape and np.array_equal(theta, ref):
                if self.p2 is None:
                    both = np.asarray(self.fn(np.concatenate(self.theta)), dtype=float)
                    n_a = self.theta[0].size
                    if both.ndim != 2 or both.shape[0] != n_a + self.theta[1].size:
                        return self.fn(theta)  # a malformed spectrum: its own call reports it
                    self.p2 = (both[:n_a], both[n_a:])
                return self.p2[k]
        return self.fn(theta)


class _Built:
    """A table built on the noise model's table thread (``future``) or already (``value``):
    calling it returns the table, waiting for the thread if need be."""

    def __init__(self, future=None, value=None):
        self._future, self._value = future, value

    def __call__(self):
        if self._future is not None:
            self._value, self._future = self._future.result(), None   # raises what fn raised
        return self._value

    def __getstate__(self):
        return {"_future": None, "_value": self()}


class _ObserverHistory:
    """The observers' samples as arrays growing by doubling, with the running maximum of LA
    and the running sum of exposure along the samples (for :meth:`NoiseModel.observer_levels`
    in constant time per step)."""

    def __init__(self, n_obs: int):
        self.n = 0
        self._n_obs = n_obs
        self._allocate(256)

    def _allocate(self, capacity: int):
        old = getattr(self, "t_reception", None)
        for name in ("t_reception", "LA", "OASPL", "LA_running_max", "exposure_running_sum"):
            a = np.zeros((capacity, self._n_obs))
            if old is not None:
                a[:self.n] = getattr(self, name)[:self.n]
            setattr(self, name, a)

    def add(self, t_reception, LA, OASPL, exposure):
        n = self.n
        if n == self.t_reception.shape[0]:
            self._allocate(2 * n)
        self.t_reception[n], self.LA[n], self.OASPL[n] = t_reception, LA, OASPL
        self.LA_running_max[n] = np.maximum(self.LA_running_max[n - 1], LA) if n else LA
        self.exposure_running_sum[n] = (self.exposure_running_sum[n - 1] + exposure if n
                                        else exposure)
        self.n = n + 1


class NoiseModel:
    """Jet noise on a receiver grid and at observers, accumulated over emission steps.

    Parameters
    ----------
    params : NoiseParameters
    """

    def __init__(self, params: NoiseParameters):
        from .bands import third_octave_bands

        if params.source_method == "sae_arp876":
            import importlib.util

            if importlib.util.find_spec("enoise.noise.sae_arp876") is None:
                raise ModelRangeError("source_method = 'sae_arp876': the SAE ARP876 module "
                                      "enoise.noise.sae_arp876 is not available in this build")
        if params.kernel == "compiled":
            try:
                from . import compiled  # noqa: F401  (numba present and importable)
            except ImportError as exc:
                raise ModelRangeError(f"kernel = 'compiled' needs numba ({exc}); use "
                                      f"kernel = 'reference'") from exc
        self.params = params
        self.f, self.f_nominal = (np.asarray(a, dtype=float)
                                  for a in third_octave_bands(params.f_min, params.f_max))
        self.propagation = build_propagation(params, self.f)
        self.sound_speed = self.propagation.sound_speed
        gx, gy = params.grid.points()
        self._grid_x = gx.astype(np.float32)
        self._grid_y = gy.astype(np.float32)
        self._grid_bounds = tuple(np.array([a.min(), a.max()]) if a.size else a
                                  for a in (self._grid_x, self._grid_y))
        # the grid's axes as the receivers hold them (float32), for progress()
        self._grid_axes = tuple(np.asarray(a, dtype=np.float32).astype(float)
                                for a in (params.grid.x, params.grid.y))
        corners_x = np.array([params.grid.x_min, params.grid.x_max])
        corners_y = np.array([params.grid.y_min, params.grid.y_max])
        self._corners = np.array(np.meshgrid(corners_x, corners_y)).reshape(2, -1)
        self._grid_metrics = metrics.GridMetrics(params.grid.count)
        self._obs_x, self._obs_y = params.observers.points()
        n_obs = params.observers.count
        self.observer_metrics = metrics.GridMetrics(n_obs)
        self._obs_spectrum_at_max = np.full((n_obs, self.f.size), LEVEL_FLOOR_DB)
        self._near_field = np.zeros(params.grid.count, dtype=bool)
        self.obs_near_field = np.zeros(n_obs, dtype=bool)
        self.silent_source_steps = 0
        self._table_cache = None
        # adaptive receiver sampling: per-receiver state, the previous step's phase and the
        # inputs of the last step (the end of the run evaluates every pending receiver there)
        self._adaptive = params.kernel == "compiled" and params.receiver_sampling == "adaptive"
        self._schedules: dict = {}
        self._sweep = None
        self._previous_phase: int | None = None
        self._last_inputs = None
        self._grid_evaluations = 0
        # the adaptive kernel's calls of a step run on a second thread while the co-simulation
        # goes on (comment "Concurrency" below); joined before anything reads their arrays
        self._kernel_thread = None
        self._table_thread = None
        self._pending: list = []
        self._kernel_failure = None
        self._source_cache: dict = {}
        self._source_table_kept = None
        self._term_cache = None
        self._warning_cache = None
        self.source_reuses = 0
        # per source: grid and observer accumulators, observer histories (created at the
        # first step with the names of that step's sources)
        self.source_names: tuple[str, ...] | None = None
        self._source_grid_rows = np.zeros((3, 0, params.grid.count))
        self._source_obs: list[metrics.EnergyMetrics] = []
        self._obs_source_LA: list[np.ndarray] = []
        self._obs_source_spectrum_at_max = None
        self._t_emission: list[float] = []
        self._obs_t_reception: list[np.ndarray] = []
        self._obs_exposure: list[np.ndarray] = []
        self._obs_LA: list[np.ndarray] = []
        self._obs_OASPL: list[np.ndarray] = []
        self._obs_band_levels: list[np.ndarray] = []
        self._obs_history = _ObserverHistory(n_obs)
        # per flight phase: (grid, observer, line) accumulators, by phase number
        self._phase_metrics: dict[int, tuple] = {}
        lx = params.grid.x
        self._line_x = np.asarray(lx, dtype=float)
        n_lines = len(params.receiver_lines)
        self._line_points = (np.tile(self._line_x, n_lines).astype(np.float32),
                             np.repeat(np.asarray(params.receiver_lines, dtype=float),
                                       self._line_x.size).astype(np.float32))
        self._line_metrics = metrics.GridMetrics(n_lines * self._line_x.size)
        self._footprints: dict[int, tuple[float, np.ndarray, np.ndarray]] = {}
        self._source_track: list[tuple[float, float, float]] = []
        self._LA_step_max: list[float] = []
        self._final_source_window: collections.deque = collections.deque()
        self._final_since: float | None = None
        self._next_completion_check = -np.inf
        self._completion_witness: dict[int, np.ndarray] = {}
        # the witnesses and their (LA_max, exposure) after the last joined step (_adaptive_job)
        self._witness_values: dict[int, tuple[np.ndarray, ...]] = {}
        # advance(): the call kept for a merged emission step, and what the last step's
        # merging is measured against: (phase, final segment, method inputs, body axes)
        self._deferred = None
        self._merge_reference = None
        self._calls = 0
        self.footprint_complete = False
        self.completion_time: float | None = None

    # ------------------------------------------------------------------ stepping
    def source_spectrum(self, source: SourceState, jet: JetState) -> SpectrumFunction:
        """The jet-mixing spectrum function of this source and jet state (theta -> p2 at 1 m)."""
        from .jet_source import jet_mixing_spectrum

        def spectrum(theta: np.ndarray) -> np.ndarray:
            return jet_mixing_spectrum(
                self.f, theta, jet.jet_velocity, jet.jet_T_total, jet.jet_T_static,
                jet.jet_density, jet.jet_area, source.Mach, source.T_amb, source.p_amb,
                method=self.params.source_method)

        return spectrum

    def propagation_warnings(self) -> list[str]:
        """Soft validity-limit messages of the propagation models for this run's bands and
        ground state (delany_bazley.impedance_warnings, the absorption method's
        absorption_warnings); empty when none applies."""
        p = self.params
        out: list[str] = []
        if p.ground:
            from .delany_bazley import impedance_warnings

            out += impedance_warnings(self.f, p.flow_resistivity)
        if p.absorption == "iso9613_1":
            from .iso9613_1 import absorption_warnings

            out += absorption_warnings(p.T_ground, p.p_ground, p.relative_humidity)
        elif p.absorption == "sae_arp866a":
            from .sae_arp866a import absorption_warnings

            out += absorption_warnings(p.T_ground, p.relative_humidity)
        return list(out)

    def source_warnings(self, source: SourceState, jet: JetState,
                        engine: EngineNoiseState | None = None,
                        airframe: AirframeState | None = None) -> list[str]:
        """Soft validity-limit messages of the selected sources' methods for this state
        (:func:`enoise.noise.sources.source_warnings`; raises where a hard limit is crossed)."""
        from .sources import source_warnings

        inputs = self._method_inputs(source, jet, engine, airframe)
        cached = self._warning_cache
        if self._adaptive and cached is not None and _within(inputs, cached[0], SOURCE_REUSE_RTOL):
            return list(cached[1])   # the state the source table is kept for (SOURCE_REUSE_RTOL)
        theta = np.linspace(0.0, np.pi, self.params.n_theta)
        out = list(source_warnings(self.params.sources, self.f, theta, source, jet, engine,
                                   airframe, jet_method=self.params.source_method,
                                   fan_geometry=self.params.fan_geometry))
        self._warning_cache = (inputs, tuple(out))
        return out

    def _build(self, fn, *args, **kwargs) -> "_Built":
        """``fn(*args, **kwargs)``, on the table thread with adaptive receiver sampling
        (Concurrency, below), else now."""
        if not self._adaptive:
            return _Built(value=fn(*args, **kwargs))
        if self._table_thread is None:
            from concurrent.futures import ThreadPoolExecutor

            self._table_thread = ThreadPoolExecutor(1, thread_name_prefix="enoise-noise-tables")
        return _Built(self._table_thread.submit(fn, *args, **kwargs))

    def _propagation_table(self, source: SourceState) -> "_Built":
        """Propagation table for the source height, reused while the height is unchanged
        (ground roll) and the grid stays within its distance range (exact reuse: the table
        depends only on the heights, the band data and its distance range).  With adaptive
        receiver sampling also while the height stays within HEIGHT_REUSE_RTOL of the table's
        (the table's own height then also divides out its spreading, :func:`term_table`);
        its ground effect is then serial, on the table thread (:meth:`_build`)."""
        d_max = float(np.max(np.hypot(self._corners[0] - source.x, self._corners[1] - source.y)))
        cached = self._table_cache
        if cached is not None and d_max <= cached[1]:
            if cached[0] == source.h:
                return cached[2]
            if self._adaptive and abs(source.h - cached[0]) <= HEIGHT_REUSE_RTOL * max(
                    cached[0], HEIGHT_REUSE_FLOOR):
                return cached[2]
        d_cover = 1.25 * d_max + 10.0
        table = self._build(tabulate_propagation, source.h, self.params.receiver_height, d_cover,
                            self.propagation, self.params.n_distance,
                            far_field_distance=self.params.far_field_distance,
                            parallel=not self._adaptive)
        self._table_cache = (source.h, d_cover, table)
        return table

    def _term_table(self, table_s: SourceTerms, table_p: "_Built") -> "_Built":
        """The compiled kernel's term table (:func:`term_table`) of a source and a propagation
        table, kept while both are (:meth:`_build`)."""
        term = self._term_cache
        if term is None or term[0] is not table_s or term[1] is not table_p:
            hs, hr = self._table_cache[0], self.params.receiver_height   # table_p's heights
            r_far = float(np.float32(self.params.far_field_distance))  # as compiled_inputs
            term = (table_s, table_p,
                    self._build(lambda: term_table(hs, hr, table_s, table_p(), r_far)))
            self._term_cache = term
        return term[2]

    def step(self, t: float, dt: float, source: SourceState, jet: JetState, phase: int = 1,
             final_segment: bool = False, engine: EngineNoiseState | None = None,
             airframe: AirframeState | None = None) -> None:
        """One emission step with the selected sources (``params.sources``; module docstring).

        ``engine`` (:class:`EngineNoiseState`) is needed by jet_shock, fan and core,
        ``airframe`` (:class:`AirframeState`) by airframe.  A jet not faster than the flight
        (Vj <= Va) has no jet-mixing noise in this step (zero spectrum), counted in
        ``silent_source_steps``.  ``phase`` is the flight phase number of the step,
        ``final_segment`` true in the procedure's final steady segment (footprint completion).
        """
        from .jet_source import is_silent

        names = self.params.sources
        terms = source_terms(names, self.f, source, jet, engine, airframe,
                             jet_method=self.params.source_method,
                             fan_geometry=self.params.fan_geometry)
        inputs = [method_inputs(n, source, jet, engine, airframe) for n in names]
        self._step_terms(t, dt, source, names, terms, phase, final_segment, inputs)
        if self._adaptive:   # what a merged emission step after this one is measured against
            self._merge_reference = (int(phase), bool(final_segment), np.concatenate(inputs),
                                     (body_x_axis(source.phi, source.theta, source.psi),
                                      body_z_axis(source.phi, source.theta, source.psi)))
        if "jet_mixing" in names and is_silent(jet.jet_velocity, source.Mach, source.T_amb):
            self.silent_source_steps += 1

    def advance(self, t: float, dt: float, source: SourceState, jet: JetState, phase: int = 1,
                final_segment: bool = False, engine: EngineNoiseState | None = None,
                airframe: AirframeState | None = None) -> bool:
        """The communication step of length ``dt`` [s] ending at emission time ``t`` [s]
        (arguments as :meth:`step`): an emission step now, or, with adaptive receiver
        sampling, kept and merged into the emission step of a later call (module docstring,
        "Emission step").  A call in another phase or segment than the kept one first takes
        the kept call's step.  Returns True when this call's state was stepped, False when it
        is kept (:meth:`flush` steps it; :meth:`finish` and :meth:`result` flush)."""
        call = (float(t), float(dt), source, jet, int(phase), bool(final_segment), engine,
                airframe)
        self._calls += 1
        kept = self._deferred
        if kept is not None and kept[4:6] != call[4:6]:
            self.flush()
        if self._merge(call):
            self._deferred = call
            return False
        self._deferred = None
        self._step_call(call)
        return True

    def flush(self) -> None:
        """Take the emission step of the call :meth:`advance` kept, if any."""
        call, self._deferred = self._deferred, None
        if call is not None:
            self._step_call(call)

    def _step_call(self, call) -> None:
        """:meth:`step` for a call of :meth:`advance`: its interval runs from the last
        emission step (or, for the first, is the call's own)."""
        t, dt, source, jet, phase, final, engine, airframe = call
        if self._t_emission:
            dt = t - self._t_emission[-1]
        self.step(t, dt, source, jet, phase, final, engine, airframe)

    def _method_inputs(self, source, jet, engine, airframe) -> np.ndarray:
        """The inputs of the selected sources' methods, one array (method_inputs)."""
        return np.concatenate([method_inputs(n, source, jet, engine, airframe)
                               for n in self.params.sources])

    def _merge(self, call) -> bool:
        """Whether ``call`` may be kept for a merged emission step that the next call (of the
        same length) would end: in the final segment only (module docstring, "Emission
        step")."""
        p = self.params
        ref = self._merge_reference
        if not (self._adaptive and p.emission_step_angle > 0.0 and self._t_emission
                and ref is not None):
            return False
        t, dt, source, jet, phase, final, engine, airframe = call
        t_last = self._t_emission[-1]
        span = t + dt - t_last   # the merged step if the next call is merged too
        if not (final and 0.0 < span <= EMISSION_STEP_MAX) or (phase, final) != ref[:2]:
            return False
        if any(t >= t_f - 1e-9 and k not in self._footprints
               for k, t_f in enumerate(p.footprint_times)):
            return False   # a footprint falls due at this call's step
        if not _within(self._method_inputs(source, jet, engine, airframe), ref[2],
                       EMISSION_STEP_RTOL, EMISSION_STEP_ATOL):
            return False   # (NaN inputs are never merged)
        from .sampling import axes_turn

        axes = (body_x_axis(source.phi, source.theta, source.psi),
                body_z_axis(source.phi, source.theta, source.psi))
        turn_rate = axes_turn(ref[3], axes) / (t - t_last) if t > t_last else np.inf
        speed = float(np.hypot(np.hypot(source.vx, source.vy), source.vh))
        r_nearest = self._nearest_receiver_distance(source) - speed * span
        if not r_nearest > 0.0:
            return False
        return (speed / r_nearest + turn_rate) * span <= p.emission_step_angle

    def _nearest_receiver_distance(self, source: SourceState) -> float:
        """Smallest distance [m] from the source to the grid (its rectangle at the receiver
        height; the receiver lines lie in it) and the observers."""
        g = self.params.grid
        hr = self.params.receiver_height
        dx = max(g.x_min - source.x, 0.0, source.x - g.x_max)
        dy = max(g.y_min - source.y, 0.0, source.y - g.y_max)
        r = float(np.sqrt(dx * dx + dy * dy + (source.h - hr) ** 2))
        if self._obs_x.size:
            r = min(r, float(np.min(np.sqrt((self._obs_x - source.x) ** 2
                                            + (self._obs_y - source.y) ** 2
                                            + (source.h - hr) ** 2))))
        return r

    def step_spectrum(self, t: float, dt: float, source: SourceState,
                      spectrum: SpectrumFunction, phase: int = 1,
                      final_segment: bool = False) -> None:
        """One emission step with a given source spectrum function (one source, named
        "spectrum" in the per-source results).

        Parameters
        ----------
        t : float
            Emission time [s].
        dt : float
            Emission-time weight [s], > 0.
        source : SourceState
        spectrum : SpectrumFunction
            theta [rad] (n,) -> band mean-square pressure at 1 m [Pa^2], (n, n_bands),
            in the bands ``self.f``.
        phase : int
            Flight phase number of the step (per-phase accumulation).
        final_segment : bool
            The step belongs to the procedure's final steady segment.
        """
        self._step_terms(t, dt, source, ("spectrum",), [(0, None, spectrum)], phase,
                         final_segment, None)

    @property
    def _source_grid(self) -> list[metrics.EnergyMetrics]:
        """Per-source grid accumulators: views of ``_source_grid_rows`` (made here, so a copy
        of the model, e.g. an FMU state, keeps them attached to its own storage)."""
        return [metrics.EnergyMetrics.view(self._source_grid_rows[:, k, :])
                for k in range(self._source_grid_rows.shape[1])]

    def _start_sources(self, names):
        if self.source_names is None:
            n_grid, n_obs = self.params.grid.count, self.params.observers.count
            self.source_names = tuple(names)
            self._source_grid_rows = metrics.energy_rows(len(names), n_grid)[0]
            self._source_obs = [metrics.EnergyMetrics(n_obs) for _ in names]
            self._obs_source_spectrum_at_max = np.full((len(names), n_obs, self.f.size),
                                                       LEVEL_FLOOR_DB)
        elif tuple(names) != self.source_names:
            raise ModelRangeError(f"sources {tuple(names)} differ from those of the earlier "
                                  f"steps {self.source_names}")

    def _source_table(self, terms, n_s, position, axis, inputs):
        """(source table, observer terms) of a step.  Every-step sampling: the methods at the
        table's angles and the observers' exact angles.  Adaptive sampling: each source's
        rows of the table are kept while every input of its method stays within
        SOURCE_REUSE_RTOL of the values they were computed with (``inputs``: per source, from
        :func:`enoise.noise.sources.method_inputs`; None: never kept), and the observers take
        their spectra from the table, linear in mean-square pressure between its angle nodes
        (:func:`enoise.noise.kernel.table_source_levels`; observer terms None)."""
        p = self.params
        if not self._adaptive:
            terms = self._presample(terms, position, axis)
            return tabulate_source_terms(terms, n_s, self.f.size, p.n_theta), terms
        rows, rebuilt = [], False
        for k in range(n_s):
            own = [(s_i, c, fn) for s_i, c, fn in terms if s_i == k]
            key = inputs[k] if inputs is not None else None
            cached = self._source_cache.get(k)
            if key is not None and cached is not None and _within(key, cached[0],
                                                                  SOURCE_REUSE_RTOL):
                rows.append(cached[1])
                continue
            part = tabulate_source_terms([(0, c, fn) for _, c, fn in own], 1, self.f.size,
                                         p.n_theta)
            rows.append(part)
            rebuilt = True
            self._source_cache[k] = (key, part) if key is not None else None
        if rebuilt or self._source_table_kept is None:
            table_s = stack_source_terms(rows)
            self._source_table_kept = table_s
        else:
            table_s = self._source_table_kept
            self.source_reuses += 1
        return table_s, None

    def _step_terms(self, t: float, dt: float, source: SourceState, names, terms, phase: int,
                    final_segment: bool, inputs) -> None:
        """One emission step of the sources ``names`` given as kernel terms; ``inputs`` the
        inputs of each source's method (:func:`enoise.noise.sources.method_inputs`) or
        None."""
        phase = int(phase)
        if not (np.isfinite(t) and np.isfinite(dt) and dt > 0.0):
            raise ModelRangeError(f"emission step t = {t} s, dt = {dt} s: need finite t, dt > 0")
        if self._t_emission and t <= self._t_emission[-1]:
            raise ModelRangeError(
                f"emission time t = {t} s not after the previous step {self._t_emission[-1]} s")
        if self.source_names is not None and tuple(names) != self.source_names:
            self._start_sources(names)  # raises
        p = self.params
        hr = p.receiver_height
        axis = body_x_axis(source.phi, source.theta, source.psi)
        down = body_z_axis(source.phi, source.theta, source.psi)
        position, velocity = source.position, source.velocity
        n_s = len(names)
        table_s, terms = self._source_table(terms, n_s, position, axis, inputs)
        table_p = fused = None
        if p.kernel == "compiled":
            if float(np.linalg.norm(velocity)) >= self.sound_speed:
                raise ModelRangeError("compiled kernel: a source at or above the speed of sound "
                                      "(Doppler factor <= 0)")
            prop = self._propagation_table(source)
            tables = (prop, self._term_table(table_s, prop))
            if self._adaptive:   # the rest on the kernel's threads (Concurrency)
                fused = functools.partial(self._compiled_inputs, source, table_s, axis, down,
                                          tables)
            else:
                fused, table_p = self._compiled_inputs(source, table_s, axis, down, tables)
            lv = ll = None
        else:
            table_p = self._propagation_table(source)()
            lv = grid_source_levels(self._grid_x, self._grid_y, hr, position, axis, down,
                                    velocity, self.sound_speed, table_s, table_p,
                                    block=p.block, far_field_distance=p.far_field_distance)
            ll = (grid_source_levels(self._line_points[0], self._line_points[1], hr, position,
                                     axis, down, velocity, self.sound_speed, table_s, table_p,
                                     block=p.block, far_field_distance=p.far_field_distance)
                  if p.receiver_lines else None)
        ob = None
        if p.observers.count and self._adaptive:
            ob = table_source_levels(self._obs_x, self._obs_y, hr, position, axis, down,
                                     velocity, table_s, self.propagation,
                                     far_field_distance=p.far_field_distance)
        elif p.observers.count:
            ob = exact_source_levels(self._obs_x, self._obs_y, hr, position, axis, down,
                                     velocity, terms, n_s, self.propagation,
                                     far_field_distance=p.far_field_distance)
        # the kernel calls of the steps before (Concurrency, below) ran beside the source table
        # and the observers; everything evaluated without error: now update the accumulators
        self._join(KERNEL_QUEUE - 1)
        self._start_sources(names)
        c = self.sound_speed
        phase_grid, phase_obs, phase_line = self._phase_accumulators(phase)
        due = [k for k, t_f in enumerate(p.footprint_times)
               if k not in self._footprints and t >= t_f - 1e-9]
        if fused is not None:
            la_step_max, la_grid = self._accumulate_compiled(fused, t, dt, phase_grid,
                                                             phase_line, bool(due), phase,
                                                             source, table_s)
        else:
            self._grid_metrics.update(t, dt, lv.LA, lv.r1, lv.doppler, c)
            for k, acc in enumerate(self._source_grid):
                acc.update(t, dt, lv.energy[k], lv.r1, lv.doppler, c)
            phase_grid.update(t, dt, lv.LA, lv.r1, lv.doppler, c)
            if ll is not None:
                self._line_metrics.update(t, dt, ll.LA, ll.r1, ll.doppler, c)
                phase_line.update(t, dt, ll.LA, ll.r1, ll.doppler, c)
            self._near_field |= lv.near_field
            la_step_max = float(lv.LA.max()) if lv.LA.size else LEVEL_FLOOR_DB
            la_grid = lv.LA.astype(float)
        self._source_track.append((source.x, source.y, source.h))
        self._LA_step_max.append(la_step_max)
        for k in due:
            self._footprints[k] = (float(t), la_grid, source.position)
        if ob is not None:
            phase_obs.update(t, dt, ob.LA, ob.r1, ob.doppler, c)
            self.obs_near_field |= ob.near_field
            louder = ob.LA > self.observer_metrics.LA_max
            floor = 10.0 ** (LEVEL_FLOOR_DB / 10.0)
            source_bands = 10.0 * np.log10(np.maximum(ob.band_p2 / P_REF**2, floor))
            total_p2 = ob.band_p2.sum(axis=0)
            band_levels = 10.0 * np.log10(np.maximum(total_p2 / P_REF**2, floor))
            self._obs_spectrum_at_max[louder] = band_levels[louder]
            self._obs_source_spectrum_at_max[:, louder] = source_bands[:, louder]
            self.observer_metrics.update(t, dt, ob.LA, ob.r1, ob.doppler, self.sound_speed)
            for k, acc in enumerate(self._source_obs):
                acc.update(t, dt, ob.energy[k], ob.r1, ob.doppler, c)
            self._obs_exposure.append(10.0 ** (ob.LA / 10.0) * dt * ob.doppler)
            self._obs_t_reception.append(t + ob.r1 / self.sound_speed)
            self._obs_history.add(self._obs_t_reception[-1], ob.LA,
                                  metrics.level_from_energy(total_p2.sum(axis=1) / P_REF**2),
                                  self._obs_exposure[-1])
            self._obs_LA.append(ob.LA)
            self._obs_source_LA.append(metrics.level_from_energy(ob.energy))
            self._obs_OASPL.append(metrics.level_from_energy(total_p2.sum(axis=1) / P_REF**2))
            self._obs_band_levels.append(band_levels)
        self._t_emission.append(float(t))
        self._check_completion(t, source, table_s, table_p, final_segment)

    def _presample(self, terms, position, axis):
        """The terms with each spectrum function evaluated once, at the source table's
        emission angles and the observers' together (:class:`_Presampled`)."""
        p = self.params
        theta_table = np.linspace(0.0, np.pi, p.n_theta)   # as tabulate_source_terms
        theta_obs = (emission_angle(position, axis, self._obs_x, self._obs_y,
                                    np.full_like(self._obs_x, p.receiver_height))[0]
                     if p.observers.count else np.zeros(0))
        return [(s, c, _Presampled(fn, theta_table, theta_obs)) for s, c, fn in terms]

    def _compiled_inputs(self, source: SourceState, table_s, axis, down, tables):
        """(CompiledInputs, propagation table) of a step: the propagation and term tables
        ``tables`` (:meth:`_propagation_table`, :meth:`_term_table`) and the geometry scalars,
        checked to cover the grid."""
        p = self.params
        table_p, term = tables[0](), tables[1]()
        fused = compiled_inputs(p.receiver_height, source.position, axis, down, source.velocity,
                                self.sound_speed, table_s, table_p,
                                far_field_distance=p.far_field_distance, term=term)
        # the receiver lines lie inside the grid's rectangle
        check_compiled_coverage(fused, *self._grid_bounds)
        return fused, table_p

    def _accumulate_compiled(self, fused, t: float, dt: float, phase_grid, phase_line,
                             keep_levels: bool, phase: int = 1, source: SourceState | None = None,
                             terms: SourceTerms | None = None):
        """Grid and receiver-line update of one step with the fused compiled kernel
        (:func:`enoise.noise.compiled.source_step`, or with adaptive receiver sampling
        :func:`enoise.noise.compiled.adaptive_step`): returns (largest grid LA of the step
        [dB] (of the receivers evaluated), the grid LA (n,) when ``keep_levels`` else None)."""
        from .compiled import source_step

        floor = 10.0 ** (LEVEL_FLOOR_DB / 10.0)
        inv_c = 1.0 / self.sound_speed
        la_grid = np.empty(self._grid_x.size if keep_levels else 0)
        lines = bool(self.params.receiver_lines)
        if self._adaptive:
            sweep = self._adaptive_step_data(t, dt, phase, source, terms)
            force = keep_levels or sweep[4]
            self._count_steps(phase_grid, phase_line, lines)
            clock = {which: sched.steps - 1 for which, sched in self._schedules.items()}
            job = functools.partial(self._adaptive_job, fused, t, dt, phase, phase_grid,
                                    phase_line, la_grid, sweep, force, clock,
                                    dict(self._completion_witness))
            if keep_levels or not self._grid_x.size:
                self.wait()
                stats = self._joined(job())   # the step's levels are kept now
            else:
                self._submit(job, len(self._LA_step_max))
                return float("nan"), None
        else:
            stats = source_step(self._grid_x, self._grid_y, *fused.args(), float(t), float(dt),
                                inv_c, floor, self._grid_metrics.rows, phase_grid.rows,
                                self._source_grid_rows, self._near_field, la_grid)
            self._grid_evaluations += self._grid_x.size
            if lines:
                n_line = self._line_points[0].size
                source_step(self._line_points[0], self._line_points[1], *fused.args(),
                            float(t), float(dt), inv_c, floor, self._line_metrics.rows,
                            phase_line.rows, np.zeros((3, 0, n_line)),
                            np.zeros(n_line, dtype=bool), np.empty(0))
            self._count_steps(phase_grid, phase_line, lines)
        la_max = float(stats[0]) if self._grid_x.size else LEVEL_FLOOR_DB
        return la_max, (la_grid if keep_levels else None)

    def _count_steps(self, phase_grid, phase_line, lines: bool) -> None:
        self._grid_metrics.steps += 1
        phase_grid.steps += 1
        if lines:
            self._line_metrics.steps += 1
            phase_line.steps += 1

    def _adaptive_job(self, make_inputs, t, dt, phase, phase_grid, phase_line, la_grid, sweep,
                      force, clock, witnesses):
        """The kernel's part of an adaptive step (on the kernel thread, Concurrency below):
        the step's compiled inputs (``make_inputs()``, :meth:`_compiled_inputs`), the catch-up
        of a jump, the grid and the receiver lines; returns the grid call's stats and the
        (LA_max, exposure) of the completion test's ``witnesses`` (index arrays per check,
        :meth:`_check_completion`) after the step.  ``clock``: the step's index in each
        schedule ("grid", "line"), taken when it was recorded (later steps may be recorded
        before the job runs)."""
        fused = make_inputs()[0]
        lines = bool(self.params.receiver_lines)
        previous = self._last_inputs
        calls = []
        if previous is not None and sweep[1] * float(sweep[3].max()) + sweep[2] > JUMP_SWEEP:
            # a jump in this step: the last sample before it, where the jump would take
            # the sweep above 1 (compiled.adaptive_step, catch_up)
            p_fused, p_t, p_dt, p_phase = previous
            acc = self._phase_accumulators(p_phase)
            catch = (*sweep[:4], False, p_phase)
            calls.append(self._adaptive_call("grid", p_fused, p_t, p_dt, acc[0], np.empty(0),
                                             catch, False, catch_up=True,
                                             step_index=clock["grid"] - 1,
                                             clock_index=clock["grid"]))
            if lines:
                calls.append(self._adaptive_call("line", p_fused, p_t, p_dt, acc[2],
                                                 np.empty(0), catch, False, catch_up=True,
                                                 step_index=clock["line"] - 1,
                                                 clock_index=clock["line"]))
        calls.append(self._adaptive_call("grid", fused, t, dt, phase_grid, la_grid, sweep, force,
                                         clock_index=clock["grid"]))
        if lines:
            calls.append(self._adaptive_call("line", fused, t, dt, phase_line, np.empty(0),
                                             sweep, force, clock_index=clock["line"]))
        self._last_inputs = (fused, float(t), float(dt), phase)
        stats = self._run_calls(calls)
        grids = (self._grid_metrics, self._line_metrics)
        return stats, {which: (idx, grids[which].LA_max[idx], grids[which].exposure[idx])
                       for which, idx in witnesses.items()}

    # Concurrency.  With adaptive receiver sampling the kernel's part of a step runs on two
    # more threads while this one goes on with the observers, the co-simulation with the
    # flight and engine steps and the next step's source table and observer levels.  Which
    # tables a step needs is decided here, in step order (_propagation_table, _term_table: a
    # table is kept or a new one is built); a new table is built on the table thread
    # (_build: numpy's matrix product and the compiled ground effect, which release the GIL),
    # and the step's calls (_adaptive_job: the compiled inputs and compiled.adaptive_step,
    # compiled without the GIL) run on the kernel thread, which first waits for the step's
    # tables.  So the tables of step n + 1 are built while the calls of step n run (measured
    # on the take-off's climb at 50 m: the kernel thread spent 5.8 of its 10.4 busy seconds
    # on the tables), and a step that keeps its tables (the level segment) hands the table
    # thread nothing.  Each thread takes its work in order.  Up to KERNEL_QUEUE steps' calls
    # are queued, in order: a step joins the older ones before it touches an accumulator, and
    # the completion test (once its witnesses pass on the values a joined step's job kept:
    # _check_completion), result(), finish(), wait(), pickling and the public grid
    # properties join them all first (a joined step's tables are built).  While the last
    # queued step may still run, this thread only records the new step in the schedules (a
    # new index of their running sums; the job took its own index when its step was
    # recorded) and may create a new phase's accumulators.  A table, once built, is only
    # read; the calls read and write only the grid and line accumulators, the accumulators of
    # phases already begun and the schedules' receiver state, which nothing else touches in
    # between, so results are those of running them in place, to the bit.  One parallel
    # region at a time: the kernel's calls are the only one; the table thread's ground effect
    # and this thread's (the observers', a few points: compiled.GROUND_PARALLEL_POINTS) run
    # serially on their threads.

    def _submit(self, job, step_index: int) -> None:
        from concurrent.futures import ThreadPoolExecutor

        if self._kernel_thread is None:
            self._kernel_thread = ThreadPoolExecutor(1, thread_name_prefix="enoise-noise-kernel")
        self._pending.append((self._kernel_thread.submit(self._run_job, job), step_index))

    def _run_job(self, job):
        """``job()`` on the kernel thread, unless an earlier step's calls failed (the steps
        after a failure are not accumulated)."""
        if self._kernel_failure is not None:
            raise ModelRangeError("noise kernel: not run after the failure of an earlier step's "
                                  f"calls ({self._kernel_failure})")
        try:
            return job()
        except BaseException as exc:
            self._kernel_failure = exc
            raise

    def _join(self, keep: int) -> None:
        """Join the oldest steps' compiled calls until at most ``keep`` are still queued or
        running (Concurrency, above)."""
        while len(self._pending) > keep:
            future, step_index = self._pending.pop(0)
            try:
                stats = self._joined(future.result())   # raises what the calls raised
            except BaseException:
                self._pending = []   # later steps' calls are not run (_run_job)
                raise
            self._LA_step_max[step_index] = float(stats[0])

    def _joined(self, result):
        """The stats of a joined step's :meth:`_adaptive_job` result, its witness values
        kept for the completion test."""
        stats, witness_values = result
        self._witness_values = witness_values
        return stats

    def wait(self) -> None:
        """Join the compiled calls still running (Concurrency, above): afterwards every grid
        and line array, the step maxima and ``grid_evaluations`` are up to date."""
        self._join(0)

    def __getstate__(self):
        self.wait()
        state = self.__dict__.copy()
        state["_kernel_thread"] = None   # a thread is not copied; a copy starts its own
        state["_table_thread"] = None
        state["_pending"] = []
        return state

    def _run_calls(self, calls):
        """Run :meth:`_adaptive_call` results in order; the stats of the last grid call."""
        from .compiled import adaptive_step

        stats = None
        for which, args in calls:
            out = adaptive_step(*args)
            if which == "grid":
                self._grid_evaluations += int(out[2])
                stats = out
        return stats

    def _adaptive_step_data(self, t, dt, phase, source, terms: SourceTerms):
        """(V dt, beta, level sweep, 1/angle-step table (StepSweep.step), phase changed,
        skipped-steps phase) of a step with
        adaptive receiver sampling (enoise.noise.sampling), the steps recorded in the
        schedules."""
        from .sampling import ReceiverSchedule, StepSweep

        p = self.params
        if not self._schedules:
            n_s = self._source_grid_rows.shape[1]
            self._sweep = StepSweep(p.sampling_angle, p.sampling_level, p.sampling_error)
            self._schedules = {
                "grid": ReceiverSchedule(self._grid_x.size, n_s, p.n_theta),
                "line": ReceiverSchedule(self._line_points[0].size, n_s, p.n_theta)}
        axes = (body_x_axis(source.phi, source.theta, source.psi),
                body_z_axis(source.phi, source.theta, source.psi))
        speed = float(np.linalg.norm(source.velocity))
        sweep = self._sweep.step(speed, float(dt), axes, terms.power,
                                 float(np.pi / (p.n_theta - 1)), self.propagation.weighting,
                                 smooth_power=terms.smooth_power)
        for sched in self._schedules.values():
            sched.add_step(float(t), float(dt), *sweep[:3], sweep[4])
        previous = self._previous_phase
        changed = previous is not None and previous != phase
        self._previous_phase = phase
        return (*sweep[:4], changed, previous if changed else phase)

    def _adaptive_call(self, which, fused, t, dt, phase_acc, la_out, sweep, force,
                       catch_up=False, step_index=None, clock_index=None):
        """(which, arguments) of :func:`enoise.noise.compiled.adaptive_step` on the grid
        (``which`` "grid") or the receiver lines ("line"); ``sweep`` from
        :meth:`_adaptive_step_data`; ``clock_index`` the schedule's step the bound is taken at
        (default: its last), ``step_index`` the step evaluated (default: ``clock_index``);
        checked here, run by :meth:`_run_calls`."""
        sched = self._schedules[which]
        if clock_index is None:
            clock_index = sched.steps - 1
        if which == "grid":
            x, y, rows, sources, near = (self._grid_x, self._grid_y, self._grid_metrics.rows,
                                         self._source_grid_rows, self._near_field)
        else:
            x, y, rows = self._line_points[0], self._line_points[1], self._line_metrics.rows
            sources, near = np.zeros((3, 0, x.size)), np.zeros(x.size, dtype=bool)
        skipped = self._phase_accumulators(sweep[5])[0 if which == "grid" else 2]
        if sched.last_g.shape != (1 + fused.n_sources, x.size):  # the kernel does not check
            raise ModelRangeError(f"adaptive sampling: state of shape {sched.last_g.shape} for "
                                  f"{fused.n_sources} sources and {x.size} receivers")
        return which, (x, y, *fused.args(), float(t), float(dt), 1.0 / self.sound_speed,
                              10.0 ** (LEVEL_FLOOR_DB / 10.0), rows, phase_acc.rows,
                              skipped.rows, sources, near, la_out,
                              clock_index if step_index is None else step_index,
                              clock_index, sched.prefix_dt, sched.prefix_tdt,
                              sched.step_time, sched.path, sched.turn, sched.level,
                              sched.level_nodes, sched.last_step, sched.last_g, sched.r_eval,
                              sched.inverse_step, sched.level_node, sweep[3], sched.tile_s,
                              sched.tile_r, sched.tile_inverse, sched.tile_step,
                              sweep[0], sweep[1], sweep[2], bool(force), bool(catch_up))

    def finish(self) -> None:
        """Account for the emission steps not yet evaluated at some receivers (adaptive
        receiver sampling): every such receiver is evaluated with the last step's source and
        the steps in between interpolated; a call kept by :meth:`advance` is stepped first.
        Idempotent; called by :meth:`result`."""
        self.flush()
        self.wait()
        if self._last_inputs is None:
            return
        fused, t, dt, phase = self._last_inputs
        accumulators = self._phase_accumulators(phase)
        for which, acc in (("grid", accumulators[0]), ("line", accumulators[2])):
            if self._schedules[which].pending():
                self._run_calls([self._adaptive_call(
                    which, fused, t, dt, acc, np.empty(0),
                    (0.0, 0.0, 0.0, self._sweep._inverse, False, phase), True)])
        if self._kernel_thread is not None:   # idle now; a later step starts another
            self._kernel_thread.shutdown(wait=True)
            self._kernel_thread = None
        if self._table_thread is not None:
            self._table_thread.shutdown(wait=True)
            self._table_thread = None

    def _phase_accumulators(self, phase: int):
        """(grid, observer, line) GridMetrics of a phase, created at its first step."""
        acc = self._phase_metrics.get(phase)
        if acc is None:
            p = self.params
            acc = (metrics.GridMetrics(p.grid.count), metrics.GridMetrics(p.observers.count),
                   metrics.GridMetrics(self._line_metrics.LA_max.size))
            self._phase_metrics[phase] = acc
        return acc

    def phase_name(self, phase: int) -> str:
        """Name of a flight phase number (``phase_names``; "phase k" without one)."""
        names = self.params.phase_names
        return names[phase - 1] if 1 <= phase <= len(names) else f"phase {phase}"

    #: Emission time between two footprint-completion tests [s].
    COMPLETION_CHECK_INTERVAL = 1.0
    #: Window of the source bound of the completion test [s]: the final segment's source is
    #: assumed never louder than its loudest band levels of the last SOURCE_WINDOW seconds
    #: (the engine settles within a few seconds after the take-off's re-trim), and the test
    #: starts once the segment has lasted that long.
    SOURCE_WINDOW = 10.0

    def _final_segment_start(self, t: float) -> float:
        if self._final_since is None:
            self._final_since = t
        return self._final_since

    def _check_completion(self, t, source: SourceState, terms: SourceTerms, table_p,
                          final_segment: bool) -> None:
        """Footprint-completion test (enoise.noise.footprint_completion), once per second of
        emission time in the final segment; latched once true.  ``terms``: the step's source
        table (its upper bound over azimuth, ``total_table``, is formed only in that segment)."""
        if not final_segment:
            self._final_source_window.clear()
            self._final_since = None
            return
        table_s = terms.total_table()
        # the source bound: the largest band levels of the final segment's last
        # SOURCE_WINDOW seconds (the segment is taken as steady: never louder than that)
        window = self._final_source_window
        window.append((float(t), table_s.level))
        while window and window[0][0] < t - self.SOURCE_WINDOW:
            window.popleft()
        if t - self._final_segment_start(t) < self.SOURCE_WINDOW:
            return
        if self.footprint_complete or t < self._next_completion_check:
            return
        self._next_completion_check = t + self.COMPLETION_CHECK_INTERVAL
        speed = float(np.hypot(source.vx, source.vy))
        if speed <= 0.0 or not footprint_completion.receding(
                self._corners[0], self._corners[1], source.x, source.y, source.vx, source.vy):
            return
        if table_p is None:
            table_p = self._table_cache[2]()   # the one the step used (_propagation_table)
        p = self.params
        window_db = np.max(np.array([w[1] for w in window]), axis=0)
        bound = footprint_completion.tail_bound(
            window_db, table_s, table_p, speed, self.sound_speed, self.propagation.alpha,
            self.propagation.weighting, (source.h, p.receiver_height))
        axis = body_x_axis(source.phi, source.theta, source.psi)
        checks = [(self._grid_x, self._grid_y, self._grid_metrics)]
        if p.receiver_lines:
            checks.append((self._line_points[0], self._line_points[1], self._line_metrics))

        def margin(which, idx, la_max, exposure):
            gx, gy, _ = checks[which]
            x, y = (gx, gy) if idx is None else (gx[idx], gy[idx])
            theta_lo = footprint_completion.future_angle_bound(
                x, y, p.receiver_height, source.position, axis, source.velocity)
            d = np.hypot(x.astype(float) - source.x, y.astype(float) - source.y)
            la_ub, tail = bound.at(theta_lo, d)
            return footprint_completion.incompleteness(la_ub, tail, la_max, exposure,
                                                       p.lowest_level, p.sel_tolerance)

        # the receivers that failed the last test (the witnesses) are tested first: while
        # one of them still fails, the footprint is incomplete without testing the others.
        # First with their accumulators after the last joined step (kept by its job): a
        # receiver incomplete there may be complete now, but never the other way round
        # (LA_max and exposure only grow), so the test goes on to the present state only
        # when none fails there, and the steps still running are joined only then
        for which, (idx, la_max, exposure) in self._witness_values.items():
            if np.any(margin(which, idx, la_max, exposure) >= 0.0):
                return
        self.wait()   # the grid's accumulators are read below
        for which, (_, _, gm) in enumerate(checks):
            witness = self._completion_witness.get(which)
            for idx in ((witness, None) if witness is not None else (None,)):
                sel = (slice(None) if idx is None else idx)
                m = margin(which, idx, gm.LA_max[sel], gm.exposure[sel])
                failing = np.flatnonzero(m >= 0.0)
                if failing.size:
                    if idx is None:
                        keep = failing[np.argsort(m[failing])[-COMPLETION_WITNESSES:]]
                        self._completion_witness[which] = keep
                    return
        self.footprint_complete = True
        self.completion_time = float(t)

    def progress(self, source_x: float, source_y: float, vx: float, vy: float) -> float:
        """Fraction of the grid's area behind the source along its horizontal velocity
        (0..1; 1 once the footprint is complete): a progress measure of a straight run."""
        if self.footprint_complete:
            return 1.0
        speed = float(np.hypot(vx, vy))
        if speed <= 0.0:
            return 0.0
        # per grid row y_j: the nodes x_i with (x_i - sx) ux + (y_j - sy) uy <= 0
        x, y = self._grid_axes
        ux, uy = vx / speed, vy / speed
        offset = (y - source_y) * uy
        if ux == 0.0:
            behind = np.where(offset <= 0.0, x.size, 0)
        elif ux > 0.0:
            behind = np.searchsorted(x, source_x - offset / ux, side="right")
        else:
            behind = x.size - np.searchsorted(x, source_x - offset / ux, side="left")
        return float(np.sum(behind)) / max(x.size * y.size, 1)

    # ------------------------------------------------------------------ outputs
    @property
    def grid_metrics(self) -> metrics.GridMetrics:
        """Running LA,max, its time and the exposure of every grid receiver."""
        self.wait()
        return self._grid_metrics

    @property
    def line_metrics(self) -> metrics.GridMetrics:
        """As :attr:`grid_metrics` for the receiver-line points."""
        self.wait()
        return self._line_metrics

    @property
    def near_field(self) -> np.ndarray:
        """Grid receivers that came within far_field_distance of the source (bool)."""
        self.wait()
        return self._near_field

    @property
    def grid_evaluations(self) -> int:
        """Grid receiver evaluations so far (every receiver in every step: steps x n)."""
        self.wait()
        return self._grid_evaluations

    @property
    def steps(self) -> int:
        """Emission steps taken."""
        return len(self._t_emission)

    @property
    def communication_steps(self) -> int:
        """Calls of :meth:`advance` (several may make one emission step), or the emission
        steps where :meth:`step` was called directly."""
        return max(self._calls, self.steps)

    def observer_levels(self, t: float) -> dict[str, np.ndarray]:
        """Observer outputs at time ``t`` [s].

        Returns
        -------
        dict
            Each shape (n_obs,), dB, causal at the observer: ``LA`` and ``OASPL`` arriving
            at ``t`` (metrics.level_at_reception_time), ``LA_max`` of the level received up
            to ``t`` (samples with reception time <= t and ``LA`` itself) and ``SEL`` of
            the samples received up to ``t``.  The result file's
            ``obs_LA_max``/``obs_SEL`` count all sound emitted, also what is still on its way.
        """
        n_obs = self.params.observers.count
        la = np.full(n_obs, LEVEL_FLOOR_DB)
        oaspl = np.full(n_obs, LEVEL_FLOOR_DB)
        la_max = np.full(n_obs, LEVEL_FLOOR_DB)
        sel = np.full(n_obs, LEVEL_FLOOR_DB)
        hist = self._obs_history
        if hist.n:
            # reception times increase along the samples (subsonic source): the samples
            # received by t are a prefix, whose running maximum and sum are kept
            n = hist.n
            exposure = np.zeros(n_obs)
            for k in range(n_obs):  # at most 8 observers
                tr = hist.t_reception[:n, k]
                m = int(np.searchsorted(tr, t, side="right"))
                if m:
                    la_max[k] = hist.LA_running_max[m - 1, k]
                    exposure[k] = hist.exposure_running_sum[m - 1, k]
                # the samples bracketing t (t_reception[m - 1] <= t < t_reception[m]): the
                # same interpolation as over all samples
                pair = slice(max(m - 1, 0), m + 1)
                la[k] = metrics.level_at_reception_time(tr[pair], hist.LA[:n, k][pair], t)
                oaspl[k] = metrics.level_at_reception_time(tr[pair], hist.OASPL[:n, k][pair], t)
            sel = metrics.level_from_energy(exposure / metrics.SEL_REFERENCE_DURATION)
            la_max = np.maximum(la_max, la)  # the interpolated level arriving now counts
        return {"LA": la, "OASPL": oaspl, "LA_max": la_max, "SEL": sel}

    def result(self) -> dict[str, np.ndarray]:
        """Result arrays (the ``noise.npz`` content README.md lists, plus metadata).

        Keys: ``x`` (nx), ``y`` (ny) [m]; ``f``, ``f_nominal`` (n_bands) [Hz]; ``LA_max``,
        ``t_LA_max`` [s, reception time], ``SEL``, ``Lden`` (ny, nx) [dB]; observers:
        ``obs_x``, ``obs_y`` (n_obs) [m], ``obs_LA_max``, ``obs_SEL``, ``obs_Lden`` [dB],
        ``obs_t_LA_max`` [s], ``obs_spectrum_at_LA_max`` (n_obs, n_bands) band SPL [dB];
        per source (``source_names`` (n_s), index first): ``source_LA_max``, ``source_SEL``
        (n_s, ny, nx), ``obs_source_LA_max``, ``obs_source_SEL`` (n_s, n_obs) [dB],
        ``obs_source_LA`` (n_steps, n_s, n_obs) [dB, at the reception times
        ``obs_t_reception``], ``obs_source_spectrum_at_LA_max`` (n_s, n_obs, n_bands) band SPL
        of each source in the step of the total's LA,max [dB];
        time histories ``t_emission`` (n_steps) [s], ``obs_t_reception``, ``obs_LA``,
        ``obs_OASPL`` (n_steps, n_obs), ``obs_band_levels`` (n_steps, n_obs, n_bands) [dB];
        ``near_field`` (ny, nx) and ``obs_near_field`` (n_obs) bool: True where the receiver
        was within ``far_field_distance`` of the source in some step (its levels of those
        steps are those at the far-field distance);
        ``metadata`` (JSON string: parameters, units, steps, ``far_field_distance_m``,
        ``near_field_receivers``, ``near_field_observers``, ``silent_source_steps``).
        """
        self.finish()
        p = self.params
        shape = p.grid.shape
        n_obs = p.observers.count
        n_b = self.f.size
        gm, om = self._grid_metrics, self.observer_metrics
        stack = (lambda lst, tail: np.array(lst) if lst else np.zeros((0,) + tail))
        meta = {
            "model": "enoise.noise.model.NoiseModel",
            "parameters": {k: (asdict(v) if hasattr(v, "__dataclass_fields__") else v)
                           for k, v in ((f.name, getattr(p, f.name)) for f in fields(p))},
            "steps": self.steps,
            "sound_speed_m_s": self.sound_speed,
            "grid_layout": "arrays (ny, nx): row j = y[j], column i = x[i]",
            "units": {"x": "m", "y": "m", "f": "Hz", "LA_max": "dB", "SEL": "dB",
                      "Lden": "dB", "t_LA_max": "s (reception time)",
                      "obs_band_levels": "dB re 20 uPa, unweighted"},
            "level_floor_dB": LEVEL_FLOOR_DB,
            "far_field_distance_m": p.far_field_distance,
            "near_field_receivers": int(self._near_field.sum()),
            "near_field_observers": int(self.obs_near_field.sum()),
            "silent_source_steps": self.silent_source_steps,
            "receiver_sampling": "adaptive" if self._adaptive else "every_step",
            "grid_evaluations": self._grid_evaluations,
            "source_table_reuses": self.source_reuses,
            "communication_steps": self.communication_steps,
            "grid_evaluation_share": (self._grid_evaluations
                                      / max(self.communication_steps * self._grid_x.size, 1)),
            "phase_names": {str(k): self.phase_name(k) for k in sorted(self._phase_metrics)},
            "footprint_complete": self.footprint_complete,
            "footprint_completion_time_s": self.completion_time,
            "lowest_level_dB": p.lowest_level,
            "sel_tolerance_dB": p.sel_tolerance,
        }
        return {
            "x": p.grid.x, "y": p.grid.y, "f": self.f, "f_nominal": self.f_nominal,
            "LA_max": gm.LA_max.reshape(shape), "t_LA_max": gm.t_LA_max.reshape(shape),
            "SEL": gm.SEL.reshape(shape),
            "Lden": metrics.lden(gm.SEL, p.n_day, p.n_evening, p.n_night).reshape(shape),
            "obs_x": self._obs_x, "obs_y": self._obs_y,
            "obs_LA_max": om.LA_max.copy(), "obs_SEL": om.SEL, "obs_t_LA_max": om.t_LA_max.copy(),
            "obs_Lden": metrics.lden(om.SEL, p.n_day, p.n_evening, p.n_night),
            "obs_spectrum_at_LA_max": self._obs_spectrum_at_max.copy(),
            "t_emission": np.array(self._t_emission, dtype=float),
            "obs_t_reception": stack(self._obs_t_reception, (n_obs,)),
            "obs_LA": stack(self._obs_LA, (n_obs,)),
            "obs_OASPL": stack(self._obs_OASPL, (n_obs,)),
            "obs_band_levels": stack(self._obs_band_levels, (n_obs, n_b)),
            "near_field": self._near_field.reshape(shape).copy(),
            "obs_near_field": self.obs_near_field.copy(),
            **self._source_result(),
            **self._segment_result(),
            "metadata": np.array(json.dumps(meta)),
        }

    def _source_result(self) -> dict[str, np.ndarray]:
        """Per-source arrays of :meth:`result` (source index first)."""
        p = self.params
        shape = p.grid.shape
        n_obs, n_b = p.observers.count, self.f.size
        names = self.source_names or ()
        n_s = len(names)
        spectrum = (self._obs_source_spectrum_at_max if self._obs_source_spectrum_at_max is not None
                    else np.zeros((0, n_obs, n_b)))
        return {
            "source_names": np.array(names, dtype=str),
            "source_LA_max": np.array([a.LA_max.reshape(shape) for a in self._source_grid]
                                      ).reshape((n_s,) + shape),
            "source_SEL": np.array([a.SEL.reshape(shape) for a in self._source_grid]
                                   ).reshape((n_s,) + shape),
            "obs_source_LA_max": np.array([a.LA_max for a in self._source_obs]).reshape(n_s, n_obs),
            "obs_source_SEL": np.array([a.SEL for a in self._source_obs]).reshape(n_s, n_obs),
            "obs_source_LA": (np.array(self._obs_source_LA) if self._obs_source_LA
                              else np.zeros((0, n_s, n_obs))),
            "obs_source_spectrum_at_LA_max": spectrum.copy(),
        }

    def _segment_result(self) -> dict[str, np.ndarray]:
        """Per-phase, receiver-line, footprint and track arrays of :meth:`result`."""
        p = self.params
        shape = p.grid.shape
        n_obs = p.observers.count
        n_lines, nx = len(p.receiver_lines), self._line_x.size
        phases = sorted(self._phase_metrics)
        acc = [self._phase_metrics[k] for k in phases]
        n_p = len(phases)
        stack = (lambda arrays, tail: np.array(arrays).reshape((n_p,) + tail) if n_p
                 else np.zeros((0,) + tail))
        lm = self._line_metrics
        fp = [self._footprints[k] for k in sorted(self._footprints)]
        track = np.array(self._source_track, dtype=float).reshape(-1, 3)
        return {
            "phase_numbers": np.array(phases, dtype=int),
            "phase_names": np.array([self.phase_name(k) for k in phases], dtype=str),
            "phase_LA_max": stack([a[0].LA_max for a in acc], shape),
            "phase_SEL": stack([a[0].SEL for a in acc], shape),
            "obs_phase_LA_max": stack([a[1].LA_max for a in acc], (n_obs,)),
            "obs_phase_SEL": stack([a[1].SEL for a in acc], (n_obs,)),
            "line_y": np.array(p.receiver_lines, dtype=float),
            "line_x": self._line_x.copy(),
            "line_LA_max": lm.LA_max.reshape(n_lines, nx).copy(),
            "line_SEL": lm.SEL.reshape(n_lines, nx),
            "line_t_LA_max": lm.t_LA_max.reshape(n_lines, nx).copy(),
            "line_phase_LA_max": stack([a[2].LA_max for a in acc], (n_lines, nx)),
            "line_phase_SEL": stack([a[2].SEL for a in acc], (n_lines, nx)),
            "footprint_t": np.array([f[0] for f in fp], dtype=float),
            "footprint_LA": np.array([f[1].reshape(shape) for f in fp]).reshape(
                (len(fp),) + shape),
            "footprint_source": np.array([f[2] for f in fp], dtype=float).reshape(-1, 3),
            "source_x": track[:, 0].copy(), "source_y": track[:, 1].copy(),
            "source_h": track[:, 2].copy(),
            "LA_step_max": np.array(self._LA_step_max, dtype=float),
        }

    def write(self, path: str | Path) -> Path:
        """Write :meth:`result` to ``path`` (.npz) atomically (enoise.results.write_npz_atomic)."""
        from ..results import write_npz_atomic

        return write_npz_atomic(path, **self.result())
