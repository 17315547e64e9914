"""The figures of a result folder, as PNG files (matplotlib with the Agg backend, imported
lazily; nothing is shown on screen).  Every function takes a :class:`~.result.ResultFolder`
and an output folder and returns the paths it wrote; a figure whose data are absent is not
drawn.

- ``LA_max.png``, ``SEL.png``: contour maps on the receiver grid, levels from the data in
  5 dB steps (:func:`~.contour_geometry.data_levels`), labelled contour lines, the region
  below the lowest level left blank, the ground track, the observers, and a red warning (text
  and the grid edge drawn red where it cuts a contour) when a contour reaches the grid edge;
- ``footprint_LA_t<t>s.png``: instantaneous LA footprints (emission time t) with the aircraft
  marked (the reference study's figures 10 and 11; NLR E-NoiSE, ICAS 2010);
- ``LA_max_lateral.png`` (level flight): LA,max and SEL against lateral distance on the grid
  column x = const nearest the middle of the track over the grid (figure 9);
- ``LA_max_radial.png`` (turns): LA,max against radial distance from the turn centre, fitted
  to the ground track (figure 12);
- ``receiver_line_y<y>.png``: trajectory h(x) above LA,max along the receiver line, total and
  per phase group (figure 22);
- ``trajectory.png``: h, pitch, angle of attack and thrust against x, with the take-off events
  (figures 13-16, 19, 20); ``flight_path.png``: h(x) and the ground track; ``states.png``:
  KCAS, TAS, pitch, alpha, throttle, thrust and the jet state against time;
- ``observers_LA.png``: LA(t) at the observers (reception time).
- ``sources_obs<k>.png`` (a result with several noise sources): at observer k, LA(t) of the total
  and of each source, the sources' shares of LA(t), and each source's band spectrum at the
  observer's LA,max.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .contour_geometry import cut_by_grid_edge, data_levels
from .events import takeoff_events
from .result import KT, ResultFolder, combine_LA_max, phase_groups

__all__ = ["draw_figures", "contour_map", "footprint_maps", "lateral_profile", "radial_profile",
           "receiver_line_figures", "trajectory_figure", "flight_path_figure", "states_figure",
           "observers_figure", "fit_circle", "lateral_section_x"]

#: Values at or below this level [dB] are "nothing received" (the noise model's floor is -100).
FLOOR_DB = -50.0


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


#: Resolution of the PNG figures [dots per inch] and the margin around their content [in].
DPI = 120
PAD_INCHES = 0.1
#: zlib level of the PNG files (lossless at every level): 3 encodes a 1440 x 780 figure in
#: about 60 % of the time of Pillow's default 6 (29 against 47 ms), files about 10 % larger.
PNG_COMPRESS_LEVEL = 3


def _save(fig, path: Path, close: bool = True) -> Path:
    """Write ``fig`` to ``path`` (:func:`_write_png`) and close it (unless ``close`` is
    False: a figure drawn again with other data)."""
    from ..results import atomic_open

    with atomic_open(path, "wb") as f:
        _write_png(fig, f)
    if close:
        _pyplot().close(fig)
    return path


def _write_png(fig, f) -> None:
    """Write ``fig`` as a PNG cropped to its content plus PAD_INCHES into the binary file f.

    The figure is laid out and rendered once and the image cropped to its tight bounding box:
    the picture ``savefig(bbox_inches="tight")`` writes, which lays the whole figure out a
    second time only to find that box.  Where the content reaches beyond the figure (a legend
    beside the axes), savefig renders that box (it enlarges the canvas), given the box found
    here rather than finding it again."""
    from PIL import Image

    fig.set_dpi(DPI)
    fig.canvas.draw()
    box = fig.get_tightbbox(fig.canvas.get_renderer()).padded(PAD_INCHES)
    width, height = fig.get_size_inches()
    if box.x0 >= 0.0 and box.y0 >= 0.0 and box.x1 <= width and box.y1 <= height:
        rgba = np.asarray(fig.canvas.buffer_rgba())
        rows = rgba.shape[0]
        x0, x1 = (int(round(v * DPI)) for v in (box.x0, box.x1))
        y0, y1 = (rows - int(round(v * DPI)) for v in (box.y1, box.y0))
        Image.fromarray(rgba[y0:y1, x0:x1]).save(f, format="png",
                                                  compress_level=PNG_COMPRESS_LEVEL)
    else:
        fig.savefig(f, format="png", dpi=DPI, bbox_inches=box,
                    pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})


def _map_size(x, y, width=11.0):
    ratio = (y[-1] - y[0]) / max(x[-1] - x[0], 1e-9)
    return width, float(np.clip(width * ratio, 3.0, 10.0)) + 1.0


def _perimeter(x, y, z):
    """Grid nodes around the outer edge, in order (closed): (x, y, z)."""
    ny, nx = z.shape
    idx = ([(0, i) for i in range(nx)] + [(j, nx - 1) for j in range(1, ny)]
           + [(ny - 1, i) for i in range(nx - 2, -1, -1)] + [(j, 0) for j in range(ny - 2, -1, -1)])
    jj, ii = np.array(idx).T
    return x[ii], y[jj], z[jj, ii]


def _filled_map(ax, x, y, z, levels, cmap="YlOrRd", label_lines=True):
    """Filled bands from each level up (nothing below the lowest), black labelled lines."""
    top = max(float(np.max(z)), float(levels[-1])) + 1e-6
    bounds = np.append(levels, top) if top > levels[-1] else np.asarray(levels)
    if bounds.size < 2:
        bounds = np.array([levels[0], levels[0] + 1e-6])
    cf = ax.contourf(x / 1e3, y / 1e3, z, levels=bounds, cmap=cmap)
    cs = ax.contour(x / 1e3, y / 1e3, z, levels=levels, colors="k", linewidths=0.6)
    if label_lines and len(cs.levels):
        # more than 7 lines: label every other one (multiples of 10 dB) so labels do not crowd
        shown = [L for L in cs.levels if len(cs.levels) <= 7 or round(L) % 10 == 0] or list(cs.levels)
        ax.clabel(cs, levels=shown, inline=True, fontsize=7, fmt="%g", inline_spacing=2)
    return cf


def _colorbar(fig, ax, cf, levels, label):
    cb = fig.colorbar(cf, ax=ax, label=label, shrink=0.9, pad=0.02)
    cb.set_ticks(levels)
    cb.set_ticklabels([f"{L:g}" for L in levels])
    return cb


def contour_map(res: ResultFolder, metric: str, out_dir: Path) -> list[Path]:
    """``<metric>.png``: the contour map of ``LA_max`` or ``SEL`` (module docstring)."""
    z = res.n(metric)
    if z is None or not res.has_noise("x", "y"):
        return []
    x, y = np.asarray(res.n("x"), float), np.asarray(res.n("y"), float)
    z = np.asarray(z, float)
    levels = data_levels(z)
    if levels.size == 0:
        return []
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=_map_size(x, y))
    cf = _filled_map(ax, x, y, z, levels)
    label = {"LA_max": "LA,max", "SEL": "SEL"}.get(metric, metric)
    _colorbar(fig, ax, cf, levels, f"{label} [dB(A)]")
    track = res.ground_track()
    if track is not None:
        ax.plot(track[0] / 1e3, track[1] / 1e3, color="navy", lw=1.2, ls="--", label="ground track")
    ox, oy = res.n("obs_x"), res.n("obs_y")
    if ox is not None and oy is not None and len(ox):
        ax.plot(np.asarray(ox) / 1e3, np.asarray(oy) / 1e3, "^", color="tab:blue", ms=6, mec="k", mew=0.5,
                label="observers", ls="none")
    cut = [float(L) for L in levels if cut_by_grid_edge(z, L)]
    if cut:
        px, py, pz = _perimeter(x, y, z)
        edge = np.where(pz >= min(cut), py, np.nan)
        ax.plot(px / 1e3, edge / 1e3, color="red", lw=3.0, solid_capstyle="butt", label="contour cut by grid edge",
                clip_on=False)
        ax.text(0.5, 1.01, f"WARNING: contours up to {max(cut):g} dB(A) are cut by the grid edge (red): "
                           "their areas, lengths and widths are lower bounds; enlarge the grid",
                transform=ax.transAxes, va="bottom", ha="center", fontsize=8, color="darkred",
                bbox=dict(boxstyle="round", fc="white", ec="red"))
    ax.set_xlim(x[0] / 1e3, x[-1] / 1e3)
    ax.set_ylim(y[0] / 1e3, y[-1] / 1e3)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the runway from brake release [km]")
    ax.set_ylabel("y to the right [km]")
    ax.set_title(f"{label} at receiver height, contours every 5 dB(A): {res.label}", pad=24 if cut else 6)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    return [_save(fig, Path(out_dir) / f"{metric}.png")]


def footprint_maps(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``footprint_LA_t<t>s.png`` for each footprint time (module docstring)."""
    ft, fla, src = res.n("footprint_t"), res.n("footprint_LA"), res.n("footprint_source")
    if ft is None or fla is None or not res.has_noise("x", "y"):
        return []
    x, y = np.asarray(res.n("x"), float), np.asarray(res.n("y"), float)
    plt = _pyplot()
    written = []
    for k, t in enumerate(np.asarray(ft, float)):
        z = np.asarray(fla[k], float)
        levels = data_levels(z)
        if levels.size == 0:
            continue
        fig, ax = plt.subplots(figsize=_map_size(x, y))
        cf = _filled_map(ax, x, y, z, levels, cmap="viridis")
        _colorbar(fig, ax, cf, levels, "LA [dB(A)]")
        track = res.ground_track()
        if track is not None:
            ax.plot(track[0] / 1e3, track[1] / 1e3, color="w", lw=1.0, ls="--", label="ground track")
        title = f"instantaneous LA of the sound emitted at t = {t:.1f} s"
        if src is not None:
            sx, sy, sh = (float(v) for v in src[k])
            ax.plot(sx / 1e3, sy / 1e3, "o", color="tab:blue", ms=9, mec="w", mew=1.5,
                    label=f"aircraft (x {sx / 1e3:.2f} km, h {sh:.0f} m)", ls="none")
        ax.set_xlim(x[0] / 1e3, x[-1] / 1e3)
        ax.set_ylim(y[0] / 1e3, y[-1] / 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel("x [km]")
        ax.set_ylabel("y [km]")
        ax.set_title(f"{title}: {res.label}")
        ax.legend(loc="lower right", fontsize=8, facecolor="0.6", framealpha=0.9)
        written.append(_save(fig, Path(out_dir) / f"footprint_LA_t{t:.1f}s.png"))
    return written


def lateral_section_x(x_grid, track_x) -> float:
    """The grid column x [m] nearest the middle of the part of the track over the grid."""
    xg = np.asarray(x_grid, float)
    tx = np.asarray(track_x, float)
    lo, hi = max(xg[0], float(np.min(tx))), min(xg[-1], float(np.max(tx)))
    mid = 0.5 * (lo + hi) if lo <= hi else 0.5 * (xg[0] + xg[-1])
    return float(xg[np.argmin(np.abs(xg - mid))])


def lateral_profile(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``LA_max_lateral.png`` for a level (straight) run (module docstring)."""
    if res.procedure() != "level" or not res.has_noise("x", "y", "LA_max"):
        return []
    x, y = np.asarray(res.n("x"), float), np.asarray(res.n("y"), float)
    track = res.ground_track()
    xc = lateral_section_x(x, track[0] if track is not None else x)
    i = int(np.argmin(np.abs(x - xc)))
    yc = float(np.interp(xc, track[0], track[1])) if track is not None and np.all(np.diff(track[0]) > 0) else 0.0
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for metric, color in (("LA_max", "tab:red"), ("SEL", "tab:blue")):
        z = res.n(metric)
        if z is None:
            continue
        col = np.asarray(z, float)[:, i]
        d = y - yc
        name = "LA,max" if metric == "LA_max" else "SEL"
        ax.plot(d[d >= 0] / 1e3, col[d >= 0], color=color, label=f"{name}, right of the track")
        ax.plot(-d[d <= 0] / 1e3, col[d <= 0], color=color, ls="--", label=f"{name}, left of the track")
    ax.set_xlabel("lateral distance to the flight path [km]")
    ax.set_ylabel("level [dB(A)]")
    ax.set_title(f"LA,max and SEL across the track at x = {xc / 1e3:.2f} km: {res.label}")
    ax.grid(True)
    ax.legend(fontsize=8)
    return [_save(fig, Path(out_dir) / "LA_max_lateral.png")]


def fit_circle(x, y) -> tuple[float, float, float]:
    """(x_c, y_c, R) [m] of the least-squares circle through points (x, y): the algebraic fit
    x^2 + y^2 + D x + E y + F = 0 (Kasa 1976, IEEE Trans. Instrum. Meas. 25, 8-14)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    A = np.column_stack([x, y, np.ones_like(x)])
    b = -(x**2 + y**2)
    (D, E, F), *_ = np.linalg.lstsq(A, b, rcond=None)
    xc, yc = -D / 2.0, -E / 2.0
    return float(xc), float(yc), float(np.sqrt(max(xc**2 + yc**2 - F, 0.0)))


def radial_profile(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``LA_max_radial.png`` for a turn (module docstring)."""
    track = res.ground_track()
    if res.procedure() != "turn" or track is None or len(track[0]) < 3 or not res.has_noise("x", "y", "LA_max"):
        return []
    xc, yc, R = fit_circle(*track)
    X, Y = np.meshgrid(np.asarray(res.n("x"), float), np.asarray(res.n("y"), float))
    r = np.hypot(X - xc, Y - yc).ravel()
    z = np.asarray(res.n("LA_max"), float).ravel()
    keep = z > FLOOR_DB
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(r[keep] / 1e3, z[keep], ".", ms=2, color="0.6", label="grid receivers")
    edges = np.linspace(0.0, r.max(), 60)
    which = np.digitize(r, edges)
    rb, zb = [], []
    for k in range(1, edges.size):
        m = (which == k) & keep
        if np.any(m):
            rb.append(0.5 * (edges[k - 1] + edges[k]))
            zb.append(z[m].max())
    ax.plot(np.array(rb) / 1e3, zb, color="tab:red", label="highest in each ring")
    ax.axvline(R / 1e3, color="k", ls=":", label=f"turn radius {R / 1e3:.2f} km")
    ax.set_xlabel(f"radial distance from the turn centre ({xc / 1e3:.2f}, {yc / 1e3:.2f}) km [km]")
    ax.set_ylabel("LA,max [dB(A)]")
    ax.set_title(f"LA,max against radial distance, level turn: {res.label}")
    ax.grid(True)
    ax.legend(fontsize=8)
    return [_save(fig, Path(out_dir) / "LA_max_radial.png")]


def receiver_line_figures(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``receiver_line_y<y>.png`` per receiver line (module docstring)."""
    if not res.has_noise("line_y", "line_x", "line_LA_max"):
        return []
    from .summary import line_file_name

    ly, lx, lam = res.n("line_y"), np.asarray(res.n("line_x"), float), np.asarray(res.n("line_LA_max"), float)
    p_lam = res.n("line_phase_LA_max")
    phases = res.phases()
    x_series, h_series = res.var("x"), res.var("h")
    plt = _pyplot()
    written = []
    for j, yv in enumerate(ly):
        fig, (a0, a1) = plt.subplots(2, 1, figsize=(10, 7), sharex=True, gridspec_kw={"height_ratios": [1, 2]})
        if x_series is not None and h_series is not None:
            a0.plot(x_series / 1e3, h_series, color="k")
        a0.set_ylabel("height h [m]")
        a0.set_title(f"trajectory and LA,max at y = {float(yv):g} m: {res.label}")
        a0.grid(True)
        def masked(v):
            v = np.asarray(v, float)
            return np.where(v > FLOOR_DB, v, np.nan)
        a1.plot(lx / 1e3, masked(lam[j]), color="k", lw=2.2, label="total")
        if p_lam is not None and len(phases) == p_lam.shape[0]:
            styles = [("tab:red", "-"), ("tab:blue", "--"), ("tab:purple", "-.")]
            for (label, idx), (color, ls) in zip(phase_groups([n for n, _ in phases]), styles):
                a1.plot(lx / 1e3, masked(combine_LA_max(p_lam[idx, j])), color=color, ls=ls, lw=1.4, label=label)
        a1.set_xlabel("x [km]")
        a1.set_ylabel("LA,max [dB(A)]")
        a1.grid(True)
        a1.legend(fontsize=8, loc="best")
        name = line_file_name(yv).replace(".csv", ".png")
        written.append(_save(fig, Path(out_dir) / name))
    return written


def _event_markers(ax, events, xs_key="x", ys=None):
    markers = "osD^vP*X"
    for e, m in zip(events, markers):
        if e.reached:
            ax.plot(e.x / 1e3, e.h if ys is None else ys, m, ms=6, ls="none", label=e.label, mec="k", mew=0.5)


def trajectory_figure(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``trajectory.png``: h, pitch, angle of attack, thrust against x (module docstring)."""
    x = res.var("x")
    if x is None or res.var("h") is None:
        return []
    panels = [("h", 1.0, "height h [m]"), ("theta", 180 / np.pi, "pitch angle theta [deg]"),
              ("alpha", 180 / np.pi, "angle of attack alpha [deg]"), ("thrust", 1e-3, "thrust [kN]")]
    present = [(v, f, lab) for v, f, lab in panels if res.var(v) is not None]
    plt = _pyplot()
    fig, axes = plt.subplots(len(present), 1, figsize=(9, 2.2 * len(present) + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    events, _ = takeoff_events(res)
    for ax, (v, f, lab) in zip(axes, present):
        ax.plot(x / 1e3, res.var(v) * f, color="k", lw=1.2)
        ax.set_ylabel(lab)
        ax.grid(True)
    if events:
        _event_markers(axes[0], events)
        axes[0].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    axes[0].set_title(f"trajectory: {res.label}")
    axes[-1].set_xlabel("distance from brake release x [km]")
    return [_save(fig, Path(out_dir) / "trajectory.png")]


def flight_path_figure(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``flight_path.png``: h(x) and the ground track y(x)."""
    x, h, y = res.var("x"), res.var("h"), res.var("y")
    if x is None or h is None:
        return []
    plt = _pyplot()
    fig, ax = plt.subplots(2, 1, figsize=(8, 6.5))
    ax[0].plot(x / 1e3, h, color="k")
    ax[0].set_xlabel("x [km]")
    ax[0].set_ylabel("height h [m]")
    ax[0].set_title(f"flight path: {res.label}")
    ax[0].grid(True)
    if y is not None:
        ax[1].plot(x / 1e3, y / 1e3, color="k")
        ax[1].set_aspect("equal", adjustable="datalim")
    ax[1].set_xlabel("x [km]")
    ax[1].set_ylabel("y [km]")
    ax[1].set_title("ground track")
    ax[1].grid(True)
    fig.tight_layout()
    return [_save(fig, Path(out_dir) / "flight_path.png")]


def states_figure(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``states.png``: the flight, engine and jet state against time."""
    t = res.series.get("time")
    if t is None:
        return []
    panels = [("V_cas", 1 / KT, "KCAS [kt]"), ("V_t", 1.0, "V_t [m/s]"), ("theta", 180 / np.pi, "theta [deg]"),
              ("alpha", 180 / np.pi, "alpha [deg]"), ("throttle", 1.0, "throttle [-]"), ("thrust", 1e-3, "thrust [kN]"),
              ("jet_velocity", 1.0, "jet velocity [m/s]"), ("jet_T_total", 1.0, "jet T_t [K]")]
    present = [(v, f, lab) for v, f, lab in panels if res.var(v) is not None]
    if not present:
        return []
    plt = _pyplot()
    fig, axes = plt.subplots(len(present), 1, figsize=(8, 1.6 * len(present) + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (v, f, lab) in zip(axes, present):
        ax.plot(t, res.var(v) * f, color="k", lw=1.0)
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(True)
    axes[0].set_title(f"states: {res.label}")
    axes[-1].set_xlabel("time [s]")
    fig.align_ylabels(axes)
    return [_save(fig, Path(out_dir) / "states.png")]


def observers_figure(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``observers_LA.png``: LA(t) at each observer against reception time (noise result), else
    the recorded ``<instance>.obs<k>_LA`` against simulation time."""
    plt = _pyplot()
    la, tr = res.n("obs_LA"), res.n("obs_t_reception")
    curves = []
    if la is not None and tr is not None and np.ndim(la) == 2:
        ox, oy = res.n("obs_x"), res.n("obs_y")
        for k in range(la.shape[1]):
            where = f" ({ox[k]:g}, {oy[k]:g}) m" if ox is not None and oy is not None else ""
            curves.append((f"obs{k + 1}{where}", np.asarray(tr[:, k], float), np.asarray(la[:, k], float)))
        xlabel = "reception time [s]"
    else:
        t = res.series.get("time")
        keys = sorted(k for k in res.series if k.endswith("_LA") and "." in k)
        curves = [(k.split(".", 1)[1][:-3], t, np.asarray(res.series[k], float)) for k in keys] if t is not None else []
        xlabel = "time [s]"
    curves = [(n, t, np.where(v > FLOOR_DB, v, np.nan)) for n, t, v in curves]
    curves = [c for c in curves if np.any(np.isfinite(c[2]))]
    if not curves:
        return []
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name, t, v in curves:
        ax.plot(t, v, label=name, lw=1.1)
    top = max(np.nanmax(v) for _, _, v in curves)
    ax.set_ylim(max(top - 60.0, min(np.nanmin(v) for _, _, v in curves)), top + 3.0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("LA [dB(A)]")
    ax.set_title(f"LA(t) at the observers: {res.label}")
    ax.grid(True)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return [_save(fig, Path(out_dir) / "observers_LA.png")]


def source_shares(source_la) -> np.ndarray:
    """Share of each source in the total energy [%], per sample: ``source_la`` (..., n_s) in dB
    -> 100 10^(L_s/10) / sum_s 10^(L_s/10) (incoherent sources), 0 where all are silent."""
    e = 10.0 ** (np.asarray(source_la, float) / 10.0)
    total = e.sum(axis=-1, keepdims=True)
    return np.where(total > 0.0, 100.0 * e / np.where(total > 0.0, total, 1.0), 0.0)


def sources_figures(res: ResultFolder, out_dir: Path) -> list[Path]:
    """``sources_obs<k>.png`` per observer: LA(t) of the total and of each source against
    reception time, the sources' shares of LA(t) [% of the A-weighted energy] stacked, and the
    band spectrum of each source and of the total in the step of the observer's LA,max.

    The observers' figures share one figure whose curves are replaced for each: its axes,
    labels and ticks are made once (the same PNG bytes as a figure of its own)."""
    names, src_la = res.n("source_names"), res.n("obs_source_LA")
    la, tr = res.n("obs_LA"), res.n("obs_t_reception")
    spec, f = res.n("obs_source_spectrum_at_LA_max"), res.n("f_nominal")
    if names is None or src_la is None or la is None or tr is None or np.ndim(src_la) != 3:
        return []
    if f is None:
        f = res.n("f")
    with_spectrum = spec is not None and f is not None
    plt = _pyplot()
    ox, oy = res.n("obs_x"), res.n("obs_y")
    total_spec = res.n("obs_spectrum_at_LA_max")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig = plt.figure(figsize=(12, 6.5))
    gs = fig.add_gridspec(2, 2, width_ratios=(1.4, 1.0))
    ax_la, ax_share, ax_spec = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[:, 1])
    ax_la.set_ylabel("LA [dB(A)]")
    ax_la.grid(True)
    ax_share.set_ylabel("share of LA(t) [%]")
    ax_share.set_xlabel("reception time [s]")
    ax_share.grid(True)
    if with_spectrum:
        ax_spec.set_xscale("log")
        ax_spec.set_xlabel("1/3-octave band [Hz]")
        ax_spec.set_ylabel("band SPL at LA,max [dB, unweighted]")
        ax_spec.grid(True, which="both")
    title = fig.suptitle("")
    written = []
    try:
        for k in range(la.shape[1]):
            audible = la[:, k] > FLOOR_DB
            if not np.any(audible):
                continue
            for ax in (ax_la, ax_share, ax_spec):
                _clear_curves(ax)
            t = np.asarray(tr[:, k], float)
            ax_la.plot(t, np.where(audible, la[:, k], np.nan), "k", lw=1.6, label="total")
            for i, name in enumerate(names):
                v = src_la[:, i, k]
                ax_la.plot(t, np.where(v > FLOOR_DB, v, np.nan), lw=1.0,
                           color=colours[i % len(colours)], label=str(name))
            top = float(np.max(la[audible, k]))
            ax_la.set_ylim(top - 50.0, top + 3.0)
            ax_la.legend(fontsize=7, ncol=3)
            share = source_shares(src_la[:, :, k])
            share[~audible] = 0.0                 # nothing heard: no shares drawn
            ax_share.stackplot(t, share.T, labels=[str(n) for n in names],
                               colors=[colours[i % len(colours)] for i in range(len(names))])
            ax_share.set_ylim(0.0, 100.0)
            ax_share.set_xlim(ax_la.get_xlim())
            if with_spectrum:
                for i, name in enumerate(names):
                    v = spec[i, k]
                    ax_spec.plot(f, np.where(v > FLOOR_DB, v, np.nan), "o-", ms=3, lw=1.0,
                                 color=colours[i % len(colours)], label=str(name))
                if total_spec is not None:
                    ax_spec.plot(f, total_spec[k], "k-", lw=1.6, label="total")
                    top = float(np.max(total_spec[k]))
                    ax_spec.set_ylim(top - 80.0, top + 5.0)
                ax_spec.legend(fontsize=7)
            where = f" ({ox[k]:g}, {oy[k]:g}) m" if ox is not None and oy is not None else ""
            title.set_text(f"noise sources at obs{k + 1}{where}: {res.label}")
            written.append(_save(fig, Path(out_dir) / f"sources_obs{k + 1}.png", close=False))
    finally:
        plt.close(fig)
    return written


def _clear_curves(ax) -> None:
    """Remove the curves, areas and legend of ``ax`` and let its limits follow the next data
    again, as on new axes; labels, scales, grid and tick objects stay."""
    for artist in list(ax.lines) + list(ax.collections):
        artist.remove()
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    ax.set_prop_cycle(None)
    ax.relim()
    ax.set_autoscale_on(True)


#: The figures in drawing order: (name, function of (result, output folder) -> paths).
FIGURES = (
    ("flight path", flight_path_figure),
    ("trajectory", trajectory_figure),
    ("states", states_figure),
    ("observers", observers_figure),
    ("LA_max map", lambda r, o: contour_map(r, "LA_max", o)),
    ("SEL map", lambda r, o: contour_map(r, "SEL", o)),
    ("footprints", footprint_maps),
    ("lateral profile", lateral_profile),
    ("radial profile", radial_profile),
    ("receiver lines", receiver_line_figures),
    ("noise sources", sources_figures),
)
#: Figures drawn by a second process while this one draws the others and writes the rest of
#: the report (see :class:`FigureWorker`): the per-observer figures, the receiver-line
#: figures and the SEL map, about half of the drawing time of the default take-off at 50 m
#: (2.9 s against 3.4 s with the source figures alone, report wall time, median of 3).
WORKER_FIGURES = ("noise sources", "observers", "receiver lines", "SEL map")


def _draw(res: ResultFolder, out: Path, names, problems: list[str] | None) -> dict[str, list[Path]]:
    """The figures ``names`` (of FIGURES) drawn into ``out``: name -> paths written."""
    written: dict[str, list[Path]] = {}
    for name, draw in FIGURES:
        if name not in names:
            continue
        try:
            written[name] = draw(res, out)
        except Exception as exc:  # noqa: BLE001 - reported to the caller, the rest is drawn
            if problems is None:
                raise
            problems.append(f"figure {name}: {type(exc).__name__}: {exc}")
            _pyplot().close("all")
    return written


def _draw_in_worker(result_dir: str, out: str, names) -> tuple[dict[str, list[Path]], list[str]]:
    """FigureWorker's task in the second process: (name -> paths, problems)."""
    from .result import load_result

    problems: list[str] = []
    return _draw(load_result(Path(result_dir)), Path(out), names, problems), problems


def _warm_up() -> None:
    """FigureWorker's first task: the imports and matplotlib's first-use set-up (fonts, text
    layout, the PNG writer) of a figure process, by drawing a small figure into memory (about
    0.4 s that the first real figure then does not take)."""
    import io

    plt = _pyplot()
    fig, ax = plt.subplots()
    ax.semilogx([1.0, 10.0], [0.0, 1.0], label="warm-up")
    ax.set_xlabel("x [s]")
    ax.legend()
    fig.suptitle("warm-up")
    _write_png(fig, io.BytesIO())
    plt.close(fig)


class FigureWorker:
    """WORKER_FIGURES of a result folder drawn in a second process (``spawn``, so nothing of
    this process's threads is inherited) while :func:`draw_figures` draws the others here:
    with two cores the report takes the time of the larger half.  The process may be started
    before the result exists (``result_dir`` None: it imports and sets up matplotlib while a
    run goes on) and given the folder later (:meth:`submit`).  Where no process can be
    started, or it fails, the figures are drawn here instead (same files)."""

    def __init__(self, result_dir: Path | None = None, out_dir: Path | None = None):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        self.out = None
        self._pool = self._future = None
        try:
            self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
            self._pool.submit(_warm_up)
        except (OSError, RuntimeError):
            self.close()
        if result_dir is not None:
            self.submit(result_dir, out_dir)

    def submit(self, result_dir: Path, out_dir: Path | None = None) -> None:
        """Start drawing the WORKER_FIGURES of ``result_dir`` into ``out_dir`` (default the
        result folder)."""
        self.out = Path(out_dir) if out_dir is not None else Path(result_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        if self._pool is None:
            return
        try:
            self._future = self._pool.submit(_draw_in_worker, str(result_dir), str(self.out),
                                             WORKER_FIGURES)
        except (OSError, RuntimeError):
            self.close()

    def collect(self, res: ResultFolder, problems: list[str] | None) -> dict[str, list[Path]]:
        """The worker's figures (drawn here if the worker could not draw them)."""
        from concurrent.futures.process import BrokenProcessPool

        try:
            if self._future is not None:
                written, worker_problems = self._future.result()
                if worker_problems and problems is None:
                    raise RuntimeError(worker_problems[0])
                if problems is not None:
                    problems += worker_problems
                return written
        except (BrokenProcessPool, OSError, EOFError):
            pass   # drawn here, below
        finally:
            self.close()
        return _draw(res, self.out, WORKER_FIGURES, problems)

    @staticmethod
    def worthwhile(res: ResultFolder) -> bool:
        """A second core and something for the worker to draw (a result with several noise
        sources at observers)."""
        import os

        return (os.cpu_count() or 1) > 1 and res.n("obs_source_LA") is not None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = self._future = None


def draw_figures(res: ResultFolder, out_dir: Path | None = None, problems: list[str] | None = None,
                 worker: FigureWorker | bool | None = None) -> list[Path]:
    """Every figure of a result folder that its data allow (module docstring).  With a
    ``problems`` list, a figure that fails is reported there (name and error) and the others
    are still drawn; without it the error propagates.  ``worker``: a :class:`FigureWorker`
    already started for this folder, True to start one here, None (default) to start one
    when :meth:`FigureWorker.worthwhile`, False to draw everything in this process; a worker
    started without a folder is given this one."""
    out = Path(out_dir) if out_dir is not None else res.path
    out.mkdir(parents=True, exist_ok=True)
    if worker is None:
        worker = FigureWorker.worthwhile(res)
    if worker is True:
        worker = FigureWorker(res.path, out)
    elif worker and worker.out is None:
        worker.submit(res.path, out)
    names = [name for name, _ in FIGURES]
    here = [n for n in names if not worker or n not in WORKER_FIGURES]
    written = _draw(res, out, here, problems)
    if worker:
        written.update(worker.collect(res, problems))
    return [path for name in names for path in written.get(name, [])]
