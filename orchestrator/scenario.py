"""Scenario files (TOML): read, validate completely, turn into a :class:`System`.

A scenario names the FMU set (default: the built-in F16Flight, F100Engine and JetNoise), their parameters,
shared parameters fanned out to every FMU that has them (``[atmosphere]``), connections
(default: ``data/enoise_system.toml``), simulation settings, outputs and an optional
parameter sweep. Example::

    [scenario]
    name = "takeoff"

    [simulation]
    stop = 400.0
    step = 0.05
    step_multiple = { noise = 2 }

    [atmosphere]
    dT_isa = 0.0

    [flight]
    procedure = "takeoff"
    theta_climb_deg = 10.0         # _deg, _kt, _ft keys are converted to SI
    V_cas_climb_kt = 250.0

    [outputs]
    record = ["engine.fuel_flow"]

    [sweep]                        # optional: one case per combination
    "flight.V_cas_climb_kt" = [250.0, 300.0, 350.0]

    [site]                         # optional: the runway frame on the earth, for the GeoJSON
    latitude_deg = 52.45           # contours (keys and ranges: enoise.post.site)
    longitude_deg = 5.52
    runway_heading_deg = 233.0

The whole file is validated before any FMU is instantiated and every problem is reported
at once (:class:`enoise.errors.ScenarioError`), each naming the file, the key and what is
allowed. Structural problems are found without the FMUs; variables, types and causalities
are then checked against each FMU's ``modelDescription.xml``.
"""

from __future__ import annotations

import difflib
import itertools
import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

from enoise.errors import ScenarioError
from enoise_fmi import ranges as _RANGES

from .system import Component, Connection, Settings, System
from .units import SUFFIX_FACTORS, suffix_unit_problem

#: Sections of a scenario file and their allowed keys (instance sections are added per FMU).
TOP_LEVEL_SECTIONS = ("scenario", "simulation", "fmus", "atmosphere", "connections", "outputs", "sweep", "site")
SCENARIO_KEYS = {"name": str, "description": str, "base_system": str}
BASE_SYSTEMS = ("enoise", "empty")
SIMULATION_KEYS = {
    "start": (int, float),
    "stop": (int, float),
    "step": (int, float),
    "scheme": str,
    "stop_when": (str, list),
    "progress": str,
    "coupling": str,
    "step_multiple": dict,
    "cut": list,
    "default_connections": bool,
}
OUTPUT_KEYS = {"record": list, "result_dir": str}
SCHEMES = ("gauss-seidel", "jacobi")
#: Flight-engine coupling of the built-in system ([simulation] coupling): "closed" (the
#: engine's thrust flies the aircraft) or "one-way" (the reference study's chain: the flight
#: model flies on its Stevens & Lewis thrust table and the engine matches its thrust demand).
COUPLINGS = ("closed", "one-way")
#: Parameters "one-way" sets: F16Flight thrust_source, F100Engine mode.
_ONE_WAY = {"F16Flight": ("thrust_source", "table"), "F100Engine": ("mode", "thrust")}

#: Physical validity ranges and allowed String values of the built-in FMUs' parameters, by FMU
#: name, checked before any FMU runs; the FMUs check the same table again at initialisation and
#: carry it as min/max in their model descriptions (one source: enoise_fmi.ranges). Values in SI.
PARAMETER_RANGES = _RANGES.PARAMETER_RANGES
PARAMETER_CHOICES = _RANGES.PARAMETER_CHOICES

#: Comma-separated lists of names among the allowed ones (String parameters), by FMU name.
PARAMETER_LISTS: dict[str, dict[str, tuple[str, ...]]] = {
    "JetNoise": {"sources": ("jet_mixing", "jet_shock", "fan", "core", "airframe")},
}

#: Pairs (lower, upper) of the built-in FMUs' parameters that must be ordered, by FMU name;
#: a value missing from the scenario is taken from the FMU's start value.
ORDERED_PARAMETERS: dict[str, tuple[tuple[str, str], ...]] = {
    "F16Flight": (("h0", "h_final"),),
    "JetNoise": (("grid_x_min", "grid_x_max"), ("grid_y_min", "grid_y_max"), ("f_min", "f_max")),
}

#: Unit names shown for suffixed keys.
_SUFFIX_UNITS = {"_deg": "deg", "_kt": "kt", "_ft": "ft"}

BUILTIN_SYSTEM = Path(__file__).parent / "data" / "enoise_system.toml"

#: Most cases a [sweep] may have (the product of its axes' lengths).
MAX_SWEEP_CASES = 1000


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: its base system, its sweep cases and where results go.

    ``cases`` holds (label, System) pairs; one case ``("base", system)`` without a sweep.
    """

    path: Path
    name: str
    system: System
    cases: tuple[tuple[str, System], ...]
    result_dir: Path | None
    text: str = field(repr=False, default="")


# --------------------------------------------------------------------------- helpers


def _suggest(key: str, allowed) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def _type_name(types) -> str:
    if isinstance(types, tuple):
        return " or ".join(_type_name(t) for t in types)
    return {int: "integer", float: "number", str: "string", bool: "true/false", dict: "table", list: "array"}[types]


def _is_type(value, types) -> bool:
    if isinstance(value, bool) and not (types is bool or (isinstance(types, tuple) and bool in types)):
        return False
    return isinstance(value, types)


#: JetNoise phase names of the built-in F16Flight's level and turn procedures (one phase).
_STEADY_PHASE_NAMES = {"level": "level", "turn": "turn"}


#: The receiver line a JetNoise instance gets when the scenario names none and its grid spans
#: it: y = 1000 m beside the track, the line of the reference study's figure 22.
DEFAULT_RECEIVER_LINE_Y = 1000.0


def _default_receiver_line(instances: dict, parameters: dict) -> None:
    """JetNoise instances without ``receiver_lines_y`` get the line y = 1000 m when their grid's
    y range (scenario value, else the FMU's default -4000..4000 m) contains it."""
    for inst, ref in instances.items():
        params = parameters[inst]
        if ref != "JetNoise" or "receiver_lines_y" in params:
            continue
        y_min, y_max = params.get("grid_y_min", -4000.0), params.get("grid_y_max", 4000.0)
        if isinstance(y_min, (int, float)) and isinstance(y_max, (int, float)) \
                and y_min <= DEFAULT_RECEIVER_LINE_Y <= y_max:
            params["receiver_lines_y"] = f"{DEFAULT_RECEIVER_LINE_Y:g}"


def _number_list(text) -> list[float] | None:
    """Numbers of a comma- or space-separated String parameter, None when malformed."""
    if not isinstance(text, str):
        return None
    try:
        return [float(v) for v in re.split(r"[,\s]+", text.strip()) if v]
    except ValueError:
        return None


def _noise_output_problems(where: str, instances: dict, parameters: dict, start: float,
                           stop: float) -> list[str]:
    """Receiver lines outside the grid, footprint times outside the run and malformed lists
    of the JetNoise instances, found before any FMU runs."""
    out = []
    for inst, ref in instances.items():
        params = parameters[inst]
        if ref != "JetNoise":
            continue
        y_min, y_max = params.get("grid_y_min", -4000.0), params.get("grid_y_max", 4000.0)
        if "receiver_lines_y" in params:
            lines = _number_list(params["receiver_lines_y"])
            if lines is None:
                out.append(f"{where}: [{inst}] receiver_lines_y = {params['receiver_lines_y']!r}: "
                           "expected comma-separated y values in m, e.g. \"1000, -1000\"")
            else:
                for y in lines:
                    if not (math.isfinite(y) and y_min <= y <= y_max):
                        out.append(f"{where}: [{inst}] receiver_lines_y: y = {y:g} m is outside the "
                                   f"receiver grid's y range {y_min:g}..{y_max:g} m")
        if "footprint_times" in params:
            times = _number_list(params["footprint_times"])
            if times is None:
                out.append(f"{where}: [{inst}] footprint_times = {params['footprint_times']!r}: "
                           "expected comma-separated emission times in s, e.g. \"30, 60\"")
            else:
                for t in times:
                    if not (math.isfinite(t) and start < t <= stop):
                        out.append(f"{where}: [{inst}] footprint_times: t = {t:g} s is outside the "
                                   f"run, allowed {start:g} < t <= {stop:g} s")
        if "phase_names" in params and not (isinstance(params["phase_names"], str)
                                            and all(n.strip() for n in params["phase_names"].split(";"))):
            out.append(f"{where}: [{inst}] phase_names = {params['phase_names']!r}: expected "
                       "names separated by ';', none empty")
    return out


def _apply_coupling(where: str, coupling, instances: dict, parameters: dict,
                    origins: dict) -> list[str]:
    """``[simulation] coupling``: "one-way" sets the built-in flight's thrust_source to table
    and the built-in engine's mode to thrust (COUPLINGS); a scenario value that contradicts
    it is a problem."""
    if coupling not in COUPLINGS:
        return [f"{where}: [simulation] coupling = {coupling!r}: allowed {', '.join(COUPLINGS)}"]
    if coupling == "closed":
        return []
    out = []
    for inst, ref in instances.items():
        if ref not in _ONE_WAY:
            continue
        key, value = _ONE_WAY[ref]
        given = parameters[inst].get(key)
        if given is not None and given != value and (inst, key) in origins:
            out.append(f"{where}: {origins[(inst, key)]} = {given!r} contradicts [simulation] "
                       f"coupling = \"one-way\" (which sets {inst}.{key} = {value!r})")
        parameters[inst][key] = value
    return out


def _name_steady_phases(instances: dict, parameters: dict, connections: dict) -> None:
    """A JetNoise instance fed the phase of a built-in F16Flight flying a level or turn
    procedure names its one phase after it, unless the scenario names the phases itself
    (the FMU's default names are the take-off's)."""
    for (target, variable), conn in connections.items():
        if (variable != "phase" or instances.get(target) != "JetNoise"
                or instances.get(conn.source) != "F16Flight"
                or "phase_names" in parameters[target]):
            continue
        procedure = parameters[conn.source].get("procedure", "takeoff")
        if procedure in _STEADY_PHASE_NAMES:
            parameters[target]["phase_names"] = _STEADY_PHASE_NAMES[procedure]


#: String parameters naming an input file an FMU reads (a relative path is relative to the
#: scenario file's folder).
INPUT_PATH_PARAMETERS = ("track_path",)


def _resolve_input_files(where: str, folder: Path, parameters: dict) -> list[str]:
    """Make the input-file parameters (INPUT_PATH_PARAMETERS) absolute, relative to the
    scenario's folder; a problem for each file that does not exist."""
    out = []
    for inst, params in parameters.items():
        for key in INPUT_PATH_PARAMETERS:
            value = params.get(key)
            if not isinstance(value, str):
                continue
            p = Path(value) if Path(value).is_absolute() else (folder / value).resolve()
            if not p.is_file():
                out.append(f"{where}: [{inst}] {key} = {value!r}: file not found ({p})")
            params[key] = str(p)
    return out


def parse_connection(text: str) -> tuple[str, str, str, str]:
    """Parse ``"a.x -> b.y"`` into (a, x, b, y); raise ValueError if malformed."""
    if not isinstance(text, str) or "->" not in text:
        raise ValueError(f"'{text}' is not of the form 'instance.output -> instance.input'")
    left, right = (s.strip() for s in text.split("->", 1))
    a, x = _split_ref(left)
    b, y = _split_ref(right)
    return a, x, b, y


def _split_ref(ref: str) -> tuple[str, str]:
    if not isinstance(ref, str) or "." not in ref or ref.startswith(".") or ref.endswith("."):
        raise ValueError(f"'{ref}' is not of the form 'instance.variable'")
    a, x = ref.split(".", 1)
    return a.strip(), x.strip()


def _unit_of(var) -> str:
    """The unit of an fmpy model variable (its own, else its declared type's; "" if none)."""
    unit = getattr(var, "unit", None)
    if not unit and getattr(var, "declaredType", None) is not None:
        unit = getattr(var.declaredType, "unit", None)
    return unit or ""


def _grid_problems(where: str, instances: dict, parameters: dict, variables: dict) -> list[str]:
    """The receiver grid of each built-in JetNoise instance (scenario values, else the FMU's
    start values), checked as the FMU will check it (size, order, finiteness:
    enoise_fmi.ranges.grid_problem), before any FMU runs."""
    out = []
    for inst, ref in instances.items():
        if ref != "JetNoise" or inst not in variables:
            continue
        values = {}
        for key in _RANGES.GRID_KEYS:
            var = variables[inst].get(key)
            default = float(var.start) if var is not None and var.start is not None else None
            values[key] = parameters[inst].get(key, default)
        ordered = all(isinstance(values[a], (int, float)) and isinstance(values[b], (int, float))
                      and values[a] < values[b] for a, b in (("grid_x_min", "grid_x_max"), ("grid_y_min", "grid_y_max")))
        problem = _RANGES.grid_problem(values) if ordered else None  # else reported as unordered
        if problem:
            out.append(f"{where}: [{inst}] {problem}")
    return out


def convert_key(key: str, value):
    """Convert a ``_deg``/``_kt``/``_ft`` suffixed key to its SI name and value.

    Returns (si_key, si_value, suffix or None). Non-numeric values are not converted.
    """
    for suffix, factor in SUFFIX_FACTORS.items():
        if key.endswith(suffix) and len(key) > len(suffix):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return key[: -len(suffix)], value, suffix
            return key[: -len(suffix)], float(value) * factor, suffix
    return key, value, None


def model_variables(fmu_path: Path) -> dict[str, Any]:
    """Variables of an FMU by name, read from its modelDescription.xml with fmpy."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path), validate=False)
    return {v.name: v for v in md.modelVariables}


def default_fmu_resolver(name: str) -> Path:
    """Build (if missing or stale) the built-in FMU ``name`` (``fmus/<name>.py``, e.g.
    ``F16Flight`` or ``demo/DemoPlant``) and return its path."""
    from . import build

    import fmus

    script = Path(fmus.__file__).parent / f"{name}.py"
    if not script.exists():
        raise FileNotFoundError(f"no built-in FMU script {script}")
    return build.build_fmu(script)


# --------------------------------------------------------------------------- loading


def load_scenario(path: Path | str, fmu_resolver: Callable[[str], Path] | None = None) -> System:
    """Read and validate a scenario file; return the base :class:`System` (first case)."""
    return load_scenario_file(path, fmu_resolver).system


def load_scenario_file(path: Path | str, fmu_resolver: Callable[[str], Path] | None = None) -> Scenario:
    """Read and validate a scenario file completely.

    Parameters
    ----------
    path : path of the TOML file.
    fmu_resolver : maps a built-in FMU name ("F16Flight", ...) to a built FMU path;
        default builds it from ``fmus/<name>.py`` when missing or stale.

    Raises
    ------
    ScenarioError
        With every problem found (structure first; then, if the structure is sound,
        variables, causalities and types against the FMUs' model descriptions).
    """
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ScenarioError([f"{where}: scenario file not found"])
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError([f"{where}: not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line} "
                             f"(offset {exc.start}); save the file as UTF-8"]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([f"{where}: not valid TOML: {exc}"]) from None

    problems: list[str] = []
    base = data.get("scenario", {}).get("base_system", "enoise") if isinstance(data.get("scenario"), dict) else "enoise"
    if base not in BASE_SYSTEMS:
        problems.append(f"{where}: [scenario] base_system = {base!r}; allowed: {', '.join(BASE_SYSTEMS)}")
        base = "enoise"
    if base == "enoise":
        builtin = tomllib.loads(BUILTIN_SYSTEM.read_text())
    else:
        builtin = {"components": {}, "settings": {"connections": [], "cut": [], "stop_when": None}}

    # ---- [fmus]: the FMU set
    instances: dict[str, str] = dict(builtin["components"])
    fmus_section = data.get("fmus", {})
    if not isinstance(fmus_section, dict):
        problems.append(f"{where}: [fmus] must be a table of instance = FMU name or path")
        fmus_section = {}
    for inst, ref in fmus_section.items():
        if not inst.isidentifier():
            problems.append(f"{where}: [fmus] '{inst}': instance names must be identifiers")
        if ref is False:
            instances.pop(inst, None)  # instance removed from the system
        elif isinstance(ref, str) and ref:
            instances[inst] = ref
        else:
            problems.append(f"{where}: [fmus] {inst}: expected an FMU name or a path to a .fmu file, or false to remove it")

    # ---- top-level sections
    for section in data:
        if section not in TOP_LEVEL_SECTIONS and section not in instances:
            allowed = list(TOP_LEVEL_SECTIONS) + list(instances)
            problems.append(
                f"{where}: unknown section [{section}]{_suggest(section, allowed)}; allowed: "
                + ", ".join(allowed)
            )

    def check_keys(section: str, table, schema: dict):
        if not isinstance(table, dict):
            problems.append(f"{where}: [{section}] must be a table")
            return {}
        for key, value in table.items():
            if key not in schema:
                problems.append(
                    f"{where}: [{section}] unknown key '{key}'{_suggest(key, schema)}; allowed: {', '.join(schema)}"
                )
            elif not _is_type(value, schema[key]):
                problems.append(
                    f"{where}: [{section}] {key} = {value!r}: expected {_type_name(schema[key])}"
                )
        return table

    # ---- [site]: where the runway frame is on the earth (read by the report, enoise.post.site)
    if "site" in data:
        from enoise.post.site import site_problems

        problems.extend(f"{where}: {p}" for p in site_problems(data["site"]))

    meta = check_keys("scenario", data.get("scenario", {}), SCENARIO_KEYS)
    sim = check_keys("simulation", data.get("simulation", {}), SIMULATION_KEYS)
    outputs_section = check_keys("outputs", data.get("outputs", {}), OUTPUT_KEYS)
    name = meta["name"] if isinstance(meta.get("name"), str) else path.stem

    # ---- [simulation]
    def num(key, default):
        v = sim.get(key, default)
        return float(v) if _is_type(v, (int, float)) else default

    start = num("start", 0.0)
    if "stop" not in sim:
        problems.append(f"{where}: [simulation] stop is required (stop time in s)")
    stop = num("stop", start + 1.0)
    step = num("step", 0.05)
    if not math.isfinite(step) or step <= 0.0:
        problems.append(f"{where}: [simulation] step = {sim.get('step')}: must be a positive number of seconds")
        step = 0.05
    if not (math.isfinite(stop) and math.isfinite(start)) or stop <= start:
        problems.append(f"{where}: [simulation] stop = {sim.get('stop')}: must be greater than start = {start}")
    elif (stop - start) / step > 1e7:
        problems.append(f"{where}: [simulation] (stop - start)/step = {(stop - start) / step:.3g} steps: at most 1e7 allowed")
    scheme = sim.get("scheme", "gauss-seidel")
    if isinstance(scheme, str) and scheme not in SCHEMES:
        problems.append(f"{where}: [simulation] scheme = '{scheme}'{_suggest(scheme, SCHEMES)}; allowed: {', '.join(SCHEMES)}")
        scheme = "gauss-seidel"
    step_multiple = sim.get("step_multiple", {}) if isinstance(sim.get("step_multiple", {}), dict) else {}
    for inst, m in step_multiple.items():
        if inst not in instances:
            problems.append(f"{where}: [simulation] step_multiple.{inst}: no such instance{_suggest(inst, instances)}; instances: {', '.join(instances)}")
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            problems.append(f"{where}: [simulation] step_multiple.{inst} = {m!r}: must be an integer >= 1")
    stop_when = sim.get("stop_when", builtin["settings"].get("stop_when"))
    if isinstance(stop_when, list):
        if not all(isinstance(v, str) for v in stop_when):
            problems.append(f"{where}: [simulation] stop_when = {stop_when!r}: expected a string "
                            "or an array of strings (\"instance.variable\" Boolean outputs)")
            stop_when = []
        stop_when = ",".join(v.strip() for v in stop_when if v.strip())
    stop_names = [v.strip() for v in (stop_when or "").split(",") if v.strip()]
    if "stop_when" not in sim:
        # built-in stop conditions of instances the scenario removed are dropped
        stop_names = [v for v in stop_names if "." in v and v.split(".", 1)[0] in instances]
    stop_when = ",".join(stop_names) or None
    progress_ref = sim.get("progress", builtin["settings"].get("progress"))
    if "progress" not in sim and progress_ref and progress_ref.split(".", 1)[0] not in instances:
        progress_ref = None
    progress_ref = progress_ref or None

    # ---- connections
    use_default = sim.get("default_connections", True) is not False
    raw_connections: list[tuple[str, str]] = []  # (text, origin)
    if use_default:
        raw_connections += [(c, "built-in system") for c in builtin["settings"]["connections"]]
    conn_section = data.get("connections", [])
    if isinstance(conn_section, list):
        for i, item in enumerate(conn_section):
            if isinstance(item, str):
                raw_connections.append((item, f"connections[{i}]"))
            elif isinstance(item, dict):
                extra = set(item) - {"from", "to"}
                if extra or "from" not in item or "to" not in item:
                    problems.append(f"{where}: [[connections]] #{i + 1}: needs exactly the keys 'from' and 'to', got {sorted(item)}")
                    continue
                raw_connections.append((f"{item['from']} -> {item['to']}", f"connections[{i}]"))
            else:
                problems.append(f"{where}: connections[{i}] = {item!r}: expected 'a.x -> b.y' or a table with from/to")
    else:
        problems.append(f"{where}: connections must be an array")
    connections: dict[tuple[str, str], Connection] = {}  # keyed by target: a later one replaces
    origins: dict[tuple[str, str], str] = {}
    for text_c, origin in raw_connections:
        try:
            a, x, b, y = parse_connection(text_c)
        except ValueError as exc:
            problems.append(f"{where}: {origin}: {exc}")
            continue
        if origin == "built-in system" and (a not in instances or b not in instances):
            continue  # an instance removed by the scenario takes its default connections with it
        for inst in (a, b):
            if inst not in instances:
                problems.append(f"{where}: {origin} '{text_c}': no instance '{inst}'{_suggest(inst, instances)}; instances: {', '.join(instances)}")
        if a == b:
            problems.append(f"{where}: {origin} '{text_c}': an FMU cannot feed itself")
        connections[(b, y)] = Connection(a, x, b, y)
        origins[(b, y)] = origin
    cuts: list[Connection] = []
    cut_list = sim.get("cut", builtin["settings"].get("cut", [])) if isinstance(sim.get("cut", []), list) else []
    for c in cut_list:
        try:
            a, x, b, y = parse_connection(c)
        except ValueError as exc:
            problems.append(f"{where}: [simulation] cut: {exc}")
            continue
        if connections.get((b, y)) != Connection(a, x, b, y):
            if "cut" in sim:
                problems.append(f"{where}: [simulation] cut '{c}' is not one of the connections")
            continue
        cuts.append(Connection(a, x, b, y))

    # ---- parameters: per instance and shared [atmosphere]
    parameters: dict[str, dict[str, Any]] = {inst: {} for inst in instances}
    param_origin: dict[tuple[str, str], str] = {}
    shown: dict[tuple[str, str], tuple[Any, float, str]] = {}  # user value, factor to SI, unit
    suffixed: list[tuple[str, str | None, str, str]] = []  # (origin, instance or None, SI key, suffix)
    for inst in instances:
        table = data.get(inst, {})
        if not isinstance(table, dict):
            problems.append(f"{where}: [{inst}] must be a table of parameter = value")
            continue
        for key, value in table.items():
            si_key, si_value, suffix = convert_key(key, value)
            if suffix and (isinstance(value, bool) or not isinstance(value, (int, float))):
                problems.append(f"{where}: [{inst}] {key} = {value!r}: a '{suffix}' key needs a number")
                continue
            if si_key in parameters[inst]:
                problems.append(f"{where}: [{inst}] {key}: '{si_key}' is given twice (with and without a unit suffix)")
            parameters[inst][si_key] = si_value
            param_origin[(inst, si_key)] = f"[{inst}] {key}"
            if suffix:
                shown[(inst, si_key)] = (value, SUFFIX_FACTORS[suffix], _SUFFIX_UNITS[suffix])
                suffixed.append((f"[{inst}] {key}", inst, si_key, suffix))
    shared: dict[str, Any] = {}
    atmosphere = data.get("atmosphere", {})
    if isinstance(atmosphere, dict):
        for key, value in atmosphere.items():
            si_key, si_value, suffix = convert_key(key, value)
            if suffix and (isinstance(value, bool) or not isinstance(value, (int, float))):
                problems.append(f"{where}: [atmosphere] {key} = {value!r}: a '{suffix}' key needs a number")
                continue
            shared[si_key] = (si_value, f"[atmosphere] {key}")
            if suffix:
                suffixed.append((f"[atmosphere] {key}", None, si_key, suffix))
    else:
        problems.append(f"{where}: [atmosphere] must be a table")

    # ---- range checks of known parameters (SI values)
    def check_range(origin: str, key: str, value, inst: str | None = None, user=None):
        refs = [instances[inst]] if inst is not None else list(instances.values())
        ranges = [PARAMETER_RANGES[r][key] for r in refs if key in PARAMETER_RANGES.get(r, {})]
        if ranges and _is_type(value, (int, float)):
            lo, hi = ranges[0]
            if not (math.isfinite(value) and lo <= value <= hi):
                if user is not None:
                    given, factor, unit = user
                    problems.append(f"{where}: {origin} = {given!r}: outside the allowed range "
                                    f"{lo / factor:.6g}..{hi / factor:.6g} {unit}")
                else:
                    problems.append(f"{where}: {origin} = {value!r}: outside the allowed range {lo:.6g}..{hi:.6g} (SI)")
        choices = [PARAMETER_CHOICES[r][key] for r in refs if key in PARAMETER_CHOICES.get(r, {})]
        if choices and isinstance(value, str) and value not in choices[0]:
            problems.append(f"{where}: {origin} = {value!r}{_suggest(value, choices[0])}; allowed: {', '.join(choices[0])}")
        lists = [PARAMETER_LISTS[r][key] for r in refs if key in PARAMETER_LISTS.get(r, {})]
        if lists and isinstance(value, str):
            names = [v for v in value.replace(",", " ").split() if v]
            unknown = [v for v in names if v not in lists[0]]
            if unknown or not names:
                problems.append(f"{where}: {origin} = {value!r}: "
                                + (f"unknown name(s) {', '.join(map(repr, unknown))}" if unknown
                                   else "no name given")
                                + f"; allowed (comma-separated): {', '.join(lists[0])}")

    for inst, params in parameters.items():
        for key, value in params.items():
            check_range(param_origin[(inst, key)], key, value, inst, shown.get((inst, key)))
    for key, (value, origin) in shared.items():
        check_range(origin, key, value)

    # ---- outputs
    record = outputs_section.get("record", []) if isinstance(outputs_section.get("record", []), list) else []
    for r in record:
        try:
            inst, _ = _split_ref(r)
        except ValueError as exc:
            problems.append(f"{where}: [outputs] record: {exc}")
            continue
        if inst not in instances:
            problems.append(f"{where}: [outputs] record '{r}': no instance '{inst}'{_suggest(inst, instances)}")
    result_dir = None
    if isinstance(outputs_section.get("result_dir"), str):
        rd = Path(outputs_section["result_dir"])
        if not outputs_section["result_dir"].strip():
            problems.append(f"{where}: [outputs] result_dir = '': must name a folder (or leave the key "
                            "out for results/<scenario file name>)")
        elif rd.is_absolute() or ".." in rd.parts:
            problems.append(f"{where}: [outputs] result_dir = '{rd}': must be a relative path inside the working directory, without '..'")
        else:
            result_dir = rd

    # ---- sweep
    sweep = data.get("sweep", {})
    sweep_axes: list[tuple[str, str, list]] = []  # (instance, si_key, values)
    sweep_labels: list[tuple[str, list]] = []  # ("instance.key" as written, values as written)
    if not isinstance(sweep, dict):
        problems.append(f"{where}: [sweep] must be a table of \"instance.parameter\" = [values]")
        sweep = {}
    for ref, values in sweep.items():
        try:
            inst, key = _split_ref(ref)
        except ValueError as exc:
            problems.append(f"{where}: [sweep] {exc}")
            continue
        if inst not in instances:
            problems.append(f"{where}: [sweep] '{ref}': no instance '{inst}'{_suggest(inst, instances)}")
            continue
        if not isinstance(values, list) or not values:
            problems.append(f"{where}: [sweep] '{ref}': expected a non-empty array of values")
            continue
        si_values = []
        for v in values:
            si_key, si_v, suffix = convert_key(key, v)
            check_range(f"[sweep] {ref}", si_key, si_v, inst,
                        (v, SUFFIX_FACTORS[suffix], _SUFFIX_UNITS[suffix]) if suffix else None)
            if si_v in si_values and not isinstance(si_v, bool):
                problems.append(f"{where}: [sweep] '{ref}': the value {v!r} is listed twice; "
                                "every case of a sweep must differ")
            si_values.append(si_v)
        if suffix:
            suffixed.append((f"[sweep] {ref}", inst, si_key, suffix))
        sweep_axes.append((inst, si_key, si_values))
        sweep_labels.append((ref, list(values)))
    n_cases = math.prod(len(values) for _, _, values in sweep_axes)
    if n_cases > MAX_SWEEP_CASES:
        problems.append(f"{where}: [sweep] has {n_cases} cases ("
                        + " x ".join(str(len(v)) for _, _, v in sweep_axes)
                        + f"), more than the {MAX_SWEEP_CASES} allowed; split it into several scenarios")

    # The FMU stage runs even when the structural stage found problems, so that every
    # problem is reported at once; checks that need an FMU skip instances not resolved.

    # ---- second stage: the FMUs' model descriptions
    resolver = fmu_resolver or default_fmu_resolver
    fmu_paths: dict[str, Path] = {}
    variables: dict[str, dict[str, Any]] = {}
    for inst, ref in instances.items():
        looks_like_path = ref.endswith(".fmu")
        try:
            if looks_like_path:
                p = Path(ref)
                if not p.is_absolute():
                    p = (path.parent / p).resolve()
                if not p.is_file():
                    problems.append(f"{where}: [fmus] {inst} = '{ref}': file not found ({p})")
                    continue
            else:
                p = resolver(ref)
            fmu_paths[inst] = Path(p)
            variables[inst] = model_variables(Path(p))
        except FileNotFoundError as exc:
            problems.append(f"{where}: [fmus] {inst} = '{ref}': {exc}")
        except ScenarioError:
            raise
        except Exception as exc:  # noqa: BLE001 - any reader failure is a bad FMU file
            problems.append(f"{where}: [fmus] {inst} = '{ref}': not a readable FMU ({type(exc).__name__}: {exc})")

    def check_value(origin: str, inst: str, key: str, value):
        if inst not in variables:
            return
        var = variables[inst].get(key)
        if var is None:
            names = [n for n, v in variables[inst].items() if v.causality in ("parameter", "input")]
            problems.append(f"{where}: {origin}: FMU '{inst}' has no parameter '{key}'{_suggest(key, names)}")
            return
        if var.causality not in ("parameter", "input"):
            problems.append(f"{where}: {origin}: '{inst}.{key}' is {_article(var.causality)} {var.causality}, not a parameter or input")
            return
        expected = {"Real": (int, float), "Float64": (int, float), "Integer": int, "Boolean": bool, "String": str}.get(var.type)
        if expected is not None and not _is_type(value, expected):
            problems.append(f"{where}: {origin} = {value!r}: '{inst}.{key}' is a {var.type}, expected {_type_name(expected)}")
            return
        if var.type in ("Real", "Float64", "Integer") and not math.isfinite(float(value)):
            problems.append(f"{where}: {origin} = {value!r}: must be finite")
            return
        if any(p.startswith(f"{where}: {origin} = ") and ": outside the allowed range" in p for p in problems):
            return  # already reported from the same range table (enoise_fmi.ranges)
        for bound, op in ((var.min, lambda v, b: v < b), (var.max, lambda v, b: v > b)):
            if bound is not None and op(float(value), float(bound)):
                problems.append(f"{where}: {origin} = {value!r}: outside the FMU's range {var.min}..{var.max}")

    for inst, params in parameters.items():
        for key, value in params.items():
            check_value(param_origin[(inst, key)], inst, key, value)
    for key, (value, origin) in shared.items():
        takers = [inst for inst in variables if key in variables[inst] and variables[inst][key].causality == "parameter"]
        if not takers and len(variables) == len(instances):
            all_params = {n for inst in instances for n, v in variables[inst].items() if v.causality == "parameter"}
            problems.append(f"{where}: {origin}: no FMU has a parameter '{key}'{_suggest(key, all_params)}")
        for inst in takers:
            if key in parameters[inst]:
                continue  # an instance's own value wins over the shared one
            check_value(origin, inst, key, value)
            parameters[inst][key] = value
    for (b, y), conn in connections.items():
        origin = origins[(b, y)]
        if conn.source not in variables or conn.target not in variables:
            continue
        src = variables[conn.source].get(conn.source_variable)
        dst = variables[conn.target].get(conn.target_variable)
        if src is None:
            outs = [n for n, v in variables[conn.source].items() if v.causality == "output"]
            problems.append(f"{where}: {origin} '{conn}': '{conn.source}' has no output '{conn.source_variable}'{_suggest(conn.source_variable, outs)}")
        elif src.causality != "output":
            problems.append(f"{where}: {origin} '{conn}': '{conn.source}.{conn.source_variable}' is {_article(src.causality)} {src.causality}, not an output")
        if dst is None:
            ins = [n for n, v in variables[conn.target].items() if v.causality == "input"]
            problems.append(f"{where}: {origin} '{conn}': '{conn.target}' has no input '{conn.target_variable}'{_suggest(conn.target_variable, ins)}")
        elif dst.causality != "input":
            problems.append(f"{where}: {origin} '{conn}': '{conn.target}.{conn.target_variable}' is {_article(dst.causality)} {dst.causality}, not an input")
        if src is not None and dst is not None and src.type != dst.type and not (src.type == "Integer" and dst.type in ("Real", "Float64")):
            problems.append(f"{where}: {origin} '{conn}': incompatible types {src.type} -> {dst.type}")
        if src is not None and dst is not None and src.unit and dst.unit and src.unit != dst.unit:
            problems.append(f"{where}: {origin} '{conn}': incompatible units {src.unit} -> {dst.unit}")
    def check_output(key: str, ref: str, vtype: str, what: str) -> None:
        """[simulation] ``key`` names an output of type ``vtype`` of one of the instances."""
        try:
            inst, var_name = _split_ref(ref)
        except ValueError as exc:
            problems.append(f"{where}: [simulation] {key}: {exc}")
            return
        var = variables.get(inst, {}).get(var_name)
        if inst not in instances:
            problems.append(f"{where}: [simulation] {key} = '{ref}': no instance '{inst}'")
        elif inst in variables and (var is None or var.causality != "output" or var.type != vtype):
            problems.append(f"{where}: [simulation] {key} = '{ref}': must name {what}")

    for stop_name in stop_names:
        check_output("stop_when", stop_name, "Boolean", "a Boolean output")
    if progress_ref:
        check_output("progress", progress_ref, "Real", "a Real output (0..1)")
    for r in record:
        try:
            inst, var_name = _split_ref(r)
        except ValueError:
            continue  # reported by the structural stage
        if inst in variables and var_name not in variables[inst]:
            problems.append(f"{where}: [outputs] record '{r}': '{inst}' has no variable '{var_name}'{_suggest(var_name, variables[inst])}")
    for inst, key, values in sweep_axes:
        for v in values:
            check_value(f"[sweep] {inst}.{key}", inst, key, v)
    # ---- unit suffixes against the unit each FMU declares for the variable
    for origin, inst, key, suffix in suffixed:
        for target in ([inst] if inst is not None else list(variables)):
            var = variables.get(target, {}).get(key)
            if var is not None:
                problem = suffix_unit_problem(origin.split()[-1].split(".")[-1], suffix, key, _unit_of(var))
                if problem:
                    problems.append(f"{where}: {origin}: {problem}")
    problems += _grid_problems(where, instances, parameters, variables)

    # ---- parameters that must be ordered (lower < upper), with FMU start values as defaults
    for inst, ref in instances.items():
        for lower, upper in ORDERED_PARAMETERS.get(ref, ()):
            def value_of(key):
                if key in parameters[inst]:
                    return parameters[inst][key], param_origin.get((inst, key), f"[atmosphere] {key}")
                var = variables.get(inst, {}).get(key)
                if var is not None and var.start is not None:
                    return float(var.start), f"{inst}.{key} (FMU default)"
                return None, None
            lo, lo_origin = value_of(lower)
            hi, hi_origin = value_of(upper)
            if (lower not in parameters[inst] and upper not in parameters[inst]) or lo is None or hi is None:
                continue
            if not (_is_type(lo, (int, float)) and _is_type(hi, (int, float))):
                continue
            if ref == "F16Flight" and parameters[inst].get("procedure", "takeoff") != "takeoff":
                continue  # h_final is the take-off's final altitude only
            if not lo < hi:
                problems.append(f"{where}: {hi_origin} = {hi:g} must be greater than {lo_origin} = {lo:g}")

    _name_steady_phases(instances, parameters, connections)
    _default_receiver_line(instances, parameters)
    problems += _resolve_input_files(where, path.parent, parameters)
    problems += _noise_output_problems(where, instances, parameters, start, stop)
    problems += _apply_coupling(where, sim.get("coupling", "closed"), instances, parameters,
                                param_origin)

    if problems:
        raise ScenarioError(list(dict.fromkeys(problems)))

    settings = Settings(
        start=start,
        stop=stop,
        step=step,
        scheme=scheme,
        stop_when=stop_when,
        cut=tuple(cuts),
        outputs=tuple(record),
        progress=progress_ref,
    )
    components = tuple(
        Component(inst, fmu_paths[inst], dict(parameters[inst]), int(step_multiple.get(inst, 1)))
        for inst in instances
    )
    system = System(components=components, connections=tuple(connections.values()), settings=settings, name=name,
                    source=path.resolve())
    cases = tuple(_sweep_cases(system, sweep_axes, sweep_labels))
    return Scenario(path=path, name=name, system=cases[0][1], cases=cases, result_dir=result_dir, text=text)


def _sweep_cases(system: System, axes: list[tuple[str, str, list]], labels: list[tuple[str, list]]):
    """Cartesian product of the sweep axes; each case is labelled with the keys and values as
    the scenario writes them, e.g. ``flight.V_cas_climb_kt=300`` (also its result sub-folder)."""
    if not axes:
        yield "base", system
        return
    combos = list(itertools.product(*(values for _, _, values in axes)))
    shown = list(itertools.product(*(values for _, values in labels)))
    names = sweep_labels(labels, shown)
    for combo, label in zip(combos, names):
        comps = []
        for c in system.components:
            params = dict(c.parameters)
            for (inst, key, _), v in zip(axes, combo):
                if inst == c.name:
                    params[key] = v
            comps.append(replace(c, parameters=params))
        yield label, replace(system, components=tuple(comps))


def sweep_labels(labels: list[tuple[str, list]], shown: list[tuple]) -> list[str]:
    """One distinct label (and result sub-folder name) per case: ``ref=value`` joined by ``_``,
    numbers with 6 significant digits, or with all 17 where 6 would make two labels equal;
    a label that still repeats gets ``_case<n>``. Path separators are replaced by ``-``."""

    def label(case: tuple, digits: int | None) -> str:
        parts = []
        for (ref, _), v in zip(labels, case):
            text = (f"{v:.6g}" if digits == 6 else repr(v)) if isinstance(v, float) else str(v)
            parts.append(f"{ref}={text}")
        return "_".join(parts).replace("/", "-").replace("\\", "-")

    out = [label(c, 6) for c in shown]
    if len(set(out)) < len(out):
        out = [label(c, None) for c in shown]
    seen: dict[str, int] = {}
    for i, name in enumerate(out):
        seen[name] = seen.get(name, 0) + 1
    return [f"{name}_case{i}" if seen[name] > 1 else name for i, name in enumerate(out)]
