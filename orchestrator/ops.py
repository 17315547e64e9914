"""A day of airfield traffic: the operations file, its flights, and the cumulative metrics.

An operations file (TOML) places runways on the earth, assigns procedures (scenario files,
optionally flying a recorded track with TrackReplay) to them and counts their movements per
END period (day 07-19 h, evening 19-23 h, night 23-07 h)::

    [operations]
    name = "day"
    result_dir = "results/ops_day"      # optional (default results/<file name>)

    [airfield]                          # reference point of the common grid
    latitude_deg = 52.0
    longitude_deg = 5.0

    [grid]                              # common grid: m east / north of the reference point
    east_min = -6000.0
    east_max = 30000.0
    north_min = -8000.0
    north_max = 8000.0
    spacing = 500.0

    [[runway]]
    name = "09"
    latitude_deg = 52.0                 # brake release (the runway frame's origin), WGS84
    longitude_deg = 5.0
    heading_deg = 90.0                  # true heading of the take-off direction
    elevation = 0.0                     # m above MSL (the flight's h0)

    [[procedure]]
    name = "T250"
    scenario = "../scenarios/takeoff.toml"
    track = "flight.csv"                # optional: fly this track with TrackReplay instead
    runway = "09"
    day = 20                            # movements per period
    evening = 4
    night = 1
    dispersion_sigma = 300.0            # lateral standard deviation S [m] (0: backbone only)
    subtracks = 7                       # odd, ECAC Doc 29 vol. 2 App. C
    set = { "noise.grid_spacing" = 500.0, "flight.V_cas_climb_kt" = 300.0 }

    [[observer]]
    name = "village"
    latitude_deg = 52.01
    longitude_deg = 5.2

Each distinct flight (scenario, track, ``set`` edits and runway elevation) is simulated once
(``flights/<label>/`` in the result folder; through :func:`orchestrator.master.run_cases`, local
processes or a Dask cluster, with a bar counting the finished flights) to its completed
footprint, as ``enoise run`` flies the scenario: the noise FMU's ``footprint_complete`` output
is one of the flight's stop conditions (added to ``stop_when`` when the scenario lacks it; no
sound still to come changes LA,max or SEL by more than its ``sel_tolerance``, 0.1 dB, above its
``lowest_level``, :mod:`enoise.noise.footprint_completion`). ``lowest_level`` is lowered where
the flight's movements need it, to the SEL whose share of the lowest contour metric is the
lowest contour level, ``L_low = min(CONTOUR_LEVELS) - 10 lg(N_eq / 86400 s)`` with N_eq the
largest of the day-evening-night weighted movements of Lden, DNL and Lnight
(:func:`completion_level`); a flight that ends before its footprint is complete (another stop
condition, its stop time, a track's last sample) is named in the notes. Its runway-frame SEL
grid serves every procedure and sub-track that flies it: the common-grid nodes are placed in
each runway's frame (WGS84 via PROJ, :class:`enoise.track.RunwayFrame`), a sub-track displaced
by d is the flight's grid shifted by d to the right (:mod:`enoise.ops.resample`, which states
the error), and the period energies are summed (:mod:`enoise.ops.energy`) into Lden, DNL, Lnight
(and Lday, Levening) on the common grid and at the observers. Written: ``ops.npz`` (grids, east,
north, longitude, latitude, ``covered``), ``ops_contours.csv``, ``ops_contours.geojson`` (RFC
7946, via :func:`enoise.post.geojson.contour_features`), ``ops_summary.json`` /
``ops_summary.csv`` (movements, flights, contour areas, observer levels and each procedure's
contribution). Common-grid nodes outside a flight's grid get no sound from it (``covered`` False
where any contribution was missing): size the flights' grids to cover the common grid.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from enoise.errors import ScenarioError

__all__ = ["Operations", "load_operations", "run_operations", "combine_operations",
           "CONTOUR_LEVELS"]

#: Contour levels of the operations tables [dB].
CONTOUR_LEVELS = (45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0)
_NUM = (int, float)
_KEYS = {
    "operations": {"name": str, "description": str, "result_dir": str},
    "airfield": {"latitude_deg": _NUM, "longitude_deg": _NUM, "elevation": _NUM},
    "grid": {"east_min": _NUM, "east_max": _NUM, "north_min": _NUM, "north_max": _NUM, "spacing": _NUM},
    "runway": {"name": str, "latitude_deg": _NUM, "longitude_deg": _NUM, "heading_deg": _NUM,
               "elevation": _NUM},
    "procedure": {"name": str, "scenario": str, "track": str, "runway": str, "day": _NUM,
                  "evening": _NUM, "night": _NUM, "dispersion_sigma": _NUM, "subtracks": int,
                  "set": dict},
    "observer": {"name": str, "latitude_deg": _NUM, "longitude_deg": _NUM, "east": _NUM, "north": _NUM},
}
_REQUIRED = {"airfield": ("latitude_deg", "longitude_deg"),
             "grid": ("east_min", "east_max", "north_min", "north_max", "spacing"),
             "runway": ("name", "latitude_deg", "longitude_deg", "heading_deg"),
             "procedure": ("name", "scenario", "runway"), "observer": ("name",)}


@dataclass(frozen=True)
class Procedure:
    name: str
    scenario: Path
    runway: str
    track: Path | None = None
    day: float = 0.0
    evening: float = 0.0
    night: float = 0.0
    dispersion_sigma: float = 0.0
    subtracks: int = 7
    set: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Operations:
    """A validated operations file (module docstring)."""

    path: Path
    name: str
    airfield: dict
    grid: dict
    runways: dict
    procedures: tuple
    observers: tuple
    result_dir: Path | None
    text: str = ""


def _check_table(where, section, table, problems, index=None) -> dict:
    label = f"[{section}]" if index is None else f"[[{section}]] #{index + 1}"
    if not isinstance(table, dict):
        problems.append(f"{where}: {label} must be a table")
        return {}
    for key, value in table.items():
        types = _KEYS[section].get(key)
        if types is None:
            problems.append(f"{where}: {label} unknown key '{key}'; allowed: {', '.join(_KEYS[section])}")
        elif isinstance(value, bool) or not isinstance(value, types):
            want = "a number" if types is _NUM else {str: "a string", int: "an integer", dict: "a table"}[types]
            problems.append(f"{where}: {label} {key} = {value!r}: expected {want}")
        elif types is _NUM and not math.isfinite(value):
            problems.append(f"{where}: {label} {key} = {value!r}: must be finite")
    for key in _REQUIRED.get(section, ()):
        if key not in table:
            problems.append(f"{where}: {label} {key} is required")
    return table


def load_operations(path: Path | str) -> Operations:
    """Read and validate an operations file; :class:`ScenarioError` lists every problem,
    each naming the section, the entry and the key."""
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ScenarioError([f"{where}: operations file not found"])
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([f"{where}: not valid TOML: {exc}"]) from None
    problems: list[str] = []
    for section in data:
        if section not in _KEYS:
            problems.append(f"{where}: unknown section [{section}]; allowed: {', '.join(_KEYS)}")
    meta = _check_table(where, "operations", data.get("operations", {}), problems)
    airfield = _check_table(where, "airfield", data.get("airfield", {}), problems)
    grid = _check_table(where, "grid", data.get("grid", {}), problems)
    for key, lo, hi in (("latitude_deg", -90, 90), ("longitude_deg", -180, 180)):
        if isinstance(airfield.get(key), _NUM) and not lo <= airfield[key] <= hi:
            problems.append(f"{where}: [airfield] {key} = {airfield[key]}: outside {lo}..{hi}")
    if all(isinstance(grid.get(k), _NUM) for k in _REQUIRED["grid"]):
        if not grid["spacing"] > 0:
            problems.append(f"{where}: [grid] spacing = {grid['spacing']}: must be > 0 m")
        elif not (grid["east_min"] < grid["east_max"] and grid["north_min"] < grid["north_max"]):
            problems.append(f"{where}: [grid] needs east_min < east_max and north_min < north_max")
        else:
            n = ((grid["east_max"] - grid["east_min"]) / grid["spacing"] + 1) * \
                ((grid["north_max"] - grid["north_min"]) / grid["spacing"] + 1)
            if n > 4e6:
                problems.append(f"{where}: [grid] {n:.3g} nodes: at most 4e6 (a larger spacing)")
    runways = {}
    raw_runways = data.get("runway", [])
    if not isinstance(raw_runways, list) or not raw_runways:
        problems.append(f"{where}: at least one [[runway]] is required")
        raw_runways = []
    for i, rw in enumerate(raw_runways):
        rw = _check_table(where, "runway", rw, problems, i)
        if isinstance(rw.get("heading_deg"), _NUM) and not 0 <= rw["heading_deg"] <= 360:
            problems.append(f"{where}: [[runway]] #{i + 1} heading_deg = {rw['heading_deg']}: outside 0..360")
        if isinstance(rw.get("name"), str):
            if rw["name"] in runways:
                problems.append(f"{where}: [[runway]] #{i + 1} name '{rw['name']}' is used twice")
            runways[rw["name"]] = rw
    procedures = []
    raw_procs = data.get("procedure", [])
    if not isinstance(raw_procs, list) or not raw_procs:
        problems.append(f"{where}: at least one [[procedure]] is required")
        raw_procs = []
    names = set()
    for i, pr in enumerate(raw_procs):
        pr = _check_table(where, "procedure", pr, problems, i)
        label = f"[[procedure]] '{pr.get('name', f'#{i + 1}')}'"
        if pr.get("name") in names:
            problems.append(f"{where}: {label}: the name is used twice")
        names.add(pr.get("name"))
        if isinstance(pr.get("runway"), str) and pr["runway"] not in runways:
            problems.append(f"{where}: {label} runway = '{pr['runway']}': no such runway; runways: "
                            + ", ".join(runways))
        for key in ("day", "evening", "night", "dispersion_sigma"):
            if isinstance(pr.get(key), _NUM) and pr[key] < 0:
                problems.append(f"{where}: {label} {key} = {pr[key]}: must be >= 0")
        if sum(pr.get(k, 0) for k in ("day", "evening", "night") if isinstance(pr.get(k, 0), _NUM)) <= 0:
            problems.append(f"{where}: {label}: no movements (day, evening and night are all 0)")
        n_sub = pr.get("subtracks", 7)
        if isinstance(n_sub, int) and not (1 <= n_sub <= 25 and n_sub % 2 == 1):
            problems.append(f"{where}: {label} subtracks = {n_sub}: an odd integer 1..25 (Doc 29: 5..13)")
        files = {}
        for key in ("scenario", "track"):
            if isinstance(pr.get(key), str):
                p = Path(pr[key]) if Path(pr[key]).is_absolute() else (path.parent / pr[key]).resolve()
                if not p.is_file():
                    problems.append(f"{where}: {label} {key} = '{pr[key]}': file not found ({p})")
                files[key] = p
        for key in (pr.get("set") or {}):
            if "." not in key:
                problems.append(f"{where}: {label} set: '{key}' is not 'instance.parameter' or 'settings.name'")
        if not any(p.startswith(f"{where}: {label}") or p.startswith(f"{where}: [[procedure]] #{i + 1}")
                   for p in problems) and "scenario" in files:
            procedures.append(Procedure(
                pr["name"], files["scenario"], pr["runway"], files.get("track"),
                float(pr.get("day", 0)), float(pr.get("evening", 0)), float(pr.get("night", 0)),
                float(pr.get("dispersion_sigma", 0.0)), int(n_sub), dict(pr.get("set") or {})))
    observers = []
    for i, ob in enumerate(data.get("observer", []) if isinstance(data.get("observer", []), list) else []):
        ob = _check_table(where, "observer", ob, problems, i)
        geo = "latitude_deg" in ob and "longitude_deg" in ob
        local = "east" in ob and "north" in ob
        if geo == local:
            problems.append(f"{where}: [[observer]] #{i + 1}: give latitude_deg and longitude_deg, "
                            "or east and north (m from the airfield reference), not both")
        observers.append(ob)
    result_dir = None
    if isinstance(meta.get("result_dir"), str):
        rd = Path(meta["result_dir"])
        if rd.is_absolute() or ".." in rd.parts:
            problems.append(f"{where}: [operations] result_dir = '{rd}': must be a relative path without '..'")
        else:
            result_dir = rd
    if problems:
        raise ScenarioError(list(dict.fromkeys(problems)))
    return Operations(path, meta.get("name", path.stem), dict(airfield), dict(grid), runways,
                      tuple(procedures), tuple(observers), result_dir, text)


# ----------------------------------------------------------------------------- the flights


def _frame(runway: dict, airfield: dict):
    from enoise.track import RunwayFrame

    return RunwayFrame(float(runway["latitude_deg"]), float(runway["longitude_deg"]),
                       float(runway["heading_deg"]),
                       float(runway.get("elevation", airfield.get("elevation", 0.0))))


def _edited(system, edits: dict, where: str):
    """The system with ``instance.parameter`` (``_deg``/``_kt``/``_ft`` converted) and
    ``settings.name`` edits; ScenarioError naming an unknown instance or setting."""
    from .scenario import convert_key

    comps = {c.name: dict(c.parameters) for c in system.components}
    settings = system.settings
    for key, value in edits.items():
        inst, _, name = key.partition(".")
        if inst == "settings":
            if name not in {f.name for f in dataclasses.fields(settings)}:
                raise ScenarioError([f"{where}: set '{key}': no such setting"])
            settings = dataclasses.replace(settings, **{name: value})
        elif inst in comps:
            si_key, si_value, _ = convert_key(name, value)
            comps[inst][si_key] = si_value
        else:
            raise ScenarioError([f"{where}: set '{key}': no instance '{inst}'; instances: {', '.join(comps)}"])
    return dataclasses.replace(system, settings=settings, components=tuple(
        dataclasses.replace(c, parameters=comps[c.name]) for c in system.components))


def weighted_movements(procedures) -> float:
    """N_eq: the largest of the movements of ``procedures`` weighted as Lden, DNL and Lnight
    weight them against 86400 s (:mod:`enoise.ops.energy`: day 1, evening 10^0.5 (Lden) or
    0.75 + 10 x 0.25 (DNL), night 10; Lnight's 28800 s as 3 per night movement)."""
    from enoise.noise.metrics import DNL_NIGHT_PENALTY_DB, EVENING_IN_DNL_NIGHT, PERIOD_PENALTY_DB

    d = sum(p.day for p in procedures)
    e = sum(p.evening for p in procedures)
    n = sum(p.night for p in procedures)
    pen = {k: 10.0 ** (v / 10.0) for k, v in PERIOD_PENALTY_DB.items()}
    dnl_night = 10.0 ** (DNL_NIGHT_PENALTY_DB / 10.0)
    lden = pen["day"] * d + pen["evening"] * e + pen["night"] * n
    dnl = d + (1.0 - EVENING_IN_DNL_NIGHT) * e + dnl_night * (EVENING_IN_DNL_NIGHT * e + n)
    return max(lden, dnl, 3.0 * n)


def completion_level(procedures) -> float:
    """The SEL [dB(A)] whose share of a cumulative metric is the lowest contour level:
    ``min(CONTOUR_LEVELS) - 10 lg(N_eq / 86400 s)`` (:func:`weighted_movements`); below it a
    flight's exposure cannot lift any contour."""
    from enoise.noise.metrics import DAY_SECONDS

    return min(CONTOUR_LEVELS) - 10.0 * math.log10(weighted_movements(procedures) / DAY_SECONDS)


def _completion_outputs(system) -> dict:
    """{instance: its FMU's lowest_level start value [dB] or None} of each component whose
    FMU has the Boolean output ``footprint_complete``."""
    from fmpy import read_model_description

    found = {}
    for c in system.components:
        try:
            md = read_model_description(str(c.fmu), validate=False)
        except Exception:  # noqa: BLE001 - an unreadable FMU is reported by the run itself
            continue
        by_name = {v.name: v for v in md.modelVariables}
        v = by_name.get("footprint_complete")
        if v is not None and v.type == "Boolean" and v.causality == "output":
            low = by_name.get("lowest_level")
            found[c.name] = float(low.start) if low is not None and low.start is not None else None
    return found


def _to_completion(system, procedures):
    """The system with each ``footprint_complete`` output among its stop conditions and the
    completion test's ``lowest_level`` at most :func:`completion_level` of ``procedures``."""
    from .system import stop_conditions

    noise = _completion_outputs(system)
    stops = list(stop_conditions(system.settings))
    stops += [f"{name}.footprint_complete" for name in noise if f"{name}.footprint_complete" not in stops]
    level = completion_level(procedures)
    comps = []
    for c in system.components:
        if c.name in noise:
            current = c.parameters.get("lowest_level", noise[c.name])
            if current is None or level < float(current):
                c = dataclasses.replace(c, parameters={**c.parameters, "lowest_level": level})
        comps.append(c)
    return dataclasses.replace(system, components=tuple(comps), settings=dataclasses.replace(
        system.settings, stop_when=", ".join(stops) if stops else None))


def flight_systems(ops: Operations, fmu_resolver=None) -> tuple[dict, dict]:
    """({flight label: System}, {procedure name: flight label}): each distinct flight
    (scenario, track, set edits, runway elevation) once, flown to its completed footprint
    (module docstring, :func:`_to_completion`)."""
    from .scenario import default_fmu_resolver, load_scenario_file
    from .system import Component

    resolver = fmu_resolver or default_fmu_resolver
    flights, of_procedure, keys = {}, {}, {}
    for proc in ops.procedures:
        elevation = _frame(ops.runways[proc.runway], ops.airfield).elevation
        key = json.dumps([str(proc.scenario), str(proc.track), sorted(proc.set.items()), elevation],
                         default=str)
        if key not in keys:
            where = f"{ops.path}: [[procedure]] '{proc.name}'"
            sc = load_scenario_file(proc.scenario, fmu_resolver=resolver)
            if len(sc.cases) > 1:
                raise ScenarioError([f"{where}: scenario {proc.scenario.name} has a [sweep]; a "
                                     "procedure flies one case (use set = {...} instead)"])
            system = _edited(sc.system, {**proc.set}, where)
            comps = []
            for c in system.components:
                params = dict(c.parameters)
                if c.name == "flight":
                    params["h0"] = elevation
                    if proc.track is not None:
                        keep = {k: params[k] for k in ("dT_isa", "p_sl", "wind_10m", "wind_exponent")
                                if k in params}
                        c = Component("flight", resolver("TrackReplay"),
                                      {**keep, "h0": elevation, "track_path": str(proc.track)},
                                      c.step_multiple)
                        params = dict(c.parameters)
                comps.append(dataclasses.replace(c, parameters=params))
            outputs = system.settings.outputs
            if proc.track is not None:   # F16Flight-only records are dropped with the model
                outputs = tuple(o for o in outputs if not o.startswith("flight.")
                                or o.split(".", 1)[1] in _TRACK_OUTPUTS)
            system = dataclasses.replace(system, components=tuple(comps),
                                         settings=dataclasses.replace(system.settings, outputs=outputs))
            label = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in proc.name)
            keys[key] = label
            flights[label] = system
        of_procedure[proc.name] = keys[key]
    for label in flights:
        flights[label] = _to_completion(
            flights[label], [p for p in ops.procedures if of_procedure[p.name] == label])
    return flights, of_procedure


_TRACK_OUTPUTS = ("x", "y", "h", "altitude", "vx", "vy", "vh", "V_t", "V_cas", "Mach", "phi",
                  "theta", "psi", "alpha", "beta", "throttle", "thrust_demand", "thrust_applied",
                  "p_amb", "T_amb", "rho_amb", "phase", "on_ground", "finished", "final_segment",
                  "timed_out", "elevator", "lef", "flap", "gear")


# ----------------------------------------------------------------------------- the sums


def common_grid(ops: Operations):
    """(east (ne,), north (nn,), E, N (nn, ne)) of the common grid [m]."""
    g = ops.grid
    east = np.arange(g["east_min"], g["east_max"] + 0.5 * g["spacing"], g["spacing"])
    north = np.arange(g["north_min"], g["north_max"] + 0.5 * g["spacing"], g["spacing"])
    E, N = np.meshgrid(east, north)
    return east, north, E, N


def _reference(ops: Operations):
    from enoise.track import RunwayFrame

    return RunwayFrame(float(ops.airfield["latitude_deg"]), float(ops.airfield["longitude_deg"]), 0.0)


def combine_operations(ops: Operations, flight_dirs: dict, of_procedure: dict) -> dict:
    """The cumulative grids and tables from the flights' result folders (module docstring).

    ``flight_dirs``: flight label -> result folder holding ``noise.npz`` (a missing one leaves
    its procedures out, named in ``notes``)."""
    from enoise.ops.dispersion import subtracks
    from enoise.ops.energy import Contribution, exposure
    from enoise.ops.resample import sample_grid

    east, north, E, N = common_grid(ops)
    ref = _reference(ops)
    lon, lat = ref.to_wgs84(N, E)          # heading 0: x north, y east
    obs_names, obs_lon, obs_lat = [], [], []
    for ob in ops.observers:
        if "latitude_deg" in ob:
            lo, la = float(ob["longitude_deg"]), float(ob["latitude_deg"])
        else:
            lo, la = (float(v) for v in ref.to_wgs84(float(ob["north"]), float(ob["east"])))
        obs_names.append(ob["name"])
        obs_lon.append(lo)
        obs_lat.append(la)
    frames = {name: _frame(rw, ops.airfield) for name, rw in ops.runways.items()}
    in_frame = {name: f.from_wgs84(lon, lat) for name, f in frames.items()}
    obs_in_frame = {name: f.from_wgs84(np.array(obs_lon), np.array(obs_lat)) for name, f in frames.items()}
    grids, notes, ends = {}, [], {}
    for label, d in flight_dirs.items():
        p = Path(d) / "noise.npz" if d is not None else None
        if p is None or not p.is_file():
            notes.append(f"flight {label}: no noise result; its procedures are left out of the sums")
            continue
        with np.load(p) as z:
            grids[label] = (z["x"].copy(), z["y"].copy(), z["SEL"].copy())
            meta = json.loads(str(z["metadata"])) if "metadata" in z.files else {}
        ends[label] = {"footprint_complete": bool(meta.get("footprint_complete", False)),
                       "completion_time_s": meta.get("footprint_completion_time_s"),
                       "lowest_level_dB": meta.get("lowest_level_dB")}
        if not ends[label]["footprint_complete"]:
            notes.append(f"flight {label}: its run ended before its noise footprint was complete: "
                         "its SEL grid lacks the exposure still to come (fly it longer: "
                         "flight.level_duration, simulation stop)")
    covered = np.ones(E.shape, dtype=bool)
    grid_parts, obs_parts, per_proc = [], [], {}
    for proc in ops.procedures:
        label = of_procedure[proc.name]
        if label not in grids:
            continue
        x, y, sel = grids[label]
        xr, yr = in_frame[proc.runway]
        oxr, oyr = obs_in_frame[proc.runway]
        offsets, weights = subtracks(proc.dispersion_sigma, proc.subtracks)
        mine_grid, mine_obs = [], []
        for d, w in zip(offsets, weights):
            values, inside = sample_grid(x, y, sel, xr, yr - d)
            covered &= inside
            mine_grid.append(Contribution(np.where(inside, values, -100.0), proc.day, proc.evening, proc.night, w))
            if obs_names:
                ov, oin = sample_grid(x, y, sel, oxr, oyr - d)
                mine_obs.append(Contribution(np.where(oin, ov, -100.0), proc.day, proc.evening, proc.night, w))
        grid_parts += mine_grid
        obs_parts += mine_obs
        per_proc[proc.name] = exposure(mine_obs).levels() if obs_names else {}
    if not grid_parts:
        raise ScenarioError(["no flight has a noise result: nothing to sum"])
    levels = exposure(grid_parts).levels()
    obs_levels = exposure(obs_parts).levels() if obs_parts else {}
    return {"east": east, "north": north, "longitude": lon, "latitude": lat, "covered": covered,
            "levels": levels, "obs_names": obs_names, "obs_lon": obs_lon, "obs_lat": obs_lat,
            "obs_levels": obs_levels, "per_procedure": per_proc, "notes": notes, "reference": ref,
            "flight_ends": ends}


def _contours(res: dict) -> list[dict]:
    from enoise.post.contour_geometry import contour_geometry

    rows = []
    for metric in ("Lden", "DNL", "Lnight"):
        for level in CONTOUR_LEVELS:
            g = contour_geometry(res["east"], res["north"], res["levels"][metric], level, metric)
            rows.append({"metric": metric, "level_dB": level, "area_km2": g.area_km2,
                         "length_km": g.length_km, "width_km": g.width_km, "parts": g.n_parts,
                         "cut_by_grid_edge": g.cut_by_grid_edge})
    return rows


def _geojson(res: dict) -> dict:
    from enoise.post.geojson import contour_features

    ref = res["reference"]
    to_wgs84 = lambda e, n: ref.to_wgs84(n, e)  # noqa: E731 - (east, north) -> (lon, lat)
    features = []
    for metric in ("Lden", "DNL", "Lnight"):
        features += contour_features(res["east"], res["north"], res["levels"][metric], CONTOUR_LEVELS,
                                     metric, to_wgs84)
    for k, name in enumerate(res["obs_names"]):
        props = {"kind": "observer", "name": name,
                 **{f"{m}_dB": float(res["obs_levels"][m][k]) for m in ("Lden", "DNL", "Lnight")}}
        features.append({"type": "Feature", "properties": props,
                         "geometry": {"type": "Point", "coordinates": [res["obs_lon"][k], res["obs_lat"][k]]}})
    return {"type": "FeatureCollection", "features": features,
            "properties": {"frame": "common grid east/north of the airfield reference (PROJ aeqd, WGS84)"}}


def summary_table(ops: Operations, res: dict, flights: dict, of_procedure: dict, flight_status: dict) -> dict:
    """Movements, flights, contour areas, observer levels and contributions as a dict."""
    movements = []
    for proc in ops.procedures:
        movements.append({"procedure": proc.name, "runway": proc.runway, "flight": of_procedure[proc.name],
                          "day": proc.day, "evening": proc.evening, "night": proc.night,
                          "total": proc.day + proc.evening + proc.night,
                          "dispersion_sigma_m": proc.dispersion_sigma,
                          "subtracks": proc.subtracks if proc.dispersion_sigma > 0 else 1})
    observers = []
    for k, name in enumerate(res["obs_names"]):
        row = {"observer": name, "longitude_deg": res["obs_lon"][k], "latitude_deg": res["obs_lat"][k],
               **{f"{m}_dB": float(res["obs_levels"][m][k]) for m in ("Lden", "DNL", "Lnight")},
               "contributions": {}}
        total = {m: 10 ** (res["obs_levels"][m][k] / 10) for m in ("Lden", "DNL", "Lnight")}
        for proc, lv in res["per_procedure"].items():
            row["contributions"][proc] = {
                **{f"{m}_dB": float(lv[m][k]) for m in ("Lden", "DNL", "Lnight")},
                **{f"{m}_share_pct": float(100 * 10 ** (lv[m][k] / 10) / total[m]) if lv[m][k] > -100 else 0.0
                   for m in ("Lden", "DNL", "Lnight")}}
        observers.append(row)
    return {"operations": ops.name, "file": str(ops.path), "movements": movements,
            "total_movements": sum(m["total"] for m in movements),
            "flights": {label: flight_status.get(label, "not run") for label in flights},
            "flight_ends": res.get("flight_ends", {}),
            "contours": _contours(res), "observers": observers,
            "covered_fraction": float(res["covered"].mean()), "notes": res["notes"]}


def format_summary(summary: dict) -> str:
    """The printed summary: movements, contour areas, observers with contributions."""
    lines = [f"operations {summary['operations']}: {summary['total_movements']:g} movements"]
    lines.append(f"{'procedure':14s} {'runway':>6s} {'day':>5s} {'eve':>5s} {'night':>5s} {'S [m]':>6s} {'sub':>4s}")
    for m in summary["movements"]:
        lines.append(f"{m['procedure']:14s} {m['runway']:>6s} {m['day']:5g} {m['evening']:5g} {m['night']:5g} "
                     f"{m['dispersion_sigma_m']:6g} {m['subtracks']:4d}")
    for label, end in summary.get("flight_ends", {}).items():
        lines.append(f"flight {label}: " + (
            f"footprint complete at t = {end['completion_time_s']:.1f} s (above "
            f"{end['lowest_level_dB']:.1f} dB(A))" if end["footprint_complete"] and
            end["completion_time_s"] is not None else "footprint NOT complete at its end"))
    lines.append("contour areas [km2] (* cut by the grid edge: lower bound)")
    lines.append(f"{'level':>7s} " + " ".join(f"{m:>9s}" for m in ("Lden", "DNL", "Lnight")))
    by = {(c["metric"], c["level_dB"]): c for c in summary["contours"]}
    for level in CONTOUR_LEVELS:
        cells = []
        for m in ("Lden", "DNL", "Lnight"):
            c = by[(m, level)]
            cells.append(f"{c['area_km2']:8.2f}{'*' if c['cut_by_grid_edge'] else ' '}")
        lines.append(f"{level:5.0f} dB " + " ".join(cells))
    for ob in summary["observers"]:
        lines.append(f"observer {ob['observer']}: Lden {ob['Lden_dB']:.1f}, DNL {ob['DNL_dB']:.1f}, "
                     f"Lnight {ob['Lnight_dB']:.1f} dB")
        for proc, c in ob["contributions"].items():
            lines.append(f"    {proc:14s} Lden {c['Lden_dB']:6.1f} dB ({c['Lden_share_pct']:5.1f} %)  "
                         f"DNL {c['DNL_dB']:6.1f}  Lnight {c['Lnight_dB']:6.1f}")
    lines.append(f"common grid covered by every flight grid: {100 * summary['covered_fraction']:.1f} %")
    lines += [f"note: {n}" for n in summary["notes"]]
    return "\n".join(lines)


def write_outputs(result_dir: Path, res: dict, summary: dict) -> list[Path]:
    """ops.npz, ops_contours.csv, ops_contours.geojson, ops_summary.json/.csv."""
    from enoise.results import write_csv_atomic, write_json_atomic, write_npz_atomic, write_text_atomic

    result_dir = Path(result_dir)
    result_dir.mkdir(parents=True, exist_ok=True)
    files = [write_npz_atomic(result_dir / "ops.npz", east=res["east"], north=res["north"],
                              longitude=res["longitude"], latitude=res["latitude"],
                              covered=res["covered"], **res["levels"],
                              obs_names=np.array(res["obs_names"], dtype=str),
                              **{f"obs_{k}": v for k, v in res["obs_levels"].items()})]
    rows = summary["contours"]
    files.append(write_csv_atomic(result_dir / "ops_contours.csv", {
        "level_dB": [r["level_dB"] for r in rows], "area_km2": [r["area_km2"] for r in rows],
        "length_km": [r["length_km"] for r in rows], "width_km": [r["width_km"] for r in rows],
        "cut_by_grid_edge": [r["cut_by_grid_edge"] for r in rows]},
        header_comment="metric per row block: " + ", ".join(
            f"rows {i * len(CONTOUR_LEVELS) + 1}-{(i + 1) * len(CONTOUR_LEVELS)} {m}"
            for i, m in enumerate(("Lden", "DNL", "Lnight")))))
    files.append(write_json_atomic(result_dir / "ops_contours.geojson", _geojson(res), compact=True))
    files.append(write_json_atomic(result_dir / "ops_summary.json", summary))
    csv_lines = ["section,item,quantity,value,unit"]
    for m in summary["movements"]:
        for q in ("day", "evening", "night", "total", "dispersion_sigma_m", "subtracks"):
            csv_lines.append(f"movements,{m['procedure']},{q},{m[q]},{'m' if q.endswith('_m') else ''}")
    for c in rows:
        csv_lines.append(f"contours,{c['metric']} {c['level_dB']:g} dB,area,{c['area_km2']:.6g},km2")
    for ob in summary["observers"]:
        for m in ("Lden", "DNL", "Lnight"):
            csv_lines.append(f"observers,{ob['observer']},{m},{ob[m + '_dB']:.3f},dB")
        for proc, c in ob["contributions"].items():
            csv_lines.append(f"contributions,{ob['observer']} {proc},Lden share,{c['Lden_share_pct']:.3f},%")
    files.append(write_text_atomic(result_dir / "ops_summary.csv", "\n".join(csv_lines) + "\n"))
    return files


def run_operations(ops: Operations, result_dir: Path, workers: int = 1, cluster: str | None = None,
                   fmu_resolver=None, timeout: float | None = None, progress: bool | None = None):
    """Simulate each distinct flight once (``result_dir/flights/<label>``), sum, write the
    outputs; returns (summary dict, printed text, {label: RunResult}).  ``progress``: the bar
    of finished flights (:class:`orchestrator.distributed.CaseProgress`; None: on a terminal)."""
    from .master import run_cases

    flights, of_procedure = flight_systems(ops, fmu_resolver)
    labels = list(flights)
    dirs = [Path(result_dir) / "flights" / label for label in labels]
    results = run_cases([flights[k] for k in labels], dirs, workers=workers, timeout=timeout,
                        cluster=cluster, progress=progress)
    runs = dict(zip(labels, results))
    flight_dirs = {k: (d if r.status == "done" else None) for k, d, r in zip(labels, dirs, results)}
    res = combine_operations(ops, flight_dirs, of_procedure)
    for k, r in runs.items():
        if r.status != "done":
            res["notes"].append(f"flight {k} {r.status}: {r.message}")
    summary = summary_table(ops, res, flights, of_procedure, {k: r.status for k, r in runs.items()})
    summary["status"] = "done" if all(r.status == "done" for r in results) else "partial"
    write_outputs(result_dir, res, summary)
    return summary, format_summary(summary), runs
