"""Summary of a result folder (enoise.post.summary, .events) on synthetic folders whose events
and contours are known by construction (tests/synthetic_result.py): phases start at 16, 18,
23, 32, 58 s, x = 100 t m, lift-off at 18 s, throttle cut 0.74 -> 0.40 at 58 s; SEL contours
ellipses of semi-axes 2r, r (r = (120 - L)/0.01 m) about x = 3000 m."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from enoise.post.events import takeoff_events
from enoise.post.result import combine_SEL, load_result, phase_groups
from enoise.post.summary import build_summary, format_summary, write_receiver_lines, write_summary
from tests.synthetic_result import write_level_folder, write_takeoff_folder


def test_takeoff_events(tmp_path):
    """Each event at its construction time (to the 0.05 s sample), with x = 100 t, h, KCAS,
    throttle and thrust of that sample; the cut-back is the level-off's throttle reduction."""
    events, note = takeoff_events(load_result(write_takeoff_folder(tmp_path / "r")))
    by = {e.key: e for e in events}
    expected_t = {"brake_release": 0.0, "rotation": 16.0, "lift_off": 18.0, "retraction_start": 23.0,
                  "second_climb": 32.0, "cut_back": 58.0, "level_off": 58.0}
    assert note == "all take-off events reached"
    for key, t in expected_t.items():
        e = by[key]
        assert e.reached and e.t == pytest.approx(t, abs=1e-9), key
        assert e.x == pytest.approx(100.0 * t, abs=1e-6)
        assert e.kcas == pytest.approx(min(2.0 * t + 1.0, 250.0), rel=1e-9)
    assert by["second_climb"].h == pytest.approx(20.0 * (32.0 - 18.0), abs=1e-9)
    assert by["cut_back"].throttle == pytest.approx(0.40) and by["cut_back"].thrust == pytest.approx(30000.0)
    assert by["rotation"].throttle == pytest.approx(0.74)


def test_events_not_reached_and_level_run(tmp_path):
    """A take-off cut at 40 s reaches no cut-back nor level-off, and says so; a level run has
    no take-off events and says it is a level run."""
    run = write_takeoff_folder(tmp_path / "r")
    with np.load(run / "timeseries.npz") as z:
        ts = {k: z[k][z["time"] <= 40.0] for k in z.files}
    np.savez(run / "timeseries.npz", **ts)
    events, note = takeoff_events(load_result(run))
    assert [e.key for e in events if not e.reached] == ["cut_back", "level_off"]
    assert note == "not reached in this run: cut-back (throttle reduction), level-off"
    events, note = takeoff_events(load_result(write_level_folder(tmp_path / "lvl")))
    assert events == [] and "a level run" in note


@pytest.mark.parametrize("new_keys", [True, False])
def test_summary_files(tmp_path, new_keys):
    """summary.json/.csv and contours.csv are written with or without the newer noise keys; the
    SEL 100 dB(A) contour is the ellipse of semi-axes 4000 m x 2000 m (area pi 4 2 km^2,
    length 8 km, width 4 km within 0.2 % on the 100 m grid, not cut), the 65 dB(A) one (11 km semi-axis) is cut by the grid;
    observers carry their known SEL (120 dB(A) at the cone's apex) and, with the new keys, per
    phase values."""
    run = write_takeoff_folder(tmp_path / "r", new_keys=new_keys)
    res = load_result(run)
    summary = build_summary(res)
    files = write_summary(res, summary)
    assert sorted(p.name for p in files) == ["contours.csv", "summary.csv", "summary.json"]
    data = json.loads((run / "summary.json").read_text())
    sel100 = next(c for c in data["contours"] if c["metric"] == "SEL" and c["level"] == 100.0)
    assert sel100["area_km2"] == pytest.approx(math.pi * 4.0 * 2.0, rel=2e-3)
    assert sel100["length_km"] == pytest.approx(8.0, rel=2e-3) and sel100["width_km"] == pytest.approx(4.0, rel=2e-3)
    assert not sel100["cut_by_grid_edge"]
    assert next(c for c in data["contours"] if c["metric"] == "SEL" and c["level"] == 65.0)["cut_by_grid_edge"]
    assert any("cut by the grid edge" in n for n in data["notes"])
    assert data["observers"][0]["SEL_dBA"] == pytest.approx(120.0)
    assert ("phases" in data["observers"][0]) == new_keys
    if new_keys:
        assert data["observers"][0]["phases"]["second climb"]["SEL_dBA"] == pytest.approx(120.0)
        assert data["observers"][0]["phases"]["level"]["LA_max_dBA"] == pytest.approx(90.0)
    rows = list(csv.DictReader((run / "summary.csv").open()))
    lof = {r["quantity"]: r["value"] for r in rows if r["item"] == "lift-off"}
    assert float(lof["t"]) == pytest.approx(18.0) and float(lof["kcas"]) == pytest.approx(37.0)
    table = list(csv.DictReader((run / "contours.csv").open()))
    assert len(table) == 16 and table[0]["metric"] == "SEL" and table[0]["cut_by_grid_edge"] == "1"
    text = format_summary(summary)
    assert "lift-off" in text and "SEL 80 dB(A)" in text and "obs1 (3000, 0) m" in text


def test_receiver_line_csv(tmp_path):
    """receiver_line_y1000.csv: x, LA_max, SEL, t_LA_max and a column per phase; SEL at x = 3000
    m is 120 - 0.01 * 1000 = 110 dB(A); the energy sum of the phase SELs is above the loudest
    phase; without the line keys no file is written."""
    res = load_result(write_takeoff_folder(tmp_path / "r"))
    (path,) = write_receiver_lines(res)
    assert path.name == "receiver_line_y1000.csv"
    rows = list(csv.DictReader(line for line in path.open() if not line.startswith("#")))
    cols = list(rows[0])
    assert cols[:4] == ["x", "LA_max", "SEL", "t_LA_max"]
    assert "LA_max_5_second_climb" in cols and "SEL_2_rotation" in cols and "SEL_6_level_off" in cols
    r3000 = next(r for r in rows if float(r["x"]) == 3000.0)
    assert float(r3000["SEL"]) == pytest.approx(110.0, abs=1e-9)
    phase_sels = [float(r3000[c]) for c in cols if c.startswith("SEL_")]
    assert combine_SEL(np.array(phase_sels)) > max(phase_sels)
    assert write_receiver_lines(load_result(write_takeoff_folder(tmp_path / "old", new_keys=False))) == []


def test_combine_and_groups():
    """Energy sum of two equal levels is +10 log10 2 = 3.0103 dB; the figure-22 groups of a run
    with phases 1-7 are phases 1-4, 1-5 and 6-7; a run that ends in phase 3 has one group."""
    assert combine_SEL(np.array([80.0, 80.0])) == pytest.approx(80.0 + 10 * math.log10(2), abs=1e-12)
    groups = phase_groups(range(1, 8))
    assert [g[1] for g in groups] == [[0, 1, 2, 3], [0, 1, 2, 3, 4], [5, 6]]
    assert [g[1] for g in phase_groups([1, 2, 3])] == [[0, 1, 2]]


def test_no_noise_result(tmp_path):
    """A folder without noise.npz: no contours, a note saying why, events still found."""
    run = write_takeoff_folder(tmp_path / "r")
    (run / "noise.npz").unlink()
    summary = build_summary(load_result(run))
    assert summary["contours"] == [] and summary["observers"] == []
    assert any("no noise result" in n for n in summary["notes"])
    assert len(summary["events"]) == 7
    assert summary["events"][2]["kcas"] == pytest.approx(37.0)  # lift-off at 18 s: 2 t + 1 kt


def test_source_contributions(tmp_path):
    """Per-source observer table: each source's LA,max and SEL as in the result and its share of
    the sound exposure 100 10^((SEL_s - SEL)/10) %, here 75 % and 25 % by construction
    (tests/synthetic_result.SOURCE_SHARES) to 1e-9; in summary.csv and the printed summary; a
    result without per-source keys has no ``sources``."""
    from tests.synthetic_result import SOURCE_SHARES

    run = write_takeoff_folder(tmp_path / "r", sources=True)
    res = load_result(run)
    summary = build_summary(res)
    write_summary(res, summary)
    obs = summary["observers"][0]
    assert list(obs["sources"]) == list(SOURCE_SHARES)
    for name, share in SOURCE_SHARES.items():
        p = obs["sources"][name]
        assert p["SEL_share_pct"] == pytest.approx(100.0 * share, abs=1e-9)
        assert p["SEL_dBA"] == pytest.approx(120.0 + 10.0 * math.log10(share), abs=1e-9)
        assert p["LA_max_dBA"] == pytest.approx(110.0 + 10.0 * math.log10(share), abs=1e-9)
    rows = list(csv.DictReader((run / "summary.csv").open()))
    share_rows = [r for r in rows if r["quantity"] == "SEL share source fan"]
    assert len(share_rows) == 3 and float(share_rows[0]["value"]) == pytest.approx(25.0)
    text = format_summary(summary)
    assert "per source" in text and "jet_mixing" in text and "(75.0%)" in text
    assert "sources" not in build_summary(load_result(write_takeoff_folder(tmp_path / "o")))["observers"][0]
