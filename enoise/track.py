"""Physics-free playback of a recorded or measured flight track (the TrackReplay FMU's model).

A track is a CSV file: optional ``#`` comment lines, one header row of column names, then one
row per sample.  Columns (SI unless the name says otherwise; a ``_deg`` column may replace
its radian twin, e.g. ``theta_deg`` for ``theta``):

=====================  ========  ==========================================================
column                 unit      meaning (required / default)
=====================  ========  ==========================================================
time                   s         sample time, strictly increasing (required)
x, y, h                m         runway frame: along the take-off direction, to its right,
                                 height above the runway (either these three ...)
latitude_deg,          deg, m    ... or WGS84 position and altitude above mean sea level;
longitude_deg,                   converted to the runway frame with the runway's threshold,
altitude                         heading and elevation (:class:`RunwayFrame`, PROJ aeqd)
vx, vy, vh             m/s       earth-frame ground velocity (all three, or none: then
                                 differentiated from the positions, second-order
                                 ``numpy.gradient`` on the sample times)
phi, theta, psi        rad       3-2-1 Euler attitude; theta required; phi default 0;
                                 psi default the ground-track heading atan2(vy, vx)
throttle               1         engine throttle 0..1 (0.77 military, 1.0 full afterburner)
thrust                 N         thrust demand; throttle or thrust is required.  Without
                                 ``thrust`` the demand is the Stevens & Lewis steady thrust at
                                 the throttle (as F16Flight); without ``throttle`` the throttle
                                 output is 0 and the engine must run in ``mode = "thrust"``
V_t, Mach, V_cas       m/s, 1    airspeeds; default from the ground velocity and the headwind
                                 profile: V_t = |(vx + w(h), vy, vh)|, Mach = V_t / a(T_amb),
                                 V_cas from V_t, T_amb, p_amb (enoise.atmosphere)
p_amb, T_amb, rho_amb  Pa, K,    ambient state at the aircraft; default the ISA (dT_isa, p_sl)
                       kg/m3     at altitude h0 + h
phase                  1         flight segment number (default 1)
on_ground,             0/1       default h <= 0.5 m; default false
final_segment
alpha, beta            rad       default theta - flight-path angle (wings level), 0
elevator, lef, flap,   rad, 1    default 0
gear, p, q, r
=====================  ========  ==========================================================

Interpolation between samples: linear in time for positions, velocities and every other
scalar; the attitude by spherical linear interpolation of the body quaternion (slerp,
``scipy.spatial.transform.Slerp``) and converted back to 3-2-1 Euler angles; integers and
flags (phase, on_ground, final_segment) hold the value of the last sample at or before t.
At a sample time the played-back values are the sample's (to rounding).

A track is refused (:class:`TrackError`, a :class:`~enoise.errors.ScenarioError` listing every
problem, each naming the file line and the column) when a required column is missing, a value
is not a finite number, time does not increase, a gap between samples exceeds ``max_gap``,
a value's unit cannot be right (angles in rad beyond 2 pi, speeds beyond 700 m/s, throttle
outside 0..1, thrust outside 0..250 kN, h below -5 m), or a sample leaves the F100 engine's
input envelope (altitude h0 + h, Mach: :data:`enoise.engine.engine.ALTITUDE_RANGE`,
:data:`~enoise.engine.engine.MACH_RANGE`).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import atmosphere
from .errors import ScenarioError

__all__ = ["TrackError", "RunwayFrame", "Track", "read_track", "write_track", "TRACK_COLUMNS",
           "MAX_GAP"]

#: Default longest accepted gap between two samples [s].
MAX_GAP = 5.0
#: Columns a track may hold (module docstring); ``_deg`` twins of the angles are also accepted.
TRACK_COLUMNS = ("time", "x", "y", "h", "latitude_deg", "longitude_deg", "altitude", "vx", "vy",
                 "vh", "phi", "theta", "psi", "throttle", "thrust", "V_t", "Mach", "V_cas",
                 "p_amb", "T_amb", "rho_amb", "phase", "on_ground", "final_segment", "alpha",
                 "beta", "elevator", "lef", "flap", "gear", "p", "q", "r", "aileron", "rudder")
_ANGLES = ("phi", "theta", "psi", "alpha", "beta", "elevator", "lef", "flap", "aileron", "rudder")
_FLAGS = ("phase", "on_ground", "final_segment")
#: Plausibility limits (lo, hi) of columns, SI: a value outside has a wrong unit or is corrupt.
_PLAUSIBLE = {**{a: (-2 * math.pi, 2 * math.pi) for a in _ANGLES},
              "vx": (-700.0, 700.0), "vy": (-700.0, 700.0), "vh": (-700.0, 700.0),
              "V_t": (0.0, 700.0), "V_cas": (0.0, 700.0), "Mach": (0.0, 3.0),
              "throttle": (0.0, 1.0), "thrust": (0.0, 250e3), "h": (-5.0, 30000.0),
              "altitude": (-500.0, 30000.0), "latitude_deg": (-90.0, 90.0),
              "longitude_deg": (-180.0, 180.0), "p_amb": (1000.0, 110000.0),
              "T_amb": (150.0, 340.0), "rho_amb": (0.01, 2.0), "gear": (0.0, 1.0),
              "p": (-10.0, 10.0), "q": (-10.0, 10.0), "r": (-10.0, 10.0)}


class TrackError(ScenarioError):
    """A track file is unusable; ``problems`` lists each (file, line, column, what is wrong)."""


@dataclass(frozen=True)
class RunwayFrame:
    """The runway frame on the earth: threshold ``latitude_deg``, ``longitude_deg`` (WGS84),
    true ``heading_deg`` of +x, ``elevation`` [m above MSL].  :meth:`from_wgs84` maps WGS84
    points to (x, y) [m] by the forward azimuthal-equidistant projection centred on the
    threshold (PROJ ``aeqd`` on the WGS84 ellipsoid, Karney's geodesics), the inverse of
    :class:`enoise.post.site.RunwayToWGS84`."""

    latitude_deg: float
    longitude_deg: float
    heading_deg: float
    elevation: float = 0.0

    def _transformer(self, inverse: bool):
        from pyproj import CRS, Transformer

        aeqd = CRS.from_proj4(f"+proj=aeqd +lat_0={self.latitude_deg!r} +lon_0={self.longitude_deg!r}"
                              " +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs")
        geo = CRS.from_epsg(4326)
        return Transformer.from_crs(aeqd, geo, always_xy=True) if inverse else \
            Transformer.from_crs(geo, aeqd, always_xy=True)

    def from_wgs84(self, longitude_deg, latitude_deg) -> tuple[np.ndarray, np.ndarray]:
        """Runway-frame (x, y) [m] of WGS84 points."""
        east, north = self._transformer(False).transform(np.asarray(longitude_deg, float),
                                                         np.asarray(latitude_deg, float))
        psi = math.radians(self.heading_deg)
        east, north = np.asarray(east), np.asarray(north)
        return east * math.sin(psi) + north * math.cos(psi), east * math.cos(psi) - north * math.sin(psi)

    def to_wgs84(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(longitude, latitude) [deg] of runway-frame points (x, y) [m]."""
        psi = math.radians(self.heading_deg)
        x, y = np.asarray(x, float), np.asarray(y, float)
        east = x * math.sin(psi) + y * math.cos(psi)
        north = x * math.cos(psi) - y * math.sin(psi)
        lon, lat = self._transformer(True).transform(east, north)
        return np.asarray(lon), np.asarray(lat)


def _read_columns(path: Path) -> tuple[dict[str, np.ndarray], list[int], list[str]]:
    """(columns, file line of each row, problems) of a CSV track."""
    problems: list[str] = []
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    body = [(i + 1, line) for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")]
    if not body:
        return {}, [], [f"{path}: no header row and no samples"]
    header_line, header = body[0]
    names = [n.strip() for n in next(csv.reader([header]))]
    for n in names:
        base = n[:-4] if n.endswith("_deg") and n[:-4] in _ANGLES else n
        if base not in TRACK_COLUMNS:
            problems.append(f"{path}:{header_line}: unknown column '{n}'; allowed: {', '.join(TRACK_COLUMNS)}"
                            " (angles also as <name>_deg)")
    if len(set(names)) != len(names):
        problems.append(f"{path}:{header_line}: a column name is repeated ({', '.join(names)})")
    rows, row_lines = [], []
    for line_no, line in body[1:]:
        cells = next(csv.reader([line]))
        if len(cells) != len(names):
            problems.append(f"{path}:{line_no}: {len(cells)} values, the header has {len(names)} columns")
            continue
        values = []
        for name, cell in zip(names, cells):
            try:
                v = float(cell)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                problems.append(f"{path}:{line_no}: column '{name}' = {cell.strip()!r} is not a finite number")
            values.append(v)
        rows.append(values)
        row_lines.append(line_no)
    data = np.array(rows, dtype=float).reshape(len(rows), len(names))
    columns = {}
    for j, n in enumerate(names):
        if n.endswith("_deg") and n[:-4] in _ANGLES:
            if n[:-4] in names:
                problems.append(f"{path}:{header_line}: both '{n}' and '{n[:-4]}' given")
            columns[n[:-4]] = np.radians(data[:, j])
        else:
            columns[n] = data[:, j]
    return columns, row_lines, problems


class Track:
    """A validated track, played back by :meth:`at` (module docstring).

    Parameters
    ----------
    columns : dict name -> (n,) array, SI (module docstring's columns)
    h0 : runway altitude above mean sea level [m]
    dT_isa, p_sl : ISA temperature offset [K] and sea-level pressure [Pa] of defaulted ambients
    wind_10m, wind_exponent : headwind at 10 m [m/s] and its power-law exponent
    max_gap : longest accepted gap between samples [s]
    runway : RunwayFrame for WGS84 tracks (required when the track has latitude_deg)
    source : name of the file, for the messages
    row_lines : file line of each sample, for the messages
    """

    def __init__(self, columns: dict, h0: float = 0.0, dT_isa: float = 0.0,
                 p_sl: float = atmosphere.P0, wind_10m: float = 0.0, wind_exponent: float = 0.14,
                 max_gap: float = MAX_GAP, runway: RunwayFrame | None = None,
                 source: str = "track", row_lines: list[int] | None = None):
        self.source = source
        self.h0 = float(h0)
        cols = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
        n = len(cols.get("time", ()))
        lines = list(row_lines) if row_lines is not None else list(range(2, n + 2))
        problems: list[str] = []

        def at_row(i: int, name: str, text: str):
            problems.append(f"{source}:{lines[i]}: column '{name}' {text}")

        if "time" not in cols:
            problems.append(f"{source}: required column 'time' is missing")
        wgs = "latitude_deg" in cols or "longitude_deg" in cols or "altitude" in cols
        if wgs:
            missing = [c for c in ("latitude_deg", "longitude_deg", "altitude") if c not in cols]
            if missing:
                problems.append(f"{source}: WGS84 position needs latitude_deg, longitude_deg and "
                                f"altitude; missing {', '.join(missing)}")
            if runway is None:
                problems.append(f"{source}: a WGS84 track needs the runway threshold (latitude, "
                                "longitude, runway_heading, h0 = runway elevation)")
            if any(c in cols for c in ("x", "y", "h")):
                problems.append(f"{source}: give the position either as x, y, h or as latitude_deg, "
                                "longitude_deg, altitude, not both")
        else:
            missing = [c for c in ("x", "y", "h") if c not in cols]
            if missing:
                problems.append(f"{source}: required position columns missing: {', '.join(missing)} "
                                "(or latitude_deg, longitude_deg, altitude)")
        vel = [c for c in ("vx", "vy", "vh") if c in cols]
        if vel and len(vel) != 3:
            problems.append(f"{source}: give all of vx, vy, vh or none (found {', '.join(vel)})")
        if "theta" not in cols:
            problems.append(f"{source}: required column 'theta' (or theta_deg) is missing")
        if "throttle" not in cols and "thrust" not in cols:
            problems.append(f"{source}: a 'throttle' or a 'thrust' column is required (engine input)")
        if n < 2 and "time" in cols:
            problems.append(f"{source}: at least 2 samples are needed, found {n}")
        if problems:
            raise TrackError(problems)

        t = cols["time"]
        dt = np.diff(t)
        for i in np.flatnonzero(dt <= 0.0):
            at_row(i + 1, "time", f"= {t[i + 1]:g} s does not increase (previous sample {t[i]:g} s)")
        for i in np.flatnonzero(dt > max_gap):
            at_row(i + 1, "time", f"= {t[i + 1]:g} s: gap of {dt[i]:g} s after {t[i]:g} s exceeds "
                                  f"max_gap = {max_gap:g} s")
        for name, (lo, hi) in _PLAUSIBLE.items():
            if name in cols:
                bad = np.flatnonzero((cols[name] < lo) | (cols[name] > hi))
                for i in bad[:3]:
                    unit = "rad (a _deg column for degrees)" if name in _ANGLES else ""
                    at_row(i, name, f"= {cols[name][i]:g} outside {lo:g}..{hi:g} {unit}".rstrip()
                                    + ": wrong unit or corrupt value")
                if bad.size > 3:
                    problems.append(f"{source}: column '{name}': {bad.size - 3} more rows outside "
                                    f"{lo:g}..{hi:g}")
        if problems:
            raise TrackError(problems)

        if wgs:
            x, y = runway.from_wgs84(cols.pop("longitude_deg"), cols.pop("latitude_deg"))
            cols["x"], cols["y"] = x, y
            cols["h"] = cols.pop("altitude") - self.h0
        self.derived: list[str] = []
        if not vel:
            for p, v in (("x", "vx"), ("y", "vy"), ("h", "vh")):
                cols[v] = np.gradient(cols[p], t, edge_order=2 if n > 2 else 1)
            self.derived.append("vx, vy, vh differentiated from the positions")
        altitude = self.h0 + np.maximum(cols["h"], 0.0)
        T_isa, p_isa, _, _ = atmosphere.state(altitude, dT_isa, p_sl)
        for name, value in (("T_amb", T_isa), ("p_amb", p_isa)):
            if name not in cols:
                cols[name] = np.asarray(value, dtype=float)
                self.derived.append(f"{name} from the ISA")
        if "rho_amb" not in cols:
            cols["rho_amb"] = atmosphere.density(cols["T_amb"], cols["p_amb"])
        if "V_t" not in cols:
            w = atmosphere.wind_profile(cols["h"], wind_10m, wind_exponent)
            cols["V_t"] = np.sqrt((cols["vx"] + w) ** 2 + cols["vy"] ** 2 + cols["vh"] ** 2)
            self.derived.append("V_t from the ground velocity and the headwind")
        if "Mach" not in cols:
            cols["Mach"] = cols["V_t"] / atmosphere.speed_of_sound(cols["T_amb"])
        if "V_cas" not in cols:
            cols["V_cas"] = np.asarray(atmosphere.cas_from_tas(cols["V_t"], cols["T_amb"], cols["p_amb"]), float)
        if "psi" not in cols:
            cols["psi"] = np.unwrap(np.arctan2(cols["vy"], cols["vx"]))
            self.derived.append("psi from the ground-track heading")
        cols.setdefault("phi", np.zeros(n))
        if "alpha" not in cols:
            gamma = np.arctan2(cols["vh"], np.hypot(cols["vx"], cols["vy"]))
            cols["alpha"] = cols["theta"] - gamma
        for name in ("beta", "elevator", "lef", "flap", "gear", "p", "q", "r", "aileron", "rudder",
                     "final_segment"):
            cols.setdefault(name, np.zeros(n))
        cols.setdefault("phase", np.ones(n))
        cols.setdefault("on_ground", (cols["h"] <= 0.5).astype(float))
        if "throttle" not in cols:
            cols["throttle"] = np.zeros(n)
            self.derived.append("throttle 0 (thrust given: run the engine in mode thrust)")
        self._engine_envelope(cols, altitude, lines, problems)
        if problems:
            raise TrackError(problems)
        if "thrust" not in cols:
            from .errors import ModelRangeError
            from .flight.thrust_table import steady_thrust

            try:
                cols["thrust"] = np.array([float(steady_thrust(th, a, m)) for th, a, m in
                                           zip(cols["throttle"], altitude, cols["Mach"])])
            except ModelRangeError as exc:
                raise TrackError([f"{source}: no 'thrust' column and the Stevens & Lewis thrust "
                                  f"table cannot give the demand at the throttle: {exc}"]) from None
        self.columns = cols
        self.time = t
        from scipy.spatial.transform import Rotation, Slerp

        self._slerp = Slerp(t, Rotation.from_euler("ZYX", np.column_stack([cols["psi"], cols["theta"], cols["phi"]])))

    def _engine_envelope(self, cols, altitude, lines, problems) -> None:
        from .engine.engine import ALTITUDE_RANGE, MACH_RANGE

        for name, values, (lo, hi) in (("h", altitude, ALTITUDE_RANGE), ("Mach", cols["Mach"], MACH_RANGE)):
            bad = np.flatnonzero((values < lo) | (values > hi))
            if bad.size:
                i = bad[0]
                what = f"altitude h0 + h = {values[i]:g} m" if name == "h" else f"Mach = {values[i]:g}"
                problems.append(f"{self.source}:{lines[i]}: column '{name}': {what} leaves the F100 "
                                f"engine's envelope {lo:g}..{hi:g} ({bad.size} samples)")

    @property
    def t_start(self) -> float:
        return float(self.time[0])

    @property
    def t_end(self) -> float:
        return float(self.time[-1])

    def at(self, t: float) -> dict:
        """The F16Flight-like outputs (F16Flight's output names, SI) at time ``t`` [s],
        clamped to the
        track's time span; ``finished`` is true at and after the last sample."""
        t_c = min(max(float(t), self.t_start), self.t_end)
        out = {}
        for name, values in self.columns.items():
            if name in _FLAGS:
                i = int(np.searchsorted(self.time, t_c, side="right")) - 1
                out[name] = values[max(i, 0)]
            elif name not in ("psi", "theta", "phi"):
                out[name] = float(np.interp(t_c, self.time, values))
        i = int(np.searchsorted(self.time, t_c))
        if i < self.time.size and self.time[i] == t_c:
            psi, theta, phi = self.columns["psi"][i], self.columns["theta"][i], self.columns["phi"][i]
        else:
            psi, theta, phi = self._slerp([t_c]).as_euler("ZYX")[0]
        out.update(psi=float(psi), theta=float(theta), phi=float(phi))
        out["phase"] = int(out["phase"])
        out["on_ground"] = bool(out["on_ground"])
        out["final_segment"] = bool(out["final_segment"])
        out["altitude"] = self.h0 + max(out["h"], 0.0)
        out["h"] = max(out["h"], 0.0)
        out["thrust_demand"] = out.pop("thrust")
        out["wind"] = 0.0
        out["finished"] = float(t) >= self.t_end - 1e-9
        return out


def read_track(path: str | Path, **kwargs) -> Track:
    """Read and validate a CSV track (module docstring); keyword arguments go to :class:`Track`.
    Raises :class:`TrackError` listing every problem."""
    path = Path(path)
    if not path.is_file():
        raise TrackError([f"{path}: track file not found"])
    columns, lines, problems = _read_columns(path)
    if problems:
        raise TrackError(problems)
    return Track(columns, source=str(path), row_lines=lines, **kwargs)


#: Columns written by :func:`write_track` from a run's recorded flight outputs.
_WRITTEN = ("x", "y", "h", "vx", "vy", "vh", "phi", "theta", "psi", "throttle", "thrust",
            "V_t", "Mach", "V_cas", "p_amb", "T_amb", "rho_amb", "phase", "on_ground",
            "final_segment", "alpha", "beta", "elevator", "lef", "flap", "gear")


def write_track(path: str | Path, time, values: dict, instance: str = "flight") -> Path:
    """Write a track CSV from a run's time series: ``values`` maps ``"<instance>.<name>"`` to
    arrays (a RunResult's values); the flight's ``thrust_demand`` is written as ``thrust``.
    Only the columns the run recorded are written (at least x, y, h, theta)."""
    from .results import write_csv_atomic

    columns = {"time": np.asarray(time, dtype=float)}
    for name in _WRITTEN:
        key = f"{instance}.{'thrust_demand' if name == 'thrust' else name}"
        if key in values:
            columns[name] = np.asarray(values[key], dtype=float)
    return write_csv_atomic(Path(path), columns, header_comment="E-NoiSE flight track (SI units, runway frame)")
