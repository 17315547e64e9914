"""Small synthetic result folders with the keys of the result-file contract, for the
post-processing tests (they run in a fraction of a second, no FMU).

``write_takeoff_folder(path, new_keys=True)``: a take-off-like time series (phases 1-7 at
known times, throttle cut at the level-off) and a noise result whose SEL and LA_max are cones
with elliptic level sets of known size, SEL = 120 - 0.01 rho, LA_max = SEL - 10 dB,
rho = hypot((x - 3000) / 2, y) m, so the SEL contour of level L is the ellipse of semi-axes
2 r, r with r = (120 - L) / 0.01 m.  With ``new_keys`` the folder also has the per-phase,
ground-track, receiver-line and footprint keys; without it, only the older keys.
``write_level_folder(path, turn=False)``: a straight level run (or a circular turn of radius
3000 m about (0, 3000) m) with no take-off events.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from enoise.constants import KT

#: Take-off phase start times [s] of the synthetic time series (phases 1..7).
PHASE_STARTS = {1: 0.0, 2: 16.0, 3: 18.0, 4: 23.0, 5: 32.0, 6: 58.0, 7: 80.0}
PHASE_NAMES = ["ground roll", "rotation", "first climb", "clean-up", "second climb", "level-off", "level"]
X_SPEED = 100.0  # m/s, x = 100 t in the synthetic take-off


def sel_field(X, Y, x0=3000.0):
    return 120.0 - 0.01 * np.hypot((X - x0) / 2.0, Y)


def _grid(h=100.0):
    x = np.arange(-2000.0, 12000.0 + h / 2, h)
    y = np.arange(-4000.0, 4000.0 + h / 2, h)
    return x, y


#: Energy shares of the two noise sources of ``write_takeoff_folder(..., sources=True)``.
SOURCE_SHARES = {"jet_mixing": 0.75, "fan": 0.25}


def write_takeoff_folder(path: Path, new_keys: bool = True, h: float = 100.0, status: str = "done",
                         scenario_text: str = "", sources: bool = False) -> Path:
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    t = np.round(np.arange(0.0, 100.0 + 1e-9, 0.05), 10)
    phase = np.ones_like(t)
    for k, t0 in PHASE_STARTS.items():
        phase[t >= t0] = k
    x = X_SPEED * t
    h_ = np.clip(20.0 * (t - 18.0), 0.0, 1500.0)
    on_ground = (t < 18.0).astype(float)
    throttle = np.where(t < 58.0, 0.74, 0.40)
    series = {
        "time": t, "flight.x": x, "flight.y": np.zeros_like(t), "flight.h": h_,
        "flight.V_cas": np.minimum(2.0 * t + 1.0, 250.0) * KT, "flight.V_t": np.minimum(2.0 * t + 1.0, 250.0) * KT,
        "flight.theta": np.radians(np.where(t >= 16.0, 10.0, 0.0)), "flight.alpha": np.radians(np.where(t >= 16.0, 6.0, 0.0)),
        "flight.throttle": throttle, "engine.thrust": 75000.0 * throttle, "flight.phase": phase,
        "flight.on_ground": on_ground, "flight.flap": np.where(t < 23.0, 0.35, 0.0),
        "flight.gear": np.where(t < 23.0, 1.0, 0.0),
        "noise.obs1_LA": 60.0 + 30.0 * np.exp(-((t - 40.0) / 5.0) ** 2),
    }
    np.savez(path / "timeseries.npz", **series)

    xg, yg = _grid(h)
    X, Y = np.meshgrid(xg, yg)
    sel = sel_field(X, Y)
    lamax = sel - 10.0
    te = t[::2]
    obs_x, obs_y = np.array([3000.0, 3000.0, 9000.0]), np.array([0.0, 1000.0, 0.0])
    obs_sel = sel_field(obs_x, obs_y)
    n_obs = obs_x.size
    obs_t = te[:, None] + 1.0 + np.zeros((1, n_obs))
    obs_LA = 50.0 + 40.0 * np.exp(-((te[:, None] - np.array([30.0, 32.0, 70.0])) / 6.0) ** 2)
    noise = dict(x=xg, y=yg, f=np.array([50.0, 63.0, 80.0]), LA_max=lamax, SEL=sel,
                 t_LA_max=np.full_like(sel, 40.0), Lden=sel + 5.0, obs_x=obs_x, obs_y=obs_y,
                 obs_LA_max=obs_sel - 10.0, obs_SEL=obs_sel, obs_t_LA_max=np.array([31.0, 33.0, 71.0]),
                 t_emission=te, obs_t_reception=obs_t, obs_LA=obs_LA, obs_OASPL=obs_LA + 5.0,
                 near_field=np.zeros_like(sel, dtype=bool), metadata=np.array(json.dumps({"synthetic": True})))
    if new_keys:
        nums = np.arange(1, 8)
        # phase k contributes the total field lowered by (7 - k) dB... except phase 5, the loudest
        offsets = np.array([3.0, 8.0, 6.0, 4.0, 0.0, 12.0, 20.0])
        p_lam = lamax[None] - offsets[:, None, None]
        p_sel = sel[None] - offsets[:, None, None]
        line_x = xg.copy()
        line_y = np.array([1000.0])
        line_sel = sel_field(line_x, 1000.0)[None]
        noise.update(
            phase_numbers=nums, phase_names=np.array(PHASE_NAMES),
            phase_LA_max=p_lam, phase_SEL=p_sel,
            obs_phase_LA_max=(obs_sel - 10.0)[None] - offsets[:, None],
            obs_phase_SEL=obs_sel[None] - offsets[:, None],
            source_x=X_SPEED * te, source_y=np.zeros_like(te), source_h=np.clip(20.0 * (te - 18.0), 0.0, 1500.0),
            line_y=line_y, line_x=line_x, line_LA_max=line_sel - 10.0, line_SEL=line_sel,
            line_t_LA_max=np.tile(line_x / X_SPEED + 3.0, (1, 1)),
            line_phase_LA_max=(line_sel - 10.0)[None] - offsets[:, None, None],
            line_phase_SEL=line_sel[None] - offsets[:, None, None],
            footprint_t=np.array([20.0, 40.0]),
            footprint_LA=np.stack([lamax - 5.0, lamax - 8.0]),
            footprint_source=np.array([[2000.0, 0.0, 40.0], [4000.0, 0.0, 440.0]]),
            LA_step_max=np.full_like(te, 100.0),
        )
    if sources:
        # two sources sharing every level's energy 3:1 (SOURCE_SHARES)
        d = np.array([10.0 * np.log10(v) for v in SOURCE_SHARES.values()])
        noise.update(
            source_names=np.array(list(SOURCE_SHARES)),
            source_LA_max=lamax[None] + d[:, None, None], source_SEL=sel[None] + d[:, None, None],
            obs_source_LA_max=(obs_sel - 10.0)[None] + d[:, None], obs_source_SEL=obs_sel[None] + d[:, None],
            obs_source_LA=obs_LA[:, None, :] + d[None, :, None],
            obs_spectrum_at_LA_max=np.full((n_obs, 3), 80.0),
            obs_source_spectrum_at_LA_max=np.full((2, n_obs, 3), 80.0) + d[:, None, None],
            f_nominal=np.array([50.0, 63.0, 80.0]))
    np.savez(path / "noise.npz", **noise)
    text = scenario_text or '[flight]\nprocedure = "takeoff"\n'
    meta = {"status": status, "message": "synthetic take-off", "scenario": {"name": "synthetic", "path": "x.toml",
                                                                            "text": text},
            "fmus": {"flight": {"parameters": {"procedure": "takeoff"}}}}
    (path / "metadata.json").write_text(json.dumps(meta))
    return path


def write_level_folder(path: Path, turn: bool = False, h: float = 200.0) -> Path:
    """A level (or turn) run at 1500 m, 200 m/s: time series, and a noise result whose
    LA_max = 100 - 0.005 d dB(A) with d the lateral distance to the track (straight: |y|;
    turn: |radius - 3000 m| about the centre (0, 3000) m)."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    t = np.arange(0.0, 60.0 + 1e-9, 0.1)
    if turn:
        ang = -np.pi / 2 + 200.0 * t / 3000.0
        x, y = 3000.0 * np.cos(ang), 3000.0 + 3000.0 * np.sin(ang)
    else:
        x, y = -6000.0 + 200.0 * t, np.zeros_like(t)
    series = {"time": t, "flight.x": x, "flight.y": y, "flight.h": np.full_like(t, 1500.0),
              "flight.V_cas": np.full_like(t, 180.0), "flight.throttle": np.full_like(t, 0.5),
              "engine.thrust": np.full_like(t, 30e3), "flight.phase": np.ones_like(t),
              "flight.on_ground": np.zeros_like(t), "flight.theta": np.full_like(t, 0.05),
              "flight.alpha": np.full_like(t, 0.05)}
    np.savez(path / "timeseries.npz", **series)
    xg = np.arange(-8000.0, 8000.0 + h / 2, h)
    yg = np.arange(-6000.0, 8000.0 + h / 2, h) if turn else np.arange(-4000.0, 4000.0 + h / 2, h)
    X, Y = np.meshgrid(xg, yg)
    d = np.abs(np.hypot(X, Y - 3000.0) - 3000.0) if turn else np.abs(Y)
    lamax = 100.0 - 0.005 * d
    np.savez(path / "noise.npz", x=xg, y=yg, LA_max=lamax, SEL=lamax + 8.0, f=np.array([50.0]),
             obs_x=np.array([0.0]), obs_y=np.array([0.0]), obs_LA_max=np.array([100.0]), obs_SEL=np.array([108.0]),
             source_x=x, source_y=y, source_h=np.full_like(t, 1500.0), t_emission=t,
             phase_numbers=np.array([1]), phase_names=np.array(["turn" if turn else "level"]))
    procedure = "turn" if turn else "level"
    (path / "metadata.json").write_text(json.dumps({
        "status": "done", "message": "synthetic level", "scenario": {"text": f'[flight]\nprocedure = "{procedure}"\n'},
        "fmus": {"flight": {"parameters": {"procedure": procedure}}}}))
    return path
