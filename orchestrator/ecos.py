"""Run an SSP package in Ecos, the C++ SSP 1.0 co-simulation master of PyPI ``ecospy``.

Used to check that an SSP written by :func:`orchestrator.ssp.write_ssp` runs in another master
and that our Jacobi scheme reproduces it (tests/orchestrator/test_ecos.py).

What Ecos does (ecospy 0.7, read from its package and the Ecos sources ``ssp_loader.cpp``,
``ssp.cpp``): it loads ``SystemStructure.ssd`` by the literal ``ssd:``/``ssc:``/``ssv:`` element
names, registers every component's bound ParameterSet under the set's ``name`` and applies it
only when that name is passed to ``init``; in ``init`` every FMU enters initialisation mode,
then, in as many rounds as there are FMUs, Ecos sets the inputs, reads the outputs and copies
them along the connections, still in initialisation mode (our FMUs compute their outputs
then, ``initial="calculated"``), then every FMU leaves initialisation mode and the
post-initialisation outputs are copied into the connected inputs before the first step; it
steps all FMUs with a fixed step in Jacobi fashion; its time is accumulated (``t += h``); it
does not stop on an fmi2Fatal or fmi2Discard status. Its shared library needs ``libtbb.so.12`` (PyPI
``tbb``) on the loader path, so it must be set before the process starts: Ecos runs here in a
child Python process (:func:`ecos_environment`), which also keeps a crash of the C++ side or of
an FMU out of the caller's process. The ``ecos`` command-line program additionally needs
``LD_PRELOAD`` of the shared libpython (pythonfmu binaries leave the Python C-API unresolved,
and the CLI is no Python host) and a ``PYTHONPATH`` holding pythonfmu, numpy and scipy; the
wheel ships it without its run bit (:func:`ecos_binary` restores it). It stops on accumulated
time, so it is given ``stop = n h + h/2`` (:func:`run_ecos_cli`).

Recorded: every connected output and every requested output (``settings.outputs``,
``settings.stop_when``) of the SSP, keyed ``"instance.variable"`` like
:class:`orchestrator.master.RunResult`, plus ``"time"``; sampled after initialisation and after
every step. Runs end at ``stop`` or, when the SSP names ``stop_when``, after the step at which
one of its Boolean outputs turns true (already after initialisation: no step), as
:func:`orchestrator.master.simulate` does.

The child writes its results after fmi2Terminate and before Ecos frees the instances, and
reports both stages on stderr; it ends with ``os._exit`` (no interpreter shutdown with the
pythonfmu libraries loaded, PythonFMU https://github.com/NTNU-IHB/PythonFMU/issues/228).  A
child died once with SIGSEGV in a full test-suite run, with no output (the stage is unknown;
not in 3 of 3 reruns of the same case).  The stage reports tell the two cases apart: a crash
while Ecos frees the instances after a complete run returns the complete results with a
RuntimeWarning naming the crash; a crash at any earlier stage is a CouplingError showing the
last stage reached.
"""

from __future__ import annotations

import csv
import importlib.metadata
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
import sysconfig
import warnings
from pathlib import Path

import numpy as np

from enoise.errors import CouplingError, ScenarioError
from orchestrator.system import stop_conditions

__all__ = [
    "run_ecos",
    "run_ecos_cli",
    "recorded_variables",
    "ecos_environment",
    "ecos_binary",
    "libtbb_dir",
    "libpython_path",
]

_PROJECT_ROOT = Path(__file__).resolve().parent.parent
_DTYPES = {"Real": np.float64, "Integer": np.int64, "Boolean": np.bool_, "String": np.str_}


# --------------------------------------------------------------------------------------
# environment
# --------------------------------------------------------------------------------------


def libtbb_dir() -> Path:
    """Directory holding ``libtbb.so.12`` (PyPI ``tbb`` installs it under ``<prefix>/lib``)."""
    candidates: list[Path] = []
    try:
        for f in importlib.metadata.distribution("tbb").files or []:
            if Path(str(f)).name == "libtbb.so.12":
                candidates.append(Path(f.locate()).resolve().parent)
    except importlib.metadata.PackageNotFoundError:
        pass  # tbb is not installed as a package: the other candidate folders remain
    for base in (sys.prefix, sys.base_prefix, sysconfig.get_config_var("LIBDIR") or ""):
        if base:
            candidates.append(Path(base) / "lib")
            candidates.append(Path(base))
    candidates += [Path("/usr/lib/x86_64-linux-gnu"), Path("/usr/lib"), Path("/usr/local/lib")]
    for d in candidates:
        if (d / "libtbb.so.12").exists():
            return d
    raise CouplingError("libtbb.so.12 not found (Ecos needs it): install PyPI 'tbb' "
                        f"(looked in {', '.join(str(c) for c in candidates)})")


def libpython_path() -> Path:
    """The shared libpython of this interpreter (for ``LD_PRELOAD`` of the Ecos CLI)."""
    libdir = sysconfig.get_config_var("LIBDIR")
    names = [sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY")]
    dirs = [d for d in (libdir, os.path.join(sys.base_prefix, "lib")) if d]
    for d in dirs:
        for n in names:
            if n and ".so" in n:
                p = Path(d) / n
                if p.exists():
                    return p.resolve()
    raise CouplingError(f"no shared libpython found (looked for {names} in {dirs}); this "
                        "Python was built without --enable-shared, the Ecos CLI cannot host "
                        "pythonfmu FMUs")


def _ecospy_dir() -> Path:
    spec = importlib.util.find_spec("ecospy")  # does not import it (that needs libtbb loaded)
    if spec is None or spec.origin is None:
        raise CouplingError("PyPI package 'ecospy' is not installed (pip install ecospy tbb)")
    return Path(spec.origin).parent


def ecos_binary(name: str = "ecos") -> Path:
    """Path of an Ecos program from the ecospy wheel (``ecos``, ``proxyfmu``) with its run
    bit set: wheels do not keep file modes, so it is restored here when missing."""
    path = _ecospy_dir() / "binaries" / name
    if not path.is_file():
        raise CouplingError(f"ecospy has no {name} program at {path}")
    if not os.access(path, os.X_OK):
        try:
            path.chmod(path.stat().st_mode | 0o111)
        except OSError as exc:
            raise CouplingError(f"{path} is not executable and chmod failed: {exc}") from exc
    return path


def ecos_environment(preload_python: bool = False) -> dict[str, str]:
    """Environment for a process that runs Ecos: ``LD_LIBRARY_PATH`` with libtbb's directory,
    ``PYTHONPATH`` with this project and this interpreter's import path (pythonfmu, numpy,
    scipy for the FMUs' embedded Python), and with ``preload_python`` the ``LD_PRELOAD`` of
    the shared libpython that a non-Python host (the ``ecos`` CLI) needs."""
    env = dict(os.environ)
    ld = [str(libtbb_dir())]
    if env.get("LD_LIBRARY_PATH"):
        ld.append(env["LD_LIBRARY_PATH"])
    env["LD_LIBRARY_PATH"] = os.pathsep.join(ld)
    paths = [str(_PROJECT_ROOT)] + [p for p in sys.path if p and os.path.isdir(p)]
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    if preload_python:
        pre = [str(libpython_path())]
        if env.get("LD_PRELOAD"):
            pre.append(env["LD_PRELOAD"])
        env["LD_PRELOAD"] = " ".join(pre)
    else:
        env.pop("LD_PRELOAD", None)
    return env


# --------------------------------------------------------------------------------------
# what to record
# --------------------------------------------------------------------------------------


def recorded_variables(system, extra: tuple[str, ...] = ()) -> list[tuple[str, str]]:
    """``("instance.variable", FMI type)`` of every connected output and every requested
    output of ``system`` (an :class:`orchestrator.system.System`) and of ``extra``, in
    first-use order."""
    from fmpy import read_model_description

    types: dict[str, dict[str, str]] = {}
    for c in system.components:
        md = read_model_description(str(c.fmu), validate=False)
        types[c.name] = {v.name: v.type for v in md.modelVariables}
    keys = [f"{con.source}.{con.source_variable}" for con in system.connections]
    keys += list(system.settings.outputs)
    keys += list(stop_conditions(system.settings))
    if system.settings.progress:
        keys.append(system.settings.progress)
    keys += list(extra)
    out, problems = [], []
    for key in dict.fromkeys(keys):
        inst, _, var = key.partition(".")
        t = types.get(inst, {}).get(var)
        if t not in _DTYPES:
            problems.append(f"cannot record {key!r}: " + (
                "no such variable" if t is None else f"type {t} is not Real/Integer/Boolean/String"))
            continue
        out.append((key, t))
    if problems:
        raise ScenarioError(problems)
    return out


def _step_count(start: float, stop: float, step: float) -> int:
    if not (step > 0 and math.isfinite(step) and math.isfinite(stop) and stop > start):
        raise ScenarioError(f"Ecos run needs step > 0 and stop > start (start={start}, "
                            f"stop={stop}, step={step})")
    n = round((stop - start) / step)
    if n < 1 or abs(start + n * step - stop) > 1e-9 * max(abs(stop), step):
        raise ScenarioError(f"stop - start = {stop - start} s is not a whole number of steps "
                            f"of {step} s")
    return n


def _prepare(ssp_path: Path, workdir: Path):
    from orchestrator.ssp import PARAMETER_SET_NAME, read_ssp

    ssp_path = Path(ssp_path).resolve()
    workdir = Path(workdir).resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    system = read_ssp(ssp_path, workdir / "ssp")
    multi = [c.name for c in system.components if c.step_multiple != 1]
    if multi:
        raise ScenarioError(f"{ssp_path}: Ecos steps every FMU at the one communication step; "
                            f"step multiples of {', '.join(multi)} cannot be run in it")
    if system.settings.start != 0.0:
        raise ScenarioError(f"{ssp_path}: start time {system.settings.start} s: Ecos 0.7 passes "
                            "the start time to fmi2SetupExperiment but keeps its own clock at 0 "
                            "(simulation::init), so only runs starting at 0 s agree")
    # output files FMUs write (String parameters *result_path/*output_path) land in the Ecos
    # process's working directory, workdir; values that would leave it are refused
    from orchestrator.master import OUTPUT_PATH_SUFFIXES, safe_result_path

    problems = []
    for c in system.components:
        for name, value in c.parameters.items():
            if isinstance(value, str) and value and name.endswith(OUTPUT_PATH_SUFFIXES):
                try:
                    safe_result_path(workdir, value)
                except ScenarioError as exc:
                    problems += [f"{ssp_path}: {c.name}.{name}: {p}" for p in exc.problems]
    if problems:
        raise ScenarioError(problems)
    has_parameters = any(c.parameters for c in system.components)
    return ssp_path, workdir, system, (PARAMETER_SET_NAME if has_parameters else None)


# --------------------------------------------------------------------------------------
# the ecospy run (child process)
# --------------------------------------------------------------------------------------


def run_ecos(ssp_path: Path, stop: float, step: float, workdir: Path,
             timeout: float = 600.0, record: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Run the SSP in Ecos (through ecospy, in a child Python process) and return the
    recorded arrays by ``"instance.variable"`` and ``"time"`` [s].

    ``stop`` [s] and ``step`` [s] are the run's stop time and communication step (the start
    time is the SSP's and must be 0: Ecos 0.7 keeps its clock at 0 whatever ``init`` gets).
    Ecos runs with ``workdir`` as its working directory: output files named by String
    parameters ``*result_path``/``*output_path`` are written there and may not leave it. ``workdir`` receives the extracted package, the run specification
    and the result file. The SSP's ParameterSet is applied at ``init``. ``record``: more
    ``"instance.variable"`` names to record (e.g. the outputs of a package without our
    annotation, which names none).

    Raises
    ------
    ScenarioError
        Malformed SSP, step multiples, start time not 0, stop not a whole number of steps,
        an output-file parameter that leaves ``workdir``.
    CouplingError
        Ecos or an FMU failed (message holds the child's error output), or timed out.
    """
    ssp_path, workdir, system, parameter_set = _prepare(ssp_path, workdir)
    start = system.settings.start
    n_steps = _step_count(start, stop, step)
    variables = recorded_variables(system, tuple(record))
    stops = stop_conditions(system.settings)
    spec = {
        "ssp": str(ssp_path), "start": start, "step": step, "n_steps": n_steps,
        "parameter_set": parameter_set,
        "variables": [[key, _identifier(key), t] for key, t in variables],
        "stop_when": [_identifier(v) for v in stops],
        "result": str(workdir / "ecos_result.npz"),
    }
    spec_path = workdir / "ecos_run.json"
    spec_path.write_text(json.dumps(spec, indent=1))
    result = Path(spec["result"])
    result.unlink(missing_ok=True)
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "orchestrator.ecos", str(spec_path)],
            env=ecos_environment(), cwd=workdir, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        raise CouplingError(f"Ecos run of {ssp_path} did not finish in {timeout} s") from exc
    if proc.returncode != 0 and result.exists() and TERMINATED in proc.stderr and FREED not in proc.stderr:
        # the run was complete and its results written; the process died freeing the
        # instances (module docstring): the results stand, the crash is reported
        warnings.warn(f"Ecos run of {ssp_path}: the process died with exit {proc.returncode} while "
                      "freeing the FMU instances, after fmi2Terminate and after the results were "
                      "written; the results are complete", RuntimeWarning, stacklevel=2)
    elif proc.returncode != 0 or not result.exists():
        raise CouplingError(f"Ecos run of {ssp_path} failed (exit {proc.returncode}):\n"
                            f"{_tail(proc.stderr)}{_tail(proc.stdout)}")
    with np.load(result) as data:
        return {k: data[k] for k in data.files}


def _identifier(key: str) -> str:
    inst, _, var = key.partition(".")
    return f"{inst}::{var}"


def _tail(text: str, n: int = 40) -> str:
    lines = text.strip().splitlines()
    return "\n".join(lines[-n:]) + ("\n" if lines else "")


def _worker(spec_path: Path) -> None:
    """Child process: run the specified Ecos simulation and write the recorded arrays."""
    spec = json.loads(Path(spec_path).read_text())
    from ecospy import EcosLib, EcosSimulation

    EcosLib.set_log_level("warn")
    getters = {"Real": "get_real", "Integer": "get_integer", "Boolean": "get_bool",
               "String": "get_string"}
    sim = EcosSimulation(step_size=spec["step"], ssp_path=spec["ssp"])
    try:
        if not sim.init(spec["start"], spec["parameter_set"]):
            raise RuntimeError(f"Ecos init failed: {EcosLib.get_last_error()}")
        reads = [(key, getattr(sim, getters[t])) for key, _, t in spec["variables"]]
        idents = [ident for _, ident, _ in spec["variables"]]
        columns: dict[str, list] = {key: [] for key, _, _ in spec["variables"]}
        times = []

        def sample() -> None:
            times.append(sim.get_time())
            for (key, get), ident in zip(reads, idents):
                columns[key].append(get(ident))

        def stop_now() -> bool:
            return any(sim.get_bool(v) for v in spec["stop_when"])

        _stage("initialised")
        sample()
        if not stop_now():
            for _ in range(spec["n_steps"]):
                sim.step(1)
                sample()
                if stop_now():
                    break
        sim.terminate()
        _stage(TERMINATED)
        arrays = {"time": np.asarray(times, dtype=np.float64)}
        for key, _, t in spec["variables"]:
            arrays[key] = np.asarray(columns[key], dtype=_DTYPES[t])
        tmp = Path(spec["result"]).with_suffix(".tmp.npz")
        np.savez(tmp, **arrays)
        os.replace(tmp, spec["result"])
    finally:
        sim.free()
    _stage(FREED)
    sys.stdout.flush()
    os._exit(0)   # no interpreter shutdown with pythonfmu libraries loaded (module docstring)


#: Stages the Ecos child reports on stderr (the parent tells a crash while the FMUs are freed,
#: after a complete run, from one before).
TERMINATED, FREED = "ecos child: terminated, results written", "ecos child: instances freed"


def _stage(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------------------
# the ecos command-line program
# --------------------------------------------------------------------------------------


def run_ecos_cli(ssp_path: Path, stop: float, step: float, workdir: Path,
                 timeout: float = 600.0) -> dict[str, np.ndarray]:
    """Run the SSP with the ``ecos simulate`` command-line program and return its CSV
    columns by ``"instance.variable"`` (every non-String variable it logs) and ``"time"``.

    Two limits of the CLI (ecospy 0.7.2): it applies no ParameterSet (it has no option to
    name one), so it runs the FMUs' start values; and its CSV holds six decimals. It shows
    that the package loads and steps in Ecos's own program; agreement to 1e-9 is checked with
    :func:`run_ecos`. It stops on accumulated time, so it is passed
    ``stop = start + n h + h/2``.
    """
    ssp_path, workdir, system, _ = _prepare(ssp_path, workdir)
    start = system.settings.start
    n_steps = _step_count(start, stop, step)
    out_dir = workdir / "ecos_cli"
    if out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir()
    cmd = [str(ecos_binary("ecos")), "simulate", "--path", str(ssp_path),
           "--startTime", repr(start), "--stopTime", repr(start + n_steps * step + step / 2),
           "--stepSize", repr(step), "--noParallel", "-l", "warn"]
    try:
        proc = subprocess.run(cmd, env=ecos_environment(preload_python=True), cwd=out_dir,
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        raise CouplingError(f"ecos CLI run of {ssp_path} did not finish in {timeout} s") from exc
    csvs = sorted(out_dir.rglob("*.csv"))
    if proc.returncode != 0 or not csvs:
        raise CouplingError(f"ecos CLI run of {ssp_path} failed (exit {proc.returncode}, "
                            f"{len(csvs)} CSV files):\n{_tail(proc.stderr)}{_tail(proc.stdout)}")
    with open(csvs[0], newline="") as fh:
        rows = [r for r in csv.reader(fh, skipinitialspace=True) if r]
    out: dict[str, np.ndarray] = {}
    for j, head in enumerate(rows[0]):
        name, _, kind = head.strip().partition("[")
        if name == "iterations" or kind.startswith("STR"):
            continue
        key = "time" if name == "time" else name.replace("::", ".", 1)
        out[key] = np.array([float(r[j]) for r in rows[1:]], dtype=np.float64)
    return out


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m orchestrator.ecos RUN_SPEC.json  (internal: run_ecos' child)")
    _worker(Path(sys.argv[1]))
