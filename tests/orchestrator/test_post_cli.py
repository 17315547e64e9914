"""`enoise report`, `enoise plot`, `enoise compare` through subprocess on synthetic result
folders (tests/synthetic_result.py), and the report `enoise run` writes after a coarse take-off.

References: the exit-code contract (0 done, 2 bad input with a message naming the thing that is
wrong, no traceback); the synthetic SEL field 120 - 0.01 rho (rho = hypot((x - 3000)/2, y)),
whose L contour is the ellipse of semi-axes 2r, r with r = (120 - L)/0.01 m.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.synthetic_result import write_takeoff_folder

ROOT = Path(__file__).resolve().parents[2]


def enoise(*args, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    return subprocess.run([sys.executable, "-m", "orchestrator.cli", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def _quieter(folder: Path, db: float) -> Path:
    """The folder's SEL and LA_max lowered by ``db`` dB."""
    with np.load(folder / "noise.npz") as z:
        noise = {k: z[k] for k in z.files}
    for k in ("SEL", "LA_max", "obs_SEL", "obs_LA_max"):
        noise[k] = noise[k] - db
    np.savez(folder / "noise.npz", **noise)
    return folder


def test_report_writes_every_file(tmp_path):
    """`enoise report` writes the summary files, the receiver line, the figures and, with a
    site.json, contours.geojson; it prints the events and contours; exit 0."""
    run = write_takeoff_folder(tmp_path / "run")
    (run / "site.json").write_text(json.dumps({"latitude_deg": 52.0, "longitude_deg": 5.0, "runway_heading_deg": 90.0}))
    r = enoise("report", run, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    for name in ("summary.json", "summary.csv", "contours.csv", "receiver_line_y1000.csv", "contours.geojson",
                 "SEL.png", "LA_max.png", "trajectory.png"):
        assert (run / name).is_file(), name
    assert "lift-off" in r.stdout and "SEL 80 dB(A)" in r.stdout


def test_plot_redraws(tmp_path):
    """`enoise plot` redraws the figures (exit 0, the PNG names printed)."""
    run = write_takeoff_folder(tmp_path / "run")
    r = enoise("plot", run, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "SEL.png" in r.stdout and (run / "receiver_line_y1000.png").is_file()


def test_compare_two_cases(tmp_path):
    """Case b is case a lowered by 3 dB: its SEL 100 dB(A) contour is a's ellipse for r =
    1700 m instead of 2000 m (areas pi 2 r^2 within 0.5 %, difference b - a likewise); the
    observers' differences are -3 dB exactly; comparison.png/.csv/.json written, exit 0."""
    a = write_takeoff_folder(tmp_path / "a")
    b = _quieter(write_takeoff_folder(tmp_path / "b"), 3.0)
    out = tmp_path / "cmp"
    r = enoise("compare", a, b, "-o", out, "--level", "100", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert {p.name for p in out.iterdir()} == {"comparison.png", "comparison.csv", "comparison.json"}
    data = json.loads((out / "comparison.json").read_text())
    assert [c["label"] for c in data["cases"]] == ["a", "b"] and data["level_dBA"] == 100.0
    row = next(x for x in data["rows"] if x["quantity"] == "SEL 100 dB(A) contour area")
    area = {k: math.pi * 2 * r_**2 / 1e6 for k, r_ in (("a", 2000.0), ("b", 1700.0))}
    assert row["values"]["a"] == pytest.approx(area["a"], rel=5e-3)
    assert row["values"]["b"] == pytest.approx(area["b"], rel=5e-3)
    assert row["differences"]["b"] == pytest.approx(area["b"] - area["a"], rel=2e-2)
    obs = next(x for x in data["rows"] if x["quantity"] == "observer (3000, 0) m SEL")
    assert obs["values"]["a"] == pytest.approx(120.0) and obs["differences"]["b"] == pytest.approx(-3.0, abs=1e-9)
    rows = list(csv.reader((out / "comparison.csv").open()))
    assert rows[0] == ["quantity", "unit", "a", "b", "b - a"]
    assert "comparison against a" in r.stdout and "SEL 100 dB(A) contour area" in r.stdout


def test_compare_sweep_folder(tmp_path):
    """One sweep folder as argument: its case sub-folders are compared, output in that folder."""
    top = tmp_path / "sweep"
    write_takeoff_folder(top / "flight.V_cas_climb_kt=250")
    _quieter(write_takeoff_folder(top / "flight.V_cas_climb_kt=300"), 1.0)
    r = enoise("compare", top, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (top / "comparison.csv").is_file()
    assert json.loads((top / "comparison.json").read_text())["reference"] == "flight.V_cas_climb_kt=250"


@pytest.mark.parametrize("command", ["plot", "compare", "report"])
def test_bad_arguments(tmp_path, command):
    """A missing folder and a folder without noise.npz: exit 2, each named, no traceback."""
    empty = tmp_path / "empty"
    empty.mkdir()
    good = write_takeoff_folder(tmp_path / "good")
    r = enoise(command, tmp_path / "missing", empty, good, cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "missing: no such result folder" in r.stderr
    assert "empty: not a result folder with a noise result (no noise.npz)" in r.stderr
    assert "Traceback" not in r.stderr


def test_compare_bad_level_and_single_case(tmp_path):
    """--level outside 0..200 dB(A) and a single case: exit 2 with the reason."""
    a = write_takeoff_folder(tmp_path / "a")
    r = enoise("compare", a, a, "--level", "-5", cwd=tmp_path)
    assert r.returncode == 2 and "--level -5: must be a level between 0 and 200 dB(A)" in r.stderr
    r = enoise("compare", a, cwd=tmp_path)
    assert r.returncode == 2 and "compare needs at least two result folders" in r.stderr
    assert "Traceback" not in r.stderr


def test_run_writes_the_report(built_fmu, tmp_path):
    """`enoise run` of the shipped take-off on a 500 m grid with a [site], to 10 s after the
    level-off (its footprint-complete end is run by tests/coupled/test_study_takeoff.py):
    exit 0, the printed summary, summary.json with the seven take-off events in procedure
    order (increasing t), lift-off between 15 and 30 s, the level-off above 1000 m;
    contours.geojson and the maps."""
    text = (ROOT / "scenarios" / "takeoff.toml").read_text()
    text = text.replace("grid_spacing = 100.0", "grid_spacing = 500.0")
    assert "level_duration = 3600.0" in text
    text = text.replace("level_duration = 3600.0", "level_duration = 10.0")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("result_dir"))
    assert "[site]" in text  # the shipped take-off places its runway frame on the earth
    (tmp_path / "takeoff.toml").write_text(text)
    fmus = tmp_path / "build" / "fmus"
    fmus.mkdir(parents=True)
    for name in ("F16Flight", "F100Engine", "JetNoise"):  # the session's FMUs, not rebuilt
        fmu = built_fmu(name)
        shutil.copy(fmu, fmus / fmu.name)
        shutil.copy(fmu.with_name(f"{name}.sources.sha256"), fmus / f"{name}.sources.sha256")
    r = enoise("run", "takeoff.toml", "--no-progress", "--result-dir", "out", cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    out = tmp_path / "out"
    summary = json.loads((out / "summary.json").read_text())
    events = {e["key"]: e for e in summary["events"]}
    assert all(e["reached"] for e in summary["events"]), summary["events_note"]
    times = [e["t"] for e in summary["events"]]
    assert times == sorted(times)
    assert 15.0 < events["lift_off"]["t"] < 30.0 and events["level_off"]["h"] > 1000.0
    for name in ("contours.geojson", "SEL.png", "LA_max.png", "trajectory.png", "summary.csv"):
        assert (out / name).is_file(), name
    assert "lift-off" in r.stdout and "report:" in r.stdout
