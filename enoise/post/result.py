"""Reading a result folder written by ``enoise run``: time series, noise grids, metadata.

Every part is optional (an older run lacks the newer noise keys, a failed run may lack
``noise.npz``, a system without the noise FMU has none): the accessors return None for what is
absent, and the report says what it left out.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..constants import KT  # one knot [m/s]

__all__ = ["ResultFolder", "load_result", "KT", "phase_groups", "combine_LA_max", "combine_SEL"]


#: Phase names of the take-off procedure, by phase number (flight procedure segments).
TAKEOFF_PHASE_NAMES = {1: "ground roll", 2: "rotation", 3: "first climb", 4: "clean-up",
                       5: "second climb", 6: "level-off", 7: "level"}


@dataclass
class ResultFolder:
    """The files of one result folder: ``series`` ("time" and "instance.variable" arrays, or
    empty), ``noise`` (``noise.npz`` arrays, or None), ``metadata`` (``metadata.json``, or
    empty)."""

    path: Path
    series: dict = field(default_factory=dict)
    noise: dict | None = None
    metadata: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        return self.path.name

    @property
    def status(self) -> str:
        return str(self.metadata.get("status", "unknown"))

    def var(self, name: str):
        """Recorded ``<instance>.<name>`` (e.g. ``"phase"`` finds ``flight.phase``): the
        ``flight`` or ``engine`` instance first, else any instance; None when absent."""
        for inst in ("flight", "engine"):
            if f"{inst}.{name}" in self.series:
                return np.asarray(self.series[f"{inst}.{name}"], dtype=float)
        for key, value in self.series.items():
            if key.endswith("." + name):
                return np.asarray(value, dtype=float)
        return None

    def n(self, key: str):
        """``noise.npz`` array ``key`` or None."""
        if self.noise is None or key not in self.noise:
            return None
        return self.noise[key]

    def has_noise(self, *keys: str) -> bool:
        return self.noise is not None and all(k in self.noise for k in keys)

    def ground_track(self):
        """(x, y) [m] of the ground track: ``source_x``/``source_y`` of the noise result (the
        emission positions), else ``flight.x``/``flight.y``; None when neither is there."""
        sx, sy = self.n("source_x"), self.n("source_y")
        if sx is not None and sy is not None:
            return np.asarray(sx, float), np.asarray(sy, float)
        x, y = self.var("x"), self.var("y")
        if x is not None and y is not None:
            return x, y
        return None

    def phases(self) -> list[tuple[int, str]]:
        """[(number, name)] of the flight phases seen (``phase_numbers``/``phase_names`` of the
        noise result, else the recorded ``flight.phase`` with the take-off names when the run
        is a take-off)."""
        nums = self.n("phase_numbers")
        if nums is not None:
            names = self.n("phase_names")
            names = [str(s) for s in names] if names is not None else [f"phase {int(k)}" for k in nums]
            return [(int(k), nm) for k, nm in zip(nums, names)]
        phase = self.var("phase")
        if phase is None:
            return []
        seen = sorted({int(round(p)) for p in phase})
        takeoff = self.procedure() == "takeoff"
        return [(k, TAKEOFF_PHASE_NAMES.get(k, f"phase {k}") if takeoff else f"phase {k}") for k in seen]

    def procedure(self) -> str | None:
        """The flight procedure ("takeoff", "level", "turn") from the recorded FMU parameters
        in the metadata, else guessed from the time series (a take-off starts on the ground);
        None when unknown."""
        for fmu in self.metadata.get("fmus", []) if isinstance(self.metadata.get("fmus"), list) else []:
            params = fmu.get("parameters", {}) if isinstance(fmu, dict) else {}
            if "procedure" in params:
                return str(params["procedure"])
        fmus = self.metadata.get("fmus")
        if isinstance(fmus, dict):
            for fmu in fmus.values():
                params = fmu.get("parameters", {}) if isinstance(fmu, dict) else {}
                if "procedure" in params:
                    return str(params["procedure"])
        names = self.n("phase_names")
        if names is not None and len(names):
            first = str(names[0])
            return "takeoff" if first == "ground roll" else first if first in ("level", "turn") else None
        ground = self.var("on_ground")
        if ground is not None and ground.size:
            return "takeoff" if ground[0] > 0.5 else None
        return None


def load_result(result_dir: Path | str) -> ResultFolder:
    """Read a result folder; FileNotFoundError when the folder does not exist."""
    path = Path(result_dir)
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: no such result folder")
    res = ResultFolder(path)
    ts = path / "timeseries.npz"
    if ts.is_file():
        with np.load(ts, allow_pickle=False) as data:
            res.series = {k: np.asarray(data[k]) for k in data.files}
    nz = path / "noise.npz"
    if nz.is_file():
        with np.load(nz, allow_pickle=False) as data:
            res.noise = {k: np.asarray(data[k]) for k in data.files}
    meta = path / "metadata.json"
    if meta.is_file():
        try:
            res.metadata = json.loads(meta.read_text(encoding="utf-8"))
        except ValueError:
            res.metadata = {}
    return res


def combine_LA_max(levels) -> np.ndarray:
    """LA,max of several phases together: the maximum over the first axis [dB]."""
    return np.max(np.asarray(levels, dtype=float), axis=0)


def combine_SEL(levels) -> np.ndarray:
    """SEL of several phases together: the energy sum 10 log10(sum 10^(L/10)) over the first
    axis [dB] (sound exposure adds; ISO 1996-1:2016, 3.6)."""
    L = np.asarray(levels, dtype=float)
    top = np.max(L, axis=0)
    return top + 10.0 * np.log10(np.sum(10.0 ** ((L - top) / 10.0), axis=0))


#: Phase groups of the receiver-line figure (the study's figure 22), by phase numbers.
PHASE_GROUPS = (
    ("ground roll + rotation + first climb + clean-up", (1, 2, 3, 4)),
    ("up to the final altitude (phases 1-5)", (1, 2, 3, 4, 5)),
    ("level (phases 6-7)", (6, 7)),
)


def phase_groups(phase_numbers) -> list[tuple[str, list[int]]]:
    """[(label, indices into phase_numbers)] of the figure-22 phase groups that have at least
    one phase present and differ from the previous group (a run that never reaches phase 5
    has only the first group)."""
    nums = [int(k) for k in phase_numbers]
    out = []
    previous = None
    for label, members in PHASE_GROUPS:
        idx = [i for i, k in enumerate(nums) if k in members]
        if idx and idx != previous:
            out.append((label, idx))
            previous = idx
    return out
