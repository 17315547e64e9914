"""SSP 1.0 export and import of a co-simulation :class:`~orchestrator.system.System`.

An SSP package is a zip archive holding

* ``SystemStructure.ssd`` - components, their connectors, the connections, a parameter binding
  per component, and the default experiment (start and stop time);
* ``resources/<Name>.fmu`` - the FMUs (``resources/<instance>/<Name>.fmu`` when instances of
  one FMU differ in their start values, below);
* ``resources/<instance>.ssv`` - one ParameterSet per component with its parameter values
  (Real, Integer, Boolean, String), referenced from the component's ``ssd:ParameterBinding``.

References: Modelica Association, *System Structure and Parameterization 1.0* (SSP 1.0, 2019),
sections 5 (SSD), 6 (SSV) and the schema files ``SystemStructureDescription.xsd``,
``SystemStructureParameterValues.xsd`` and ``SystemStructureCommon.xsd`` (the copies shipped
with fmpy under ``fmpy/ssp/schema`` are what the tests validate against).

The FMUs built on :class:`enoise_fmi.guard.GuardedSlave` (the physics FMUs; recognised by its
parameter ``zero_first_inputs_are_unset``) take their start values from their own
``modelDescription.xml``. Their copies in the package carry the component's parameter values
as the ``start`` of those parameters (the ParameterBindings stay: the two agree), and, when
:func:`write_ssp` is given ``input_starts`` (:func:`orchestrator.portable.initial_inputs`: the
values our master copies into the inputs after initialisation), those as the inputs' start
values with ``zero_first_inputs_are_unset = true``. A master that applies no ParameterBinding,
cannot set a String parameter and feeds 0.0 into every input at the first step (fmpy 0.3's
``simulate_ssp``) then runs the system as ours does. The demonstration FMUs do not read their
model description; they are copied unchanged.

What SSP 1.0 has no element for (communication step, Gauss-Seidel/Jacobi, step multiples, the
stop condition, cut connections, extra recorded outputs) is carried in one vendor annotation
``org.enoise.settings`` of the ``ssd:DefaultExperiment``, so that
``read_ssp(write_ssp(system))`` gives the same system back. Other tools ignore it.

The XML is written with the literal ``ssd:``, ``ssc:`` and ``ssv:`` prefixes: Ecos looks
elements up by their prefixed names (``ssd:Component``, ``ssc:Real``, ``ssv:Parameter``), so the
``ns0:`` prefixes ElementTree invents would make it see an empty system. Reading is namespace
aware and accepts any prefixes.

Every problem found when reading is collected and raised at once as a
:class:`~enoise.errors.ScenarioError` naming the file and the element. Paths inside the package
(zip members, ``source`` attributes) cannot point outside the working directory, and the
archive's members are checked for size before anything is extracted (:data:`MAX_MEMBERS`,
:data:`MAX_MEMBER_BYTES`, :data:`MAX_TOTAL_BYTES`, and :data:`MAX_RATIO` for members over
:data:`RATIO_CHECK_BYTES`: a zip bomb is refused, not unpacked).
"""

from __future__ import annotations

import dataclasses
import io
import math
import os
import shutil
import stat
import tempfile
import zipfile
from pathlib import Path, PurePosixPath
from urllib.parse import quote, unquote, urlsplit
from xml.etree import ElementTree as ET

from enoise.errors import ScenarioError
from orchestrator import validation
from orchestrator.system import Component, Connection, ParameterValue, Settings, System, stop_conditions

NS_SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
NS_SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NS_SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS_ENOISE = "urn:enoise:ssp:settings:1"

SSD_NAME = "SystemStructure.ssd"
ANNOTATION_TYPE = "org.enoise.settings"
PARAMETER_SET_NAME = "parameters"
"""Name of every component's ParameterSet: Ecos merges sets of the same name over the
components and applies them when that name is passed to its ``init``."""

FMU_MIME = "application/x-fmu-sharedlibrary"
SSV_MIME = "application/x-ssp-parameter-set"

#: Limits of a package read by :func:`read_ssp`, checked on the archive's directory before any
#: member is extracted: number of members, uncompressed size of one member and of all [bytes],
#: and the compression ratio of members larger than RATIO_CHECK_BYTES (an FMU's binaries and
#: sources deflate by a factor of about 3 to 5; a block of zeros by about 1000).
MAX_MEMBERS = 10_000
MAX_MEMBER_BYTES = 256 * 2**20
MAX_TOTAL_BYTES = 1024 * 2**20
MAX_RATIO = 100.0
RATIO_CHECK_BYTES = 8 * 2**20
_FIXED_ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # reproducible archives: same system -> same bytes
_TYPES = ("Real", "Integer", "Boolean", "String")
_INT32 = (-(2**31), 2**31 - 1)

# Fields this module writes explicitly; any field added later to the dataclasses of
# orchestrator/system.py is carried generically (see _encode_extra).
_SETTINGS_FIELDS = {"start", "stop", "step", "scheme", "stop_when", "cut", "outputs"}
_COMPONENT_FIELDS = {"name", "fmu", "parameters", "step_multiple"}
# System.source (the file a system was read from) is not part of the system: not written;
# read_ssp sets it to the package's path.


# --------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------


def write_ssp(system: System, path: Path,
              input_starts: dict[str, dict[str, ParameterValue]] | None = None) -> Path:
    """Write ``system`` as an SSP 1.0 package and return its path.

    The FMUs are copied into ``resources/`` (one copy per distinct content; those that read
    their model description get the start values of the module docstring, ``input_starts``:
    instance -> input -> value), each component's parameters go to
    ``resources/<instance>.ssv``. The archive is written to a temporary name
    and renamed, so ``path`` never holds a half-written package, and it is byte-for-byte
    reproducible (fixed member order and time stamps).

    Raises
    ------
    ScenarioError
        FMU file missing or unreadable, a parameter or connected variable the FMU does not
        have, a value whose type does not fit the FMU variable, a setting that cannot be
        written.
    """
    path = Path(path)
    problems: list[str] = []
    variables = {c.name: _fmu_variables(c, problems) for c in system.components}
    for name in sorted(set(input_starts or {}) - {c.name for c in system.components}):
        problems.append(f"input start values for {name!r}: no component of that name")
    fmu_data: dict[str, bytes | Path] = {}
    for c in system.components:
        if variables[c.name] is not None:
            fmu_data[c.name] = _exported_fmu(c, variables[c.name], (input_starts or {}).get(c.name, {}),
                                             problems)
    resources = _resource_names(system.components, fmu_data)
    ssv_texts: dict[str, bytes] = {}
    for component in system.components:
        vars_ = variables[component.name]
        if vars_ is None:
            continue
        ssv_texts[component.name] = _serialise(_parameter_set(component, vars_, problems))
    ssd = _system_structure(system, variables, resources, problems)
    if problems:
        raise ScenarioError([f"cannot export {system.name!r} to {path}: {p}" for p in problems])

    members: list[tuple[str, bytes | Path]] = [(SSD_NAME, _serialise(ssd))]
    written: set[str] = set()
    for component in system.components:
        member = resources[component.name]
        if member not in written:
            members.append((member, fmu_data[component.name]))
            written.add(member)
        members.append((_ssv_member(component.name), ssv_texts[component.name]))

    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp_name, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name, data in members:
                info = zipfile.ZipInfo(name, date_time=_FIXED_ZIP_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = (stat.S_IFREG | 0o644) << 16
                zf.writestr(info, data.read_bytes() if isinstance(data, Path) else data)
        # mkstemp creates the file 0600; give the package the usual mode of a new file
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_name, 0o666 & ~umask)
        os.replace(tmp_name, path)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise
    return path


def _size_problems(infos: list[zipfile.ZipInfo]) -> list[tuple[str, str]]:
    """(member, problem) for an archive beyond the limits (MAX_MEMBERS, MAX_MEMBER_BYTES,
    MAX_TOTAL_BYTES, MAX_RATIO), from the sizes its directory declares; zipfile reads no more
    than a member's declared size."""
    out = []
    if len(infos) > MAX_MEMBERS:
        out.append(("archive", f"{len(infos)} members, more than the {MAX_MEMBERS} allowed"))
    total = 0
    for info in infos:
        total += info.file_size
        if info.file_size > MAX_MEMBER_BYTES:
            out.append((info.filename, f"{info.file_size} bytes uncompressed, more than the "
                        f"{MAX_MEMBER_BYTES} allowed for one member"))
        elif info.file_size > RATIO_CHECK_BYTES and info.file_size > MAX_RATIO * max(info.compress_size, 1):
            out.append((info.filename, f"compressed {info.file_size / max(info.compress_size, 1):.0f}:1"
                        f" ({info.compress_size} -> {info.file_size} bytes), more than the {MAX_RATIO:g}:1"
                        " allowed for members over "
                        f"{RATIO_CHECK_BYTES} bytes (a zip bomb?)"))
    if total > MAX_TOTAL_BYTES:
        out.append(("archive", f"{total} bytes uncompressed in all, more than the {MAX_TOTAL_BYTES} allowed"))
    return out


def _fmu_variables(component: Component, problems: list[str]) -> dict | None:
    """name -> fmpy ScalarVariable of the component's FMU, or None (problem recorded)."""
    from fmpy import read_model_description

    fmu = Path(component.fmu)
    if not fmu.is_file():
        problems.append(f"component {component.name!r}: FMU file {fmu} does not exist")
        return None
    try:
        md = read_model_description(str(fmu), validate=False)
    except Exception as exc:  # fmpy raises plain Exception/zip/XML errors
        problems.append(f"component {component.name!r}: cannot read {fmu}: {exc}")
        return None
    return {v.name: v for v in md.modelVariables}


def _content_key(data: bytes | Path | None, fmu: Path) -> object:
    if isinstance(data, bytes):
        import hashlib

        return hashlib.sha256(data).hexdigest()
    return Path(fmu).resolve()


def _resource_names(components: tuple[Component, ...],
                    data: dict[str, bytes | Path] | None = None) -> dict[str, str]:
    """Zip member of each component's FMU: resources/<file name>, made unique when two
    different contents share a name (then resources/<instance>/<file name>)."""
    data = data or {}
    by_name: dict[str, set] = {}
    for c in components:
        by_name.setdefault(Path(c.fmu).name, set()).add(_content_key(data.get(c.name), c.fmu))
    out = {}
    for c in components:
        name = Path(c.fmu).name
        if len(by_name[name]) == 1:
            out[c.name] = f"resources/{name}"
        else:
            out[c.name] = f"resources/{c.name}/{name}"
    return out


def _exported_fmu(component: Component, variables: dict, inputs: dict[str, ParameterValue],
                  problems: list[str]) -> bytes | Path:
    """The FMU to put in the package: its file unchanged, or, for an FMU that reads its start
    values from its model description (module docstring), a copy whose model description
    carries the component's parameters and ``inputs`` as start values."""
    from enoise_fmi.guard import ZERO_INPUTS_PARAMETER

    fmu = Path(component.fmu)
    if ZERO_INPUTS_PARAMETER not in variables:
        if inputs:
            problems.append(f"component {component.name!r}: its FMU {fmu.name} does not read "
                            "start values from its model description; input start values "
                            "cannot be exported")
        return fmu
    starts: dict[str, str] = {}
    values = dict(component.parameters)
    if inputs:
        values.setdefault(ZERO_INPUTS_PARAMETER, True)
    for name, value in inputs.items():
        var = variables.get(name)
        if var is None or var.causality != "input":
            problems.append(f"input start value {component.name}.{name}: its FMU has no input {name!r}")
            continue
        values[name] = value
    for name, value in values.items():
        var = variables.get(name)
        if var is None or _check_value(var.type, value):
            continue  # reported by _parameter_set
        starts[name] = _format_value(var.type, value)
    try:
        with zipfile.ZipFile(fmu) as zf:
            infos = zf.infolist()
            md = _with_starts(zf.read("modelDescription.xml"), starts)
            out = io.BytesIO()
            with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as dst:
                for info in infos:
                    dst.writestr(info, md if info.filename == "modelDescription.xml" else zf.read(info))
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError) as exc:
        problems.append(f"component {component.name!r}: cannot rewrite the start values of {fmu}: {exc}")
        return fmu
    return out.getvalue()


def _with_starts(md: bytes, starts: dict[str, str]) -> bytes:
    """FMI 2.0 ``modelDescription.xml`` with the ``start`` of the named variables replaced;
    every other byte of meaning kept (element order, attributes, whitespace)."""
    root = ET.fromstring(md)
    variables = root.find("ModelVariables")
    for sv in (variables if variables is not None else []):
        text = starts.get(sv.get("name"))
        typed = next(iter(sv), None)
        if text is not None and typed is not None:
            typed.set("start", text)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _ssv_member(instance: str) -> str:
    return f"resources/{instance}.ssv"


def _format_real(value: float) -> str:
    """xs:double lexical form that reads back to the same float (repr is round-trip exact)."""
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "INF" if value > 0 else "-INF"
    return repr(float(value))


def _format_value(type_name: str, value: ParameterValue) -> str:
    if type_name == "Real":
        return _format_real(float(value))
    if type_name == "Integer":
        return str(int(value))
    if type_name == "Boolean":
        return "true" if value else "false"
    return str(value)


def _check_value(type_name: str, value: object) -> str | None:
    """Why ``value`` cannot be given to an FMU variable of ``type_name`` (None if it can):
    orchestrator.validation.type_problem, for the types an SSV can hold (_TYPES)."""
    if type_name not in _TYPES:
        return f"FMU variable type {type_name} cannot be exported (only {', '.join(_TYPES)})"
    why = validation.type_problem(type_name, value)
    return None if why is None else f"{why}, got {type(value).__name__} {value!r}"


def _parameter_set(component: Component, variables: dict, problems: list[str]) -> ET.Element:
    root = ET.Element(
        "ssv:ParameterSet",
        {"xmlns:ssv": NS_SSV, "xmlns:ssc": NS_SSC, "version": "1.0", "name": PARAMETER_SET_NAME},
    )
    params = ET.SubElement(root, "ssv:Parameters")
    for name, value in component.parameters.items():
        var = variables.get(name)
        if var is None:
            problems.append(f"component {component.name!r}: its FMU has no variable {name!r}")
            continue
        why = _check_value(var.type, value)
        if why:
            problems.append(f"parameter {component.name}.{name} ({var.type}): {why}")
            continue
        p = ET.SubElement(params, "ssv:Parameter", {"name": name})
        ET.SubElement(p, f"ssv:{var.type}", {"value": _format_value(var.type, value)})
    return root


_KIND = {"input": "input", "output": "output", "parameter": "parameter",
         "calculatedParameter": "calculatedParameter"}


def _connectors(system: System, variables: dict) -> dict[str, list[str]]:
    """Variables that get an ssd:Connector, per instance, in first-use order: both ends of
    every connection, and the requested outputs and the stop condition when they are FMU
    outputs (so SSP tools that only record connectors show them)."""
    used: dict[str, list[str]] = {c.name: [] for c in system.components}

    def add(instance: str, var: str, only_outputs: bool = False) -> None:
        if instance not in used or var in used[instance]:
            return
        vars_ = variables.get(instance)
        if only_outputs and (vars_ is None or var not in vars_ or vars_[var].causality != "output"):
            return
        used[instance].append(var)

    for con in system.connections:
        add(con.source, con.source_variable)
        add(con.target, con.target_variable)
    named = list(system.settings.outputs) + list(stop_conditions(system.settings))
    for key in named:
        instance, _, var = key.partition(".")
        add(instance, var, only_outputs=True)
    return used


def _system_structure(system: System, variables: dict, resources: dict[str, str],
                      problems: list[str]) -> ET.Element:
    root = ET.Element(
        "ssd:SystemStructureDescription",
        {"xmlns:ssd": NS_SSD, "xmlns:ssc": NS_SSC, "xmlns:ssv": NS_SSV,
         "version": "1.0", "name": system.name, "generationTool": "E-NoiSE orchestrator.ssp"},
    )
    sys_el = ET.SubElement(root, "ssd:System", {"name": system.name})
    elements = ET.SubElement(sys_el, "ssd:Elements")
    names = [c.name for c in system.components]
    for dup in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"component name {dup!r} is used more than once")
    known = set(names)
    for con in system.connections + tuple(system.settings.cut):
        for inst in (con.source, con.target):
            if inst not in known:
                problems.append(f"connection {con}: no component named {inst!r}")
    named = list(system.settings.outputs) + list(stop_conditions(system.settings))
    for key in named:
        inst, _, var = key.partition(".")
        if inst not in known:
            problems.append(f"output {key!r}: no component named {inst!r}")
        elif variables.get(inst) is not None and var not in variables[inst]:
            problems.append(f"output {key!r}: the FMU of {inst!r} has no variable {var!r}")
    connectors = _connectors(system, variables)
    for component in system.components:
        if "." in component.name or not component.name:
            problems.append(f"component name {component.name!r} must be non-empty without '.'")
        comp_el = ET.SubElement(elements, "ssd:Component", {
            "name": component.name, "type": FMU_MIME, "source": quote(resources[component.name])})
        vars_ = variables.get(component.name)
        if connectors[component.name]:
            cons_el = ET.SubElement(comp_el, "ssd:Connectors")
            for var_name in connectors[component.name]:
                var = None if vars_ is None else vars_.get(var_name)
                if var is None:
                    if vars_ is not None:
                        problems.append(f"component {component.name!r}: its FMU has no "
                                        f"variable {var_name!r} (used in a connection)")
                    continue
                kind = _KIND.get(var.causality)
                if kind is None:
                    problems.append(f"{component.name}.{var_name}: causality {var.causality!r} "
                                    "cannot be an SSP connector (needs input/output/parameter)")
                    continue
                if var.type not in _TYPES:
                    problems.append(f"{component.name}.{var_name}: type {var.type} cannot be "
                                    f"exported (only {', '.join(_TYPES)})")
                    continue
                con_el = ET.SubElement(cons_el, "ssd:Connector", {"name": var_name, "kind": kind})
                ET.SubElement(con_el, f"ssc:{var.type}")
        bindings = ET.SubElement(comp_el, "ssd:ParameterBindings")
        ET.SubElement(bindings, "ssd:ParameterBinding", {
            "type": SSV_MIME, "source": quote(_ssv_member(component.name))})
    if system.connections:
        cons_el = ET.SubElement(sys_el, "ssd:Connections")
        for con in system.connections:
            ET.SubElement(cons_el, "ssd:Connection", _connection_attrs(con))
    s = system.settings
    experiment = ET.SubElement(root, "ssd:DefaultExperiment", {
        "startTime": _format_real(s.start), "stopTime": _format_real(s.stop)})
    annotations = ET.SubElement(experiment, "ssd:Annotations")
    annotation = ET.SubElement(annotations, "ssc:Annotation", {"type": ANNOTATION_TYPE})
    annotation.append(_settings_element(system, problems))
    return root


def _connection_attrs(con: Connection) -> dict[str, str]:
    return {"startElement": con.source, "startConnector": con.source_variable,
            "endElement": con.target, "endConnector": con.target_variable}


def _settings_element(system: System, problems: list[str]) -> ET.Element:
    s = system.settings
    attrs = {"xmlns:en": NS_ENOISE, "step": _format_real(s.step), "scheme": s.scheme}
    if s.stop_when is not None:
        attrs["stopWhen"] = s.stop_when
    el = ET.Element("en:Settings", attrs)
    for c in system.components:
        ET.SubElement(el, "en:StepMultiple", {"component": c.name, "value": str(c.step_multiple)})
    for con in s.cut:
        ET.SubElement(el, "en:Cut", _connection_attrs(con))
    for out in s.outputs:
        ET.SubElement(el, "en:Output", {"name": out})
    for f in dataclasses.fields(s):
        if f.name not in _SETTINGS_FIELDS:
            _encode_extra(el, "settings", f.name, getattr(s, f.name), problems)
    for c in system.components:
        for f in dataclasses.fields(c):
            if f.name not in _COMPONENT_FIELDS:
                _encode_extra(el, f"component:{c.name}", f.name, getattr(c, f.name), problems)
    return el


def _encode_extra(parent: ET.Element, owner: str, name: str, value: object,
                  problems: list[str]) -> None:
    """A dataclass field this module does not know by name: None, bool, int, float, str,
    Path or a tuple of str, written as <en:Field owner name type value>."""
    attrs = {"owner": owner, "name": name}
    if value is None:
        attrs["type"] = "None"
    elif isinstance(value, bool):
        attrs.update(type="Boolean", value=_format_value("Boolean", value))
    elif isinstance(value, int):
        attrs.update(type="Integer", value=str(value))
    elif isinstance(value, float):
        attrs.update(type="Real", value=_format_real(value))
    elif isinstance(value, str):
        attrs.update(type="String", value=value)
    elif isinstance(value, Path):
        attrs.update(type="Path", value=str(value))
    elif isinstance(value, tuple) and all(isinstance(v, str) for v in value):
        attrs["type"] = "StringTuple"
        field_el = ET.SubElement(parent, "en:Field", attrs)
        for v in value:
            ET.SubElement(field_el, "en:Item", {"value": v})
        return
    else:
        problems.append(f"{owner} field {name!r} = {value!r} has a type SSP export does not know")
        return
    ET.SubElement(parent, "en:Field", attrs)


def _serialise(root: ET.Element) -> bytes:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


# --------------------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------------------


def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


class _Problems:
    """Collects the problems of one package; each message names file and element."""

    def __init__(self, ssp: Path):
        self.ssp = ssp
        self.items: list[str] = []

    def add(self, member: str, where: str, what: str) -> None:
        self.items.append(f"{self.ssp}: {member}: {where}: {what}")

    def raise_if_any(self) -> None:
        if self.items:
            raise ScenarioError(self.items)


def _member_target(workdir: Path, name: str) -> Path | None:
    """Where zip member ``name`` lands under ``workdir``, or None if it would escape it."""
    if not name or name.startswith(("/", "\\")) or "\\" in name or ":" in name.split("/")[0]:
        return None
    parts = PurePosixPath(name).parts
    if any(p == ".." for p in parts):
        return None
    target = (workdir / Path(*parts)).resolve()
    return target if target.is_relative_to(workdir) else None


def _package_path(uri: str | None) -> str | None:
    """Relative path inside the package of a ``source`` URI, or None if it is not one."""
    if not uri:
        return None
    parts = urlsplit(uri)
    if parts.scheme or parts.netloc or parts.query or parts.fragment:
        return None
    rel = unquote(parts.path)
    pure = PurePosixPath(rel)
    if pure.is_absolute() or any(p == ".." for p in pure.parts) or not pure.parts:
        return None
    return str(pure)


def read_ssp(path: Path, workdir: Path) -> System:
    """Read an SSP 1.0 package into a :class:`System`, extracting it into ``workdir``.

    Component FMU paths point into ``workdir``; ``System.source`` is ``path``. Reads what :func:`write_ssp` writes and
    SSPs of other tools (single flat ``ssd:System`` of FMU components; the
    ``org.enoise.settings`` annotation is optional: without it the scheme is Jacobi, as in
    the masters that write SSPs, and the step is Settings' default).

    Raises
    ------
    ScenarioError
        With every problem found: not a zip, members escaping ``workdir`` (zip-slip),
        unparsable XML, missing or wrong elements and attributes, unknown components or
        connectors, parameter values that do not parse or do not fit the FMU variable.
    """
    path = Path(path)
    workdir = Path(workdir).resolve()
    problems = _Problems(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: SSP file does not exist")
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise ScenarioError(f"{path}: not an SSP (zip) archive: {exc}") from None
    with zf:
        infos = zf.infolist()
        for member, problem in _size_problems(infos):
            problems.add(member, "size", problem)
        problems.raise_if_any()
        for info in infos:
            mode = info.external_attr >> 16
            if _member_target(workdir, info.filename) is None:
                problems.add(info.filename, "zip member", "path escapes the working directory "
                             f"{workdir} (absolute, drive or '..' path)")
            elif stat.S_ISLNK(mode):
                problems.add(info.filename, "zip member", "symbolic links are not allowed")
        names = {i.filename for i in infos}
        if SSD_NAME not in names:
            problems.add(SSD_NAME, "archive", "missing (an SSP must hold SystemStructure.ssd)")
        problems.raise_if_any()
        workdir.mkdir(parents=True, exist_ok=True)
        for info in infos:
            target = _member_target(workdir, info.filename)
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            with zf.open(info) as src, open(target, "wb") as dst:
                shutil.copyfileobj(src, dst, 1 << 20)
    return _read_extracted(workdir, names, problems)


def _parse_xml(workdir: Path, member: str, problems: _Problems) -> ET.Element | None:
    try:
        return ET.parse(workdir / member).getroot()
    except ET.ParseError as exc:
        problems.add(member, "XML", f"not well-formed: {exc}")
    except OSError as exc:
        problems.add(member, "file", f"cannot be read: {exc}")
    return None


def _read_extracted(workdir: Path, names: set[str], problems: _Problems) -> System:
    root = _parse_xml(workdir, SSD_NAME, problems)
    problems.raise_if_any()
    m = SSD_NAME
    if root.tag != _q(NS_SSD, "SystemStructureDescription"):
        problems.add(m, f"root element <{root.tag}>",
                     f"must be ssd:SystemStructureDescription in namespace {NS_SSD}")
        problems.raise_if_any()
    if root.get("version") != "1.0":
        problems.add(m, "ssd:SystemStructureDescription",
                     f"version={root.get('version')!r}: only SSP version 1.0 is read")
    name = root.get("name")
    if not name:
        problems.add(m, "ssd:SystemStructureDescription", "attribute 'name' is required")
    sys_el = root.find(_q(NS_SSD, "System"))
    if sys_el is None:
        problems.add(m, "ssd:SystemStructureDescription", "has no ssd:System element")
        problems.raise_if_any()
    elements = sys_el.find(_q(NS_SSD, "Elements"))
    comp_els = [] if elements is None else list(elements)
    components: list[dict] = []
    connectors: dict[str, set[str]] = {}
    models_read: dict[str, validation.ModelInfo | None] = {}
    origins: dict[tuple[str, str], validation.Origin] = {}
    unreadable: set[str] = set()  # components already reported: their connections are not
    for el in comp_els:
        if el.tag != _q(NS_SSD, "Component"):
            problems.add(m, f"ssd:Elements/<{el.tag}>", "only ssd:Component elements are "
                         "supported (no nested systems or signal dictionaries)")
            continue
        comp = _read_component(workdir, names, el, problems)
        if comp is None:
            unreadable.add(el.get("name") or "")
            continue
        if comp["name"] in connectors:
            problems.add(m, f"ssd:Component name={comp['name']!r}", "name is used twice")
            continue
        connectors[comp["name"]] = comp.pop("connectors")
        models_read[comp["name"]] = comp.pop("model")
        origins.update(comp.pop("origins"))
        components.append(comp)
    if not components and not problems.items:
        problems.add(m, "ssd:System/ssd:Elements", "has no ssd:Component")

    connections = []
    cons_el = sys_el.find(_q(NS_SSD, "Connections"))
    for i, el in enumerate([] if cons_el is None else list(cons_el)):
        con = _read_connection(el, f"ssd:Connections/ssd:Connection[{i + 1}]", m, problems)
        if con is None:
            continue
        for inst, var in ((con.source, con.source_variable), (con.target, con.target_variable)):
            if inst in unreadable:
                continue  # its component's problem is reported once, above
            if inst not in connectors:
                problems.add(m, f"ssd:Connection {con}", f"no component named {inst!r}")
            elif var not in connectors[inst]:
                problems.add(m, f"ssd:Connection {con}",
                             f"component {inst!r} has no ssd:Connector {var!r}")
        connections.append(con)

    settings, multiples, extras = _read_experiment(root, m, problems)
    problems.raise_if_any()
    known = {c["name"] for c in components}
    stops = [v.strip() for v in (settings.get("stop_when") or "").split(",") if v.strip()]
    for key in list(settings.get("outputs", ())) + stops:
        if key.partition(".")[0] not in known:
            problems.add(m, f"en:Settings output/stopWhen {key!r}", "no such component")
    for con in settings.get("cut", ()):
        if con not in connections:
            problems.add(m, f"en:Cut {con}", "not one of the ssd:Connections")
    for inst in multiples:
        if inst not in known:
            problems.add(m, f"en:StepMultiple component={inst!r}", "no such component")
    for owner in extras:
        if owner.startswith("component:") and owner[len("component:"):] not in known:
            problems.add(m, f"en:Field owner={owner!r}", "no such component")
    problems.raise_if_any()
    built = []
    for comp in components:
        kwargs = dict(comp)
        kwargs["step_multiple"] = multiples.get(comp["name"], 1)
        kwargs.update(extras.get(f"component:{comp['name']}", {}))
        try:
            built.append(Component(**kwargs))
        except TypeError as exc:
            problems.add(m, f"en:Field owner='component:{comp['name']}'", str(exc))
    try:
        settings_obj = Settings(**settings, **extras.get("settings", {}))
    except TypeError as exc:
        problems.add(m, "en:Settings", str(exc))
    problems.raise_if_any()
    extra = {}
    if "source" in {f.name for f in dataclasses.fields(System)}:
        extra["source"] = problems.ssp  # where it was read from (run metadata)
    system = System(components=tuple(built), connections=tuple(connections),
                    settings=settings_obj, name=name, **extra)
    _validate(system, {k: v for k, v in models_read.items() if v is not None}, origins, problems)
    return system


def _validate(system: System, models: dict, origins: dict, problems: _Problems) -> None:
    """The one validation of a system (orchestrator.validation: parameters against the model
    descriptions' types, ranges and allowed values; connections; named outputs), each problem
    naming the member and element it came from."""
    labels = validation.Labels(connection=f"{SSD_NAME}: ssd:Connection", cut=f"{SSD_NAME}: en:Cut",
                               stop_when=f"{SSD_NAME}: en:Settings stopWhen",
                               progress=f"{SSD_NAME}: en:Field progress", outputs=f"{SSD_NAME}: en:Output",
                               instances={c.name: f"{SSD_NAME}: ssd:Component name={c.name!r}:"
                                          for c in system.components})
    problems.items += [f"{problems.ssp}: {p}" for p in validation.system_problems(system, models, origins, labels)]
    problems.raise_if_any()


def _read_component(workdir: Path, names: set[str], el: ET.Element,
                    problems: _Problems) -> dict | None:
    m = SSD_NAME
    name = el.get("name")
    where = f"ssd:Component name={name!r}"
    if not name:
        problems.add(m, "ssd:Component", "attribute 'name' is required")
        return None
    if "." in name:
        problems.add(m, where, "instance names must not contain '.'")
    ctype = el.get("type", FMU_MIME)
    if ctype != FMU_MIME:
        problems.add(m, where, f"type={ctype!r}: only FMUs ({FMU_MIME}) are supported")
        return None
    source = _package_path(el.get("source"))
    if source is None:
        problems.add(m, where, f"source={el.get('source')!r} must be a relative path inside "
                     "the package (no scheme, absolute path or '..')")
        return None
    if source not in names:
        problems.add(m, where, f"source {source!r} is not in the package")
        return None
    fmu = workdir / source
    try:
        model = validation.read_model(fmu)
    except validation.ModelReadError as exc:
        problems.add(source, where, str(exc))
        model = None
    variables = None if model is None else model.variables
    connectors: set[str] = set()
    cons_el = el.find(_q(NS_SSD, "Connectors"))
    for i, c in enumerate([] if cons_el is None else list(cons_el)):
        cname = c.get("name")
        cwhere = f"{where}/ssd:Connector[{i + 1}] name={cname!r}"
        if not cname:
            problems.add(m, cwhere, "attribute 'name' is required")
            continue
        if c.get("kind") not in ("input", "output", "parameter", "calculatedParameter", "inout"):
            problems.add(m, cwhere, f"kind={c.get('kind')!r} is not an SSP 1.0 connector kind")
        if variables is not None and cname not in variables:
            problems.add(m, cwhere, f"FMU {source} has no variable {cname!r}")
        connectors.add(cname)
    parameters: dict[str, ParameterValue] = {}
    labels: dict[str, str] = {}
    bind_el = el.find(_q(NS_SSD, "ParameterBindings"))
    for i, b in enumerate([] if bind_el is None else list(bind_el)):
        _read_binding(workdir, names, b, f"{where}/ssd:ParameterBinding[{i + 1}]",
                      parameters, problems, labels)
    # the values are checked with the whole system (_validate), named by their SSV parameter
    origins = {(name, p): validation.Origin(labels[p]) for p in parameters}
    return {"name": name, "fmu": fmu, "parameters": parameters, "connectors": connectors,
            "model": model, "origins": origins}


def _read_binding(workdir: Path, names: set[str], b: ET.Element, where: str,
                  parameters: dict, problems: _Problems, labels: dict) -> None:
    m = SSD_NAME
    if b.tag != _q(NS_SSD, "ParameterBinding"):
        problems.add(m, where, f"unexpected element <{b.tag}>")
        return
    btype = b.get("type", SSV_MIME)
    if btype != SSV_MIME:
        problems.add(m, where, f"type={btype!r}: only {SSV_MIME} is supported")
        return
    if b.get("prefix"):
        problems.add(m, where, "attribute 'prefix' is not supported")
    inline = b.find(_q(NS_SSD, "ParameterValues"))
    if inline is not None:
        pset = inline.find(_q(NS_SSV, "ParameterSet"))
        member = m
        if pset is None:
            problems.add(m, where, "ssd:ParameterValues holds no ssv:ParameterSet")
            return
    else:
        member = _package_path(b.get("source"))
        if member is None:
            problems.add(m, where, f"source={b.get('source')!r} must be a relative path inside "
                         "the package")
            return
        if member not in names:
            problems.add(m, where, f"source {member!r} is not in the package")
            return
        pset = _parse_xml(workdir, member, problems)
        if pset is None:
            return
        if pset.tag != _q(NS_SSV, "ParameterSet"):
            problems.add(member, f"root element <{pset.tag}>",
                         f"must be ssv:ParameterSet in namespace {NS_SSV}")
            return
    params_el = pset.find(_q(NS_SSV, "Parameters"))
    if params_el is None:
        problems.add(member, "ssv:ParameterSet", "has no ssv:Parameters element")
        return
    for j, p in enumerate(params_el):
        pname = p.get("name")
        pwhere = f"ssv:Parameter[{j + 1}] name={pname!r}"
        if p.tag != _q(NS_SSV, "Parameter") or not pname:
            problems.add(member, pwhere, "must be an ssv:Parameter with a name")
            continue
        typed = [c for c in p if c.tag in {_q(NS_SSV, t) for t in _TYPES}]
        if len(typed) != 1:
            problems.add(member, pwhere, f"needs exactly one of ssv:{', ssv:'.join(_TYPES)}")
            continue
        type_name = typed[0].tag.split("}")[1]
        text = typed[0].get("value")
        if text is None:
            problems.add(member, f"{pwhere}/ssv:{type_name}", "attribute 'value' is required")
            continue
        try:
            value = _parse_value(type_name, text)
        except ValueError as exc:
            problems.add(member, f"{pwhere}/ssv:{type_name}", f"value={text!r}: {exc}")
            continue
        if pname in parameters:
            problems.add(member, pwhere, "parameter is bound twice")
        parameters[pname] = value
        labels[pname] = f"{member}: {pwhere}"


def _parse_value(type_name: str, text: str) -> ParameterValue:
    """xs:double / xs:int / xs:boolean / xs:string lexical forms to Python values."""
    if type_name == "Real":
        t = text.strip()
        special = {"INF": math.inf, "-INF": -math.inf, "+INF": math.inf, "NaN": math.nan}
        if t in special:
            return special[t]
        if t.lower() in ("inf", "-inf", "+inf", "nan", "infinity", "-infinity"):
            raise ValueError("xs:double writes INF, -INF, NaN")
        return float(t)
    if type_name == "Integer":
        value = int(text.strip())
        if not _INT32[0] <= value <= _INT32[1]:
            raise ValueError("outside the 32-bit range of an FMI Integer")
        return value
    if type_name == "Boolean":
        t = text.strip()
        if t in ("true", "1"):
            return True
        if t in ("false", "0"):
            return False
        raise ValueError("xs:boolean is true, false, 1 or 0")
    return text


def _read_connection(el: ET.Element, where: str, member: str, problems: _Problems,
                     tag: str = _q(NS_SSD, "Connection")) -> Connection | None:
    if el.tag != tag:
        problems.add(member, where, f"unexpected element <{el.tag}>")
        return None
    attrs = {k: el.get(k) for k in ("startElement", "startConnector", "endElement", "endConnector")}
    missing = [k for k, v in attrs.items() if not v]
    if missing:
        problems.add(member, where, f"needs attribute(s) {', '.join(missing)} (connections to "
                     "the system's own connectors are not supported)")
        return None
    if any(c.tag != _q(NS_SSD, "ConnectionGeometry") and c.tag != _q(NS_SSD, "Annotations")
           for c in el):
        problems.add(member, where, "transformations on connections are not supported")
    return Connection(attrs["startElement"], attrs["startConnector"],
                      attrs["endElement"], attrs["endConnector"])


def _read_real_attr(el: ET.Element, attr: str, where: str, problems: _Problems) -> float | None:
    text = el.get(attr)
    if text is None:
        return None
    try:
        value = _parse_value("Real", text)
    except ValueError:
        problems.add(SSD_NAME, where, f"{attr}={text!r} is not a number")
        return None
    if not math.isfinite(value):
        problems.add(SSD_NAME, where, f"{attr}={text!r} must be finite")
        return None
    return value


def _read_experiment(root: ET.Element, m: str, problems: _Problems):
    """Settings keyword arguments, step multiples and generic extra fields."""
    settings: dict = {"scheme": "jacobi"}
    multiples: dict[str, int] = {}
    extras: dict[str, dict] = {}
    exp = root.find(_q(NS_SSD, "DefaultExperiment"))
    if exp is None:
        return settings, multiples, extras
    for attr, key in (("startTime", "start"), ("stopTime", "stop")):
        value = _read_real_attr(exp, attr, "ssd:DefaultExperiment", problems)
        if value is not None:
            settings[key] = value
    en = None
    for ann in exp.iterfind(f"{_q(NS_SSD, 'Annotations')}/{_q(NS_SSC, 'Annotation')}"):
        if ann.get("type") == ANNOTATION_TYPE:
            en = ann.find(_q(NS_ENOISE, "Settings"))
            if en is None:
                problems.add(m, f"ssc:Annotation type={ANNOTATION_TYPE!r}", "has no en:Settings")
    if en is None:
        return settings, multiples, extras
    where = "en:Settings"
    step = _read_real_attr(en, "step", where, problems)
    if step is not None:
        settings["step"] = step
    scheme = en.get("scheme", "jacobi")
    if scheme not in ("gauss-seidel", "jacobi"):
        problems.add(m, where, f"scheme={scheme!r}: allowed 'gauss-seidel' or 'jacobi'")
    settings["scheme"] = scheme
    if en.get("stopWhen") is not None:
        settings["stop_when"] = en.get("stopWhen")
    cut, outputs = [], []
    for i, child in enumerate(en):
        cwhere = f"{where}/{child.tag.split('}')[-1]}[{i + 1}]"
        if child.tag == _q(NS_ENOISE, "StepMultiple"):
            inst, text = child.get("component"), child.get("value", "")
            try:
                value = int(text)
                if value < 1:
                    raise ValueError
            except ValueError:
                problems.add(m, cwhere, f"value={text!r} must be an integer >= 1")
                continue
            if not inst:
                problems.add(m, cwhere, "attribute 'component' is required")
                continue
            multiples[inst] = value
        elif child.tag == _q(NS_ENOISE, "Cut"):
            con = _read_connection(child, cwhere, m, problems, tag=child.tag)
            if con is not None:
                cut.append(con)
        elif child.tag == _q(NS_ENOISE, "Output"):
            if not child.get("name"):
                problems.add(m, cwhere, "attribute 'name' is required")
                continue
            outputs.append(child.get("name"))
        elif child.tag == _q(NS_ENOISE, "Field"):
            owner, fname = child.get("owner"), child.get("name")
            try:
                value = _decode_extra(child)
            except ValueError as exc:
                problems.add(m, cwhere, str(exc))
                continue
            if not owner or not fname:
                problems.add(m, cwhere, "attributes 'owner' and 'name' are required")
                continue
            extras.setdefault(owner, {})[fname] = value
        else:
            problems.add(m, cwhere, f"unknown element <{child.tag}>")
    settings["cut"] = tuple(cut)
    settings["outputs"] = tuple(outputs)
    return settings, multiples, extras


def _decode_extra(el: ET.Element) -> object:
    ftype, text = el.get("type"), el.get("value")
    if ftype == "None":
        return None
    if ftype == "StringTuple":
        return tuple(item.get("value", "") for item in el)
    if ftype == "Path":
        if text is None:
            raise ValueError("attribute 'value' is required")
        return Path(text)
    if ftype in _TYPES:
        if text is None:
            raise ValueError("attribute 'value' is required")
        return _parse_value(ftype, text)
    raise ValueError(f"type={ftype!r} is not one of None, Real, Integer, Boolean, String, "
                     "Path, StringTuple")
