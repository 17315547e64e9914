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
allowed. Structural problems are found without the FMUs; parameters (type, range, allowed
values, unit suffix), connections and named outputs are then checked against each FMU's
``modelDescription.xml`` by :mod:`orchestrator.validation`, the same checks an SSP package and
the master get.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

from enoise.errors import ScenarioError

from . import validation
from .system import Component, Connection, Settings, System
from .units import SUFFIX_FACTORS
from .validation import ORDERED_PARAMETERS, PARAMETER_LISTS, suggest  # noqa: F401 - public names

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
    a, x = validation.split_ref(left)
    b, y = validation.split_ref(right)
    return a, x, b, y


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
        With every problem found: the file's structure (sections, keys, TOML types, settings,
        connections' syntax and instances, sweep), and against the FMUs' model descriptions
        (orchestrator.validation: parameters, connections, named outputs). The FMU stage runs
        even when the structural stage found problems, so that every problem is reported at
        once; checks that need an FMU skip instances not resolved.
    """
    path = Path(path)
    where = str(path)
    text, data = _read_toml(path)
    problems: list[str] = []
    builtin = _base_system(where, data, problems)
    instances = _instances(where, data, builtin, problems)
    _check_sections(where, data, instances, problems)
    if "site" in data:  # where the runway frame is on the earth (read by the report, enoise.post.site)
        from enoise.post.site import site_problems

        problems.extend(f"{where}: {p}" for p in site_problems(data["site"]))
    meta = _check_keys(where, "scenario", data.get("scenario", {}), SCENARIO_KEYS, problems)
    sim = _check_keys(where, "simulation", data.get("simulation", {}), SIMULATION_KEYS, problems)
    outputs_section = _check_keys(where, "outputs", data.get("outputs", {}), OUTPUT_KEYS, problems)
    name = meta["name"] if isinstance(meta.get("name"), str) else path.stem
    settings, step_multiple = _simulation(where, sim, builtin, instances, problems)
    connections, conn_origins, cuts = _connections(where, data, sim, builtin, instances, problems)
    parameters, origins, shared = _parameters(where, data, instances, problems)
    record, result_dir = _outputs(where, outputs_section, problems)
    sweep = _sweep(where, data, instances, problems)

    fmu_paths, models = _resolve_fmus(where, path, instances, fmu_resolver or default_fmu_resolver, problems)
    _fan_out(where, shared, instances, models, parameters, origins, problems)
    _name_steady_phases(instances, parameters, connections)
    _default_receiver_line(instances, parameters)
    problems += _resolve_input_files(where, path.parent, parameters)
    problems += _apply_coupling(where, sim.get("coupling", "closed"), instances, parameters,
                                {k: o.label for k, o in origins.items()})

    settings = replace(settings, cut=tuple(cuts), outputs=tuple(record))
    components = tuple(Component(inst, fmu_paths.get(inst, Path(ref)), dict(parameters[inst]),
                                 int(step_multiple.get(inst, 1)) if _is_type(step_multiple.get(inst, 1), int) else 1)
                       for inst, ref in instances.items())
    system = System(components=components, connections=tuple(connections.values()), settings=settings,
                    name=name, source=path.resolve())
    labels = validation.Labels(connections=conn_origins, cut="[simulation] cut", stop_when="[simulation] stop_when",
                               progress="[simulation] progress", outputs="[outputs] record",
                               instances={inst: f"[{inst}]" for inst in instances})
    problems += [f"{where}: {p}" for p in validation.system_problems(system, models, origins, labels)]
    problems += [f"{where}: {p}" for p in validation.output_request_problems(system, models, origins)]
    problems += [f"{where}: {p}" for p in _sweep_problems(sweep, models)]
    if problems:
        raise ScenarioError(list(dict.fromkeys(problems)))
    cases = tuple(_sweep_cases(system, [(i, k, v) for i, k, v, _ in sweep.axes], sweep.labels))
    return Scenario(path=path, name=name, system=cases[0][1], cases=cases, result_dir=result_dir, text=text)


def _read_toml(path: Path) -> tuple[str, dict]:
    """The text and the parsed TOML of ``path``; ScenarioError if missing, not UTF-8 or not TOML."""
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
        return text, tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([f"{where}: not valid TOML: {exc}"]) from None


def _base_system(where: str, data: dict, problems: list[str]) -> dict:
    """``[scenario] base_system``: the built-in system (data/enoise_system.toml) or an empty one."""
    scenario = data.get("scenario")
    base = scenario.get("base_system", "enoise") if isinstance(scenario, dict) else "enoise"
    if base not in BASE_SYSTEMS:
        problems.append(f"{where}: [scenario] base_system = {base!r}; allowed: {', '.join(BASE_SYSTEMS)}")
        base = "enoise"
    if base == "enoise":
        return tomllib.loads(BUILTIN_SYSTEM.read_text())
    return {"components": {}, "settings": {"connections": [], "cut": [], "stop_when": None}}


def _instances(where: str, data: dict, builtin: dict, problems: list[str]) -> dict[str, str]:
    """``[fmus]``: instance -> FMU name or path, over the base system's (false removes one)."""
    instances: dict[str, str] = dict(builtin["components"])
    section = data.get("fmus", {})
    if not isinstance(section, dict):
        problems.append(f"{where}: [fmus] must be a table of instance = FMU name or path")
        section = {}
    for inst, ref in section.items():
        if not inst.isidentifier():
            problems.append(f"{where}: [fmus] '{inst}': instance names must be identifiers")
        if ref is False:
            instances.pop(inst, None)
        elif isinstance(ref, str) and ref:
            instances[inst] = ref
        else:
            problems.append(f"{where}: [fmus] {inst}: expected an FMU name or a path to a .fmu file, or false to remove it")
    return instances


def _check_sections(where: str, data: dict, instances: dict, problems: list[str]) -> None:
    for section in data:
        if section not in TOP_LEVEL_SECTIONS and section not in instances:
            allowed = list(TOP_LEVEL_SECTIONS) + list(instances)
            problems.append(f"{where}: unknown section [{section}]{suggest(section, allowed)}; allowed: "
                            + ", ".join(allowed))


def _check_keys(where: str, section: str, table, schema: dict, problems: list[str]) -> dict:
    """Keys of ``[section]`` among ``schema`` (key -> TOML type); the table ({} if not one)."""
    if not isinstance(table, dict):
        problems.append(f"{where}: [{section}] must be a table")
        return {}
    for key, value in table.items():
        if key not in schema:
            problems.append(f"{where}: [{section}] unknown key '{key}'{suggest(key, schema)}; allowed: {', '.join(schema)}")
        elif not _is_type(value, schema[key]):
            problems.append(f"{where}: [{section}] {key} = {value!r}: expected {_type_name(schema[key])}")
    return table


def _simulation(where: str, sim: dict, builtin: dict, instances: dict,
                problems: list[str]) -> tuple[Settings, dict]:
    """``[simulation]``: the Settings (without cut and outputs) and the step multiples."""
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
    if not isinstance(scheme, str) or scheme not in SCHEMES:
        if isinstance(scheme, str):
            problems.append(f"{where}: [simulation] scheme = '{scheme}'{suggest(scheme, SCHEMES)}; allowed: {', '.join(SCHEMES)}")
        scheme = "gauss-seidel"
    step_multiple = sim.get("step_multiple", {}) if isinstance(sim.get("step_multiple", {}), dict) else {}
    for inst, m in step_multiple.items():
        if inst not in instances:
            problems.append(f"{where}: [simulation] step_multiple.{inst}: no such instance{suggest(inst, instances)}; instances: {', '.join(instances)}")
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            problems.append(f"{where}: [simulation] step_multiple.{inst} = {m!r}: must be an integer >= 1")
    stop_when = _stop_when(where, sim, builtin, instances, problems)
    progress = sim.get("progress", builtin["settings"].get("progress"))
    if "progress" not in sim and progress and progress.split(".", 1)[0] not in instances:
        progress = None
    return Settings(start=start, stop=stop, step=step, scheme=scheme, stop_when=stop_when,
                    progress=progress or None), step_multiple


def _stop_when(where: str, sim: dict, builtin: dict, instances: dict, problems: list[str]) -> str | None:
    """``[simulation] stop_when`` (a string or an array of strings) as one comma-separated
    string; the built-in stop conditions of instances the scenario removed are dropped."""
    stop_when = sim.get("stop_when", builtin["settings"].get("stop_when"))
    if isinstance(stop_when, list):
        if not all(isinstance(v, str) for v in stop_when):
            problems.append(f"{where}: [simulation] stop_when = {stop_when!r}: expected a string "
                            "or an array of strings (\"instance.variable\" Boolean outputs)")
            stop_when = []
        stop_when = ",".join(v.strip() for v in stop_when if v.strip())
    names = [v.strip() for v in (stop_when or "").split(",") if v.strip()]
    if "stop_when" not in sim:
        names = [v for v in names if "." in v and v.split(".", 1)[0] in instances]
    return ",".join(names) or None


def _connection_texts(where: str, data: dict, sim: dict, builtin: dict, problems: list[str]) -> list[tuple[str, str]]:
    """(text, origin) of every connection: the base system's (unless default_connections is
    false), then ``[[connections]]`` / ``connections = [...]``."""
    texts: list[tuple[str, str]] = []
    if sim.get("default_connections", True) is not False:
        texts += [(c, "built-in system") for c in builtin["settings"]["connections"]]
    section = data.get("connections", [])
    if not isinstance(section, list):
        problems.append(f"{where}: connections must be an array")
        return texts
    for i, item in enumerate(section):
        if isinstance(item, str):
            texts.append((item, f"connections[{i}]"))
        elif isinstance(item, dict):
            if set(item) != {"from", "to"}:
                problems.append(f"{where}: [[connections]] #{i + 1}: needs exactly the keys 'from' and 'to', got {sorted(item)}")
                continue
            texts.append((f"{item['from']} -> {item['to']}", f"connections[{i}]"))
        else:
            problems.append(f"{where}: connections[{i}] = {item!r}: expected 'a.x -> b.y' or a table with from/to")
    return texts


def _connections(where: str, data: dict, sim: dict, builtin: dict, instances: dict, problems: list[str]):
    """Connections keyed by target (a later one replaces an earlier one), their origins, and
    the cut connections; connections naming an unknown instance are reported and left out."""
    connections: dict[tuple[str, str], Connection] = {}
    origins: dict[Connection, str] = {}
    for text_c, origin in _connection_texts(where, data, sim, builtin, problems):
        try:
            a, x, b, y = parse_connection(text_c)
        except ValueError as exc:
            problems.append(f"{where}: {origin}: {exc}")
            continue
        if origin == "built-in system" and (a not in instances or b not in instances):
            continue  # an instance removed by the scenario takes its default connections with it
        unknown = [inst for inst in (a, b) if inst not in instances]
        for inst in unknown:
            problems.append(f"{where}: {origin} '{text_c}': no instance '{inst}'{suggest(inst, instances)}; instances: {', '.join(instances)}")
        if a == b:
            problems.append(f"{where}: {origin} '{text_c}': an FMU cannot feed itself")
        if not unknown:
            connections[(b, y)] = Connection(a, x, b, y)
            origins[connections[(b, y)]] = origin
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
    return connections, origins, cuts


def _origin(label: str, value, suffix: str | None) -> validation.Origin:
    """Where a value written as ``value`` under ``label`` came from; with its unit suffix."""
    if not suffix:
        return validation.Origin(label)
    return validation.Origin(label, value, SUFFIX_FACTORS[suffix], validation.SUFFIX_UNITS[suffix], suffix)


def _converted(where: str, label: str, key: str, value, problems: list[str]):
    """(SI key, SI value, suffix) of ``key = value``, or None (problem recorded) for a unit
    suffix on a value that is not a number."""
    si_key, si_value, suffix = convert_key(key, value)
    if suffix and (isinstance(value, bool) or not isinstance(value, (int, float))):
        problems.append(f"{where}: {label} {key} = {value!r}: a '{suffix}' key needs a number")
        return None
    return si_key, si_value, suffix


def _parameters(where: str, data: dict, instances: dict, problems: list[str]):
    """Per-instance parameters in SI, the Origin of each, and the shared ``[atmosphere]`` ones
    (SI key -> (value, Origin))."""
    parameters: dict[str, dict[str, Any]] = {inst: {} for inst in instances}
    origins: dict[tuple[str, str], validation.Origin] = {}
    for inst in instances:
        table = data.get(inst, {})
        if not isinstance(table, dict):
            problems.append(f"{where}: [{inst}] must be a table of parameter = value")
            continue
        for key, value in table.items():
            conv = _converted(where, f"[{inst}]", key, value, problems)
            if conv is None:
                continue
            si_key, si_value, suffix = conv
            if si_key in parameters[inst]:
                problems.append(f"{where}: [{inst}] {key}: '{si_key}' is given twice (with and without a unit suffix)")
            parameters[inst][si_key] = si_value
            origins[(inst, si_key)] = _origin(f"[{inst}] {key}", value, suffix)
    shared: dict[str, tuple[Any, validation.Origin]] = {}
    atmosphere = data.get("atmosphere", {})
    if not isinstance(atmosphere, dict):
        problems.append(f"{where}: [atmosphere] must be a table")
        atmosphere = {}
    for key, value in atmosphere.items():
        conv = _converted(where, "[atmosphere]", key, value, problems)
        if conv is not None:
            shared[conv[0]] = (conv[1], _origin(f"[atmosphere] {key}", value, conv[2]))
    return parameters, origins, shared


def _fan_out(where: str, shared: dict, instances: dict, models: dict, parameters: dict,
             origins: dict, problems: list[str]) -> None:
    """A shared parameter goes to every instance whose FMU has it as a parameter (an
    instance's own value wins); one that no FMU has is a problem."""
    for key, (value, origin) in shared.items():
        takers = [inst for inst, m in models.items()
                  if key in m.variables and m.variables[key].causality == "parameter"]
        if not takers and len(models) == len(instances):
            all_params = {n for m in models.values() for n, v in m.variables.items() if v.causality == "parameter"}
            problems.append(f"{where}: {origin.label}: no FMU has a parameter '{key}'{suggest(key, all_params)}")
        for inst in takers:
            if key not in parameters[inst]:
                parameters[inst][key] = value
                origins[(inst, key)] = origin


def _outputs(where: str, section: dict, problems: list[str]) -> tuple[list, Path | None]:
    """``[outputs]``: the names to record (checked with the system) and the result folder."""
    record = section.get("record", []) if isinstance(section.get("record", []), list) else []
    result_dir = None
    if isinstance(section.get("result_dir"), str):
        rd = Path(section["result_dir"])
        if not section["result_dir"].strip():
            problems.append(f"{where}: [outputs] result_dir = '': must name a folder (or leave the key "
                            "out for results/<scenario file name>)")
        elif rd.is_absolute() or ".." in rd.parts:
            problems.append(f"{where}: [outputs] result_dir = '{rd}': must be a relative path inside the working directory, without '..'")
        else:
            result_dir = rd
    return record, result_dir


@dataclass
class _Sweep:
    """``[sweep]`` axes: (instance, SI key, SI values, Origins of the values) and the labels
    (``"instance.key"`` as written, values as written)."""

    axes: list = field(default_factory=list)
    labels: list = field(default_factory=list)


def _sweep(where: str, data: dict, instances: dict, problems: list[str]) -> _Sweep:
    sweep = _Sweep()
    table = data.get("sweep", {})
    if not isinstance(table, dict):
        problems.append(f"{where}: [sweep] must be a table of \"instance.parameter\" = [values]")
        table = {}
    for ref, values in table.items():
        try:
            inst, key = validation.split_ref(ref)
        except ValueError as exc:
            problems.append(f"{where}: [sweep] {exc}")
            continue
        if inst not in instances:
            problems.append(f"{where}: [sweep] '{ref}': no instance '{inst}'{suggest(inst, instances)}")
            continue
        if not isinstance(values, list) or not values:
            problems.append(f"{where}: [sweep] '{ref}': expected a non-empty array of values")
            continue
        si_values, value_origins = [], []
        for v in values:
            si_key, si_v, suffix = convert_key(key, v)
            if si_v in si_values and not isinstance(si_v, bool):
                problems.append(f"{where}: [sweep] '{ref}': the value {v!r} is listed twice; "
                                "every case of a sweep must differ")
            si_values.append(si_v)
            value_origins.append(_origin(f"[sweep] {ref}", v, suffix))
        sweep.axes.append((inst, si_key, si_values, value_origins))
        sweep.labels.append((ref, list(values)))
    n_cases = math.prod(len(axis[2]) for axis in sweep.axes)
    if n_cases > MAX_SWEEP_CASES:
        problems.append(f"{where}: [sweep] has {n_cases} cases ("
                        + " x ".join(str(len(axis[2])) for axis in sweep.axes)
                        + f"), more than the {MAX_SWEEP_CASES} allowed; split it into several scenarios")
    return sweep


def _sweep_problems(sweep: _Sweep, models: dict) -> list[str]:
    """Each sweep value against its FMU's model description (orchestrator.validation)."""
    out = []
    for inst, key, values, value_origins in sweep.axes:
        if inst in models:
            for v, origin in zip(values, value_origins):
                out += validation.parameter_problems(origin, inst, models[inst], key, v)
    return out


def _resolve_fmus(where: str, path: Path, instances: dict, resolver, problems: list[str]):
    """The FMU file of each instance (a path relative to the scenario's folder, or a built-in
    FMU built by ``resolver``) and its model description (orchestrator.validation.read_model)."""
    fmu_paths: dict[str, Path] = {}
    models: dict[str, validation.ModelInfo] = {}
    for inst, ref in instances.items():
        try:
            if ref.endswith(".fmu"):
                p = Path(ref) if Path(ref).is_absolute() else (path.parent / ref).resolve()
                if not p.is_file():
                    problems.append(f"{where}: [fmus] {inst} = '{ref}': file not found ({p})")
                    continue
            else:
                p = resolver(ref)
            fmu_paths[inst] = Path(p)
            models[inst] = validation.read_model(Path(p))
        except FileNotFoundError as exc:
            problems.append(f"{where}: [fmus] {inst} = '{ref}': {exc}")
        except validation.ModelReadError as exc:
            problems.append(f"{where}: [fmus] {inst} = '{ref}': not a readable FMU ({exc})")
        except ScenarioError:
            raise
        except Exception as exc:  # noqa: BLE001 - a resolver failing to build is reported, not raised
            problems.append(f"{where}: [fmus] {inst} = '{ref}': not a readable FMU ({type(exc).__name__}: {exc})")
    return fmu_paths, models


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
