"""The progress of a sweep's cases (orchestrator.distributed.CaseProgress), on the local
worker processes of orchestrator.master.run_cases and through ``enoise run``.

References: the count of cases given to the sweep (the bar must reach N/N, the closing line
count the cases done and name each one that is not); the surviving case's plant position
against the analytic solution enoise.demo_system.analytic_solution (eq. 4), tolerance 2 % of
the equilibrium position (the first-order coupling error at h = 0.01 s is about 1 %, see
test_master.test_first_order_convergence).
"""

from __future__ import annotations

import io
import re

import numpy as np

from enoise.demo_system import DemoParameters, analytic_solution, equilibrium
from orchestrator.demo import demo_system
from orchestrator.distributed import CaseProgress
from orchestrator.master import run_cases

from .test_cli import enoise, scenario


class _Result:
    def __init__(self, status, message=""):
        self.status, self.message = status, message


def test_case_progress_counts_and_names_the_cases_not_done():
    """Three cases, the second failed: the bar reaches 3/3 and shows 1 failed; the closing
    line counts 2/3 done and names the failed case with its message."""
    out = io.StringIO()
    bar = CaseProgress(["a", "b", "c"], show=True, stream=out)
    bar.update(0, _Result("done"))
    bar.update(1, _Result("failed", "boom"))
    bar.update(2, _Result("done"))
    bar.close()
    text = out.getvalue()
    assert "3/3" in text and "1 failed" in text
    assert text.rstrip().splitlines()[-1] == "cases: 2/3 done, 1 not done: b failed (boom)"


def test_case_progress_quiet_unless_a_case_failed():
    """show=False: nothing when every case is done; the closing line still names a failure."""
    out = io.StringIO()
    with CaseProgress(["a"], show=False, stream=out) as bar:
        bar.update(0, _Result("done"))
    assert out.getvalue() == ""
    with CaseProgress(["a", "b"], show=False, stream=out) as bar:
        bar.update(0, _Result("done"))
        bar.update(1, _Result("interrupted", "stopped"))
    assert out.getvalue() == "cases: 1/2 done, 1 not done: b interrupted (stopped)\n"


def test_local_workers_progress_counts_both_cases_and_a_failure_stops_no_other(demo_fmus, tmp_path, capfd):
    """run_cases with 2 local workers and progress=True: the stderr bar counts 2/2; the case
    with an injected fault is named as failed at the end and the other case is done and
    matches eq. (4)."""
    systems = [demo_system(demo_fmus, step=0.01, stop=2.0, parameters={"actuator": {"gain": 2.0}}),
               demo_system(demo_fmus, step=0.01, stop=2.0,
                           parameters={"actuator": {"fault": "error", "fault_time": 1.0}})]
    dirs = [tmp_path / "good", tmp_path / "faulty"]
    results = run_cases(systems, dirs, workers=2, progress=True)
    err = capfd.readouterr().err
    assert [r.status for r in results] == ["done", "failed"]
    assert "2/2" in err
    last = err.rstrip().splitlines()[-1]
    assert last.startswith("cases: 1/2 done, 1 not done: faulty failed (") and "injected fault 'error'" in last
    p = DemoParameters(gain=2.0)
    exact = analytic_solution(results[0].time, p)[:, 0]
    assert np.max(np.abs(results[0]["plant.x"] - exact)) < 0.02 * equilibrium(p)[0]


def test_cli_sweep_progress_names_the_failed_case(demo_fmus, tmp_path):
    """`enoise run --workers 2 --progress` of a two-case sweep (fault none / error): exit 1,
    the bar reaches 2/2, the closing line names the failed case by its label, the other case
    wrote its result."""
    extra = '\n[sweep]\n"actuator.fault" = ["none", "error"]\n'
    text = scenario(demo_fmus, stop=1.0, extra=extra).replace(
        '[observer]', '[actuator]\nfault_time = 0.5\n\n[observer]')
    (tmp_path / "demo.toml").write_text(text)
    r = enoise("run", "demo.toml", "--workers", "2", "--progress", "--no-report", cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "2/2" in r.stderr
    line = [ln for ln in r.stderr.splitlines() if re.match(r"cases: \d+/\d+ done", ln)]
    assert len(line) == 1 and re.match(r"cases: 1/2 done, 1 not done: \S*error\S* failed \(", line[0]), r.stderr
    folders = sorted(p for p in (tmp_path / "results" / "demo").iterdir() if p.is_dir())
    done = [f for f in folders if "none" in f.name]
    assert len(done) == 1 and (done[0] / "timeseries.npz").is_file()
