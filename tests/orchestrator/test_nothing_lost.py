"""Nothing lost: the result folder is checked before any FMU is loaded and locked while a run
writes it, a write failure falls back to another folder, SIGINT (any number of times), SIGTERM
and SIGHUP end a run as "interrupted" with its results written, a sweep's workers stop with
their parent, an FMU failing at terminate fails the run.

Reference: the exit-code contract of orchestrator/cli.py (0 done, 1 failed or interrupted,
2 bad input, no traceback) and the result-folder layout of orchestrator/recorder.py
(timeseries.csv, timeseries.npz, metadata.json, the FMUs' own files).
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import orchestrator.master as master
from enoise.errors import ScenarioError
from orchestrator.demo import demo_system
from orchestrator.resultdir import LOCK_NAME, ResultDirLock

from .test_cli import ROOT, enoise, scenario

RESULT_FILES = ("timeseries.csv", "timeseries.npz", "metadata.json")


def _no_fmu_loading(monkeypatch):
    """Make loading an FMU fail the test: the checks must come before it."""
    import fmpy

    def extract(*args, **kwargs):
        raise AssertionError("an FMU was loaded before the result folder was checked")

    monkeypatch.setattr(fmpy, "extract", extract)


def _leftovers(*folders: Path) -> list[Path]:
    """Temporary files or folders of a run (atomic writers, lock, extracted FMUs) left behind."""
    out = []
    for folder in folders:
        if folder.exists():
            out += [p for p in folder.rglob("*")
                    if p.name.endswith(".tmp") or p.name == LOCK_NAME or p.name.startswith(("enoise-run-", ".enoise-probe"))]
    return out


# ------------------------------------------------------------------ the folder, before the run


@pytest.mark.parametrize("case", ["through a file", "existing file", "name too long"])
def test_unusable_result_folder_is_bad_input_before_the_run(demo_fmus, tmp_path, case):
    """--result-dir under an existing file, onto an existing file, or with a 300-character name:
    exit 2 at once (a 100 s run is not started), the folder named, no traceback."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, stop=100.0, step=0.001))
    (tmp_path / "afile").write_text("x")
    target = {"through a file": "afile/results", "existing file": "afile", "name too long": "r" * 300}[case]
    t0 = time.monotonic()
    r = enoise("run", "demo.toml", "--result-dir", target, cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Traceback" not in r.stderr and "cannot be written" in r.stderr and target[:40] in r.stderr, r.stderr
    assert time.monotonic() - t0 < 30
    assert not list(tmp_path.rglob("timeseries.*"))


def test_unwritable_result_folder_refused_before_any_fmu_is_loaded(demo_fmus, tmp_path, monkeypatch):
    """A folder where no file can be created (the probe file fails with EACCES, as in a
    read-only folder; injected, since the tests may run as root) and a folder under a file:
    ScenarioError naming the folder, and no FMU is loaded."""
    _no_fmu_loading(monkeypatch)
    system = demo_system(demo_fmus, stop=0.1)
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ScenarioError, match="afile.*cannot be written"):
        master.simulate(system, tmp_path / "afile" / "run", progress=False)

    import orchestrator.resultdir as resultdir

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(resultdir.tempfile, "mkstemp", refuse)
    with pytest.raises(ScenarioError, match="readonly.*no permission to write there"):
        master.simulate(system, tmp_path / "readonly", progress=False)


def test_locked_result_folder_refuses_a_second_run(demo_fmus, tmp_path, monkeypatch):
    """While a run holds the folder's lock, a second run into it is refused (naming the folder
    and the holder) before it loads an FMU; once released the folder is usable again and the
    lock file is gone."""
    system = demo_system(demo_fmus, stop=0.1)
    folder = tmp_path / "run"
    folder.mkdir()
    with ResultDirLock(folder):
        with monkeypatch.context() as m:
            _no_fmu_loading(m)
            with pytest.raises(ScenarioError, match=f"{folder.name} is being written by another run .process {os.getpid()}"):
                master.simulate(system, folder, progress=False)
    res = master.simulate(system, folder, progress=False)
    assert res.status == "done"
    assert not (folder / LOCK_NAME).exists()


def test_concurrent_cli_runs_into_one_folder(demo_fmus, tmp_path):
    """Two `enoise run` into one folder at the same time: the second is refused (exit 2, "being
    written by another run"), the first completes undisturbed."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, stop=200.0, step=0.001))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    first = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", "demo.toml", "--no-report"],
                             cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = tmp_path / "results" / "demo" / LOCK_NAME
        deadline = time.monotonic() + 60
        while not lock.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert lock.exists()
        second = enoise("run", "demo.toml", "--no-report", cwd=tmp_path)
        assert second.returncode == 2 and "being written by another run" in second.stderr, second.stderr
        first.send_signal(signal.SIGINT)
        out, err = first.communicate(timeout=60)
    finally:
        if first.poll() is None:
            first.kill()
    assert json.loads((tmp_path / "results" / "demo" / "metadata.json").read_text())["status"] == "interrupted"


# ------------------------------------------------------------------ write failures


def test_fault_between_two_result_files_falls_back(demo_fmus, tmp_path, monkeypatch):
    """The disk fills up after timeseries.csv (ENOSPC on timeseries.npz): the run is reported
    failed at "writing results", naming both folders; the fallback folder holds every result
    file with the whole run and the observer's own file; no temporary file is left."""
    fallback_root = tmp_path / "fallback"
    monkeypatch.setenv("ENOISE_FALLBACK_DIR", str(fallback_root))
    folder = (tmp_path / "run").resolve()
    import orchestrator.recorder as recorder

    real = recorder.write_npz_atomic

    def full_disk(path, **arrays):
        if Path(path).parent == folder:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, **arrays)

    monkeypatch.setattr(recorder, "write_npz_atomic", full_disk)
    system = demo_system(demo_fmus, stop=0.5, parameters={"observer": {"result_path": "observer.npz"}})
    res = master.simulate(system, folder, progress=False)
    assert res.status == "failed"
    assert res.result_dir is not None and res.result_dir.parent == fallback_root
    assert str(folder) in res.message and str(res.result_dir) in res.message and "No space left" in res.message
    for name in RESULT_FILES + ("observer.npz",):
        assert (res.result_dir / name).is_file(), name
    meta = json.loads((res.result_dir / "metadata.json").read_text())
    assert meta["status"] == "failed" and meta["failed_stage"] == "writing results"
    assert meta["run_status"] == "done" and meta["intended_result_dir"] == str(folder)
    assert len(np.load(res.result_dir / "timeseries.npz")["time"]) == 51
    assert not (folder / "metadata.json").exists()
    assert _leftovers(folder, fallback_root) == []


def test_write_failure_cli_exit_1_names_the_fallback(demo_fmus, tmp_path):
    """The same fault through the CLI (every write into the result folder fails after the run):
    exit 1, no traceback, the fallback folder printed and complete."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, stop=0.2))
    code = (
        "import errno, sys\n"
        "import enoise.results as r\n"
        "real = r.atomic_open\n"
        "def failing(path, *a, **k):\n"
        "    if 'results' in str(path) and 'fallback' not in str(path):\n"
        "        raise OSError(errno.EROFS, 'Read-only file system')\n"
        "    return real(path, *a, **k)\n"
        "r.atomic_open = failing\n"
        "from orchestrator.cli import entry\n"
        "sys.argv = ['enoise', 'run', 'demo.toml', '--no-report']\n"
        "entry()\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT), ENOISE_FALLBACK_DIR=str(tmp_path / "fallback"))
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "Traceback" not in r.stderr
    (fallback,) = (tmp_path / "fallback").iterdir()
    assert f"-> {fallback}" in r.stdout and "Read-only file system" in r.stdout
    assert all((fallback / n).is_file() for n in RESULT_FILES)


def test_fmu_failing_at_terminate_fails_the_run(demo_fmus, tmp_path):
    """The observer cannot write its file at terminate (its path is a folder): the run is
    "failed" at stage terminate, naming the instance and fmi2Terminate; the master's files
    are still written. (In a worker: the FMU raises and its instance must not be freed.)"""
    folder = tmp_path / "run"
    (folder / "observer.npz").mkdir(parents=True)
    system = demo_system(demo_fmus, stop=0.2, parameters={"observer": {"result_path": "observer.npz"}})
    (res,) = master.run_cases([system], [folder])
    assert res.status == "failed", res.message
    assert "observer: fmi2Terminate returned" in res.message
    meta = json.loads((folder / "metadata.json").read_text())
    assert meta["status"] == "failed" and meta["failed_stage"] == "terminate"


# ------------------------------------------------------------------ signals


def _start_run(tmp_path: Path, demo_fmus, args=(), stop=200.0, extra="") -> subprocess.Popen:
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, stop=stop, step=0.001, extra=extra))
    (tmp_path / "tmp").mkdir()
    env = dict(os.environ, PYTHONPATH=str(ROOT), TMPDIR=str(tmp_path / "tmp"))
    return subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", "demo.toml", "--no-report", *args],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_rows(proc: subprocess.Popen) -> None:
    """Until the stepping loop has started (the progress bar appears on stderr)."""
    buf = ""
    deadline = time.monotonic() + 60
    while "run: " not in buf and time.monotonic() < deadline:
        ch = proc.stderr.read(1)
        if not ch:
            break
        buf += ch
    assert "run: " in buf, buf
    time.sleep(0.2)


@pytest.mark.parametrize("signals", [("SIGINT",) * 6, ("SIGTERM",), ("SIGHUP",), ("SIGTERM", "SIGINT", "SIGHUP")])
def test_signals_end_the_run_interrupted_with_results(demo_fmus, tmp_path, signals):
    """Six Ctrl-C 0.02 s apart, SIGTERM, SIGHUP, or a mix: exit 1, every result file written
    and marked interrupted (csv, npz and the observer's file agree on the rows), the
    signal named, no temporary file or folder left."""
    proc = _start_run(tmp_path, demo_fmus, ["--progress"])
    try:
        _wait_for_rows(proc)
        for name in signals:
            proc.send_signal(getattr(signal, name))
            time.sleep(0.02)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, out + err
    assert "Traceback" not in err, err
    run = tmp_path / "results" / "demo"
    meta = json.loads((run / "metadata.json").read_text())
    assert meta["status"] == "interrupted" and signals[0] in meta["message"]
    n = len(np.load(run / "timeseries.npz")["time"])
    assert 1 < n < 200001
    assert len(np.load(run / "observer.npz")["time"]) == n - 1
    assert "status interrupted" in (run / "timeseries.csv").read_text().splitlines()[0]
    assert _leftovers(run, tmp_path / "tmp") == [] and list((tmp_path / "tmp").iterdir()) == []


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_signal_during_the_temporary_folders_removal_leaves_nothing(tmp_path, monkeypatch, name):
    """A stop signal that arrives while the command's temporary folder is being removed (the
    run already over, as when SIGTERM, SIGINT and SIGHUP come 0.02 s apart): the removal
    finishes, then the signal is raised. The signal is sent from inside the removal, so the
    race is not left to timing. Reference: the exit-code contract above (no temporary folder
    left); tolerance: none."""
    import shutil

    from orchestrator import signals

    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr(signals.tempfile, "tempdir", None)
    real_rmtree = shutil.rmtree
    sent = []

    def rmtree_signalled(path, *args, **kwargs):
        os.kill(os.getpid(), getattr(signal, name))
        sent.append(name)
        real_rmtree(path, *args, **kwargs)

    monkeypatch.setattr(signals.shutil, "rmtree", rmtree_signalled)
    handler = signal.default_int_handler if name == "SIGINT" else signals.raise_terminated
    old = signal.signal(getattr(signal, name), handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with signals.temporary_folder("enoise-ssp-") as folder:
                (folder / "inner").mkdir()
                (folder / "inner" / "file.bin").write_bytes(b"x" * 1000)
    finally:
        signal.signal(getattr(signal, name), old)
    assert sent == [name] and not folder.exists() and list(tmp_path.iterdir()) == []


def _sweep_pids(top: Path, n: int) -> list[int]:
    """The worker pids (from the case folders' lock files) once n workers run."""
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        locks = list(top.glob(f"*/{LOCK_NAME}"))
        pids = [int(p.read_text() or 0) for p in locks if p.exists() and p.read_text().strip()]
        if len(pids) == n:
            return pids
        time.sleep(0.05)
    raise AssertionError(f"{n} workers did not start")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (ended, not yet reaped) counts as ended
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("how", ["SIGTERM", "SIGKILL"])
def test_stopping_a_sweep_parent_stops_its_workers(demo_fmus, tmp_path, how):
    """A two-case sweep with two workers: SIGTERM to the parent only (not its process group)
    ends both cases interrupted with their results written, exit 1; SIGKILL of the parent
    leaves no worker running (each gets SIGTERM from the kernel and writes its case)."""
    proc = _start_run(tmp_path, demo_fmus, ["--workers", "2"], stop=100.0,
                      extra='\n[sweep]\n"actuator.gain" = [2.0, 3.0]\n')
    top = tmp_path / "results" / "demo"
    try:
        pids = _sweep_pids(top, 2)
        time.sleep(1.5)  # the workers are stepping
        proc.send_signal(getattr(signal, how))
        proc.wait(timeout=60)
        deadline = time.monotonic() + 60
        while any(_alive(p) for p in pids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(p) for p in pids)
    finally:
        if proc.poll() is None:
            proc.kill()
    if how == "SIGTERM":
        assert proc.returncode == 1, proc.stderr.read()
    for case in top.iterdir():
        if case.is_dir():
            assert json.loads((case / "metadata.json").read_text())["status"] == "interrupted", case
            assert _leftovers(case) == []


def test_interrupt_during_instantiation_is_interrupted(demo_fmus, tmp_path, monkeypatch):
    """Ctrl-C while an FMU is being instantiated: the instantiation completes, the run ends
    "interrupted" (not "failed") before the first step, and its folder says so."""
    real = master._Instance.instantiate

    def instantiate_then_ctrl_c(self):
        real(self)
        os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(master._Instance, "instantiate", instantiate_then_ctrl_c)
    res = master.simulate(demo_system(demo_fmus, stop=0.1), tmp_path / "run", progress=False)
    assert res.status == "interrupted", res.message
    assert "Ctrl-C" in res.message and "before the first step" in res.message
    assert json.loads((tmp_path / "run" / "metadata.json").read_text())["status"] == "interrupted"
