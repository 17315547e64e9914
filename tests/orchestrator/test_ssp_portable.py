"""An exported package gives our run in a master that ignores the E-NoiSE annotation.

Reference: our master (Jacobi) on the scenario, which stops when ``flight.finished`` turns
true; against Ecos (ecospy 0.7.2) on the exported package with the ``org.enoise.settings``
annotation removed, run to the package's ``ssd:DefaultExperiment`` stopTime, as any SSP 1.0
master does. Same tolerances as tests/orchestrator/test_ecos_takeoff.py (1e-6 relative on
flight and engine outputs, 0.05 dB on noise levels); the number of samples must be equal.
The take-off is cut short by ``t_max = 3 s`` (finished turns true at t_max) to keep the test fast.
"""

from __future__ import annotations

import dataclasses
import re
import zipfile
from pathlib import Path
from types import SimpleNamespace
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from orchestrator.ecos import run_ecos
from orchestrator.master import run_cases
from orchestrator.portable import stop_condition_closure, stop_time_for_export
from orchestrator.scenario import load_scenario
from orchestrator.ssp import write_ssp
from tests.orchestrator.test_ecos_takeoff import _compare

ROOT = Path(__file__).resolve().parents[2]


def _short_takeoff(tmp_path: Path) -> Path:
    text = (ROOT / "scenarios" / "takeoff.toml").read_text()
    text = text.replace('scheme = "gauss-seidel"', 'scheme = "jacobi"')
    text = re.sub(r"^step_multiple = .*$", "", text, flags=re.M)
    text = re.sub(r"^t_max = .*$", "t_max = 3.0", text, flags=re.M).replace("grid_spacing = 100.0", "grid_spacing = 4000.0")
    path = tmp_path / "short_takeoff.toml"
    path.write_text(text)
    return path


def _strip_annotation(src: Path, dst: Path) -> float:
    """Copy the package without the E-NoiSE annotation; return its DefaultExperiment stopTime."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == "SystemStructure.ssd":
                data = re.sub(rb"<ssd:Annotations>.*?</ssd:Annotations>", b"", data, flags=re.S)
                root = ET.fromstring(data)
                exp = root.find("{http://ssp-standard.org/SSP1/SystemStructureDescription}DefaultExperiment")
                stop = float(exp.get("stopTime"))
            zout.writestr(info, data)
    return stop


@pytest.mark.ecos
def test_package_stop_time_reproduces_our_run_without_the_annotation(built_fmu, tmp_path):
    """export: the stop conditions' closure (flight, engine, and noise for
    noise.footprint_complete) is run, the time finished turns
    true (3 s) becomes the DefaultExperiment stopTime; Ecos on the package stripped of our
    annotation then gives our run: same samples, same values."""
    system = load_scenario(_short_takeoff(tmp_path), fmu_resolver=built_fmu)
    assert stop_condition_closure(system) == ["flight", "engine", "noise"]
    stop = stop_time_for_export(system)
    assert stop == pytest.approx(3.0, abs=1e-12)
    exported = dataclasses.replace(system, settings=dataclasses.replace(system.settings, stop=stop))
    ssp = write_ssp(exported, tmp_path / "t.ssp")
    plain = tmp_path / "plain.ssp"
    assert _strip_annotation(ssp, plain) == stop
    ours = run_cases([system], [tmp_path / "ours"], timeout=300)[0]
    assert ours.status == "done" and "became true" in ours.message, ours.message
    ecos = run_ecos(plain, stop, system.settings.step, tmp_path / "ecos", timeout=300)
    assert len(ecos["time"]) == len(ours.time) == 61
    shared = {k: v for k, v in ours.values.items() if k in ecos}
    assert {"flight.x", "engine.thrust", "flight.p_amb"} <= set(shared)
    failures, _ = _compare(ecos, SimpleNamespace(time=ours.time, values=shared))
    assert not failures, failures


# --- the exported stop time with the scenario's own scheme ---------------------------------
# takeoff.toml runs Gauss-Seidel with the noise FMU at twice the communication step
# (step_multiple noise = 2); the stop time is found with that scheme (stop_time_for_export).
# Ecos (and fmpy) step every FMU at one step in Jacobi fashion, so they can only meet our run
# at that stop time up to the scheme's and the noise step's differences. Checked here: Ecos on
# the package stripped of our annotation ends at our run's last sample (equal sample count),
# for flight.finished at t_max (which no scheme moves) the condition turns true in Ecos's run
# within one communication step of the stop time, the observers' LA,max at the end agree within DB_TOL = 0.05 dB, and their SEL within
# DB_TOL or, when an observer has heard the aircraft only for a time T, within the share of
# one noise step m h of that exposure, 10 lg(1 + m h / T) dB (SEL = 10 lg of the A-weighted
# exposure summed over emission steps: the first and last steps are where a step of 0.1 s
# and one of 0.05 s sum different intervals; after 1.7 s of sound that is 0.25 dB, after 70 s
# 0.006 dB).

DB_TOL = 0.05
OBSERVER_LEVELS = tuple(f"noise.obs{k}_{q}" for k in range(1, 5) for q in ("LA_max", "SEL"))
OBSERVER_LA = tuple(f"noise.obs{k}_LA" for k in range(1, 5))
FLOOR = -100.0  # dB, the JetNoise outputs before any sound has arrived
#: LA,max of a sharply peaked fly-over differs with the noise step: at the fly-over observer
#: (6.5 km, obs1) our own master gives 0.085 dB less with the noise FMU at 0.1 s than at
#: 0.05 s (Gauss-Seidel both; Ecos at 0.05 s agrees with the latter to 0.003 dB): its A-level
#: rises 6 dB within one 0.1 s step at the peak. Bound for a run over the fly-over.
LA_MAX_NOISE_STEP_TOL = 0.1


def _own_scheme_takeoff(tmp_path: Path, edits: dict[str, str]) -> Path:
    """takeoff.toml with its scheme and step multiples, lines ``key = ...`` replaced by
    ``edits`` (key -> TOML value text), every observer's LA,max and SEL recorded."""
    text = (ROOT / "scenarios" / "takeoff.toml").read_text()
    for key, value in edits.items():
        text, n = re.subn(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
        assert n == 1, key
    extra = ", ".join(f'"{o}"' for o in OBSERVER_LEVELS + OBSERVER_LA)
    text = text.replace('"noise.obs2_SEL"]', f'"noise.obs2_SEL", {extra}]')
    path = tmp_path / "own_scheme_takeoff.toml"
    path.write_text(text)
    return path


def _first_true(times: np.ndarray, values: np.ndarray) -> float | None:
    hits = np.flatnonzero(np.asarray(values, dtype=float) != 0.0)
    return float(times[hits[0]]) if hits.size else None


def _check_exported_stop_time(system, tmp_path, condition: str, same_stop_step: bool,
                              la_max_tol: float = DB_TOL) -> dict:
    """Export with the stop time of our master's scheme, run ours and Ecos; assert the checks
    of the section comment (the stop condition's step in Ecos only with ``same_stop_step``)
    and return the figures."""
    assert system.settings.scheme == "gauss-seidel" and system.component("noise").step_multiple == 2
    h = system.settings.step
    stop = stop_time_for_export(system)
    assert stop is not None
    ours = run_cases([system], [tmp_path / "ours"], timeout=3600)[0]
    assert ours.status == "done" and f"{condition} became true" in ours.message, ours.message
    assert ours.time[-1] == stop
    exported = dataclasses.replace(system, settings=dataclasses.replace(system.settings, stop=stop))
    plain = tmp_path / "plain.ssp"
    assert _strip_annotation(write_ssp(exported, tmp_path / "t.ssp"), plain) == stop
    ecos = run_ecos(plain, stop, h, tmp_path / "ecos", timeout=3600,
                    record=(condition,) + OBSERVER_LEVELS + OBSERVER_LA)
    assert len(ecos["time"]) == len(ours.time) and abs(ecos["time"][-1] - stop) <= 1e-9 * stop
    t_ecos = _first_true(ecos["time"], ecos[condition])
    if same_stop_step:
        assert t_ecos is not None and abs(t_ecos - stop) <= h * (1 + 1e-9), (condition, t_ecos, stop)
    diffs = {k: abs(float(ecos[k][-1]) - float(ours.values[k][-1])) for k in OBSERVER_LEVELS}
    bounds = {}
    m = system.component("noise").step_multiple
    for k in range(1, 5):
        la = np.asarray(ours.values[f"noise.obs{k}_LA"], dtype=float)
        heard = np.flatnonzero(la > FLOOR)
        exposure = stop - ours.time[heard[0]] if heard.size else 0.0
        bounds[f"noise.obs{k}_LA_max"] = la_max_tol
        bounds[f"noise.obs{k}_SEL"] = max(DB_TOL, 10.0 * np.log10(1.0 + m * h / exposure)) if exposure else DB_TOL
    over = {k: (diffs[k], bounds[k]) for k in OBSERVER_LEVELS if diffs[k] > bounds[k]}
    assert not over, over
    heard = [k for k in OBSERVER_LEVELS if ours.values[k][-1] > 60.0]
    return {"stop": stop, "ecos_condition_true_at": t_ecos, "dB": diffs, "bounds": bounds, "heard": heard}


@pytest.mark.ecos
def test_exported_stop_time_of_the_own_scheme_in_ecos(built_fmu, tmp_path):
    """The take-off with its Gauss-Seidel scheme and noise step multiple 2, cut by t_max = 3 s:
    the exported stop time is 3 s; Ecos (Jacobi, noise every step) on the stripped package
    ends there too, flight.finished turns true within one step, observer LA,max within
    0.05 dB; the SEL beside brake release, heard for 1.7 s only, within 10 lg(1 + 0.1/1.7)."""
    path = _own_scheme_takeoff(tmp_path, {"t_max": "3.0", "grid_spacing": "4000.0"})
    system = load_scenario(path, fmu_resolver=built_fmu)
    figures = _check_exported_stop_time(system, tmp_path, "flight.finished", same_stop_step=True)
    assert figures["stop"] == pytest.approx(3.0, abs=1e-12)
    assert "noise.obs3_LA_max" in figures["heard"]  # the observer beside brake release hears it
    print(figures)


@pytest.mark.ecos
@pytest.mark.slow
def test_exported_footprint_stop_time_in_ecos(built_fmu, tmp_path):
    """The take-off with its own scheme ending on noise.footprint_complete (a 3 x 3 receiver
    grid 1 to 3 km behind brake release, complete at 77.7 s, long before t_max): Ecos on the
    stripped package ends at that stop time with our sample count and the observers' levels
    within the bounds above, LA,max within LA_MAX_NOISE_STEP_TOL. Its own footprint_complete is not required to turn true at the
    same step: it depends on the levels, which the scheme and the noise step change (README)."""
    path = _own_scheme_takeoff(tmp_path, {
        "grid_x_min": "-3000.0", "grid_x_max": "-1000.0", "grid_y_min": "-1000.0",
        "grid_y_max": "1000.0", "grid_spacing": "1000.0", "receiver_lines_y": '"0"'})
    system = load_scenario(path, fmu_resolver=built_fmu)
    figures = _check_exported_stop_time(system, tmp_path, "noise.footprint_complete", same_stop_step=False,
                                        la_max_tol=LA_MAX_NOISE_STEP_TOL)
    assert 30.0 < figures["stop"] < 300.0
    print(figures)
