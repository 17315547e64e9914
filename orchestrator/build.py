"""Build FMUs from the pythonfmu scripts in ``fmus/`` (and ``fmus/demo/``).

``build_fmu(script)`` runs ``pythonfmu build`` (in a subprocess, so the build's imports never
leak into the calling process), bundling the whole ``enoise`` package (with ``enoise/data``)
into the FMU's ``resources/``, then post-processes ``modelDescription.xml``:

- ``UnitDefinitions`` and a ``unit`` on every Real variable, from the slave class's
  ``units: dict[str, str]`` class attribute (every variable must have a unit entry, ``""``
  for strings and Booleans, and a ``description``; the build fails listing each one missing);
- a correct ``ModelStructure``: ``Outputs`` (one entry per output) and ``InitialUnknowns``
  (outputs with ``initial`` ``calculated``/``approx``, as FMI 2.0 section 2.2.8 requires;
  pythonfmu 0.7 writes ``Outputs`` only);

then validates the result with ``fmpy.validation.validate_fmu``; any problem fails the build
with every problem listed (:class:`BuildError`). An FMU is rebuilt only when the SHA-256 of its
script, the ``enoise`` sources, this module and the pythonfmu version changed; the hash is
stored next to the FMU as ``<Name>.sources.sha256``. Builds are serialised per FMU with a lock
file and the FMU is replaced atomically, so concurrent test sessions can share ``build/fmus``.

Where FMUs are built by default (:func:`default_build_dir`, never the working folder):
``$ENOISE_BUILD_DIR`` when set; else ``build/fmus`` in the source tree when it is writable (a
checkout or an editable install); else the per-user cache
``$XDG_CACHE_HOME/enoise/<version>/fmus`` (``~/.cache`` when unset).

pythonfmu 0.7 notes (checked in its builder/fmi2slave source): a variable with
``initial="exact"`` (and every input and parameter) gets its ``start`` from the attribute's
value when the model description is generated, so set the attribute before registering;
outputs with ``initial="calculated"`` get no start (FMI forbids one) and must be listed in
``InitialUnknowns``, which this post-processing does.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import math
import os
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from enoise.constants import FOOT, KNOT
from enoise.errors import EnoiseError
from enoise_fmi.ranges import ranges_of
from enoise.results import write_text_atomic

from .signals import temporary_folder

__all__ = ["BuildError", "build_fmu", "build_fmu3", "build_all", "source_hash", "default_build_dir",
           "PROJECT_ROOT", "FMU_DIR", "DEMO_DIR"]

#: Root of the source tree (holds enoise/, fmus/, orchestrator/).
PROJECT_ROOT = Path(__file__).resolve().parents[1]
#: Physics FMU scripts.
FMU_DIR = PROJECT_ROOT / "fmus"
#: Demonstration FMU scripts (the master's test system).
DEMO_DIR = FMU_DIR / "demo"
ENOISE_DIR = PROJECT_ROOT / "enoise"
#: FMI glue the FMU scripts import (bundled next to ``enoise`` in every FMU's resources).
FMI_SUPPORT_DIR = PROJECT_ROOT / "enoise_fmi"


def default_build_dir() -> Path:
    """The folder FMUs are built into when none is given (see the module docstring)."""
    if os.environ.get("ENOISE_BUILD_DIR"):
        return Path(os.environ["ENOISE_BUILD_DIR"]).resolve()
    in_tree = PROJECT_ROOT / "build" / "fmus"
    probe = next((p for p in (in_tree, *in_tree.parents) if p.exists()), PROJECT_ROOT)
    if probe.is_dir() and os.access(probe, os.W_OK) and (PROJECT_ROOT / "pyproject.toml").is_file():
        return in_tree
    from enoise import __version__

    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(cache) / "enoise" / __version__ / "fmus"


class BuildError(EnoiseError):
    """An FMU could not be built; ``problems`` lists everything found."""

    def __init__(self, script: Path, problems: list[str]):
        self.script = Path(script)
        self.problems = list(problems)
        super().__init__(f"building {script} failed:\n" + "\n".join(f"  - {p}" for p in self.problems))


# SI base-unit exponents of the unit strings used by the FMUs (FMI 2.0 section 2.2.2, BaseUnit).
_BASE_UNITS: dict[str, dict[str, str]] = {
    "m": {"m": "1"},
    "s": {"s": "1"},
    "kg": {"kg": "1"},
    "K": {"K": "1"},
    "rad": {"rad": "1"},
    "Hz": {"s": "-1"},
    "m/s": {"m": "1", "s": "-1"},
    "m/s2": {"m": "1", "s": "-2"},
    "rad/s": {"rad": "1", "s": "-1"},
    "rad/s2": {"rad": "1", "s": "-2"},
    "N": {"kg": "1", "m": "1", "s": "-2"},
    "N/m": {"kg": "1", "s": "-2"},
    "N.s/m": {"kg": "1", "s": "-1"},
    "N.m": {"kg": "1", "m": "2", "s": "-2"},
    "J": {"kg": "1", "m": "2", "s": "-2"},
    "W": {"kg": "1", "m": "2", "s": "-3"},
    "Pa": {"kg": "1", "m": "-1", "s": "-2"},
    "Pa.s/m2": {"kg": "1", "m": "-3", "s": "-1"},
    "kg/s": {"kg": "1", "s": "-1"},
    "kg/m3": {"kg": "1", "m": "-3"},
    "kg.m2": {"kg": "1", "m": "2"},
    "kg.m2/s": {"kg": "1", "m": "2", "s": "-1"},
    "m2": {"m": "2"},
    "m2.s": {"m": "2", "s": "1"},
    "m3": {"m": "3"},
    "J/(kg.K)": {"m": "2", "s": "-2", "K": "-1"},
    "%": {"factor": "0.01"},
    "1": {},
}


#: Display units (FMI 2.0 section 2.2.2, DisplayUnit: display = factor * value + offset) by
#: SI unit. 1 kt = 1852/3600 m/s, 1 ft = 0.3048 m (exact, international definitions).
_DISPLAY_UNITS: dict[str, tuple[str, float, float]] = {
    "rad": ("deg", 180.0 / math.pi, 0.0),
    "rad/s": ("deg/s", 180.0 / math.pi, 0.0),
    "m/s": ("kt", 1.0 / KNOT, 0.0),
    "m": ("ft", 1.0 / FOOT, 0.0),
    "K": ("degC", 1.0, -273.15),
}

#: Shared SimpleTypes (TypeDefinitions) by SI unit: (type name, quantity, display unit or None).
#: Airspeeds show in kt and heights in ft; other speeds and lengths stay SI on display.
_TYPES_BY_UNIT: dict[str, tuple[str, str, str | None]] = {
    "rad": ("Angle", "Angle", "deg"), "rad/s": ("AngularVelocity", "AngularVelocity", "deg/s"),
    "m/s": ("Velocity", "Velocity", None), "m": ("Length", "Length", None),
    "K": ("Temperature", "ThermodynamicTemperature", None), "Pa": ("Pressure", "Pressure", None),
    "N": ("Force", "Force", None), "kg": ("Mass", "Mass", None), "s": ("Time", "Time", None),
    "Hz": ("Frequency", "Frequency", None), "kg/s": ("MassFlowRate", "MassFlowRate", None),
    "kg/m3": ("Density", "Density", None), "m2": ("Area", "Area", None),
    "dB": ("SoundLevel", "SoundPressureLevel", None), "%": ("Percent", "Percent", None),
    "m/s2": ("Acceleration", "Acceleration", None),
}
_AIRSPEEDS = ("V_t", "V_cas", "V_t0", "V_cas_climb", "wind", "wind_10m")
_HEIGHTS = ("h", "altitude", "h0", "h_final", "receiver_height")
_SPECIAL_TYPES = {"Airspeed": ("Velocity", "m/s", "kt"), "Height": ("Length", "m", "ft")}

#: DefaultExperiment (start, stop, step) [s] of the physics FMUs: a take-off to the default
#: t_max at the scenarios' communication steps.
DEFAULT_EXPERIMENTS: dict[str, tuple[float, float, float]] = {
    "F16Flight": (0.0, 300.0, 0.05),
    "F100Engine": (0.0, 300.0, 0.05),
    "JetNoise": (0.0, 300.0, 0.1),
}


def _declared_type(name: str, unit: str) -> str | None:
    if unit == "m/s" and name in _AIRSPEEDS:
        return "Airspeed"
    if unit == "m" and name in _HEIGHTS:
        return "Height"
    entry = _TYPES_BY_UNIT.get(unit)
    return entry[0] if entry else None


def _simple_type(name: str, unit: str) -> tuple[str, str, str | None] | None:
    """(type name, quantity, display unit or None) of the shared SimpleType of a Real
    variable, or None when its unit has none."""
    type_name = _declared_type(name, unit)
    if type_name is None:
        return None
    if type_name in _SPECIAL_TYPES:
        quantity, _, shown = _SPECIAL_TYPES[type_name]
    else:
        _, quantity, shown = _TYPES_BY_UNIT[unit]
    return type_name, quantity, shown


def _unit_definitions(used: list[str]) -> ET.Element:
    """``UnitDefinitions`` of the units ``used``: BaseUnit exponents and DisplayUnit (same
    element layout in FMI 2.0 section 2.2.2 and FMI 3.0 section 2.4.3)."""
    unit_defs = ET.Element("UnitDefinitions")
    for u in used:
        unit_el = ET.SubElement(unit_defs, "Unit", name=u)
        base = _BASE_UNITS.get(u)
        if base:
            ET.SubElement(unit_el, "BaseUnit", base)
        if u in _DISPLAY_UNITS:
            shown, factor, offset = _DISPLAY_UNITS[u]
            ET.SubElement(unit_el, "DisplayUnit", name=shown, factor=repr(factor), offset=repr(offset))
    return unit_defs


def _tree_files(root: Path) -> list[Path]:
    return sorted(
        p for p in root.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo")
    )


def source_hash(script: Path) -> str:
    """SHA-256 (hex) of the script, every enoise source/data file, this module and pythonfmu's version."""
    import pythonfmu

    h = hashlib.sha256()
    h.update(f"pythonfmu {pythonfmu.__version__}\n".encode())
    for path in ([Path(script).resolve(), Path(__file__).resolve()] + _tree_files(ENOISE_DIR)
                 + _tree_files(FMI_SUPPORT_DIR)):
        rel = path.relative_to(PROJECT_ROOT) if path.is_relative_to(PROJECT_ROOT) else path
        h.update(str(rel).encode() + b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def _slave_class_info(script: Path) -> tuple[dict[str, str], str, bool]:
    """Import the script under a private module name; return (units dict, class name, whether
    the class is an ``enoise_fmi.guard.GuardedSlave``, which saves its whole state)."""
    name = script.stem
    spec = importlib.util.spec_from_file_location(f"_enoise_build_{name}", script)
    if spec is None or spec.loader is None:
        raise BuildError(script, [f"cannot import {script}"])
    module = importlib.util.module_from_spec(spec)
    added = str(PROJECT_ROOT) not in sys.path
    if added:
        sys.path.insert(0, str(PROJECT_ROOT))
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # the script itself is broken: report, don't crash the CLI
        raise BuildError(script, [f"importing {script.name} raised {type(exc).__name__}: {exc}"]) from exc
    finally:
        if added:
            sys.path.remove(str(PROJECT_ROOT))
    cls = getattr(module, name, None)
    if cls is None:
        raise BuildError(script, [f"{script.name} must define a class {name} (same name as the file)"])
    units = getattr(cls, "units", None)
    if not isinstance(units, dict):
        raise BuildError(script, [f"class {name} has no class attribute units: dict[str, str]"])
    return dict(units), name, any(base.__name__ == "GuardedSlave" for base in cls.__mro__)


def _postprocess(md_xml: bytes, units: dict[str, str], script: Path) -> bytes:
    """Add UnitDefinitions/unit and a correct ModelStructure; raise BuildError listing problems."""
    root = ET.fromstring(md_xml)
    problems: list[str] = []
    variables = root.find("ModelVariables")
    svs = list(variables) if variables is not None else []
    names = [sv.get("name") for sv in svs]
    for sv in svs:
        name = sv.get("name")
        if not (sv.get("description") or "").strip():
            problems.append(f"variable {name!r} has no description")
        if name not in units:
            problems.append(f"variable {name!r} has no entry in the class's units dict")
        elif sv.find("Real") is None and units[name] not in ("", "1"):
            problems.append(
                f"variable {name!r} is not Real; its units entry must be '' (string/Boolean) or '1' (integer),"
                f" not {units[name]!r}"
            )
    for extra in sorted(set(units) - set(names)):
        problems.append(f"units dict names {extra!r}, which is not a registered variable")
    if problems:
        raise BuildError(script, problems)

    # UnitDefinitions (after CoSimulation, before TypeDefinitions/LogCategories: FMI 2.0 schema order)
    for old in root.findall("UnitDefinitions"):
        root.remove(old)
    used = sorted({units[sv.get("name")] for sv in svs if sv.find("Real") is not None and units[sv.get("name")]})
    if used:
        unit_defs = _unit_definitions(used)
        children = list(root)
        pos = max((i for i, c in enumerate(children) if c.tag in ("ModelExchange", "CoSimulation")), default=-1)
        root.insert(pos + 1, unit_defs)
    for sv in svs:
        real = sv.find("Real")
        if real is not None and units[sv.get("name")]:
            real.set("unit", units[sv.get("name")])

    # TypeDefinitions: one SimpleType per quantity used, shared by the variables of that unit
    for old in root.findall("TypeDefinitions"):
        root.remove(old)
    declared: dict[str, tuple[str, str, str | None]] = {}
    for sv in svs:
        real = sv.find("Real")
        if real is None or not units[sv.get("name")]:
            continue
        unit = units[sv.get("name")]
        found = _simple_type(sv.get("name"), unit)
        if found is None:
            continue
        type_name, quantity, shown = found
        declared[type_name] = (quantity, unit, shown)
        real.set("declaredType", type_name)
        if shown:
            real.set("displayUnit", shown)
    if declared:
        type_defs = ET.Element("TypeDefinitions")
        for type_name, (quantity, unit, shown) in sorted(declared.items()):
            simple = ET.SubElement(type_defs, "SimpleType", name=type_name)
            attrs = {"quantity": quantity, "unit": unit}
            if shown:
                attrs["displayUnit"] = shown
            ET.SubElement(simple, "Real", attrs)
        children = list(root)
        pos = max((i for i, c in enumerate(children) if c.tag in ("ModelExchange", "CoSimulation", "UnitDefinitions")), default=-1)
        root.insert(pos + 1, type_defs)

    # DefaultExperiment (schema order: after LogCategories, before ModelVariables)
    if script.stem in DEFAULT_EXPERIMENTS and root.find("DefaultExperiment") is None:
        start, stop, step = DEFAULT_EXPERIMENTS[script.stem]
        exp = ET.Element("DefaultExperiment", startTime=repr(start), stopTime=repr(stop), stepSize=repr(step))
        root.insert(list(root).index(root.find("ModelVariables")), exp)

    # min/max of parameters and inputs from the table the FMU checks them against
    limits = ranges_of(script.stem)
    for sv in svs:
        real = sv.find("Real")
        if real is not None and sv.get("name") in limits and sv.get("causality") in ("parameter", "input"):
            lo, hi = limits[sv.get("name")]
            real.set("min", repr(float(lo)))
            real.set("max", repr(float(hi)))

    # Outputs are computed by the FMU at initialisation: initial="calculated" and no start
    # (FMI 2.0 section 2.2.7), so that a master reads them after (or, in initialisation mode,
    # from) the FMU's computation, never a placeholder start value.
    for sv in svs:
        if sv.get("causality") == "output":
            sv.set("initial", "calculated")
            for type_el in sv:
                type_el.attrib.pop("start", None)

    # ModelStructure: Outputs and InitialUnknowns (indices are 1-based ModelVariables positions)
    for old in root.findall("ModelStructure"):
        root.remove(old)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [(i + 1, sv) for i, sv in enumerate(svs) if sv.get("causality") == "output"]
    if outputs:
        out_el = ET.SubElement(structure, "Outputs")
        for index, _ in outputs:
            ET.SubElement(out_el, "Unknown", index=str(index))
    initial_unknowns = []
    for index, sv in outputs:
        initial = sv.get("initial") or "calculated"  # FMI 2.0 default for output
        if initial in ("calculated", "approx"):
            initial_unknowns.append(index)
    for i, sv in enumerate(svs):
        if sv.get("causality") == "calculatedParameter":
            initial_unknowns.append(i + 1)
    if initial_unknowns:
        iu_el = ET.SubElement(structure, "InitialUnknowns")
        for index in sorted(initial_unknowns):
            ET.SubElement(iu_el, "Unknown", index=str(index))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


_FMI3_FLOATS = ("Float64", "Float32")


def _postprocess3(md_xml: bytes, units: dict[str, str], script: Path) -> bytes:
    """The FMI 3.0 model description of pythonfmu3 completed like the FMI 2.0 one of
    :func:`_postprocess`, from the same tables: UnitDefinitions (BaseUnit, DisplayUnit), a
    ``unit`` on every Float64 variable, TypeDefinitions (``Float64Type``, FMI 3.0 section
    2.4.4) with ``declaredType``/``displayUnit``, DefaultExperiment, and ``min``/``max`` of
    parameters and inputs from :mod:`enoise_fmi.ranges`. FMI 3.0 schema order (section 2.4.1):
    CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories, DefaultExperiment,
    ModelVariables, ModelStructure. ``units``: the FMI 2.0 slave class's dict; the facade's
    ``time`` variable is in s. Raises BuildError for a variable without a unit entry."""
    root = ET.fromstring(md_xml)
    variables = root.find("ModelVariables")
    svs = list(variables) if variables is not None else []
    units = {**units, "time": "s"}
    missing = [sv.get("name") for sv in svs if sv.get("name") not in units]
    if missing:
        raise BuildError(script, [f"FMI 3.0 variable {n!r} has no entry in the class's units dict" for n in missing])
    for old in root.findall("UnitDefinitions") + root.findall("TypeDefinitions") + root.findall("DefaultExperiment"):
        root.remove(old)
    floats = [sv for sv in svs if sv.tag in _FMI3_FLOATS and units[sv.get("name")]]
    declared: dict[str, tuple[str, str, str | None]] = {}
    limits = ranges_of(script.stem)
    for sv in floats:
        name, unit = sv.get("name"), units[sv.get("name")]
        sv.set("unit", unit)
        found = _simple_type(name, unit)
        if found is not None:
            type_name, quantity, shown = found
            declared[type_name] = (quantity, unit, shown)
            sv.set("declaredType", type_name)
            if shown:
                sv.set("displayUnit", shown)
        if name in limits and sv.get("causality") in ("parameter", "input"):
            lo, hi = limits[name]
            sv.set("min", repr(float(lo)))
            sv.set("max", repr(float(hi)))

    def insert_after(element: ET.Element, tags: tuple[str, ...]) -> None:
        children = list(root)
        pos = max((i for i, c in enumerate(children) if c.tag in tags), default=-1)
        root.insert(pos + 1, element)

    interfaces = ("ModelExchange", "CoSimulation", "ScheduledExecution")
    used = sorted({units[sv.get("name")] for sv in floats})
    if used:
        insert_after(_unit_definitions(used), interfaces)
    if declared:
        type_defs = ET.Element("TypeDefinitions")
        for type_name, (quantity, unit, shown) in sorted(declared.items()):
            attrs = {"name": type_name, "quantity": quantity, "unit": unit}
            if shown:
                attrs["displayUnit"] = shown
            ET.SubElement(type_defs, "Float64Type", attrs)
        insert_after(type_defs, interfaces + ("UnitDefinitions",))
    if script.stem in DEFAULT_EXPERIMENTS:
        start, stop, step = DEFAULT_EXPERIMENTS[script.stem]
        exp = ET.Element("DefaultExperiment", startTime=repr(start), stopTime=repr(stop), stepSize=repr(step))
        insert_after(exp, interfaces + ("UnitDefinitions", "TypeDefinitions", "LogCategories"))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _rewrite_zip(fmu: Path, new_md: bytes, dest: Path) -> None:
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            data = new_md if info.filename == "modelDescription.xml" else src.read(info.filename)
            dst.writestr(info, data)


@contextlib.contextmanager
def _lock(path: Path):
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _pythonfmu_build(script: Path, work: Path, state: bool = False) -> Path:
    """Run ``pythonfmu build -f script -d work enoise enoise_fmi`` in a subprocess (with
    ``state``: ``--handle-state --serialize-state``); return the FMU path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(PROJECT_ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    cmd = [sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(work), str(ENOISE_DIR),
           str(FMI_SUPPORT_DIR)] + (["--handle-state", "--serialize-state"] if state else [])
    proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
    fmu = work / f"{script.stem}.fmu"
    if proc.returncode != 0 or not fmu.is_file():
        lines = (proc.stderr or proc.stdout or "").strip().splitlines()
        raise BuildError(script, [f"pythonfmu build exited with {proc.returncode}:"] + lines[-15:])
    return fmu


def build_fmu(script: Path, out_dir: Path | None = None) -> Path:
    """Build ``script`` (a pythonfmu slave script) into ``out_dir/<Name>.fmu``; return its path.

    Rebuilds only if the stored source hash differs from :func:`source_hash`. Raises
    :class:`BuildError` listing every problem (missing unit/description, pythonfmu failure,
    fmpy validation problems).
    """
    from fmpy.validation import validate_fmu

    script = Path(script).resolve()
    if not script.is_file():
        raise BuildError(script, [f"script {script} does not exist"])
    out_dir = Path(out_dir if out_dir is not None else default_build_dir()).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    name = script.stem
    target = out_dir / f"{name}.fmu"
    hash_file = out_dir / f"{name}.sources.sha256"
    with _lock(out_dir / f".{name}.lock"):
        digest = source_hash(script)
        if target.is_file() and hash_file.is_file() and hash_file.read_text().strip() == digest:
            return target
        units, _, guarded = _slave_class_info(script)
        with temporary_folder(f".build-{name}-", dir=out_dir) as work:
            raw = _pythonfmu_build(script, work, state=guarded)
            with zipfile.ZipFile(raw) as z:
                md = z.read("modelDescription.xml")
                names = z.namelist()
                if not any(n.startswith("resources/enoise/data/") or n == "resources/enoise/__init__.py"
                           for n in names):
                    raise BuildError(script, ["the enoise package was not bundled into resources/"])
                if "resources/enoise_fmi/guard.py" not in names:
                    raise BuildError(script, ["the enoise_fmi package was not bundled into resources/"])
            new_md = _postprocess(md, units, script)
            final_tmp = work / f"{name}.post.fmu"
            _rewrite_zip(raw, new_md, final_tmp)
            problems = validate_fmu(str(final_tmp))
            if problems:
                raise BuildError(script, [f"fmpy validation: {p}" for p in problems])
            os.replace(final_tmp, target)
        write_text_atomic(hash_file, digest + "\n")
    return target


_FMI3_SCRIPT = """\
# Generated by orchestrator.build: the FMI 3.0 facade of the FMI 2.0 slave {name} (_fmi2_{name}).
from enoise_fmi.fmi3 import Fmi3Adapter as Fmi3Slave
from _fmi2_{name} import {name} as _Fmi2Model


class {name}(Fmi3Slave):
    inner_class = _Fmi2Model
"""


def build_fmu3(script: Path, out_dir: Path | None = None) -> Path:
    """Build the FMI 3.0 version of ``script`` (a physics FMU script) with pythonfmu3 into
    ``out_dir/fmi3/<Name>.fmu`` (:mod:`enoise_fmi.fmi3`: the same slave class behind an FMI
    3.0 facade), its model description completed by :func:`_postprocess3` (units, display
    units, types, min/max, DefaultExperiment, as the FMI 2.0 build); rebuilt only when the
    sources changed. Raises :class:`BuildError`."""
    import shutil

    from fmpy.validation import validate_fmu

    script = Path(script).resolve()
    if not script.is_file():
        raise BuildError(script, [f"script {script} does not exist"])
    if importlib.util.find_spec("pythonfmu3") is None:
        raise BuildError(script, ["the FMI 3.0 build needs PyPI 'pythonfmu3' (pip install pythonfmu3)"])
    name = script.stem
    out_dir = Path(out_dir if out_dir is not None else default_build_dir()).resolve() / "fmi3"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{name}.fmu"
    hash_file = out_dir / f"{name}.sources.sha256"
    with _lock(out_dir / f".{name}.lock"):
        digest = source_hash(script)
        if target.is_file() and hash_file.is_file() and hash_file.read_text().strip() == digest:
            return target
        units, _, _ = _slave_class_info(script)
        with temporary_folder(f".build3-{name}-", dir=out_dir) as work:
            src = work / "src"
            src.mkdir()
            inner = src / f"_fmi2_{name}.py"
            shutil.copy2(script, inner)
            # the facade's module name differs from the FMI 2.0 script's: a process that also
            # hosts the FMI 2.0 build would otherwise import that module for both
            facade = src / f"{name}_fmi3.py"
            facade.write_text(_FMI3_SCRIPT.format(name=name))
            env = dict(os.environ)
            env["PYTHONPATH"] = os.pathsep.join([str(src), str(PROJECT_ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
            env["PYTHONDONTWRITEBYTECODE"] = "1"
            cmd = [sys.executable, "-m", "pythonfmu3", "build", "-f", str(facade), "-d", str(work),
                   str(ENOISE_DIR), str(FMI_SUPPORT_DIR), str(inner)]
            proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
            fmu = work / f"{name}.fmu"
            if proc.returncode != 0 or not fmu.is_file():
                lines = (proc.stderr or proc.stdout or "").strip().splitlines()
                raise BuildError(script, [f"pythonfmu3 build exited with {proc.returncode}:"] + lines[-15:])
            with zipfile.ZipFile(fmu) as z:
                md = z.read("modelDescription.xml")
            final = work / f"{name}.post.fmu"
            _rewrite_zip(fmu, _postprocess3(md, units, script), final)
            problems = validate_fmu(str(final))
            if problems:
                raise BuildError(script, [f"fmpy validation: {p}" for p in problems])
            os.replace(final, target)
        write_text_atomic(hash_file, digest + "\n")
    return target


def physics_scripts() -> list[Path]:
    """The physics FMU scripts ``fmus/*.py`` (not ``__init__.py``)."""
    return sorted(p for p in FMU_DIR.glob("*.py") if p.name != "__init__.py")


def demo_scripts() -> list[Path]:
    """The demonstration FMU scripts ``fmus/demo/*.py``."""
    return sorted(p for p in DEMO_DIR.glob("*.py") if p.name != "__init__.py")


def build_all(out_dir: Path | None = None, demo: bool = False, fmi: int = 2) -> dict[str, Path]:
    """Build every ``fmus/*.py`` (and with ``demo=True`` also ``fmus/demo/*.py``).

    Returns FMU name -> path. Builds every script even if one fails, then raises one
    :class:`BuildError` listing the problems of all failed scripts.
    """
    scripts = physics_scripts() + (demo_scripts() if demo and fmi == 2 else [])
    built: dict[str, Path] = {}
    failures: list[str] = []
    for script in scripts:
        try:
            built[script.stem] = build_fmu(script, out_dir) if fmi == 2 else build_fmu3(script, out_dir)
        except BuildError as exc:
            failures.extend(f"{script.name}: {p}" for p in exc.problems)
    if failures:
        raise BuildError(FMU_DIR, failures)
    return built

