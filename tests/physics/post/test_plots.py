"""Figures of a result folder (enoise.plots.plot_result -> enoise.post.figures) for synthetic
take-off, level and turn folders (tests/synthetic_result.py): the set of files each writes is
the one its data allow, every file is a valid PNG; numbers behind the figures are checked
where they are computed (turn centre, lateral section)."""

import numpy as np
import pytest

from enoise import plots
from enoise.post.figures import fit_circle, lateral_section_x
from tests.synthetic_result import write_level_folder, write_takeoff_folder

PNG = b"\x89PNG\r\n\x1a\n"


def _check_pngs(written):
    for p in written:
        assert p.read_bytes()[:8] == PNG and p.stat().st_size > 5000, p


def test_takeoff_figures(tmp_path):
    """A take-off with every noise key: maps, footprints, receiver line, trajectory, states,
    observers; without the newer keys: no footprints and no receiver-line figure."""
    written = plots.plot_result(write_takeoff_folder(tmp_path / "new"))
    assert sorted(p.name for p in written) == [
        "LA_max.png", "SEL.png", "flight_path.png", "footprint_LA_t20.0s.png", "footprint_LA_t40.0s.png",
        "observers_LA.png", "receiver_line_y1000.png", "states.png", "trajectory.png"]
    _check_pngs(written)
    written = plots.plot_result(write_takeoff_folder(tmp_path / "old", new_keys=False))
    assert sorted(p.name for p in written) == [
        "LA_max.png", "SEL.png", "flight_path.png", "observers_LA.png", "states.png", "trajectory.png"]
    _check_pngs(written)


def test_level_and_turn_figures(tmp_path):
    """A level run adds the lateral profile (figure 9), a turn the radial one (figure 12)."""
    names = {p.name for p in plots.plot_result(write_level_folder(tmp_path / "level"))}
    assert "LA_max_lateral.png" in names and "LA_max_radial.png" not in names
    written = plots.plot_result(write_level_folder(tmp_path / "turn", turn=True))
    names = {p.name for p in written}
    assert "LA_max_radial.png" in names and "LA_max_lateral.png" not in names
    _check_pngs(written)


def test_fit_circle_and_lateral_section():
    """The turn centre of a 3000 m circle about (0, 3000) m sampled over a third of a turn,
    with 5 m noise, is found within 10 m (Kasa fit); the lateral section of a track over
    x = -6..6 km on an -8..8 km grid is x = 0."""
    rng = np.random.default_rng(1)
    a = np.linspace(-np.pi / 2, np.pi / 6, 200)
    xc, yc, r = fit_circle(3000.0 * np.cos(a) + rng.normal(0, 5, a.size), 3000.0 + 3000.0 * np.sin(a) + rng.normal(0, 5, a.size))
    assert (xc, yc, r) == pytest.approx((0.0, 3000.0, 3000.0), abs=10.0)
    assert lateral_section_x(np.arange(-8000.0, 8001.0, 200.0), np.linspace(-6000.0, 6000.0, 50)) == 0.0


def test_engine_validation_figure(tmp_path):
    """examples/engine_vs_stevens_lewis.py writes its figure (a valid PNG) and its model points
    are the engine's installed thrust: military at SLS equals 12,680 lbf within 0.5 %
    (the calibration target, Stevens & Lewis)."""
    from examples.engine_vs_stevens_lewis import LBF, comparison, main

    out = tmp_path / "engine.png"
    main(["--out", str(out)])
    assert out.read_bytes()[:8] == PNG
    result, _, _ = comparison()
    assert abs(result["military"][1][0, 0] / LBF - 12680.0) < 0.005 * 12680.0


def test_source_figures_and_shares(tmp_path):
    """A result with per-source keys gets sources_obs<k>.png per observer; the shares of LA(t)
    are the energy fractions (75/25 % for levels 10 lg 0.75 and 10 lg 0.25 below a total, to
    1e-9; zero when every source is at -inf)."""
    import numpy as np

    from enoise.post.figures import source_shares

    written = plots.plot_result(write_takeoff_folder(tmp_path / "s", sources=True))
    names = sorted(p.name for p in written if p.name.startswith("sources_"))
    assert names == ["sources_obs1.png", "sources_obs2.png", "sources_obs3.png"]
    _check_pngs([p for p in written if p.name.startswith("sources_")])
    share = source_shares(np.array([[90 + 10 * np.log10(0.75), 90 + 10 * np.log10(0.25)],
                                    [-np.inf, -np.inf]]))
    np.testing.assert_allclose(share, [[75.0, 25.0], [0.0, 0.0]], atol=1e-9)


def test_source_figures_drawn_by_the_worker_process_equal_those_drawn_here(tmp_path, monkeypatch):
    """The noise-source figures come from a second process (FigureWorker) when the result has
    several sources; drawn by a worker started before the result existed, here instead
    (worker=False), or here because no process can be started, they are the same files, byte
    for byte (matplotlib's Agg output is deterministic)."""
    import concurrent.futures
    import os

    from enoise.post.figures import FigureWorker, draw_figures
    from enoise.post.result import load_result

    res = load_result(write_takeoff_folder(tmp_path / "s", sources=True))
    assert FigureWorker.worthwhile(res) == ((os.cpu_count() or 1) > 1)
    by_worker = draw_figures(res, tmp_path / "worker", worker=True)
    here = draw_figures(res, tmp_path / "here", worker=False)
    # a worker started before the result existed (as `enoise run` starts it), given it later
    prestarted = draw_figures(res, tmp_path / "prestarted", worker=FigureWorker())

    def refuse(*args, **kwargs):
        raise OSError("no process can be started here")

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", refuse)
    fallback = draw_figures(res, tmp_path / "fallback", worker=True)
    names = [p.name for p in here]
    assert ([p.name for p in by_worker] == names == [p.name for p in fallback]
            == [p.name for p in prestarted])
    assert sum(n.startswith("sources_obs") for n in names) == 3
    for a, b, c, d in zip(by_worker, here, fallback, prestarted):
        assert a.read_bytes() == b.read_bytes() == c.read_bytes() == d.read_bytes(), a.name


def test_each_observers_source_figure_equals_a_figure_of_its_own(tmp_path):
    """The observers' source figures are drawn on one figure, its curves replaced for each:
    the third observer's file, drawn after two others whose sound arrives 500 s later and
    20 dB louder (other axis limits), is the same PNG byte for byte as when it is the only
    observer drawn (the first two made inaudible, so they are skipped).
    Reference: matplotlib's Agg output of a new figure; tolerance: none."""
    from enoise.post.figures import FLOOR_DB, sources_figures
    from enoise.post.result import load_result

    res = load_result(write_takeoff_folder(tmp_path / "s", sources=True))

    class FirstTwoLaterAndLouder:
        label = res.label
        silent = False

        def n(self, key):
            value = res.n(key)
            if key in ("obs_LA", "obs_source_LA", "obs_t_reception"):
                value = np.array(value, float)
                first_two = (slice(None), slice(None), slice(0, 2)) if value.ndim == 3 else (
                    slice(None), slice(0, 2))
                value[first_two] += 500.0 if key == "obs_t_reception" else 20.0
                if key == "obs_LA" and self.silent:
                    value[:, :2] = FLOOR_DB - 1.0
            return value

    after_others = sources_figures(FirstTwoLaterAndLouder(), tmp_path / "all")
    assert [p.name for p in after_others] == ["sources_obs1.png", "sources_obs2.png",
                                              "sources_obs3.png"]
    only_the_third = FirstTwoLaterAndLouder()
    only_the_third.silent = True
    alone = sources_figures(only_the_third, tmp_path / "alone")
    assert [p.name for p in alone] == ["sources_obs3.png"]
    assert alone[0].read_bytes() == after_others[2].read_bytes()
    assert after_others[0].read_bytes() != after_others[2].read_bytes()
