"""Helpers of the coupled tests: scenario files run on the real FMUs, one worker process each.

``run_scenario_cases(built_fmu, scenario, cases, base, workers, timeout)``: ``scenario`` is a file under
``scenarios/``; ``cases`` maps a label to edits of the scenario's base system,
``{"flight.V_cas_climb": 300 * KT, "noise.grid_spacing": 400.0, "settings.scheme": "jacobi"}``
(SI values; ``settings.*`` replace fields of :class:`orchestrator.system.Settings`).  Every
case runs in its own fresh worker process (``orchestrator.master.run_cases``; pythonfmu FMUs
must not be loaded and freed repeatedly in one process: PythonFMU bug reports
https://github.com/NTNU-IHB/PythonFMU/issues/213 and /228), two at a time, and comes back as
a :class:`CoupledRun` with the time series and the noise result file.  The FMUs are the test
session's (``built_fmu`` of tests/conftest.py).
"""

from __future__ import annotations

import dataclasses
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from enoise.constants import KT

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


@dataclass
class CoupledRun:
    """One finished case: ``result`` (RunResult), ``ts`` (name -> array, incl. "time"),
    ``noise`` (the JetNoise .npz as a dict, or None), ``result_dir``."""

    label: str
    result: object
    ts: dict
    noise: dict | None
    result_dir: Path

    def __getitem__(self, name: str) -> np.ndarray:
        return self.ts[name]


def edited_system(system, edits: dict):
    """The system with component parameters and settings replaced (see module docstring)."""
    settings = system.settings
    comps = {c.name: dict(c.parameters) for c in system.components}
    multiples = {}
    for key, value in edits.items():
        inst, _, name = key.partition(".")
        if inst == "settings":
            settings = dataclasses.replace(settings, **{name: value})
        elif name == "step_multiple":
            multiples[inst] = int(value)
        else:
            comps[inst][name] = value
    components = tuple(
        dataclasses.replace(c, parameters=comps[c.name], step_multiple=multiples.get(c.name, c.step_multiple))
        for c in system.components
    )
    return dataclasses.replace(system, components=components, settings=settings)


def load(built_fmu, scenario: str):
    from orchestrator.scenario import load_scenario_file

    return load_scenario_file(SCENARIOS / scenario, fmu_resolver=built_fmu)


def run_scenario_cases(built_fmu, scenario: str | dict[str, str], cases: dict[str, dict], base: Path,
                       workers: int = 2, timeout: float = 900.0) -> dict[str, CoupledRun]:
    """Run each case (label -> edits) of ``scenario`` (a file under scenarios/, or a dict
    label -> file) in its own worker process, results in ``base/<label>``; the files are read
    back at once (``run.files`` lists what was written)."""
    from orchestrator.master import run_cases

    labels = list(cases)
    files = scenario if isinstance(scenario, dict) else {k: scenario for k in labels}
    loaded = {f: load(built_fmu, f) for f in set(files.values())}
    systems = [edited_system(loaded[files[k]].system, cases[k]) for k in labels]
    dirs = [base / k for k in labels]
    results = run_cases(systems, dirs, workers=workers, timeout=timeout)
    out = {}
    for label, res, d in zip(labels, results, dirs):
        ts = {"time": res.time, **res.values}
        noise = None
        if (d / "noise.npz").is_file():
            with np.load(d / "noise.npz") as z:
                noise = {k: z[k] for k in z.files}
        run = CoupledRun(label, res, ts, noise, d)
        run.files = sorted(p.name for p in d.iterdir()) if d.is_dir() else []
        out[label] = run
    return out


#: Coarse receiver grid of the default-suite take-offs (the scenario's own grid is 100 m).
COARSE = {"noise.grid_spacing": 400.0}
#: The procedure's own end: 10 s of level flight after the re-trim (the shipped scenario
#: flies on until the footprint is complete; the "complete" case below runs it so).
SHORT = {**COARSE, "flight.level_duration": 10.0, "settings.stop_when": "flight.finished"}
#: The default suite's take-off cases (scenarios/takeoff.toml with these edits), run once.
TAKEOFF_CASES = {
    "engine": dict(SHORT),
    "table": {**SHORT, "flight.thrust_source": "table"},
    "jacobi": {**SHORT, "settings.scheme": "jacobi"},
    "kcas350": {**SHORT, "flight.V_cas_climb": 350.0 * KT},
}


#: The study's take-off cases of the default suite, each flown until its footprint is
#: complete (the shipped scenario's end), on coarse grids (tests/coupled/test_study_takeoff.py,
#: test_noise_sources_coupled.py).
STUDY_CASES = {
    "retrim": {"noise.grid_spacing": 250.0},
    "jet_only": {"noise.grid_spacing": 250.0, "noise.sources": "jet_mixing"},
    "one_way": {"noise.grid_spacing": 250.0},
    "cutback040": {"noise.grid_spacing": 250.0, "flight.throttle_climb": 0.40},
    "steady_engine": {**SHORT, "engine.transient": False, "flight.level_duration": 60.0},
}
#: The study's cases of the slow tier (``pytest -m slow``): the level-off and climb-speed
#: variants, whose trends the slow studies of tests/coupled/test_studies_slow.py also cover.
SLOW_STUDY_CASES = {
    "capture": {"noise.grid_spacing": 250.0, "flight.level_off": "capture"},
    "kcas300": {"noise.grid_spacing": 500.0, "flight.V_cas_climb": 300.0 * KT},
    "kcas300_headwind": {"noise.grid_spacing": 500.0, "flight.V_cas_climb": 300.0 * KT,
                         "flight.wind_10m": 15.0},
}


def _scenario_file(label: str) -> str:
    return "takeoff_one_way.toml" if label == "one_way" else "takeoff.toml"


@pytest.fixture(scope="session")
def coupled_runs(built_fmu):
    """The STUDY_CASES and TAKEOFF_CASES in one pool of two worker processes (the long
    complete-footprint runs first), once per session."""
    cases = {**STUDY_CASES, **TAKEOFF_CASES}
    base = Path(tempfile.mkdtemp(prefix="enoise-coupled-"))
    yield run_scenario_cases(built_fmu, {k: _scenario_file(k) for k in cases}, cases, base,
                             timeout=1800.0)
    shutil.rmtree(base, ignore_errors=True)


@pytest.fixture(scope="session")
def study_runs(coupled_runs):
    """The STUDY_CASES (label -> CoupledRun)."""
    return {k: coupled_runs[k] for k in STUDY_CASES}


@pytest.fixture(scope="session")
def takeoff_runs(coupled_runs):
    """The TAKEOFF_CASES (label -> CoupledRun)."""
    return {k: coupled_runs[k] for k in TAKEOFF_CASES}


@pytest.fixture(scope="session")
def slow_study_runs(built_fmu):
    """The SLOW_STUDY_CASES, two worker processes at a time, once per session."""
    base = Path(tempfile.mkdtemp(prefix="enoise-study-slow-"))
    yield run_scenario_cases(built_fmu, {k: _scenario_file(k) for k in SLOW_STUDY_CASES},
                             SLOW_STUDY_CASES, base, timeout=1800.0)
    shutil.rmtree(base, ignore_errors=True)


def takeoff_events(run: CoupledRun) -> dict:
    """Figures of a take-off time series: lift-off (first sample off the ground) time,
    distance, KCAS; start of the constant-CAS climb (phase 5) and of the level-off (the
    re-trim, phase 7, or a capture, phase 6), time, distance and height."""
    t, x, h = run["time"], run["flight.x"], run["flight.h"]
    phase, ground = run["flight.phase"], run["flight.on_ground"]
    i_lof = int(np.argmax(ground < 0.5))
    i5 = int(np.argmax(phase >= 5))
    i6 = int(np.argmax(phase >= 6))
    return {
        "t_lof": t[i_lof], "x_lof": x[i_lof], "kcas_lof": run["flight.V_cas"][i_lof] / KT,
        "t_cas": t[i5], "x_cas": x[i5], "h_cas": h[i5],
        "t_level": t[i6], "x_level": x[i6], "h_level": h[i6],
    }
