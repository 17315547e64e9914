"""The summary of a result folder: ``summary.json``, ``summary.csv``, ``contours.csv``, the
receiver-line CSVs and the short printed summary.

``summary.json`` holds the run (status, message, scenario, procedure, phases), the take-off
events (:mod:`.events`), the contour table of SEL and LA,max at 65..100 dB(A) (area [km^2],
length = x extent and width = y extent [km], cut by the grid edge; :mod:`.contour_geometry`),
and LA,max and SEL at each observer (total, per flight phase and per noise source -- with the
source's share of the sound exposure -- when the noise result has them).  ``summary.csv`` is the same as one long table (section, item, quantity, value, unit);
``contours.csv`` the contour table alone.  ``receiver_line_y<y>.csv`` holds, along each
receiver line of the noise result, x [m], LA_max, SEL [dB(A)], t_LA_max [s] and per phase
``LA_max_<n>_<name>`` / ``SEL_<n>_<name>``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..results import atomic_open, write_csv_atomic, write_json_atomic
from .contour_geometry import TABLE_LEVELS, contour_table
from .events import takeoff_events
from .result import ResultFolder

__all__ = ["build_summary", "write_summary", "write_receiver_lines", "format_summary", "phase_column"]


def phase_column(metric: str, number: int, name: str) -> str:
    """Column name of a per-phase value, e.g. ``LA_max_5_second_climb``."""
    slug = "_".join(str(name).replace("-", " ").split())
    return f"{metric}_{int(number)}_{slug}"


def _f(v) -> float:
    return float(v) if v is not None else float("nan")


def source_contributions(names, total_sel: float, source_lam, source_sel) -> dict:
    """{source: {"LA_max_dBA", "SEL_dBA", "SEL_share_pct"}} at one observer: each source's own
    LA,max and SEL and its share of the total sound exposure, 100 10^((SEL_s - SEL)/10) [%]
    (incoherent sources: the shares add up to 100 %)."""
    return {str(n): {"LA_max_dBA": float(source_lam[i]), "SEL_dBA": float(source_sel[i]),
                     "SEL_share_pct": float(100.0 * 10.0 ** ((source_sel[i] - total_sel) / 10.0))}
            for i, n in enumerate(names)}


def observer_table(res: ResultFolder) -> list[dict]:
    """Per observer: name, x, y [m], LA_max, SEL [dB(A)], t_LA_max [s] and, when present,
    ``phases``: {phase name: {"LA_max", "SEL"}} and ``sources``: {source name: {"LA_max",
    "SEL", "SEL_share_pct"}} (:func:`source_contributions`)."""
    ox, oy = res.n("obs_x"), res.n("obs_y")
    if ox is None or oy is None:
        return []
    lam, sel, tmax = res.n("obs_LA_max"), res.n("obs_SEL"), res.n("obs_t_LA_max")
    p_lam, p_sel = res.n("obs_phase_LA_max"), res.n("obs_phase_SEL")
    phases = res.phases() if p_lam is not None else []
    s_names, s_lam, s_sel = res.n("source_names"), res.n("obs_source_LA_max"), res.n("obs_source_SEL")
    rows = []
    for k in range(len(ox)):
        row = {"name": f"obs{k + 1}", "x_m": float(ox[k]), "y_m": float(oy[k]),
               "LA_max_dBA": _f(lam[k] if lam is not None else None),
               "SEL_dBA": _f(sel[k] if sel is not None else None),
               "t_LA_max_s": _f(tmax[k] if tmax is not None else None)}
        if p_lam is not None and len(phases) == p_lam.shape[0]:
            row["phases"] = {name: {"number": num, "LA_max_dBA": float(p_lam[i, k]),
                                    "SEL_dBA": float(p_sel[i, k]) if p_sel is not None else float("nan")}
                             for i, (num, name) in enumerate(phases)}
        if s_names is not None and s_lam is not None and s_sel is not None and sel is not None \
                and len(s_names) == np.shape(s_lam)[0] and np.shape(s_lam)[1] == len(ox):
            row["sources"] = source_contributions(s_names, float(sel[k]), s_lam[:, k], s_sel[:, k])
        rows.append(row)
    return rows


def build_summary(res: ResultFolder, levels=TABLE_LEVELS) -> dict:
    """The summary of a result folder as a dict (module docstring); every part that the
    folder lacks is replaced by a note saying so."""
    notes: list[str] = []
    scenario = res.metadata.get("scenario") or {}
    events, event_note = takeoff_events(res)
    summary: dict = {
        "result_dir": str(res.path),
        "status": res.status,
        "message": res.metadata.get("message", ""),
        "scenario": {"name": scenario.get("name"), "path": scenario.get("path")},
        "procedure": res.procedure(),
        "phases": [{"number": n, "name": nm} for n, nm in res.phases()],
        "events": [e.as_dict() for e in events],
        "events_note": event_note,
    }
    contours = []
    if res.has_noise("x", "y"):
        x, y = res.n("x"), res.n("y")
        summary["grid"] = {"x_min_m": float(x[0]), "x_max_m": float(x[-1]), "y_min_m": float(y[0]),
                           "y_max_m": float(y[-1]), "spacing_x_m": float(x[1] - x[0]) if len(x) > 1 else None,
                           "spacing_y_m": float(y[1] - y[0]) if len(y) > 1 else None}
        for metric in ("SEL", "LA_max"):
            grid = res.n(metric)
            if grid is None:
                notes.append(f"noise.npz has no {metric}")
                continue
            contours += [c.as_dict() for c in contour_table(x, y, grid, levels, metric)]
            summary.setdefault("max_dBA", {})[metric] = float(np.max(grid))
    else:
        notes.append("no noise result (noise.npz) in the folder: no contours, observers or receiver lines")
    summary["contours"] = contours
    cut = sorted({c["level"] for c in contours if c["cut_by_grid_edge"] and c["area_km2"] > 0})
    if cut:
        notes.append("contours cut by the grid edge (areas, lengths, widths are lower bounds) at "
                     + ", ".join(f"{L:g}" for L in cut) + " dB(A): enlarge the grid")
    summary["observers"] = observer_table(res)
    lines = res.n("line_y")
    summary["receiver_lines_y_m"] = [float(v) for v in lines] if lines is not None else []
    summary["notes"] = notes
    return summary


def _csv_rows(summary: dict) -> list[tuple]:
    rows: list[tuple] = [("run", "status", "status", summary["status"], ""),
                         ("run", "message", "message", summary["message"], "")]
    units = {"t": "s", "x": "m", "h": "m", "kcas": "kt", "throttle": "-", "thrust": "N"}
    for e in summary["events"]:
        if not e["reached"]:
            rows.append(("event", e["label"], "reached", "no", ""))
            continue
        for q, u in units.items():
            rows.append(("event", e["label"], q, e[q], u))
    if not summary["events"]:
        rows.append(("event", "-", "note", summary["events_note"], ""))
    for c in summary["contours"]:
        item = f"{c['metric']} {c['level']:g} dB(A)"
        rows += [("contour", item, "area", c["area_km2"], "km2"), ("contour", item, "length", c["length_km"], "km"),
                 ("contour", item, "width", c["width_km"], "km"),
                 ("contour", item, "cut_by_grid_edge", int(c["cut_by_grid_edge"]), "0/1")]
    for o in summary["observers"]:
        item = f"{o['name']} (x={o['x_m']:g} m; y={o['y_m']:g} m)"
        rows += [("observer", item, "LA_max", o["LA_max_dBA"], "dB(A)"), ("observer", item, "SEL", o["SEL_dBA"], "dB(A)"),
                 ("observer", item, "t_LA_max", o["t_LA_max_s"], "s")]
        for name, p in o.get("phases", {}).items():
            rows += [("observer", item, f"LA_max {name}", p["LA_max_dBA"], "dB(A)"),
                     ("observer", item, f"SEL {name}", p["SEL_dBA"], "dB(A)")]
        for name, p in o.get("sources", {}).items():
            rows += [("observer", item, f"LA_max source {name}", p["LA_max_dBA"], "dB(A)"),
                     ("observer", item, f"SEL source {name}", p["SEL_dBA"], "dB(A)"),
                     ("observer", item, f"SEL share source {name}", p["SEL_share_pct"], "%")]
    for n in summary["notes"]:
        rows.append(("note", "-", "note", n, ""))
    return rows


def _cell(v):
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.10g}"
    return v


def write_summary(res: ResultFolder, summary: dict) -> list[Path]:
    """Write ``summary.json``, ``summary.csv`` and ``contours.csv`` into the result folder."""
    out = [write_json_atomic(res.path / "summary.json", summary)]
    with atomic_open(res.path / "summary.csv", "w") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(("section", "item", "quantity", "value", "unit"))
        for row in _csv_rows(summary):
            w.writerow([_cell(v) for v in row])
    out.append(res.path / "summary.csv")
    if summary["contours"]:
        with atomic_open(res.path / "contours.csv", "w") as f:
            keys = ("metric", "level", "area_km2", "length_km", "width_km", "x_min_km", "x_max_km",
                    "y_min_km", "y_max_km", "n_parts", "n_holes", "cut_by_grid_edge")
            w = csv.writer(f, lineterminator="\n")
            w.writerow(keys)
            for c in summary["contours"]:
                w.writerow([_cell(int(c[k]) if k == "cut_by_grid_edge" else c[k]) for k in keys])
        out.append(res.path / "contours.csv")
    return out


def line_file_name(y: float) -> str:
    """``receiver_line_y<y>.csv`` with y in m as the shortest exact-enough number."""
    return f"receiver_line_y{float(y):g}.csv"


def write_receiver_lines(res: ResultFolder) -> list[Path]:
    """One CSV per receiver line (module docstring); none when the noise result has no
    ``line_*`` keys."""
    if not res.has_noise("line_y", "line_x", "line_LA_max"):
        return []
    ly, lx = res.n("line_y"), res.n("line_x")
    lam, sel, tmax = res.n("line_LA_max"), res.n("line_SEL"), res.n("line_t_LA_max")
    p_lam, p_sel = res.n("line_phase_LA_max"), res.n("line_phase_SEL")
    phases = res.phases()
    written = []
    for j, yv in enumerate(ly):
        cols = {"x": lx, "LA_max": lam[j]}
        if sel is not None:
            cols["SEL"] = sel[j]
        if tmax is not None:
            cols["t_LA_max"] = tmax[j]
        if p_lam is not None and len(phases) == p_lam.shape[0]:
            for i, (num, name) in enumerate(phases):
                cols[phase_column("LA_max", num, name)] = p_lam[i, j]
                if p_sel is not None:
                    cols[phase_column("SEL", num, name)] = p_sel[i, j]
        written.append(write_csv_atomic(
            res.path / line_file_name(yv), cols,
            header_comment=f"receiver line y = {float(yv):g} m: x [m], LA_max and SEL [dB(A)], t_LA_max [s] "
                           "(reception time); per phase LA_max_<n>_<name>, SEL_<n>_<name> (-100 = nothing received)"))
    return written


def format_summary(summary: dict, levels_shown=(65.0, 80.0, 90.0, 100.0)) -> str:
    """The short printed summary: status, events, a few contour areas, observers, notes."""
    out = [f"{summary['result_dir']}: {summary['status']}: {summary['message']}"]
    if summary["events"]:
        out.append(f"  {'event':33s} {'t [s]':>7s} {'x [m]':>8s} {'h [m]':>7s} {'KCAS':>6s} {'thr':>5s} {'F [kN]':>7s}")
        for e in summary["events"]:
            if e["reached"]:
                out.append(f"  {e['label']:33s} {e['t']:7.1f} {e['x']:8.0f} {e['h']:7.0f} {e['kcas']:6.1f} "
                           f"{e['throttle']:5.3f} {e['thrust'] / 1e3:7.1f}")
            else:
                out.append(f"  {e['label']:33s} not reached")
    else:
        out.append(f"  {summary['events_note']}")
    shown = [c for c in summary["contours"] if c["level"] in levels_shown]
    if shown:
        out.append(f"  {'contour':20s} {'area km2':>9s} {'length km':>9s} {'width km':>8s}")
        for c in shown:
            flag = "  cut by grid edge" if c["cut_by_grid_edge"] and c["area_km2"] > 0 else ""
            out.append(f"  {c['metric'] + ' ' + format(c['level'], 'g') + ' dB(A)':20s} {c['area_km2']:9.2f} "
                       f"{c['length_km']:9.2f} {c['width_km']:8.2f}{flag}")
    for o in summary["observers"]:
        out.append(f"  {o['name']} ({o['x_m']:g}, {o['y_m']:g}) m: LA,max {o['LA_max_dBA']:.1f} dB(A), "
                   f"SEL {o['SEL_dBA']:.1f} dB(A)")
    with_sources = [o for o in summary["observers"] if o.get("sources")]
    if with_sources:
        names = list(with_sources[0]["sources"])
        out.append("  per source, LA,max / SEL [dB(A)] (share of the SEL energy):")
        out.append("  " + f"{'':6s}" + "".join(f" {n:>20s}" for n in names))
        for o in with_sources:
            cells = "".join(f" {p['LA_max_dBA']:5.1f}/{p['SEL_dBA']:5.1f} ({p['SEL_share_pct']:4.1f}%)"
                            for p in o["sources"].values())
            out.append(f"  {o['name']:6s}{cells}")
    for n in summary["notes"]:
        out.append(f"  note: {n}")
    return "\n".join(out)
