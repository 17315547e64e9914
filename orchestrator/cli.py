"""The ``enoise`` command line: build, run, report, plot, compare, export-ssp, validate, info.

Exit codes: 0 done; 1 a run or build failed (or was interrupted), or validation found
problems; 2 bad input (invalid scenario/SSP, missing file, or parameters an FMU rejects at
initialisation, e.g. a climb KCAS below the stall speed; a missing result folder or one
without noise.npz) - every problem is printed, no traceback. ``run`` writes the report of
every case (summary, contours, figures: enoise.post.report) unless ``--no-report``, the
figures unless ``--no-plots``, and for a sweep the comparison of its cases in the top folder.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import sys
import textwrap
from pathlib import Path

# One BLAS thread, set before numpy loads OpenBLAS (a value the user set is kept).  The models'
# matrix products are small, but one (the footprint-completion bound, once a second of flight)
# is large enough for OpenBLAS to hand half to its second thread, which then spins between
# calls: on the default take-off at 50 m that thread took 3.5-4 s of CPU from the
# co-simulation's threads and from cases run in parallel (the same results to the bit; the
# single run's wall time did not change measurably on a two-core machine).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from enoise.errors import CouplingError, ScenarioError  # noqa: E402

EXIT_DONE, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def max_workers() -> int:
    """Most worker processes ``enoise run --workers`` accepts: 4 per CPU core."""
    return 4 * (os.cpu_count() or 1)


def _version() -> str:
    import enoise

    return enoise.__version__


def _print_problems(title: str, problems: list[str]) -> None:
    print(f"enoise: {title}", file=sys.stderr)
    for p in problems:
        print(f"  - {p}", file=sys.stderr)


# ------------------------------------------------------------------------------------ build


def cmd_build(args) -> int:
    from .build import BuildError, build_all, build_fmu, build_fmu3, default_build_dir

    out = Path(args.out) if args.out else default_build_dir()
    try:
        if args.scripts:
            missing = [s for s in args.scripts if not Path(s).is_file()]
            if missing:
                _print_problems("bad input", [f"script {s} does not exist" for s in missing])
                return EXIT_BAD_INPUT
            build = build_fmu if args.fmi == 2 else build_fmu3
            built = {Path(s).stem: build(Path(s), out) for s in args.scripts}
        else:
            built = build_all(out, demo=args.demo, fmi=args.fmi)
    except BuildError as exc:
        _print_problems(f"build failed ({exc.script})", exc.problems)
        return EXIT_FAILED
    for name, path in built.items():
        print(f"{name}: {path}")
    if not built:
        print("no FMU scripts found in fmus/ (use --demo for the demonstration FMUs)")
    return EXIT_DONE


# -------------------------------------------------------------------------------------- run


def _load(path: Path, workdir: Path):
    """([(label, System), ...] cases, default result folder) of a scenario or SSP file."""
    if path.suffix.lower() == ".ssp":
        from .ssp import read_ssp

        system = read_ssp(path, workdir)
        system = dataclasses.replace(system, source=path.resolve())
        return [("base", system)], Path("results") / path.stem
    from .scenario import load_scenario_file

    sc = load_scenario_file(path)
    cases = [(label, dataclasses.replace(s, source=path.resolve())) for label, s in sc.cases]
    result_dir = sc.result_dir if sc.result_dir is not None else Path("results") / path.stem
    return cases, result_dir


def _summary(label: str, result) -> str:
    where = f" -> {result.result_dir}" if result.result_dir else ""
    return f"{label}: {result.status}: {result.message}{where}"


def cmd_run(args) -> int:
    from .master import run_cases, simulate

    from .resultdir import ResultDirLock, prepare_result_dir
    from .signals import temporary_folder

    path = Path(args.file)
    problems = []
    if not path.is_file():
        problems.append(f"{path}: file not found")
    if not 1 <= args.workers <= max_workers():
        problems.append(f"--workers {args.workers}: allowed 1..{max_workers()} (4 per CPU core)")
    if args.result_dir is not None:
        try:  # before the scenario's FMUs are built: a folder that cannot be written is found now
            prepare_result_dir(args.result_dir, "--result-dir")
        except ScenarioError as exc:
            problems.extend(exc.problems)
    if problems:
        _print_problems("bad input", problems)
        return EXIT_BAD_INPUT
    with temporary_folder("enoise-ssp-") as workdir:
        try:
            cases, result_dir = _load(path, workdir)
        except ScenarioError as exc:
            _print_problems(f"{path} is invalid", exc.problems)
            return EXIT_BAD_INPUT
        except FileNotFoundError as exc:
            _print_problems(f"{path} is invalid", [str(exc)])
            return EXIT_BAD_INPUT
        if args.result_dir:
            result_dir = Path(args.result_dir)
        progress = None if args.progress is None else args.progress
        cluster = _cluster(args)
        worker = None
        if len(cases) == 1 and cluster is None and args.report and args.plots:
            worker = _figure_worker()
        try:
            if len(cases) == 1 and cluster is None:
                results = [(cases[0][0], simulate(cases[0][1], result_dir, progress=progress))]
            else:
                top = prepare_result_dir(result_dir)
                dirs = [top / label for label, _ in cases] if len(cases) > 1 else [top]
                where = (f"on the Dask scheduler {cluster}" if cluster not in (None, "local") else
                         f"on a local Dask cluster of {args.workers} worker process(es)" if cluster else
                         f"{args.workers} worker process(es) at a time")
                print(f"{len(cases)} case(s), {where}", file=sys.stderr)
                with ResultDirLock(top):  # one sweep at a time writes this folder
                    res = run_cases([s for _, s in cases], dirs, workers=args.workers, cluster=cluster,
                                    progress=progress)
                results = list(zip([label for label, _ in cases], res))
        except ScenarioError as exc:
            _print_problems(f"{path} is invalid", exc.problems)
            if worker is not None:
                worker.close()
            return EXIT_BAD_INPUT
    code = EXIT_DONE
    for label, r in results:
        if args.verbose:
            for line in r.log:
                print(f"{label}: {line}", file=sys.stderr)
        print(_summary(label, r))
        if r.status != "done" and r.metadata.get("failed_stage") == "initialisation":
            # an FMU rejected its parameters at initialisation: bad input, not a failed run
            print(f"{label}: bad input: an FMU rejected its parameters at initialisation "
                  "(see its log message above)", file=sys.stderr)
            code = max(code, EXIT_BAD_INPUT)
        elif r.status != "done":
            code = EXIT_FAILED if code != EXIT_BAD_INPUT else code
        if args.report and r.result_dir is not None and r.status in ("done", "failed", "interrupted"):
            _report(label, r.result_dir, figures=args.plots, verbose=len(results) == 1,
                    worker=worker)
            worker = None
    if worker is not None:
        worker.close()
    if args.report and len(results) > 1:
        _compare_sweep(result_dir, [r.result_dir for _, r in results if r.result_dir is not None],
                       [label for label, r in results if r.result_dir is not None], figure=args.plots)
    return code


def _cluster(args) -> str | None:
    """The Dask cluster of ``--scheduler`` / ``--dask`` ("local"), or None (local processes)."""
    if getattr(args, "scheduler", None):
        return args.scheduler
    return "local" if getattr(args, "dask", False) else None


def _add_cluster_options(parser) -> None:
    parser.add_argument("--workers", type=int, default=1,
                        help="worker processes for the cases (default 1); with --dask the local "
                             "Dask cluster's worker processes")
    parser.add_argument("--dask", action="store_true",
                        help="run the cases on a local Dask distributed cluster of --workers processes")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run the cases on a running Dask cluster, e.g. tcp://10.0.0.5:8786 "
                             "(FMUs are shipped to its workers, results gathered here)")


def _add_progress_options(parser, what: str) -> None:
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help=f"show {what} (default: only on a terminal); a sweep names the cases "
                        "not done at the end")
    g.add_argument("--no-progress", dest="progress", action="store_false")


def _figure_worker():
    """A figure process started now, so that its imports overlap the run
    (enoise.post.figures.FigureWorker), or None with one CPU core."""
    import os

    if (os.cpu_count() or 1) < 2:
        return None
    from enoise.post.figures import FigureWorker

    return FigureWorker()


def _report(label: str, result_dir: Path, figures: bool, verbose: bool, worker=None) -> None:
    """The report of one result folder (enoise.post.report); a report problem never fails the
    run: it is printed and the run's exit code stands.  ``worker``: a figure process started
    before the run (_figure_worker), used or closed by the report."""
    try:
        from enoise.post.report import write_report

        rep = write_report(Path(result_dir), figures=figures, worker=worker)
    except Exception as exc:  # noqa: BLE001 - the results are written; report and go on
        print(f"{label}: the report of {result_dir} failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        if worker is not None:
            worker.close()
        return
    if verbose and rep.text:
        print(rep.text)
    for problem in rep.problems:
        print(f"{label}: report problem: {problem}", file=sys.stderr)
    print(f"{label}: report: {len(rep.files)} files in {rep.result_dir}")


def _compare_sweep(top: Path, dirs: list[Path], labels: list[str], figure: bool) -> None:
    """The comparison of a sweep's cases (those with a noise result) in its top folder; a
    problem is printed, never fails the run."""
    keep = [(d, lab) for d, lab in zip(dirs, labels) if (Path(d) / "noise.npz").is_file()]
    if len(keep) < 2:
        if keep:
            print("no comparison: only one case has a noise result", file=sys.stderr)
        return
    try:
        from enoise.post.compare import compare_results

        cmp = compare_results([d for d, _ in keep], Path(top), labels=[lab for _, lab in keep], figure=figure)
    except Exception as exc:  # noqa: BLE001
        print(f"the comparison of the sweep in {top} failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return
    print(cmp.text)
    print(f"comparison: {', '.join(p.name for p in cmp.files)} in {top}")


# -------------------------------------------------------------------------------------- ops


def cmd_ops(args) -> int:
    from .ops import load_operations, run_operations

    path = Path(args.file)
    try:
        ops = load_operations(path)
    except ScenarioError as exc:
        _print_problems(f"{path} is invalid", exc.problems)
        return EXIT_BAD_INPUT
    result_dir = Path(args.result_dir) if args.result_dir else (ops.result_dir or Path("results") / path.stem)
    try:
        summary, text, runs = run_operations(ops, result_dir, workers=args.workers, cluster=_cluster(args),
                                             progress=args.progress)
    except ScenarioError as exc:
        _print_problems(f"{path} is invalid", exc.problems)
        return EXIT_BAD_INPUT
    for label, r in runs.items():
        print(_summary(f"flight {label}", r))
    print(text)
    print(f"operations: ops.npz, ops_contours.csv, ops_contours.geojson, ops_summary.json/.csv in {result_dir}")
    if any(r.status != "done" and r.metadata.get("failed_stage") == "initialisation" for r in runs.values()):
        return EXIT_BAD_INPUT
    return EXIT_DONE if summary["status"] == "done" else EXIT_FAILED


# ------------------------------------------------------------------- report / plot / compare


def _result_folders(paths: list[str], command: str) -> tuple[list[Path], list[str]]:
    """(folders, problems) of result-folder arguments: each must exist and hold noise.npz."""
    problems = []
    folders = []
    for p in paths:
        d = Path(p)
        if not d.is_dir():
            problems.append(f"{d}: no such result folder")
        elif not (d / "noise.npz").is_file():
            problems.append(f"{d}: not a result folder with a noise result (no noise.npz); "
                            f"'enoise {command}' needs the folder a run wrote")
        else:
            folders.append(d)
    return folders, problems


def cmd_report(args) -> int:
    folders, problems = _result_folders(args.results, "report")
    if problems:
        _print_problems("bad input", problems)
        return EXIT_BAD_INPUT
    from enoise.post.report import write_report

    code = EXIT_DONE
    for d in folders:
        rep = write_report(d, figures=args.plots)
        if rep.text:
            print(rep.text)
        for note in rep.notes:
            print(f"{d}: {note}", file=sys.stderr)
        if rep.problems:
            _print_problems(f"{d}: part of the report failed", rep.problems)
            code = EXIT_FAILED
        print(f"{d}: {len(rep.files)} files")
    return code


def cmd_plot(args) -> int:
    folders, problems = _result_folders(args.results, "plot")
    if problems:
        _print_problems("bad input", problems)
        return EXIT_BAD_INPUT
    from enoise.post.figures import draw_figures
    from enoise.post.result import load_result

    code = EXIT_DONE
    for d in folders:
        failed: list[str] = []
        written = draw_figures(load_result(d), problems=failed)
        if failed:
            _print_problems(f"{d}: some figures could not be drawn", failed)
            code = EXIT_FAILED
        print(f"{d}: {len(written)} figures: {', '.join(p.name for p in written)}")
    return code


def cmd_compare(args) -> int:
    import math

    paths = list(args.results)
    out = Path(args.output) if args.output else None
    if len(paths) == 1 and Path(paths[0]).is_dir() and not (Path(paths[0]) / "noise.npz").is_file():
        # a sweep's top folder: its case sub-folders
        subs = sorted(str(p) for p in Path(paths[0]).iterdir() if (p / "noise.npz").is_file())
        if subs:
            out = out or Path(paths[0])
            paths = subs
    folders, problems = _result_folders(paths, "compare")
    if not problems and len(folders) < 2:
        problems.append("compare needs at least two result folders (or one sweep folder holding them)")
    if not math.isfinite(args.level) or not 0.0 < args.level < 200.0:
        problems.append(f"--level {args.level:g}: must be a level between 0 and 200 dB(A)")
    if problems:
        _print_problems("bad input", problems)
        return EXIT_BAD_INPUT
    from enoise.post.compare import compare_results

    cmp = compare_results(folders, out or Path("comparison"), level=args.level)
    print(cmp.text)
    print(f"comparison: {', '.join(str(p) for p in cmp.files)}")
    return EXIT_DONE


# ------------------------------------------------------------------------------- export-ssp


def cmd_export_ssp(args) -> int:
    from .portable import initial_inputs, stop_condition_closure, stop_time_for_export
    from .scenario import load_scenario
    from .ssp import write_ssp

    path = Path(args.scenario)
    try:
        system = load_scenario(path)
        if args.stop_run:
            stop = stop_time_for_export(system)
            if stop is not None:
                print(f"stop time {stop:g} s: {system.settings.stop_when} became true in a run of "
                      f"{', '.join(stop_condition_closure(system))} (written as the package's "
                      "DefaultExperiment stopTime)")
                system = dataclasses.replace(system, settings=dataclasses.replace(system.settings, stop=stop))
        starts = initial_inputs(system) if args.initial_run else None
        if starts:
            print(f"initial inputs of {', '.join(sorted(starts))} from a first step of the whole "
                  "system (written as the inputs' start values of the FMUs in the package)")
        out = write_ssp(system, Path(args.output), input_starts=starts)
    except ScenarioError as exc:
        _print_problems(f"{path} is invalid", exc.problems)
        return EXIT_BAD_INPUT
    except FileNotFoundError as exc:
        _print_problems("bad input", [str(exc)])
        return EXIT_BAD_INPUT
    except CouplingError as exc:
        _print_problems("the run at export failed", [str(exc)])
        return EXIT_FAILED
    print(out)
    return EXIT_DONE


# --------------------------------------------------------------------------------- validate


def cmd_validate(args) -> int:
    from fmpy.validation import validate_fmu

    missing = [f for f in args.fmus if not Path(f).is_file()]
    if missing:
        _print_problems("bad input", [f"{f}: file not found" for f in missing])
        return EXIT_BAD_INPUT
    code = EXIT_DONE
    for f in args.fmus:
        try:
            problems = validate_fmu(str(f))
        except Exception as exc:  # noqa: BLE001 - not an FMU (not a zip, no model description)
            _print_problems("bad input", [f"{f}: not an FMU: {type(exc).__name__}: {exc}"])
            code = EXIT_BAD_INPUT
            continue
        if problems:
            code = EXIT_FAILED
            _print_problems(f"{f}: {len(problems)} problem(s)", problems)
        else:
            print(f"{f}: valid")
    return code


# ------------------------------------------------------------------------------------- info


def cmd_info(args) -> int:
    from fmpy import read_model_description

    path = Path(args.fmu)
    if not path.is_file():
        _print_problems("bad input", [f"{path}: file not found"])
        return EXIT_BAD_INPUT
    try:
        md = read_model_description(str(path))
    except Exception as exc:  # not an FMU: bad input, reported without traceback
        _print_problems("bad input", [f"{path}: cannot read modelDescription.xml: {exc}"])
        return EXIT_BAD_INPUT
    print(f"{md.modelName}  (FMI {md.fmiVersion}, {md.generationTool}, guid {md.guid})")
    if md.description:
        print(md.description)
    exp = md.defaultExperiment
    if exp is not None:
        print(f"default experiment: start {exp.startTime} s, stop {exp.stopTime} s, step {exp.stepSize} s")
    displays = {u.name: {d.name: d for d in u.displayUnits} for u in md.unitDefinitions}
    rows = [("name", "causality", "variability", "type", "unit", "display", "min", "max", "start",
             "description")]
    for v in md.modelVariables:
        declared = v.declaredType
        unit = v.unit or (declared.unit if declared is not None and getattr(declared, "unit", None) else "")
        shown = v.displayUnit or (getattr(declared, "displayUnit", None) if declared is not None else None)
        display = ""
        if shown and shown in displays.get(unit, {}):
            d = displays[unit][shown]
            display = f"{shown} (x{float(d.factor):.6g}{'' if not d.offset else f' {float(d.offset):+g}'})"
        kind = v.type + (f" {declared.name}" if declared is not None else "")
        rows.append((v.name, v.causality or "", v.variability or "", kind, unit or "", display,
                     "" if v.min is None else str(v.min), "" if v.max is None else str(v.max),
                     "" if v.start is None else str(v.start), v.description or ""))
    n = len(rows[0]) - 1
    widths = [max(len(r[i]) for r in rows) for i in range(n)]
    for r in rows:
        print("  ".join(r[i].ljust(widths[i]) for i in range(n)) + "  " + r[n])
    return EXIT_DONE


# ------------------------------------------------------------------------------------- main


def _parser() -> argparse.ArgumentParser:
    fmt = argparse.RawDescriptionHelpFormatter
    p = argparse.ArgumentParser(
        prog="enoise",
        description="E-NoiSE: F-16 / F100 / jet-noise co-simulation with FMI 2.0 FMUs.",
        formatter_class=fmt,
        epilog=textwrap.dedent("""\
            examples:
              enoise run scenarios/takeoff.toml
              enoise compare results/study/fig23-24_takeoff_300kcas results/study/fig23-24_takeoff_300kcas_headwind
              enoise build
              enoise info build/fmus/F16Flight.fmu
            exit codes: 0 done, 1 run/build failed or interrupted (validate: an FMU has problems),
            2 bad input"""),
    )
    p.add_argument("--version", action="version", version=f"enoise {_version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    b = sub.add_parser("build", help="build FMUs from fmus/*.py (only what changed)", formatter_class=fmt,
                       description="Build every fmus/*.py into OUT/<Name>.fmu with pythonfmu, add units and "
                                   "ModelStructure, validate with fmpy; rebuild only what changed.",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise build
                             enoise build --demo --out build/fmus
                             enoise build fmus/demo/DemoPlant.py
                             enoise build --fmi 3"""))
    b.add_argument("scripts", nargs="*", help="FMU scripts (default: every fmus/*.py)")
    b.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                   help="FMI version: 2 (pythonfmu, default) or 3 (pythonfmu3: the same slave "
                        "classes behind an FMI 3.0 facade, into OUT/fmi3/)")
    b.add_argument("--out", default=None,
                   help="output folder (default: $ENOISE_BUILD_DIR, else build/fmus in the source tree "
                        "when writable, else ~/.cache/enoise/<version>/fmus; never the working folder)")
    b.add_argument("--demo", action="store_true", help="also build the demonstration FMUs fmus/demo/*.py")
    b.set_defaults(func=cmd_build)

    r = sub.add_parser("run", help="run a scenario (.toml) or an SSP package (.ssp)", formatter_class=fmt,
                       description="Validate and run a scenario or SSP; build missing or stale FMUs first. "
                                   "Results: RESULT_DIR/timeseries.csv, timeseries.npz, metadata.json, the "
                                   "noise FMU's noise.npz, and the report (summary.json/.csv, contours.csv, "
                                   "receiver-line CSVs, contours.geojson, PNG figures; a sweep also "
                                   "comparison.csv/.json/.png in its top folder).",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise run scenarios/takeoff.toml
                             enoise run scenarios/study/fig13-17_takeoff_kcas_sweep.toml --workers 2
                             enoise run scenarios/study/fig13-17_takeoff_kcas_sweep.toml --dask --workers 2
                             enoise run scenarios/study/fig13-17_takeoff_kcas_sweep.toml --scheduler tcp://head:8786
                             enoise run system.ssp --result-dir results/ssp"""))
    r.add_argument("file", help="scenario .toml or SSP .ssp")
    r.add_argument("--result-dir", help="result folder (default: the scenario's [outputs] result_dir, else "
                        "results/<file name without extension>)")
    _add_cluster_options(r)
    r.add_argument("--no-plots", dest="plots", action="store_false",
                   help="do not draw the figures (the summary files are still written)")
    r.add_argument("--no-report", dest="report", action="store_false",
                   help="write neither the summary, contour and GeoJSON files nor the figures")
    r.add_argument("-v", "--verbose", action="store_true",
                   help="print the master's statements (Gauss-Seidel order, loop cuts, stop reason)")
    _add_progress_options(r, "a progress bar: of the run, or of the finished cases of a sweep")
    r.set_defaults(func=cmd_run)

    o = sub.add_parser("ops", help="a day of traffic: Lden, DNL, Lnight of an operations file",
                       formatter_class=fmt,
                       description="Simulate each distinct flight of an operations file once, place "
                                   "its SEL grid on the runways and sub-tracks, sum the movements per "
                                   "period into Lden, DNL and Lnight on a common WGS84-anchored grid; "
                                   "write ops.npz, ops_contours.csv/.geojson, ops_summary.json/.csv.",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise ops examples/ops_day.toml --workers 2
                             enoise ops ops.toml --dask --workers 2
                             enoise ops ops.toml --scheduler tcp://head:8786"""))
    o.add_argument("file", help="operations .toml")
    o.add_argument("--result-dir", help="result folder (default: [operations] result_dir, else "
                        "results/<file name without extension>)")
    _add_cluster_options(o)
    _add_progress_options(o, "a progress bar of the finished flights")
    o.set_defaults(func=cmd_ops)

    rp = sub.add_parser("report", help="write the summary, contour, GeoJSON and figure files of result folders",
                        formatter_class=fmt,
                        description="Write summary.json, summary.csv, contours.csv, receiver_line_y*.csv, "
                                    "contours.geojson (when the scenario has [site]) and the figures of each "
                                    "result folder (what 'enoise run' does after a run); print the summary.",
                        epilog=textwrap.dedent("""\
                            examples:
                              enoise report results/takeoff
                              enoise report results/takeoff --no-plots"""))
    rp.add_argument("results", nargs="+", help="result folders (each with noise.npz)")
    rp.add_argument("--no-plots", dest="plots", action="store_false", help="skip the figures")
    rp.set_defaults(func=cmd_report)

    pl = sub.add_parser("plot", help="redraw every figure of result folders", formatter_class=fmt,
                        description="Redraw the PNG figures of each result folder (contour maps, footprints, "
                                    "profiles, receiver lines, trajectory, states, observers).",
                        epilog=textwrap.dedent("""\
                            examples:
                              enoise plot results/takeoff"""))
    pl.add_argument("results", nargs="+", help="result folders (each with noise.npz)")
    pl.set_defaults(func=cmd_plot)

    c = sub.add_parser("compare", help="overlay the contours of several result folders and tabulate them",
                       formatter_class=fmt,
                       description="Draw the SEL and LA,max contours of one level of every case on one map "
                                   "(comparison.png) and write comparison.csv/.json: contour areas and "
                                   "observer levels per case and their differences from the first case.",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise compare results/study/fig23-24_takeoff_300kcas results/study/fig23-24_takeoff_300kcas_headwind -o results/headwind_vs_calm
                             enoise compare results/study/fig13-17_takeoff_kcas_sweep --level 85"""))
    c.add_argument("results", nargs="+", help="result folders (each with noise.npz), or one sweep folder")
    c.add_argument("-o", "--output", help="output folder (default: the sweep folder, else ./comparison)")
    c.add_argument("--level", type=float, default=80.0, help="contour level in dB(A) (default 80)")
    c.set_defaults(func=cmd_compare)

    e = sub.add_parser("export-ssp", help="write a scenario as an SSP 1.0 package", formatter_class=fmt,
                       description="Write SystemStructure.ssd, the FMUs and the parameter values of a scenario.",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise export-ssp scenarios/takeoff.toml -o takeoff.ssp
                           With a stop condition (simulation.stop_when) the part of the system it
                           depends on is run first and the time it becomes true is written as the
                           package's DefaultExperiment stopTime, so that masters that ignore the
                           E-NoiSE annotation stop where `enoise run` stops (--no-stop-run: keep
                           simulation.stop). A first step of the whole system gives the values
                           our master sets into the connected inputs after initialisation; they
                           are written as the inputs' start values of the FMUs in the package
                           (with the parameters), so that masters that apply no parameter binding
                           and feed 0 into every input before the first exchange (fmpy's
                           simulate_ssp) run it as `enoise run` does (--no-initial-run: skip)."""))
    e.add_argument("scenario", help="scenario .toml")
    e.add_argument("-o", "--output", required=True, help="SSP file to write")
    e.add_argument("--no-stop-run", dest="stop_run", action="store_false",
                   help="do not run the stop condition; the stop time stays simulation.stop")
    e.add_argument("--no-initial-run", dest="initial_run", action="store_false",
                   help="do not run the first step; the inputs keep the FMUs' own start values")
    e.set_defaults(func=cmd_export_ssp)

    v = sub.add_parser("validate", help="fmpy validation of FMUs", formatter_class=fmt,
                       description="Validate modelDescription.xml of each FMU with fmpy (schema, "
                                   "ModelStructure, start values, units).",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise validate build/fmus/*.fmu"""))
    v.add_argument("fmus", nargs="+", help="FMU files")
    v.set_defaults(func=cmd_validate)

    i = sub.add_parser("info", help="list the variables of an FMU with units", formatter_class=fmt,
                       description="Variables with causality, variability, type, unit, start and description.",
                       epilog=textwrap.dedent("""\
                           examples:
                             enoise info build/fmus/F100Engine.fmu"""))
    i.add_argument("fmu", help="FMU file")
    i.set_defaults(func=cmd_info)
    return p


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run the command; its exit code. SIGTERM and SIGHUP end a command like
    Ctrl-C (a run stops as interrupted and writes its results; temporary folders are removed)."""
    from .signals import terminate_as_interrupt

    args = _parser().parse_args(argv)
    terminate_as_interrupt()
    try:
        return args.func(args)
    except KeyboardInterrupt as exc:
        print(f"enoise: interrupted{f' ({exc})' if str(exc) else ''}", file=sys.stderr)
        return EXIT_FAILED
    except ScenarioError as exc:
        _print_problems("bad input", exc.problems)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        raise
    except OSError as exc:  # a file system failure outside a run's own handling
        _print_problems("failed", [f"{type(exc).__name__}: {exc}"])
        return EXIT_FAILED


def entry() -> None:
    """Program entry (the ``enoise`` command and ``python -m orchestrator.cli``): run
    :func:`main`, flush the output streams and end the process with its exit code without
    the interpreter's shutdown.  pythonfmu 0.7 FMUs can abort the interpreter's shutdown
    (exit status -6, SIGABRT) after an FMU failed in the run, depending on memory layout;
    every result file is written and closed before this point, so skipping the shutdown
    loses nothing and keeps the documented exit codes."""
    try:
        code = main()
        sys.stdout.flush()
    except BrokenPipeError:
        # the reader of our output went away (`enoise info X.fmu | head`): not an error of ours
        code = EXIT_DONE
    with contextlib.suppress(BrokenPipeError):   # as for stdout above
        sys.stderr.flush()
    os._exit(int(code or 0))


if __name__ == "__main__":
    entry()
