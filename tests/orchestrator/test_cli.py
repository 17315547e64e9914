"""The `enoise` CLI (orchestrator/cli.py) through subprocess, on the demonstration FMUs.

Reference: the CLI's exit-code contract (0 done, 1 run failed, 2 bad input, no traceback on bad
input) and the result-folder layout of orchestrator/recorder.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def enoise(*args, cwd: Path, timeout: float = 120, **kw) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    return subprocess.run([sys.executable, "-m", "orchestrator.cli", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout, **kw)


def scenario(fmus: dict[str, Path], stop=1.0, step=0.01, extra="", scheme="gauss-seidel") -> str:
    return f'''
connections = ["actuator.force -> plant.force", "plant.x -> actuator.x", "plant.x -> observer.x", "plant.v -> observer.v"]

[scenario]
name = "demo"
base_system = "empty"

[fmus]
plant = "{fmus['DemoPlant']}"
actuator = "{fmus['DemoActuator']}"
observer = "{fmus['DemoObserver']}"

[simulation]
stop = {stop}
step = {step}
scheme = "{scheme}"

[observer]
result_path = "observer.npz"

[outputs]
record = ["observer.ise"]
result_dir = "results/demo"
{extra}
'''


def test_version_and_help_examples(tmp_path):
    """--version prints the package version; every subcommand's --help shows examples."""
    import enoise as pkg

    r = enoise("--version", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == f"enoise {pkg.__version__}"
    for cmd in ("build", "run", "export-ssp", "validate", "info"):
        r = enoise(cmd, "--help", cwd=tmp_path)
        assert r.returncode == 0 and "examples:" in r.stdout, (cmd, r.stdout)


def test_run_done_exit_0(demo_fmus, tmp_path):
    """A valid demo scenario runs: exit 0, result folder with the three files and the
    observer's file, metadata status done, scenario text recorded."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus))
    r = enoise("run", "demo.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    run = tmp_path / "results" / "demo"
    assert {"timeseries.csv", "timeseries.npz", "metadata.json", "observer.npz"} <= {p.name for p in run.iterdir()}
    meta = json.loads((run / "metadata.json").read_text())
    assert meta["status"] == "done" and 'base_system = "empty"' in meta["scenario"]["text"]
    assert len(np.load(run / "timeseries.npz")["time"]) == 101


@pytest.mark.parametrize("fault, status", [("discard", "fmi2Discard"), ("error", "fmi2Fatal")])
def test_run_failed_exit_1(demo_fmus, tmp_path, fault, status):
    """An FMU fault during the run: exit 1 (not a crash: pythonfmu turns an exception into
    fmi2Fatal, and the master must not free that instance), message names the instance and
    the status; results written as failed."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, extra=f'\n[actuator]\nfault = "{fault}"\nfault_time = 0.2\n'))
    r = enoise("run", "demo.toml", cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "failed" in r.stdout and "actuator" in r.stdout and status in r.stdout
    meta = json.loads((tmp_path / "results" / "demo" / "metadata.json").read_text())
    assert meta["status"] == "failed"


@pytest.mark.parametrize("text, needle", [
    ("[simulation]\nstop = 1.0\nstep = 0.01\nschem = 'jacobi'\n", "schem"),  # unknown key
    ("this is = = not toml", "not valid TOML"),
])
def test_bad_scenario_exit_2_without_traceback(tmp_path, text, needle):
    """Invalid scenario: exit 2, every problem printed, no Python traceback."""
    (tmp_path / "bad.toml").write_text(text)
    r = enoise("run", "bad.toml", cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr


def test_missing_file_and_escaping_output_exit_2(demo_fmus, tmp_path):
    """A missing scenario file, and an output path escaping the result folder, are bad input (2)."""
    r = enoise("run", "nope.toml", cwd=tmp_path)
    assert r.returncode == 2 and "not found" in r.stderr
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus).replace('"observer.npz"', '"../../evil.npz"'))
    r = enoise("run", "demo.toml", cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "outside the result folder" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "evil.npz").exists()


def test_validate_and_info(demo_fmus, tmp_path):
    """validate: exit 0 with 'valid' for each demo FMU, 2 for a missing file and for a non-FMU
    (not a zip: named, no traceback); info: lists variables with causality, type, unit and
    description, and a reader that closes the pipe early (`| head`) gives no traceback."""
    r = enoise("validate", *demo_fmus.values(), cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.count(": valid") == 3, r.stdout + r.stderr
    assert enoise("validate", "missing.fmu", cwd=tmp_path).returncode == 2
    (tmp_path / "junk.fmu").write_bytes(b"not a zip")
    r = enoise("validate", "junk.fmu", cwd=tmp_path)
    assert r.returncode == 2 and "junk.fmu: not an FMU" in r.stderr and "Traceback" not in r.stderr, r.stderr
    r = enoise("info", demo_fmus["DemoPlant"], cwd=tmp_path)
    assert r.returncode == 0
    # the reader closes the pipe before enoise writes (as `| head` does after its lines)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "info", str(demo_fmus["DemoPlant"])],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 0 and "Traceback" not in err and "BrokenPipe" not in err, err
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("stiffness"))
    assert "parameter" in line and "Real" in line and "N/m" in line and "spring stiffness" in line


def test_export_ssp_then_run_ssp(demo_fmus, tmp_path):
    """export-ssp writes an .ssp; run X.ssp runs it with exit 0 and the same plant.x as the
    scenario run (same master, same scheme) to 1e-12."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, scheme="jacobi"))
    r = enoise("export-ssp", "demo.toml", "-o", "demo.ssp", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "demo.ssp").is_file()
    r1 = enoise("run", "demo.toml", cwd=tmp_path)
    r2 = enoise("run", "demo.ssp", "--result-dir", "results/ssp", cwd=tmp_path)
    assert r1.returncode == 0 and r2.returncode == 0, r1.stderr + r2.stderr
    a = np.load(tmp_path / "results" / "demo" / "timeseries.npz")
    b = np.load(tmp_path / "results" / "ssp" / "timeseries.npz")
    np.testing.assert_allclose(b["plant.x"], a["plant.x"], rtol=1e-12, atol=0)


def test_ctrl_c_interrupts_run(demo_fmus, tmp_path):
    """SIGINT during a long run: exit 1, status interrupted in metadata, rows kept (more than
    the initial row, fewer than the full run), observer file written at terminate."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, stop=200.0, step=0.001))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", "demo.toml", "--progress"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the progress bar appears once the stepping loop has started
        buf = ""
        deadline = time.monotonic() + 60
        while "run: " not in buf and time.monotonic() < deadline:
            ch = proc.stderr.read(1)
            if not ch:
                break
            buf += ch
        assert "run: " in buf, buf
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, out + err
    assert "interrupted" in out
    run = tmp_path / "results" / "demo"
    meta = json.loads((run / "metadata.json").read_text())
    assert meta["status"] == "interrupted"
    n = len(np.load(run / "timeseries.npz")["time"])
    assert 1 < n < 200001
    assert len(np.load(run / "observer.npz")["time"]) == n - 1


def test_sweep_runs_each_case_in_its_folder(demo_fmus, tmp_path):
    """A [sweep] over actuator.gain: one worker process per case, one result folder per case
    (named by the scenario's case label), exit 0; the gains reach the FMUs (different x)."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, extra='\n[sweep]\n"actuator.gain" = [2.0, 3.0]\n'))
    r = enoise("run", "demo.toml", "--workers", "2", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    folders = sorted(p for p in (tmp_path / "results" / "demo").iterdir() if p.is_dir())
    assert len(folders) == 2, folders
    finals = [np.load(f / "timeseries.npz")["plant.x"][-1] for f in folders]
    assert abs(finals[0] - finals[1]) > 0.01
    for f in folders:
        assert json.loads((f / "metadata.json").read_text())["status"] == "done"


def test_build_command(tmp_path):
    """`enoise build SCRIPT --out DIR`: exit 0 and the FMU path printed (a second call does not
    rebuild: same mtime); a missing script is bad input (2); a script that fails the build
    (no description, no unit) exits 1 listing the problems, without a traceback."""
    script = ROOT / "fmus" / "demo" / "DemoPlant.py"
    r = enoise("build", script, "--out", tmp_path / "out", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    fmu = tmp_path / "out" / "DemoPlant.fmu"
    assert str(fmu) in r.stdout and fmu.is_file()
    mtime = fmu.stat().st_mtime_ns
    assert enoise("build", script, "--out", tmp_path / "out", cwd=tmp_path).returncode == 0
    assert fmu.stat().st_mtime_ns == mtime
    assert enoise("build", "nope.py", cwd=tmp_path).returncode == 2
    from tests.orchestrator.test_build import BROKEN

    (tmp_path / "BrokenSlave.py").write_text(BROKEN)
    r = enoise("build", "BrokenSlave.py", "--out", tmp_path / "out", cwd=tmp_path)
    assert r.returncode == 1 and "has no description" in r.stderr and "Traceback" not in r.stderr


def test_parameters_rejected_at_initialisation_exit_2(demo_fmus, tmp_path):
    """A parameter only the FMU can judge (here the actuator's time constant tau <= 0, which
    eq. (2) of enoise/demo_system.py cannot take) is rejected at initialisation: that is bad
    input, exit 2, with the FMU's own message and no traceback; results are kept, marked failed
    at the initialisation stage."""
    (tmp_path / "demo.toml").write_text(scenario(demo_fmus, extra="\n[actuator]\ntime_constant = -0.5\n"))
    r = enoise("run", "demo.toml", cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "time_constant" in r.stdout and "rejected its parameters" in r.stderr
    assert "Traceback" not in r.stderr
    meta = json.loads((tmp_path / "results" / "demo" / "metadata.json").read_text())
    assert meta["status"] == "failed" and meta["failed_stage"] == "initialisation"


def test_the_enoise_command_loads_openblas_with_one_thread():
    """The command sets OPENBLAS_NUM_THREADS=1 before numpy loads (orchestrator/cli.py): no
    BLAS worker thread is started, so none spins beside the co-simulation.  Reference: the
    thread count (Linux /proc, the supported platform) of a plain ``import numpy`` on a
    machine with more than one core."""
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    setting = subprocess.run([sys.executable, "-c", "import orchestrator.cli, os; "
                              "print(os.environ['OPENBLAS_NUM_THREADS'])"],
                             capture_output=True, text=True, env=env, check=True)
    assert setting.stdout.strip() == "1"
    assert Path("/proc/self/task").is_dir(), "threads are counted in Linux /proc"
    count = "import os; print(len(os.listdir('/proc/self/task')))"
    with_cli = subprocess.run([sys.executable, "-c", "import orchestrator.cli, numpy; " + count],
                              capture_output=True, text=True, env=env, check=True)
    assert int(with_cli.stdout) == 1
    if (os.cpu_count() or 1) > 1:   # the reference: numpy alone starts OpenBLAS's workers
        plain = subprocess.run([sys.executable, "-c", "import numpy; " + count],
                               capture_output=True, text=True, env=env, check=True)
        assert int(plain.stdout) > 1
