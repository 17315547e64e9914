"""The report of one result folder: summary files, receiver-line CSVs, GeoJSON contours (when
the scenario has a ``[site]``) and the figures; what ``enoise run`` does after every run and
``enoise report`` does on demand.  Each part is tried on its own: a part that fails is
reported in :attr:`Report.problems` and the others are still written.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .result import load_result

__all__ = ["Report", "write_report"]


@dataclass
class Report:
    """What the report wrote (``files``), its printed summary (``text``), the notes of what it
    left out and why (``notes``) and the parts that failed (``problems``)."""

    result_dir: Path
    files: list[Path] = field(default_factory=list)
    text: str = ""
    notes: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


def write_report(result_dir: Path | str, figures: bool = True, worker=None) -> Report:
    """Write the report of a result folder (module docstring); ``figures=False`` skips the PNGs.
    ``worker``: a :class:`~.figures.FigureWorker` started earlier without a folder (e.g. while
    the run went on), given this folder where a second process is worthwhile, else closed."""
    from .summary import build_summary, format_summary, write_receiver_lines, write_summary

    res = load_result(result_dir)
    rep = Report(res.path)
    if figures:
        from .figures import FigureWorker

        if FigureWorker.worthwhile(res):   # its figures drawn while this one writes the rest
            worker = worker or FigureWorker()
            worker.submit(res.path)
    if worker is not None and worker.out is None:
        worker.close()
        worker = None
    summary = None
    try:
        summary = build_summary(res)
        rep.files += write_summary(res, summary)
        rep.text = format_summary(summary)
    except Exception as exc:  # noqa: BLE001 - one part failing must not stop the others
        rep.problems.append(f"summary: {type(exc).__name__}: {exc}")
    try:
        rep.files += write_receiver_lines(res)
    except Exception as exc:  # noqa: BLE001
        rep.problems.append(f"receiver lines: {type(exc).__name__}: {exc}")
    try:
        from .site import site_from_folder

        site, origin = site_from_folder(res.path)
        if site is None:
            rep.notes.append(f"no contours.geojson: {origin}")
        elif not res.has_noise("x", "y"):
            rep.notes.append("no contours.geojson: no noise result")
        else:
            from .geojson import write_contours_geojson

            rep.files.append(write_contours_geojson(res, site))
    except Exception as exc:  # noqa: BLE001
        rep.problems.append(f"GeoJSON: {type(exc).__name__}: {exc}")
    if figures:
        try:
            from .figures import draw_figures

            rep.files += draw_figures(res, problems=rep.problems, worker=worker or False)
        except Exception as exc:  # noqa: BLE001
            rep.problems.append(f"figures: {type(exc).__name__}: {exc}")
        finally:
            if worker is not None:
                worker.close()
    return rep
