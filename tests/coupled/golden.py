"""The golden take-off trajectory: its case, its sampling and its file.

The golden case is the default-suite closed-loop take-off of tests/coupled/conftest.py
(``TAKEOFF_CASES["engine"]``: scenarios/takeoff.toml, F16Flight + F100Engine (transient) +
JetNoise on a 400 m grid, flown to 10 s of level flight after the re-trim at 1500 m).
:func:`golden_rows` samples its time series once per second of simulated time;
``python -m tests.coupled.make_golden`` writes them to :data:`GOLDEN_FILE`, and
tests/coupled/test_golden_trajectory.py compares a fresh run with that file.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from enoise.constants import KT

GOLDEN_FILE = Path(__file__).resolve().parent / "data" / "golden_takeoff_250kcas.csv"
#: Label of the golden case in conftest.TAKEOFF_CASES.
GOLDEN_CASE = "engine"
#: Columns of the file: name, unit, format, and the time series it comes from.
COLUMNS = (
    ("t", "s", "{:.2f}"),
    ("x", "m", "{:.3f}"),
    ("h", "m", "{:.3f}"),
    ("kcas", "kt", "{:.4f}"),
    ("alpha", "deg", "{:.4f}"),
    ("theta", "deg", "{:.4f}"),
    ("throttle", "1", "{:.6f}"),
    ("thrust", "N", "{:.2f}"),
    ("phase", "1", "{:d}"),
)


def golden_rows(ts: dict) -> list[tuple]:
    """Rows (t, x, h, KCAS, alpha, theta, throttle, thrust, phase) of a take-off time series
    ``ts`` (name -> array, "time" included) at every whole second of its time span: x, h [m]
    (runway frame), KCAS = flight.V_cas / KT, alpha and theta [deg], flight.throttle,
    engine.thrust (installed net thrust) [N], flight.phase."""
    t = np.asarray(ts["time"], dtype=float)
    rows = []
    for k in range(int(math.floor(t[-1] + 1e-9)) + 1):
        i = int(np.argmin(np.abs(t - k)))
        if abs(t[i] - k) > 1e-6:
            raise ValueError(f"no communication point at t = {k} s")
        rows.append((float(k), float(ts["flight.x"][i]), float(ts["flight.h"][i]),
                     float(ts["flight.V_cas"][i]) / KT, math.degrees(float(ts["flight.alpha"][i])),
                     math.degrees(float(ts["flight.theta"][i])), float(ts["flight.throttle"][i]),
                     float(ts["engine.thrust"][i]), int(round(float(ts["flight.phase"][i])))))
    return rows


def write_golden(rows: list[tuple], path: Path = GOLDEN_FILE, header: str = "") -> None:
    """Write ``rows`` as CSV with '#' comment lines ``header`` and a column-name line."""
    lines = [f"# {ln}".rstrip() for ln in header.splitlines()]
    lines.append(",".join(f"{name}_{unit}" if unit != "1" else name for name, unit, _ in COLUMNS))
    for r in rows:
        cells = (fmt.format(v) for (_, _, fmt), v in zip(COLUMNS, r))
        lines.append(",".join(c[1:] if c.startswith("-") and float(c) == 0.0 else c for c in cells))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def read_golden(path: Path = GOLDEN_FILE) -> np.ndarray:
    """The golden rows as a float array (n, len(COLUMNS))."""
    body = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return np.array([[float(v) for v in ln.split(",")] for ln in body[1:]])
