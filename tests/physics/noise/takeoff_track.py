"""The noise model's inputs along the default 250 KCAS take-off, as a data file for replay.

``tests/physics/noise/data/takeoff_250kcas_noise_inputs.npz`` holds, at every 0.05 s
communication point of the default take-off (``scenarios/takeoff.toml``, closed loop,
transient F100, to t = STOP_TIME, past its completed footprint), every variable the flight and engine FMUs
pass to the noise FMU (the connections of ``orchestrator/data/enoise_system.toml``), keyed by
the noise FMU's input name, plus ``time``.  Tests replay it through
:class:`enoise.noise.model.NoiseModel` directly (no FMU), at any emission step that is a
multiple of 0.05 s.

Regenerate (from the repository root):  python -m tests.physics.noise.takeoff_track
Regenerate only when a change of the flight, engine or coupling is intended, and say so in
the commit.
"""

from __future__ import annotations

import dataclasses
import re
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
#: End of the recording [s]: past the completion of the shipped grid's footprint at every
#: spacing down to 50 m (t = 301.7 s), so a replay can run to its own completion.
STOP_TIME = 320.0
TRACK_FILE = Path(__file__).resolve().parent / "data" / "takeoff_250kcas_noise_inputs.npz"


def noise_connections() -> list[tuple[str, str]]:
    """(source "instance.variable", noise input name) of the built-in system's connections."""
    text = (ROOT / "orchestrator" / "data" / "enoise_system.toml").read_text()
    return [(f"{a}.{b}", c) for a, b, c in
            re.findall(r'"(flight|engine)\.(\w+) -> noise\.(\w+)"', text)]


def load_track() -> dict[str, np.ndarray]:
    """The recorded inputs (name -> array over the communication points)."""
    with np.load(TRACK_FILE) as data:
        return {k: data[k] for k in data.files}


def states_at(track: dict[str, np.ndarray], i: int):
    """(SourceState, JetState, EngineNoiseState, AirframeState, phase, final_segment) of row i."""
    from enoise.noise.model import JetState, SourceState
    from enoise.noise.sources import AirframeState, EngineNoiseState

    v = {k: float(a[i]) for k, a in track.items()}
    source = SourceState(v["x"], v["y"], v["h"], v["vx"], v["vy"], v["vh"], v["phi"],
                         v["theta"], v["psi"], v["Mach"], v["p_amb"], v["T_amb"])
    jet = JetState(v["jet_velocity"], v["jet_T_total"], v["jet_T_static"], v["jet_density"],
                   v["jet_area"])
    engine = EngineNoiseState(**{f.name: v[f.name] for f in dataclasses.fields(EngineNoiseState)})
    airframe = AirframeState(v["flap"], v["gear"])
    return source, jet, engine, airframe, int(round(v["phase"])), bool(v["final_segment"] > 0.5)


def replay(params, every: int = 2, stop_on_complete: bool = True, t_end: float | None = None):
    """Run a NoiseModel with ``params`` over the recorded take-off: a communication step at
    every ``every``-th communication point (0.05 s x every), with that point's states (the
    noise FMU's view in the Gauss-Seidel order flight, engine, noise), given to
    :meth:`~enoise.noise.model.NoiseModel.advance` as the noise FMU does.  Stops after the step in
    which the footprint became complete (when ``stop_on_complete``) or at ``t_end`` [s].
    Returns the model (its result not yet taken)."""
    from enoise.noise.model import NoiseModel

    track = load_track()
    t = track["time"]
    model = NoiseModel(params)
    for i in range(every, t.size, every):
        if t_end is not None and t[i] > t_end + 1e-9:
            break
        source, jet, engine, airframe, phase, final = states_at(track, i)
        model.advance(float(t[i]), float(t[i] - t[i - every]), source, jet, phase, final,
                      engine, airframe)
        if stop_on_complete and model.footprint_complete:
            break
    return model


def main() -> None:
    from orchestrator.master import simulate
    from orchestrator.scenario import load_scenario_file

    connections = noise_connections()
    sc = load_scenario_file(ROOT / "scenarios" / "takeoff.toml")
    system = sc.system
    comps = tuple(dataclasses.replace(c, parameters={**c.parameters, "grid_spacing": 1000.0,
                                                     "receiver_lines_y": ""})
                  if c.name == "noise" else c for c in system.components)
    settings = dataclasses.replace(system.settings, stop=STOP_TIME, stop_when="flight.finished",
                                   outputs=tuple(dict.fromkeys(s for s, _ in connections)))
    system = dataclasses.replace(system, components=comps, settings=settings)
    with tempfile.TemporaryDirectory(prefix="enoise-track-") as tmp:
        res = simulate(system, Path(tmp), progress=False)
        if res.status != "done":
            raise SystemExit(f"take-off run {res.status}: {res.message}")
        with np.load(Path(tmp) / "timeseries.npz") as ts:
            columns = {"time": np.asarray(ts["time"], dtype=float)}
            for source, name in connections:
                columns[name] = np.asarray(ts[source], dtype=float)
    TRACK_FILE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(TRACK_FILE, **columns)
    print(f"wrote {TRACK_FILE.relative_to(ROOT)}: {columns['time'].size} rows, "
          f"t = {columns['time'][0]:.2f}..{columns['time'][-1]:.2f} s")


if __name__ == "__main__":
    main()
