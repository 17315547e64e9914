"""Shared pieces of the FMU tests that drive an FMU through fmpy in a child process.

A pythonfmu instance whose Python code raised must not be freed in the test process: the
interpreter can crash at exit (PythonFMU bug reports
https://github.com/NTNU-IHB/PythonFMU/issues/213 and /228).  So each such
case runs as a small driver script in its own process:

- ``run_child(script_text, *args, timeout)`` (test process) runs ``sys.executable -c
  script_text args...`` with the repository root on PYTHONPATH and returns the JSON object
  the script printed last on its standard output;
- ``open_fmu(path, unzip_dir, instance_name)`` (child script) extracts and instantiates the
  FMU with logging on and returns the instance, its variables by name and the list the
  FMU's log messages are appended to.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]


def open_fmu(path, unzip_dir, instance_name):
    """Extract the FMU at `path` into `unzip_dir` and instantiate it (co-simulation,
    loggingOn=True, a logger that collects every message as text).

    Returns (fmu, variables_by_name, messages): the fmpy FMU2Slave, the model variables
    keyed by name, and the list the FMU's log messages are appended to.
    """
    from fmpy import calloc, extract, free, read_model_description
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

    md = read_model_description(str(path))
    variables = {v.name: v for v in md.modelVariables}
    messages = []

    def logger(component, instance, status, category, message):
        messages.append(message.decode(errors="replace"))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path), unzipdir=str(unzip_dir)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
    fmu.instantiate(loggingOn=True, callbacks=callbacks)  # fmu keeps `callbacks` alive
    return fmu, variables, messages


def run_child(script_text, *args, timeout):
    """Run `script_text` with ``sys.executable -c`` and the arguments (as strings), the
    repository root first on PYTHONPATH, and return the last line of its standard output
    that starts with "{" parsed as JSON (fails the test when there is none)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT), env.get("PYTHONPATH")) if p)
    proc = subprocess.run([sys.executable, "-c", script_text, *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    assert lines, (f"driver produced no result: rc={proc.returncode}\n"
                   f"{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return json.loads(lines[-1])
