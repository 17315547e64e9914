"""The one validation of a co-simulation system, for scenarios, SSP packages and the master.

Every check of parameter values, connections and named outputs reads what it checks against
from the FMUs' model descriptions: a variable's type, causality, variability, unit and its
``min``/``max`` (which the build writes from :mod:`enoise_fmi.ranges`, the table the FMUs
check again at initialisation), so a scenario (:mod:`orchestrator.scenario`), an SSP package
(:mod:`orchestrator.ssp`) and a :class:`~orchestrator.system.System` given to the master
(:mod:`orchestrator.master`) get the same verdict from the same code. The model descriptions
are read from the ``.fmu`` files without loading or instantiating anything.

What a model description cannot say comes from :mod:`enoise_fmi.ranges` by model name: the
allowed values of String parameters (``PARAMETER_CHOICES``), the names of comma-separated
lists (:data:`PARAMETER_LISTS`), ordered pairs (:data:`ORDERED_PARAMETERS`), and the JetNoise
receiver grid, checked as the FMU will check it. :func:`output_request_problems` adds, for a
scenario file, what the file contradicts itself in (receiver lines outside its grid, footprint
times outside its run), which the FMU does not refuse.

Each front end says where a value came from with an :class:`Origin` (a scenario key as
written, with its unit suffix; an SSV parameter; ``instance.variable`` for a system built in
Python), so each message names the file's key, the value as given and what is allowed, e.g.
``[flight] V_cas_climb_kt = 900: outside the allowed range 77.75..874.6 kt``.
"""

from __future__ import annotations

import difflib
import hashlib
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from enoise_fmi import ranges as _RANGES

from .system import Connection, System, stop_conditions
from .units import SUFFIX_FACTORS, to_si

__all__ = ["Variable", "ModelInfo", "Origin", "ModelReadError", "read_model", "type_problem",
           "parameter_problems", "connection_problems", "reference_problems", "system_problems",
           "output_request_problems", "Labels", "SUFFIX_UNITS",
           "suffix_unit_problem", "resolve_parameter", "split_ref", "suggest",
           "PARAMETER_LISTS", "ORDERED_PARAMETERS", "CONNECTABLE_TYPES", "INT32",
           "SUFFIX_QUANTITIES"]

#: Types whose values the master exchanges between FMUs and records.
CONNECTABLE_TYPES = ("Real", "Integer", "Boolean")
#: Range of an FMI 2.0 Integer (fmi2Integer is a C int, 32 bits).
INT32 = (-(2**31), 2**31 - 1)

#: Comma-separated lists of names among the allowed ones (String parameters), by model name.
PARAMETER_LISTS: dict[str, dict[str, tuple[str, ...]]] = {
    "JetNoise": {"sources": ("jet_mixing", "jet_shock", "fan", "core", "airframe")},
}

#: Pairs (lower, upper) of parameters that must be ordered, by model name; a value not given
#: is taken from the FMU's start value.
ORDERED_PARAMETERS: dict[str, tuple[tuple[str, str], ...]] = {
    "F16Flight": (("h0", "h_final"),),
    "JetNoise": (("grid_x_min", "grid_x_max"), ("grid_y_min", "grid_y_max"), ("f_min", "f_max")),
}

#: Unit suffix -> (SI unit, quantity of the FMU's declared type) it may set: a ``_deg`` key sets
#: an angle in rad, ``_kt`` a velocity in m/s, ``_ft`` a length in m (build.py's TypeDefinitions).
SUFFIX_QUANTITIES: dict[str, tuple[str, str]] = {"_deg": ("rad", "Angle"), "_kt": ("m/s", "Velocity"),
                                                 "_ft": ("m", "Length")}
#: Unit names shown for values given with a suffix.
SUFFIX_UNITS = {"_deg": "deg", "_kt": "kt", "_ft": "ft"}


class ModelReadError(Exception):
    """An FMU file that cannot be used: missing, unreadable, not co-simulation, changing."""


@dataclass(frozen=True)
class Variable:
    """One model variable as the checks and the master use it.

    unit: its own unit, else its declared type's (None if neither); quantity: its declared
    type's quantity (None if none); minimum, maximum: ``min``/``max`` in the variable's unit
    (its own, else its declared type's; None where the FMU gives none); start: the start value
    as written (a string, None where there is none).
    """

    name: str
    vr: int
    type: str
    causality: str
    variability: str
    unit: str | None
    quantity: str | None
    description: str | None
    minimum: float | None
    maximum: float | None
    start: str | None


@dataclass(frozen=True)
class ModelInfo:
    """The model description of one FMU file: ``md`` the fmpy ModelDescription, ``variables``
    by name, ``sha256`` of the file that was read (the same before and after reading)."""

    path: Path
    md: object
    variables: dict[str, Variable]
    sha256: str

    @property
    def model_name(self) -> str:
        return self.md.modelName

    def start_value(self, name: str) -> float | None:
        """The numeric start value of variable ``name`` (None if absent or not a number)."""
        var = self.variables.get(name)
        try:
            return float(var.start) if var is not None and var.start is not None else None
        except ValueError:
            return None


@dataclass(frozen=True)
class Origin:
    """Where a parameter value came from, for the messages.

    label: the key as the user wrote it (``[flight] V_cas_climb_kt``); given: the value as
    written (None: shown as the SI value); factor: SI value = given * factor; unit: the
    unit of ``given`` (``kt``); suffix: the unit suffix of the key (``_kt``), checked against
    the variable's quantity.
    """

    label: str
    given: object = None
    factor: float = 1.0
    unit: str | None = None
    suffix: str | None = None


def suggest(key: str, allowed) -> str:
    """`` (did you mean 'x'?)`` for the closest allowed name, or ""."""
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def split_ref(ref) -> tuple[str, str]:
    """``"a.x"`` -> ("a", "x"); ValueError if ``ref`` is not of that form."""
    if not isinstance(ref, str) or "." not in ref or ref.startswith(".") or ref.endswith("."):
        raise ValueError(f"'{ref}' is not of the form 'instance.variable'")
    a, x = ref.split(".", 1)
    return a.strip(), x.strip()


# --------------------------------------------------------------------------- model descriptions


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _number(text) -> float | None:
    try:
        return float(text) if text is not None else None
    except ValueError:
        return None


def _variable(v) -> Variable:
    declared = getattr(v, "declaredType", None)

    def attr(name):
        own = getattr(v, name, None)
        return own if own not in (None, "") else (getattr(declared, name, None) if declared is not None else None)

    return Variable(v.name, v.valueReference, v.type, v.causality, v.variability, attr("unit") or None,
                    getattr(declared, "quantity", None) if declared is not None else None,
                    v.description, _number(attr("min")), _number(attr("max")), v.start)


#: ModelInfo by SHA-256 of the file: a file read again (scenario, then master) is parsed once.
_MODELS: dict[str, ModelInfo] = {}


def read_model(fmu: Path | str) -> ModelInfo:
    """Read the model description of the co-simulation FMU ``fmu`` (nothing is loaded).

    The SHA-256 is taken before and after reading, so that ``sha256`` names the file whose
    GUID and variables were read; raises ModelReadError (with the reason) for a missing or
    unreadable file, one that changed while it was read, or one without co-simulation.
    """
    from fmpy import read_model_description

    fmu = Path(fmu)
    if not fmu.is_file():
        raise ModelReadError(f"FMU file {fmu} does not exist")
    try:
        sha = _sha256(fmu)
        if sha in _MODELS:
            return ModelInfo(fmu, _MODELS[sha].md, _MODELS[sha].variables, sha)
        md = read_model_description(str(fmu))
        if _sha256(fmu) != sha:
            raise ModelReadError(f"{fmu} changed while it was read (being rebuilt?); run again")
    except ModelReadError:
        raise
    except Exception as exc:  # noqa: BLE001 - fmpy raises plain Exception, zip and XML errors
        raise ModelReadError(f"cannot read {fmu}: {type(exc).__name__}: {exc}") from None
    if md.coSimulation is None:
        raise ModelReadError(f"{fmu} is not a co-simulation FMU")
    info = ModelInfo(fmu, md, {v.name: _variable(v) for v in md.modelVariables}, sha)
    _MODELS[sha] = info
    return info


# --------------------------------------------------------------------------- values


def type_problem(type_name: str, value) -> str | None:
    """Why ``value`` cannot be given to an FMU variable of FMI type ``type_name`` (None if it can):
    Real takes int or float, Integer an int within 32 bits, Boolean true/false, String a string."""
    if type_name in ("Real", "Float64"):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        return None if ok else "expected integer or number"
    if type_name in ("Integer", "Enumeration"):
        if isinstance(value, bool) or not isinstance(value, int):
            return "expected integer"
        return None if INT32[0] <= value <= INT32[1] else "outside the 32-bit range of an FMI Integer"
    if type_name == "Boolean":
        return None if isinstance(value, bool) else "expected true/false"
    if type_name == "String":
        return None if isinstance(value, str) else "expected string"
    return f"variables of type {type_name} cannot be set"


def _unit_text(unit: str | None) -> str:
    return "" if unit in (None, "", "1") else f" {unit}"


def _value_problems(origin: Origin, inst: str, model: ModelInfo, var: Variable, value) -> list[str]:
    """Type, finiteness, min/max and allowed names of ``value`` for ``var``."""
    shown = value if origin.given is None else origin.given
    head = f"{origin.label} = {shown!r}"
    why = type_problem(var.type, value)
    if why is not None:
        if why.startswith("expected"):
            why = f"'{inst}.{var.name}' is {_article(var.type)} {var.type}, {why}"
        return [f"{head}: {why}"]
    if var.type in ("Real", "Float64") and not math.isfinite(float(value)):
        return [f"{head}: must be finite"]
    out = []
    lo, hi = var.minimum, var.maximum
    if var.type in ("Real", "Float64", "Integer") and ((lo is not None and value < lo) or (hi is not None and value > hi)):
        f = origin.factor if origin.given is not None else 1.0
        unit = origin.unit if origin.given is not None else var.unit
        lo_t = "-inf" if lo is None else f"{lo / f:.6g}"
        hi_t = "inf" if hi is None else f"{hi / f:.6g}"
        out.append(f"{head}: outside the allowed range {lo_t}..{hi_t}{_unit_text(unit)}")
    choices = _RANGES.choices_of(model.model_name).get(var.name)
    if choices and isinstance(value, str) and value not in choices:
        out.append(f"{head}{suggest(value, choices)}; allowed: {', '.join(choices)}")
    names_allowed = PARAMETER_LISTS.get(model.model_name, {}).get(var.name)
    if names_allowed and isinstance(value, str):
        names = [v for v in value.replace(",", " ").split() if v]
        unknown = [v for v in names if v not in names_allowed]
        if unknown or not names:
            out.append(f"{head}: " + (f"unknown name(s) {', '.join(map(repr, unknown))}" if unknown
                                      else "no name given")
                       + f"; allowed (comma-separated): {', '.join(names_allowed)}")
    return out


def suffix_unit_problem(key: str, suffix: str, var: Variable) -> str | None:
    """Why the suffixed ``key`` cannot set ``var``, or None: the suffix converts to the SI unit
    of one quantity (SUFFIX_QUANTITIES), which must be the variable's declared unit.

    (``"t_max_deg"``, ``"_deg"``, t_max in s) -> a message naming the key, the unit the suffix
    converts to (rad) and the unit the variable has (s).
    """
    expected, quantity = SUFFIX_QUANTITIES[suffix]
    if (var.unit or "") == expected:
        return None
    return (f"'{key}': the suffix '{suffix}' converts to {expected}, but '{var.name}' is in "
            f"{var.unit or 'no unit'}, not {_article(quantity.lower())} {quantity.lower()}; give "
            f"'{var.name}' in {var.unit or 'its own unit'} without a suffix")


def resolve_parameter(model: ModelInfo, key: str, value) -> tuple[Variable | None, object, str | None]:
    """The variable ``key`` sets and the value in SI: (var, value, suffix). A key ending in
    ``_deg``/``_kt``/``_ft`` whose SI name the FMU has (and ``key`` itself it has not) is
    converted (orchestrator.units); var is None when the FMU has neither."""
    var = model.variables.get(key)
    if var is None:
        conv = to_si(key, value)
        if conv is not None and conv[0] in model.variables:
            suffix = next(s for s in SUFFIX_FACTORS if key.endswith(s))
            return model.variables[conv[0]], conv[1], suffix
    return var, value, None


def parameter_problems(origin: Origin, inst: str, model: ModelInfo, key: str, value) -> list[str]:
    """Every problem of setting parameter ``key`` of instance ``inst`` to ``value`` (SI):
    unknown variable (with the closest name), not a parameter or input, a constant, the unit
    suffix against the variable's quantity, the type, a non-finite number, outside the model
    description's min..max, not an allowed String value."""
    var, value, suffix = resolve_parameter(model, key, value)
    if var is None:
        names = [n for n, v in model.variables.items() if v.causality in ("parameter", "input")]
        return [f"{origin.label}: FMU '{inst}' has no parameter '{key}'{suggest(key, names)}"]
    if var.causality not in ("parameter", "input"):
        return [f"{origin.label}: '{inst}.{var.name}' is {_article(var.causality)} {var.causality}, "
                "not a parameter or input"]
    if var.variability == "constant":
        return [f"{origin.label}: '{inst}.{var.name}' is a constant and cannot be set"]
    suffix = origin.suffix or suffix
    if suffix:
        why = suffix_unit_problem(origin.label.split()[-1].split(".")[-1], suffix, var)
        if why:
            return [f"{origin.label}: {why}"]
    return _value_problems(origin, inst, model, var, value)


# --------------------------------------------------------------------------- connections, outputs


def connection_problems(label: str, conn: Connection, models: Mapping[str, ModelInfo]) -> list[str]:
    """Problems of ``conn`` against the model descriptions (instances without one are skipped):
    the source must be an output, the target an input, both of one connectable type
    (CONNECTABLE_TYPES: no conversion, e.g. Integer -> Real is refused), in the same unit."""
    if conn.source not in models or conn.target not in models:
        return []
    where = f"{label} '{conn}'"
    out = []
    src = models[conn.source].variables.get(conn.source_variable)
    dst = models[conn.target].variables.get(conn.target_variable)
    for var, inst, name, want in ((src, conn.source, conn.source_variable, "output"),
                                  (dst, conn.target, conn.target_variable, "input")):
        if var is None:
            names = [n for n, v in models[inst].variables.items() if v.causality == want]
            out.append(f"{where}: '{inst}' has no {want} '{name}'{suggest(name, names)}")
        elif var.causality != want:
            out.append(f"{where}: '{inst}.{name}' is {_article(var.causality)} {var.causality}, not {_article(want)} {want}")
    if src is not None and dst is not None:
        if src.type != dst.type:
            out.append(f"{where}: incompatible types {src.type} -> {dst.type} (a connection joins "
                       "two variables of one type)")
        elif src.type not in CONNECTABLE_TYPES:
            out.append(f"{where}: {src.type} variables cannot be connected ({', '.join(CONNECTABLE_TYPES)})")
        if src.unit and dst.unit and src.unit != dst.unit:
            out.append(f"{where}: incompatible units {src.unit} -> {dst.unit}")
    return out


def reference_problems(label: str, ref, names, models: Mapping[str, ModelInfo],
                       want: tuple[str, str] | None = None) -> list[str]:
    """Problems of an ``"instance.variable"`` name ``ref`` (a stop condition, progress output
    or recorded variable): the form, the instance among ``names``, the variable in its model
    description; ``want`` = (type, what) asks for an output of that type (e.g. ("Boolean",
    "a Boolean output")), else any recordable variable (CONNECTABLE_TYPES)."""
    try:
        inst, name = split_ref(ref)
    except ValueError as exc:
        return [f"{label}: {exc}"]
    if inst not in names:
        return [f"{label} = '{ref}': no instance '{inst}'{suggest(inst, names)}"]
    if inst not in models:
        return []
    var = models[inst].variables.get(name)
    if var is None:
        return [f"{label} = '{ref}': '{inst}' has no variable '{name}'{suggest(name, models[inst].variables)}"]
    if want is not None and (var.type != want[0] or var.causality != "output"):
        return [f"{label} = '{ref}': must name {want[1]} (it is {_article(var.type)} {var.type} {var.causality})"]
    if want is None and var.type not in CONNECTABLE_TYPES:
        return [f"{label} = '{ref}': {var.type} variables cannot be recorded"]
    return []


# --------------------------------------------------------------------------- the FMUs' own rules


def _number_list(text) -> list[float] | None:
    """Numbers of a comma- or space-separated String parameter, None when malformed."""
    if not isinstance(text, str):
        return None
    try:
        return [float(v) for v in re.split(r"[,\s]+", text.strip()) if v]
    except ValueError:
        return None


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _ordered_problems(inst: str, model: ModelInfo, params: dict, label) -> list[str]:
    """Pairs of ORDERED_PARAMETERS (lower < upper), an FMU start value standing in for a value
    not given; F16Flight's h_final counts for the take-off only."""
    out = []
    for lower, upper in ORDERED_PARAMETERS.get(model.model_name, ()):
        if lower not in params and upper not in params:
            continue
        if model.model_name == "F16Flight" and params.get("procedure", "takeoff") != "takeoff":
            continue
        pair = []
        for key in (lower, upper):
            if key in params:
                pair.append((params[key], label(inst, key)))
            else:
                pair.append((model.start_value(key), f"{inst}.{key} (FMU default)"))
        (lo, lo_label), (hi, hi_label) = pair
        if _is_number(lo) and _is_number(hi) and not lo < hi:
            out.append(f"{hi_label} = {hi:g} must be greater than {lo_label} = {lo:g}")
    return out


def _grid_problems(inst: str, model: ModelInfo, params: dict, inst_label: str) -> list[str]:
    """JetNoise: the receiver grid as the FMU will check it (enoise_fmi.ranges.grid_problem),
    FMU start values standing in for values not given."""
    if model.model_name != "JetNoise":
        return []
    values = {k: params.get(k, model.start_value(k)) for k in _RANGES.GRID_KEYS}
    ordered = all(_is_number(values[a]) and _is_number(values[b]) and values[a] < values[b]
                  for a, b in (("grid_x_min", "grid_x_max"), ("grid_y_min", "grid_y_max")))
    problem = _RANGES.grid_problem(values) if ordered else None  # else reported as unordered
    return [f"{inst_label} {problem}"] if problem else []


def _noise_output_problems(inst: str, model: ModelInfo, params: dict, start: float, stop: float,
                           label) -> list[str]:
    """JetNoise: receiver lines inside the grid, footprint times inside the run, phase names."""
    out = []
    y_min = params.get("grid_y_min", model.start_value("grid_y_min"))
    y_max = params.get("grid_y_max", model.start_value("grid_y_max"))
    if "receiver_lines_y" in params and _is_number(y_min) and _is_number(y_max):
        lines = _number_list(params["receiver_lines_y"])
        if lines is None:
            out.append(f"{label(inst, 'receiver_lines_y')} = {params['receiver_lines_y']!r}: expected "
                       "comma-separated y values in m, e.g. \"1000, -1000\"")
        else:
            out += [f"{label(inst, 'receiver_lines_y')}: y = {y:g} m is outside the receiver grid's "
                    f"y range {y_min:g}..{y_max:g} m" for y in lines if not (math.isfinite(y) and y_min <= y <= y_max)]
    if "footprint_times" in params:
        times = _number_list(params["footprint_times"])
        if times is None:
            out.append(f"{label(inst, 'footprint_times')} = {params['footprint_times']!r}: expected "
                       "comma-separated emission times in s, e.g. \"30, 60\"")
        else:
            out += [f"{label(inst, 'footprint_times')}: t = {t:g} s is outside the run, allowed "
                    f"{start:g} < t <= {stop:g} s" for t in times if not (math.isfinite(t) and start < t <= stop)]
    names = params.get("phase_names")
    if "phase_names" in params and not (isinstance(names, str) and all(n.strip() for n in names.split(";"))):
        out.append(f"{label(inst, 'phase_names')} = {names!r}: expected names separated by ';', none empty")
    return out


def output_request_problems(system: System, models: Mapping[str, ModelInfo],
                            origins: Mapping[tuple[str, str], Origin] | None = None) -> list[str]:
    """What a scenario asks of the JetNoise outputs that its own file contradicts: receiver
    lines outside its grid, footprint times outside its run, malformed lists. The FMU does not
    refuse these (a line or footprint outside is left empty), so a system built in Python or
    read from an SSP may carry them (e.g. a run shortened for a test); a scenario file states
    both sides, and gets them reported."""
    origins = origins or {}
    s = system.settings
    out: list[str] = []
    for comp in system.components:
        model = models.get(comp.name)
        if model is not None and model.model_name == "JetNoise":
            out += _noise_output_problems(comp.name, model, comp.parameters, float(s.start), float(s.stop),
                                          lambda i, k: (origins.get((i, k)) or Origin(f"{i}.{k}")).label)
    return out


def _same_identifier_problems(system: System, models: Mapping[str, ModelInfo]) -> list[str]:
    """pythonfmu FMUs share the host's interpreter: two *different* FMUs with the same model
    identifier (script name) would share one imported Python module and run the same code."""
    by_identifier: dict[str, dict[str, str]] = {}
    for comp in system.components:
        model = models.get(comp.name)
        if model is not None and (model.md.generationTool or "").startswith("PythonFMU"):
            by_identifier.setdefault(model.md.coSimulation.modelIdentifier, {})[comp.name] = model.sha256
    return [f"instances {', '.join(shas)} use different pythonfmu FMUs with the same model identifier"
            f" {ident!r}; in one process they would share one Python module (rename one script)"
            for ident, shas in by_identifier.items() if len(set(shas.values())) > 1]


# --------------------------------------------------------------------------- a whole system


@dataclass(frozen=True)
class Labels:
    """How :func:`system_problems` names the parts of a system in its messages (defaults: the
    field names of :class:`~orchestrator.system.Settings`)."""

    connection: str = "connection"
    connections: Mapping[Connection, str] | None = None
    cut: str = "settings.cut"
    stop_when: str = "settings.stop_when"
    progress: str = "settings.progress"
    outputs: str = "settings.outputs"
    #: an instance as a whole (the receiver grid's several keys), default "<instance>:"
    instances: Mapping[str, str] | None = None


def system_problems(system: System, models: Mapping[str, ModelInfo],
                    origins: Mapping[tuple[str, str], Origin] | None = None,
                    labels: Labels = Labels()) -> list[str]:
    """Every problem of ``system`` against the model descriptions ``models`` (by instance;
    instances without one are skipped where a check needs it): parameters, connections (an
    input fed twice, cut edges that are not connections), stop condition, progress and
    recorded outputs, the FMUs' ordered pairs and noise outputs, and pythonfmu FMUs sharing a
    model identifier. ``origins`` names where each (instance, parameter) came from (default
    ``instance.parameter``). Messages carry no file name; the caller prefixes it."""
    origins = origins or {}
    names = [c.name for c in system.components]
    s = system.settings
    out: list[str] = []

    def origin(inst: str, key: str) -> Origin:
        return origins.get((inst, key)) or Origin(f"{inst}.{key}")

    def label(inst: str, key: str) -> str:
        return origin(inst, key).label

    for comp in system.components:
        model = models.get(comp.name)
        if model is None:
            continue
        for key, value in comp.parameters.items():
            out += parameter_problems(origin(comp.name, key), comp.name, model, key, value)
        si = {}
        for key, value in comp.parameters.items():
            var, v, _ = resolve_parameter(model, key, value)
            si[var.name if var is not None else key] = v
        out += _ordered_problems(comp.name, model, si, label)
        out += _grid_problems(comp.name, model, si, (labels.instances or {}).get(comp.name, f"{comp.name}:"))
    targets: dict[str, Connection] = {}
    for c in system.connections:
        where = (labels.connections or {}).get(c, labels.connection)
        for inst in (c.source, c.target):
            if inst not in names:
                out.append(f"{where} '{c}': no instance '{inst}'{suggest(inst, names)}")
        out += connection_problems(where, c, models)
        key = f"{c.target}.{c.target_variable}"
        if key in targets:
            out.append(f"input {key} is fed by two connections: {targets[key]} and {c}")
        targets[key] = c
    for c in s.cut:
        if c not in system.connections:
            out.append(f"{labels.cut} '{c}': not one of the system's connections")
    for ref in stop_conditions(s):
        out += reference_problems(labels.stop_when, ref, names, models, ("Boolean", "a Boolean output"))
    if s.progress:
        out += reference_problems(labels.progress, s.progress, names, models, ("Real", "a Real output (0..1)"))
    for ref in s.outputs:
        out += reference_problems(labels.outputs, ref, names, models)
    out += _same_identifier_problems(system, models)
    return list(dict.fromkeys(out))
