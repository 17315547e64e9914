"""Shared helpers of the study scripts: run scenario cases on the real FMUs, summarise a
take-off (path figures, noise contour areas, observer levels, fuel)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from enoise.constants import KT
from enoise.contours import contour_area, touches_boundary

ROOT = Path(__file__).resolve().parents[1]


def edited(system, edits: dict):
    """``system`` with parameters ("instance.name": SI value) and settings ("settings.field")
    replaced."""
    settings = system.settings
    params = {c.name: dict(c.parameters) for c in system.components}
    for key, value in edits.items():
        inst, _, name = key.partition(".")
        if inst == "settings":
            settings = dataclasses.replace(settings, **{name: value})
        else:
            params[inst][name] = value
    comps = tuple(dataclasses.replace(c, parameters=params[c.name]) for c in system.components)
    return dataclasses.replace(system, components=comps, settings=settings)


def run_scenario(scenario: Path | str, result_root: Path | str, edits: dict | None = None,
                 workers: int = 2, fmu_resolver=None, timeout: float | None = 1800.0):
    """Run every case of a scenario file (its [sweep], or the base case), each in its own
    worker process; ``edits`` apply to every case.  Returns [(label, RunResult, noise dict)]."""
    from orchestrator.master import run_cases
    from orchestrator.scenario import load_scenario_file

    sc = load_scenario_file(Path(scenario), fmu_resolver=fmu_resolver)
    labels = [label for label, _ in sc.cases]
    systems = [edited(s, edits or {}) for _, s in sc.cases]
    dirs = [Path(result_root) / label for label in labels]
    results = run_cases(systems, dirs, workers=workers, timeout=timeout)
    out = []
    for label, res, d in zip(labels, results, dirs):
        noise = None
        if (d / "noise.npz").is_file():
            with np.load(d / "noise.npz") as z:
                noise = {k: z[k] for k in z.files}
        out.append((label, res, noise))
    return out


def takeoff_summary(label: str, res, noise, levels=(85.0, 90.0, 95.0), h_final: float = 1500.0) -> dict:
    """Figures of one take-off: status, lift-off distance/KCAS, start of the CAS climb,
    distance and time to h_final - 10 m, mean climb angle of the CAS segment, fuel burnt
    (integral of engine.fuel_flow, kg), SEL contour areas [km2] at ``levels`` (with a flag
    when the contour reaches the grid edge), observer LA_max and SEL [dB(A)]."""
    v = res.values
    t = res.time
    row = {"case": label, "status": res.status}
    if res.status != "done" or t.size < 2:
        row["message"] = res.message
        return row
    x, h = v["flight.x"], v["flight.h"]
    i_lof = int(np.argmax(v["flight.on_ground"] < 0.5))
    i5 = int(np.argmax(v["flight.phase"] >= 5))
    i6 = int(np.argmax(v["flight.phase"] >= 6))
    reached = np.nonzero(h >= h_final - 10.0)[0]
    row.update(
        x_lof=float(x[i_lof]), kcas_lof=float(v["flight.V_cas"][i_lof] / KT), t_lof=float(t[i_lof]),
        t_cas=float(t[i5]), x_cas=float(x[i5]),
        climb_deg=float(np.degrees(np.arctan2(h[i6] - h[i5], x[i6] - x[i5]))),
        x_final=float(x[reached[0]]) if reached.size else float("nan"),
        t_final=float(t[reached[0]]) if reached.size else float("nan"),
    )
    if "engine.fuel_flow" in v:
        row["fuel_kg"] = float(np.trapezoid(v["engine.fuel_flow"], t))
    if noise is not None:
        for L in levels:
            row[f"SEL{L:.0f}_km2"] = contour_area(noise["x"], noise["y"], noise["SEL"], L) / 1e6
            row[f"SEL{L:.0f}_cut"] = touches_boundary(noise["SEL"], L)
        for k in range(noise["obs_x"].size):
            row[f"obs{k + 1}_LA_max"] = float(noise["obs_LA_max"][k])
            row[f"obs{k + 1}_SEL"] = float(noise["obs_SEL"][k])
    return row


def format_table(rows: list[dict], columns: list[tuple[str, str, str]]) -> str:
    """Plain-text table: ``columns`` = (key, heading, format)."""
    head = " | ".join(h for _, h, _ in columns)
    lines = [head, "-" * len(head)]
    for r in rows:
        cells = []
        for key, h, fmt in columns:
            val = r.get(key)
            if val is None:
                cells.append("-".rjust(len(h)))
            elif isinstance(val, str):
                cells.append(val.rjust(len(h)))
            else:
                s = format(val, fmt)
                if r.get(key.replace("_km2", "_cut")) is True and key.endswith("_km2"):
                    s += "*"
                cells.append(s.rjust(len(h)))
        lines.append(" | ".join(cells))
    return "\n".join(lines)
