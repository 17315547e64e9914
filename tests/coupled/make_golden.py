"""Regenerate tests/coupled/data/golden_takeoff_250kcas.csv.

Run from the repository root:  python -m tests.coupled.make_golden

Builds the three FMUs into a temporary folder (orchestrator.build.build_fmu), runs the golden
case (tests/coupled/golden.py: conftest.TAKEOFF_CASES["engine"]) in a worker process exactly
as the test session does (conftest.run_scenario_cases), samples it once per second and writes
the file.  Regenerate it only when a change of the flight, engine or coupling is intended,
and say so in the commit.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from tests.coupled.conftest import TAKEOFF_CASES, run_scenario_cases
from tests.coupled.golden import GOLDEN_CASE, GOLDEN_FILE, golden_rows, write_golden

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    from orchestrator.build import build_fmu

    tmp = Path(tempfile.mkdtemp(prefix="enoise-golden-"))
    try:
        built = {}

        def built_fmu(name: str) -> Path:
            if name not in built:
                built[name] = build_fmu(ROOT / "fmus" / f"{name}.py", tmp / "fmus")
            return built[name]

        case = TAKEOFF_CASES[GOLDEN_CASE]
        run = run_scenario_cases(built_fmu, "takeoff.toml", {GOLDEN_CASE: case}, tmp / "runs",
                                 workers=1)[GOLDEN_CASE]
        if run.result.status != "done":
            raise SystemExit(f"golden run {run.result.status}: {run.result.message}")
        rows = golden_rows(run.ts)
        edits = ", ".join(f"{k} = {v!r}" for k, v in case.items())
        header = (
            "Golden take-off trajectory: the default 250 KCAS take-off (scenarios/takeoff.toml:\n"
            "theta 10 deg, throttle 0.74, 250 KCAS climb to 1500 m, re-trim, ISA, no wind), closed\n"
            "thrust loop F16Flight <-> F100Engine (transient), Gauss-Seidel, step 0.05 s, with the\n"
            f"edits {edits}\n"
            "(the default suite's take-off case \"engine\" of tests/coupled/conftest.py), sampled\n"
            "at every whole second.  kcas = V_cas / (1852/3600 m/s); thrust = engine.thrust (installed net).\n"
            "Produced by:  python -m tests.coupled.make_golden   (tests/coupled/make_golden.py)\n"
            "Checked by:   tests/coupled/test_golden_trajectory.py")
        write_golden(rows, GOLDEN_FILE, header)
        print(f"wrote {GOLDEN_FILE} ({len(rows)} rows, t = 0..{rows[-1][0]:.0f} s)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
