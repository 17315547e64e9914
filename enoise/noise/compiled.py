"""Compiled (numba) noise step: the several-source kernel fused with the metric updates.

:func:`source_step` does, per receiver and in one pass, what
:func:`enoise.noise.kernel.grid_source_levels` followed by the accumulator updates of
:class:`enoise.noise.model.NoiseModel` does with numpy arrays: geometry (direct distance,
emission angle, azimuth, Doppler factor), the bilinear interpolation in dB of every active
term's band-summed table (module section "several sources" of :mod:`enoise.noise.kernel`),
``exp``, spherical spreading, the quadratic Lagrange azimuth weights, the per-source and total
A-weighted energies, and the in-place update of the running LA,max (and its reception time)
and sound exposure of the total, of the current flight phase and of every source
(:mod:`enoise.noise.metrics` definitions), the near-field flags and optionally the
instantaneous level.  No (n, n_terms) temporaries are formed.

Arithmetic is float64 per receiver on the float32 tables of :mod:`enoise.noise.kernel`
(the reference numpy path works in float32 throughout); both paths agree to well below
1e-3 dB (tests/physics/noise/test_compiled.py).  Receivers are processed in fixed
chunks of :data:`CHUNK` on one thread; every receiver's result depends on that receiver
alone and the per-chunk maxima are reduced in chunk order, so results are bit-identical run
to run.  :func:`source_step` (every receiver in every step) is serial: with OpenMP's spinning
waiting threads it became up to three times slower on a busy two-core machine
(benchmarks/bench_takeoff.py).  :func:`adaptive_step` runs its chunks on numba's threads
(``prange``; OMP_WAIT_POLICY=PASSIVE, below): 1.67 times faster on two cores, results
bit-identical for any thread count; it and :func:`ground_effect_points` release the GIL
(``nogil``), so the noise model runs them on a thread of its own while the co-simulation goes
on (enoise.noise.model, comment "Concurrency").

Compile cache.  The functions are compiled on first use and cached on disk
(``cache=True``).  numba's own cache locators key the cache on the source file's folder,
which changes with every extraction of an FMU (and is read-only in an installed FMU), so
this module registers itself with :func:`enoise.compile_cache.register_module`: the cache lives under
:func:`enoise.compile_cache.cache_root` (``$ENOISE_NUMBA_CACHE_DIR``, else
``$XDG_CACHE_HOME/enoise/numba``), in a subfolder named by the SHA-256 of this file's
content, and never in the package folder.  A source change thus gets a new cache, an unchanged source
found at any path reuses it.  Where no cache folder is writable numba's default locators
apply (recompilation in every process).
"""

from __future__ import annotations

import math
import os

import numpy as np

# The adaptive kernel runs on numba's threads (OpenMP layer where present): waiting worker
# threads sleep instead of spinning, so they take no CPU from the co-simulation's own thread
# between the kernel's parallel loops (measured: the same wall time, 20 % less CPU).  Set
# before numba starts its thread pool; a value the user set is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from numba import njit, prange  # noqa: E402

from ..compile_cache import module_cache_dir, register_module

#: Receivers per chunk (the step's maxima are reduced per chunk, then over chunks in order).
CHUNK = 2048
#: Node marker of an azimuth-independent term (the azimuth nodes are -1, 0, 1).
NO_AZIMUTH = 2.0


def cache_dir() -> str:
    """Folder of this module's compile cache (module docstring), not created here."""
    return module_cache_dir(__file__)


register_module(__file__)


@njit(cache=True, fastmath=False, inline="always")
def _azimuth_weight(cos_phi, node):
    """Quadratic Lagrange weight of the azimuth node ``node`` (cos phi = -1, 0 or 1;
    NO_AZIMUTH: 1) at ``cos_phi`` (enoise.noise.kernel.azimuth_weights)."""
    if node == 0.0:
        return 1.0 - cos_phi * cos_phi
    if node != NO_AZIMUTH:
        return 0.5 * cos_phi * (cos_phi + node)
    return 1.0


@njit(cache=True, fastmath=False)
def _receiver(k, rx, ry, geo, table, n_theta, n_nodes, term_source, term_node, silent, es):
    """Energies at receiver k: fills es[0..n_s-1] (per source, >= 0) and returns
    (total energy >= 0, r1 [m], doppler, near flag, fractional emission-angle node of the
    table); es has n_s entries."""
    sx, sy, dh = geo[0], geo[1], geo[2]
    dx = np.float64(rx[k]) - sx
    dy = np.float64(ry[k]) - sy
    d2 = dx * dx + dy * dy
    r1 = math.sqrt(d2 + dh * dh)
    near = r1 < geo[12]
    if r1 < geo[17]:
        r1 = geo[17]
    inv_r = 1.0 / r1
    proj = (geo[3] * dx + geo[4] * dy + geo[5] * dh) * inv_r
    proj = min(max(proj, -1.0), 1.0)
    ft = (math.acos(proj) - geo[13]) * geo[14]
    ft = min(max(ft, 0.0), n_theta - 1.0)
    it = min(int(ft), n_theta - 2)
    wt = ft - it
    fu = math.asinh(math.sqrt(d2) * geo[15]) * geo[16]
    fu = min(fu, n_nodes - 1.0)
    iu = min(int(fu), n_nodes - 2)
    wu = fu - iu
    doppler = 1.0 - (geo[9] * dx + geo[10] * dy + geo[11] * dh) * inv_r
    rs = max(r1, geo[12])
    spread = 1.0 / (rs * rs)
    cos_phi = 1.0
    sin_theta = math.sqrt(max(1.0 - proj * proj, 0.0))
    if sin_theta > 1e-6:
        down = (geo[6] * dx + geo[7] * dy + geo[8] * dh) * inv_r
        cos_phi = min(max(down / sin_theta, -1.0), 1.0)
    for s in range(es.shape[0]):
        es[s] = 0.0
    total = 0.0
    if not silent:
        i00 = iu * n_theta + it   # node (theta_i, d_j): row j n_theta + i (kernel.term_table)
        i10 = i00 + 1
        w0 = 1.0 - wu
        a0 = 1.0 - wt
        for j in range(table.shape[1]):
            v = ((table[i00, j] * w0 + table[i00 + n_theta, j] * wu) * a0
                 + (table[i10, j] * w0 + table[i10 + n_theta, j] * wu) * wt)
            e = math.exp(v) * spread * _azimuth_weight(cos_phi, term_node[j])
            es[term_source[j]] += e
            total += e
    for s in range(es.shape[0]):
        if es[s] < 0.0:
            es[s] = 0.0
    if total < 0.0:
        total = 0.0
    return total, r1, doppler, near, ft


@njit(cache=True, fastmath=False, inline="always")
def _record(k, la, doppler, is_near, near, store, la_out, la_hi, dop_lo):
    """Receiver k's near-field flag and kept level; returns the step's running (largest LA,
    smallest Doppler factor) with this receiver's."""
    if is_near:
        near[k] = True
    if store:
        la_out[k] = la
    return max(la_hi, la), min(dop_lo, doppler)


@njit(cache=True, fastmath=False)
def source_step(rx, ry, geo, table, n_theta, n_nodes, term_source, term_node, silent, n_sources,
                t, dt, inv_c, floor, total_acc, phase_acc, source_acc, near, la_out):
    """One emission step over receivers ``rx, ry`` with in-place accumulation.

    Parameters
    ----------
    rx, ry : float32 (n,)
        Receiver coordinates [m].
    geo : float64 (18,)
        sx, sy [m], hr - hs [m], inlet axis (3), body z axis (3), velocity / c (3),
        far-field distance [m], theta0 [rad], 1/dtheta [1/rad], 1/a [1/m], 1/du [-],
        R_MIN [m] (as in :func:`enoise.noise.kernel.grid_source_levels`).
    table : float32 (n_nodes * n_theta, n_terms)
        ln of the band-summed term power on the (theta, distance) nodes.
    term_source : int64 (n_terms,), term_node : float64 (n_terms,)
        Source index and cos(phi) node (NO_AZIMUTH: none) of every term.
    silent : bool
        Every term silent (all energies zero).
    n_sources : int
    t, dt : float
        Emission time and weight [s].
    inv_c : float
        1/c [s/m].
    floor : float
        Energy of LEVEL_FLOOR_DB [-].
    total_acc, phase_acc : float64 (3, n)
        Rows LA_max [dB], t_LA_max [s], exposure [s] of the total and of the phase.
    source_acc : float64 (3, n_sources or 0, n)
        Rows energy_max [-], t_LA_max [s], exposure [s] per source (metrics.EnergyMetrics);
        an empty middle axis skips the per-source update.
    near : bool (n,)
        Or-ed with the near-field flag.
    la_out : float32 (n,) or (0,)
        Receives the step's LA [dB] when of length n.

    Returns
    -------
    float64 (2,)
        Largest LA [dB] and smallest Doppler factor of the step (floor and 1 for n = 0).
    """
    n = rx.shape[0]
    n_chunks = (n + CHUNK - 1) // CHUNK
    stats = np.empty((max(n_chunks, 1), 2))
    stats[:, 0] = 10.0 * math.log10(floor)
    stats[:, 1] = 1.0
    keep_sources = source_acc.shape[1] > 0
    store = la_out.shape[0] == n
    for c in range(n_chunks):
        es = np.empty(n_sources, dtype=np.float64)
        la_hi = 10.0 * math.log10(floor)
        dop_lo = 1.0
        for k in range(c * CHUNK, min((c + 1) * CHUNK, n)):
            total, r1, doppler, is_near, _ = _receiver(k, rx, ry, geo, table, n_theta, n_nodes,
                                                       term_source, term_node, silent, es)
            if total < floor:
                total = floor
            la = 10.0 * math.log10(total)
            t_rec = t + r1 * inv_c
            w = dt * doppler
            if la > total_acc[0, k]:
                total_acc[0, k] = la
                total_acc[1, k] = t_rec
            total_acc[2, k] += total * w
            if la > phase_acc[0, k]:
                phase_acc[0, k] = la
                phase_acc[1, k] = t_rec
            phase_acc[2, k] += total * w
            if keep_sources:
                for s in range(n_sources):
                    e = es[s]
                    if e > source_acc[0, s, k]:
                        source_acc[0, s, k] = e
                        source_acc[1, s, k] = t_rec
                    source_acc[2, s, k] += e * w
            la_hi, dop_lo = _record(k, la, doppler, is_near, near, store, la_out, la_hi,
                                    dop_lo)
        stats[c, 0] = la_hi
        stats[c, 1] = dop_lo
    out = np.empty(2)
    out[0] = 10.0 * math.log10(floor)
    out[1] = 1.0
    for c in range(n_chunks):
        out[0] = max(out[0], stats[c, 0])
        out[1] = min(out[1], stats[c, 1])
    return out


@njit(cache=True, fastmath=False)
def source_levels(rx, ry, geo, table, n_theta, n_nodes, term_source, term_node, silent,
                  n_sources, floor):
    """Levels without accumulation (arguments as :func:`source_step`): LA [dB] (n,), energy
    (n_sources, n) [-], r1 [m] (n,), doppler (n,), near (n,) -- the compiled counterpart of
    :func:`enoise.noise.kernel.grid_source_levels`, float64."""
    n = rx.shape[0]
    LA = np.empty(n)
    energy = np.empty((n_sources, n))
    r1_out = np.empty(n)
    doppler = np.empty(n)
    near = np.empty(n, dtype=np.bool_)
    n_chunks = (n + CHUNK - 1) // CHUNK
    for c in range(n_chunks):
        es = np.empty(n_sources, dtype=np.float64)
        for k in range(c * CHUNK, min((c + 1) * CHUNK, n)):
            total, r1, dop, is_near, _ = _receiver(k, rx, ry, geo, table, n_theta, n_nodes,
                                                   term_source, term_node, silent, es)
            LA[k] = 10.0 * math.log10(max(total, floor))
            for s in range(n_sources):
                energy[s, k] = es[s]
            r1_out[k] = r1
            doppler[k] = dop
            near[k] = is_near
    return LA, energy, r1_out, doppler, near


# ---------------------------------------------------------------------------------------------
# Adaptive receiver sampling
#
# A receiver is evaluated only when its geometry or the source may have changed by more than a
# set amount since its last evaluation; the emission steps in between are filled by linear
# interpolation in time of its Doppler-weighted energies (the trapezoid counterpart of the
# rectangle rule of every-step sampling).  The bound, for receiver k last evaluated at step a
# at direct distance r_a, at step b:
#
#   - the source has flown the path dS = S_b - S_a since (S_i = sum of V_j dt_j), so its
#     distance to the receiver is at least r_a - dS at every step in between, and the
#     direction from the receiver to the source has turned by at most
#     int dS / (r_a - S) = ln(r_a / (r_a - dS)) (rad); ln r has changed by at most as much;
#   - the body axes have turned by at most dB = B_b - B_a (rad, B_i the summed turns), which
#     changes every emission angle by at most dB;
#   - the source's A-weighted level at 1 m, at the emission angles the receiver sees until
#     its next evaluation, has changed by at most dL_k = L_b(n_k) - L_a(n_k) (in units of
#     level_step): L_i(n) sums over the steps the largest change within a window of nodes
#     around the emission-angle node n (the angle step and two nodes:
#     enoise.noise.sampling.StepSweep.step), n_k the node of the receiver's emission angle
#     at step a.  The largest change over all angles, summed as L_i, bounds every dL_k.
#
# The sweep bound  s_k = (ln(r_a / (r_a - dS)) + dB) / angle_step_k + dL_k  needs no state
# updated per step: S, B and L are running sums over the steps.  A change confined to some
# emission angles (a fan tone crossing a band edge near the inlet axis as the shaft speed
# drifts, about once a second in the take-off's climb) makes only the receivers that see
# those angles due (measured on the take-off's complete footprint at 50 m: 31.8 M
# evaluations against 42.5 M with the largest change over all angles for every receiver).
# The receiver is evaluated at the step after which one more step like the present one could
# take s_k above 1; between two evaluations, therefore, its emission angle changes by at most
# angle_step_k, its distance by at most a factor exp(angle_step_k) and the source level by at
# most level_step (up to the change of the step's rates over one step).  Receivers are tested
# in tiles of TILE.  The sweep bound grows additively (the logarithms add exactly): from a
# step c after a to b,
#   s_k(b) = s_k(c) + (ln(q_k / (q_k - (S_b - S_c))) + (B_b - B_c)) / angle_step_k
#            + (L_b(n_k) - L_c(n_k))
# with q_k = r_a - (S_c - S_a) the receiver's remaining distance at c; the increment
# decreases in q_k.  A tile therefore keeps, from the last step c it was looked at, the
# largest s_k(c), the smallest q_k and the largest 1/angle_step_k of its receivers; the same
# sum with these bounds and the largest level change over all angles bounds every
# receiver's bound, and a tile where it stays below 1 (less a
# rounding margin) is skipped as a whole: exactly the receivers the per-receiver test finds
# due are evaluated (measured on the take-off's level segment at 50 m: 2.0 times fewer tiles
# opened than with the tile's smallest r_a, largest 1/angle_step and oldest a combined).  A
# tile with a receiver due also evaluates its receivers whose bound exceeds TILE_SYNC
# (evaluating early is never less accurate), so that its receivers keep evaluating together
# (measured on the take-off's complete footprint at 50 m: 16 % more evaluations, 2.9 times
# fewer receiver bound tests, the kernel 20 % faster).  A jump (the
# body axes or the source changing by much in one step, e.g. a re-trim) would leave the last
# sample before it unevaluated: the receivers whose bound the jump takes above 1 are first
# evaluated at the previous step, with its inputs (catch-up).  angle_step_k is set at each
# evaluation from the source's directivity around the receiver's emission angle
# (enoise.noise.sampling.angle_steps: the interpolation error of a parabolic peak stays within
# a set budget).  A forced step evaluates every receiver (flight-phase changes, kept
# footprints, the end of the run).
# ---------------------------------------------------------------------------------------------

#: Receivers per tile of the adaptive kernel's bound test (consecutive receivers; a chunk of
#: CHUNK receivers holds CHUNK // TILE tiles).
TILE = 32
#: A tile with a receiver due is evaluated at every receiver whose sweep bound exceeds this
#: fraction of 1 as well (early, hence never less accurate): the receivers of a tile then keep
#: evaluating together and the tile is tested as a whole, instead of being opened at every
#: step for one of its receivers.
TILE_SYNC = 0.5
#: A tile is skipped when its bound is at most 1 less this margin, so that rounding in its
#: sum (a few ulp) never skips a receiver the per-receiver test finds due.
TILE_MARGIN = 1e-9


@njit(cache=True, fastmath=False, inline="always")
def _remaining(r_a, a, path_b, path):
    """Distance [m] left at the clock's step of a receiver (or tile) at r_a at step a after
    the source flew the path since: r_a - (S_b - S_a) (section comment)."""
    return r_a - (path_b - path[a])


@njit(cache=True, fastmath=False)
def _sweep_bound(r_a, remaining, inverse, a, turn_b, turn, level_change, r_min):
    """The sweep bound s of the section comment for a receiver (or tile) last evaluated at
    step a at distance r_a, ``remaining`` from :func:`_remaining` (2 where it is within
    r_min: due at once), ``level_change`` the summed source-level changes since a (its own
    emission angles' for a receiver, the largest for a tile: :func:`_node_level_change`)."""
    if remaining <= r_min:
        return 2.0
    return (math.log(r_a / remaining) + (turn_b - turn[a])) * inverse + level_change


@njit(cache=True, fastmath=False, inline="always")
def _node_level_change(level_nodes, node, a, b):
    """The summed source-level changes / level_step [-] at the emission-angle node ``node``
    from step a to step b (0 for a >= b; from the first step for a < 0)."""
    if a >= b:
        return 0.0
    if a < 0:
        return level_nodes[b, node]
    return level_nodes[b, node] - level_nodes[a, node]


@njit(cache=True, fastmath=False, inline="always")
def _next_step_sweep(remaining, inverse, v_dt, beta, level_sweep, r_min):
    """What one more step like the present one adds to the sweep bound at ``remaining``
    (0 within r_min, where the bound is 2 already)."""
    if remaining <= r_min:
        return 0.0
    return (v_dt / remaining + beta) * inverse + level_sweep


@njit(cache=True, fastmath=False)
def _tile_summary(tile, lo, hi, swept, remaining, last_step, r_eval, inverse_step, level_node,
                  step_index, clock_index, path_b, turn_b, path, turn, level_nodes, r_min,
                  tile_s, tile_r, tile_inverse, tile_step):
    """The tile's summary at the step ``clock_index`` (section comment): the largest sweep
    bound (no prediction), the smallest remaining distance [m] and the largest inverse step of
    receivers lo..hi-1; ``swept`` and ``remaining`` hold, for the receivers not evaluated at
    ``step_index``, their values computed in this step; tile_step -1 while a receiver has not
    been evaluated."""
    s_hi = 0.0
    q_lo = np.inf
    inv_hi = 0.0
    for k in range(lo, hi):
        a = last_step[k]
        if a < 0:
            tile_step[tile] = -1
            return
        if a == clock_index:
            s_k = 0.0
            q_k = r_eval[k]
        elif a == step_index:   # evaluated at the step before the clock (a catch-up)
            q_k = _remaining(r_eval[k], a, path_b, path)
            s_k = _sweep_bound(r_eval[k], q_k, inverse_step[k], a, turn_b, turn,
                               _node_level_change(level_nodes, level_node[k], a, clock_index),
                               r_min)
        else:
            s_k = swept[k - lo]
            q_k = remaining[k - lo]
        s_hi = max(s_hi, s_k)
        q_lo = min(q_lo, q_k)
        inv_hi = max(inv_hi, inverse_step[k])
    tile_s[tile] = s_hi
    tile_r[tile] = q_lo
    tile_inverse[tile] = inv_hi
    tile_step[tile] = clock_index


@njit(cache=True, parallel=True, nogil=True, fastmath=False)
def adaptive_step(rx, ry, geo, table, n_theta, n_nodes, term_source, term_node, silent,
                  n_sources, t, dt, inv_c, floor, total_acc, phase_acc, skipped_phase_acc,
                  source_acc, near, la_out, step_index, clock_index, prefix_dt, prefix_tdt,
                  step_time, path, turn, level, level_nodes, last_step, last_g, r_eval,
                  inverse_step, level_node, inverse_step_table, tile_s, tile_r, tile_inverse,
                  tile_step, v_dt, beta, level_sweep, force, catch_up):
    """One emission step with adaptive receiver sampling (section comment above).

    Arguments as :func:`source_step` up to ``la_out`` (``la_out`` is written only for the
    receivers evaluated in this step), and

    skipped_phase_acc : float64 (3, n)
        Accumulator of the flight phase of the skipped steps (the phase of the previous step:
        a phase change forces every receiver, so skipped steps never span two phases).
    step_index : int
        Index of the step evaluated (0 for the first).
    clock_index : int
        Index of the step whose running sums ``path``, ``turn``, ``level`` the bound uses:
        ``step_index``, or ``step_index + 1`` in a catch-up.
    prefix_dt, prefix_tdt : float64 (>= step_index + 1,)
        Running sums over steps 0..i of dt_i and t_i dt_i [s, s^2].
    step_time : float64
        Emission time of every step so far [s].
    path, turn, level : float64 (>= clock_index + 1,)
        Running sums of V_i dt_i [m], of the body-axes turns [rad] and of the largest
        source-level changes / level_step [-] (over the emission angles).
    level_nodes : float64 (>= clock_index + 1, n_theta)
        Running sums of the source-level changes / level_step [-] at each emission-angle
        node of the table, each the largest within the angle window around the node
        (:meth:`enoise.noise.sampling.StepSweep.step`).
    last_step : int64 (n,)
        Step of each receiver's last evaluation (-1: none yet); updated.
    last_g : float64 (1 + n_sources, n)
        Doppler-weighted energies of the last evaluation (total, then each source); updated.
    r_eval : float64 (n,)
        Direct distance at the last evaluation [m]; updated.
    inverse_step : float64 (n,)
        1 / angle_step of each receiver [1/rad], set at its evaluation from
        ``inverse_step_table`` at its emission angle; updated.
    level_node : int64 (n,)
        The emission-angle node nearest each receiver's emission angle at its last
        evaluation, whose ``level_nodes`` its bound takes; updated.
    inverse_step_table : float64 (n_theta,)
        1 / angle_step [1/rad] at the table's emission-angle nodes.
    tile_s, tile_r, tile_inverse, tile_step : float64, float64, float64, int64 (ceil(n / TILE),)
        Per tile, at the step tile_step it was last looked at (-1: a receiver not evaluated
        yet), the largest sweep bound, the smallest remaining distance [m] and the largest
        inverse_step of its receivers (section comment); updated.
    v_dt, beta, level_sweep : float
        This step's V dt [m], turn of the body axes [rad] and largest source-level change /
        level_step [-] (the prediction of the next step; a receiver's own from
        ``level_nodes``).
    force : bool
        Evaluate every receiver not yet evaluated in this step.
    catch_up : bool
        This is the previous step again, before the step ``clock_index``: evaluate the
        receivers whose bound that step took above 1 (no prediction), the others untouched.

    Returns
    -------
    float64 (3,)
        Largest LA [dB] and smallest Doppler factor of the evaluated receivers (floor and 1
        when none), number of receivers evaluated.
    """
    n = rx.shape[0]
    n_chunks = (n + CHUNK - 1) // CHUNK
    n_tiles = (n + TILE - 1) // TILE
    tiles_per_chunk = CHUNK // TILE
    stats = np.empty((max(n_chunks, 1), 3))
    floor_db = 10.0 * math.log10(floor)
    stats[:, 0] = floor_db
    stats[:, 1] = 1.0
    stats[:, 2] = 0.0
    keep_sources = source_acc.shape[1] > 0
    store = la_out.shape[0] == n
    r_min = geo[17]
    path_b = path[clock_index]
    turn_b = turn[clock_index]
    level_b = level[clock_index]
    predict = not catch_up
    for c in prange(n_chunks):
        es = np.empty(n_sources, dtype=np.float64)
        bound = np.empty(TILE)
        swept = np.empty(TILE)
        remaining = np.empty(TILE)
        la_hi = floor_db
        dop_lo = 1.0
        count = 0.0
        for tile in range(c * tiles_per_chunk, min((c + 1) * tiles_per_chunk, n_tiles)):
            if not force and tile_step[tile] >= 0:
                q = _remaining(tile_r[tile], tile_step[tile], path_b, path)
                s_tile = _sweep_bound(tile_r[tile], q, tile_inverse[tile], tile_step[tile],
                                      turn_b, turn, level_b - level[tile_step[tile]], r_min)
                if predict:
                    s_tile += _next_step_sweep(q, tile_inverse[tile], v_dt, beta,
                                               level_sweep, r_min)
                if tile_s[tile] + s_tile <= 1.0 - TILE_MARGIN:
                    continue
            lo = tile * TILE
            hi = min(lo + TILE, n)
            due = False
            for k in range(lo, hi):
                a = last_step[k]
                if a == step_index:
                    bound[k - lo] = -1.0
                elif force or a < 0:
                    bound[k - lo] = 2.0
                else:
                    node = level_node[k]
                    remaining[k - lo] = _remaining(r_eval[k], a, path_b, path)
                    swept[k - lo] = _sweep_bound(
                        r_eval[k], remaining[k - lo], inverse_step[k], a, turn_b, turn,
                        _node_level_change(level_nodes, node, a, clock_index), r_min)
                    bound[k - lo] = swept[k - lo]
                    if predict:
                        bound[k - lo] += _next_step_sweep(
                            remaining[k - lo], inverse_step[k], v_dt, beta,
                            _node_level_change(level_nodes, node, clock_index - 1, clock_index),
                            r_min)
                due = due or bound[k - lo] > 1.0
            if not due:
                _tile_summary(tile, lo, hi, swept, remaining, last_step, r_eval,
                              inverse_step, level_node, step_index, clock_index, path_b,
                              turn_b, path, turn, level_nodes, r_min, tile_s, tile_r,
                              tile_inverse, tile_step)
                continue
            for k in range(lo, hi):   # a due receiver is past TILE_SYNC: one at least
                if bound[k - lo] <= TILE_SYNC:
                    continue
                a = last_step[k]
                total, r1, doppler, is_near, ft = _receiver(k, rx, ry, geo, table, n_theta,
                                                            n_nodes, term_source, term_node,
                                                            silent, es)
                node = min(int(ft + 0.5), n_theta - 1)
                inverse_step[k] = inverse_step_table[node]
                level_node[k] = node
                if total < floor:
                    total = floor
                la = 10.0 * math.log10(total)
                t_rec = t + r1 * inv_c
                g = total * doppler
                w_a = 0.0
                w_b = dt
                if a >= 0 and a < step_index - 1:
                    skipped = prefix_dt[step_index - 1] - prefix_dt[a]
                    t_a = step_time[a]
                    moment = prefix_tdt[step_index - 1] - prefix_tdt[a] - t_a * skipped
                    w_skip_b = moment / (t - t_a)
                    w_a = skipped - w_skip_b
                    skipped_phase_acc[2, k] += w_a * last_g[0, k] + w_skip_b * g
                    w_b = dt + w_skip_b
                    total_acc[2, k] += w_a * last_g[0, k] + w_b * g
                    phase_acc[2, k] += g * dt
                else:
                    total_acc[2, k] += g * dt
                    phase_acc[2, k] += g * dt
                if la > total_acc[0, k]:
                    total_acc[0, k] = la
                    total_acc[1, k] = t_rec
                if la > phase_acc[0, k]:
                    phase_acc[0, k] = la
                    phase_acc[1, k] = t_rec
                last_g[0, k] = g
                for s_i in range(n_sources):
                    e = es[s_i]
                    g_s = e * doppler
                    if keep_sources:
                        if e > source_acc[0, s_i, k]:
                            source_acc[0, s_i, k] = e
                            source_acc[1, s_i, k] = t_rec
                        source_acc[2, s_i, k] += w_a * last_g[1 + s_i, k] + w_b * g_s
                    last_g[1 + s_i, k] = g_s
                last_step[k] = step_index
                r_eval[k] = r1
                la_hi, dop_lo = _record(k, la, doppler, is_near, near, store, la_out, la_hi,
                                        dop_lo)
                count += 1.0
            _tile_summary(tile, lo, hi, swept, remaining, last_step, r_eval, inverse_step,
                          level_node, step_index, clock_index, path_b, turn_b, path, turn,
                          level_nodes, r_min, tile_s, tile_r, tile_inverse, tile_step)
        stats[c, 0] = la_hi
        stats[c, 1] = dop_lo
        stats[c, 2] = count
    out = np.empty(3)
    out[0] = floor_db
    out[1] = 1.0
    out[2] = 0.0
    for c in range(n_chunks):
        out[0] = max(out[0], stats[c, 0])
        out[1] = min(out[1], stats[c, 1])
        out[2] += stats[c, 2]
    return out


# ---------------------------------------------------------------------------------------------
# Ground effect
#
# The band-averaged ground-effect factor of enoise.noise.ground_reflection.ground_effect_factor
# (spherical-wave reflection coefficient Q with the Faddeeva function w, slice-averaged
# interference) for points x bands in one compiled pass, for the propagation tables and the
# observers: the numpy function forms some twenty complex temporaries of shape
# (n_sub, n, n_bands); here each (point, band) is summed over its sub-frequencies in
# registers, in the same order.
# ---------------------------------------------------------------------------------------------

#: Terms N of the rational approximation of w(z) (Weideman 1994, below).
FADDEEVA_TERMS = 32
#: |z|^2 from which the asymptotic series of w(z) is used: to n = 6 from |z| = 20, to n = 13
#: from |z| = 8 (the first term left out, (2n - 1)!! / (2 |z|^2)^n, below 1e-15 at both).
FADDEEVA_ASYMPTOTIC_Z2 = 400.0
FADDEEVA_ASYMPTOTIC_NEAR_Z2 = 64.0


def _weideman_coefficients(n: int):
    """Coefficients a_1..a_N (highest power first) and L = sqrt(N / sqrt 2) of Weideman's
    rational approximation of w(z) (J. A. C. Weideman, Computation of the complex error
    function, SIAM J. Numer. Anal. 31(5), 1994, pp. 1497-1518, section 3: the a_n are the
    discrete Fourier coefficients of f(t) = exp(-t^2) (L^2 + t^2) at t = L tan(theta/2),
    theta = k pi / M, M = 2 N)."""
    m = 2 * n
    length = math.sqrt(n / math.sqrt(2.0))
    theta = np.arange(-m + 1, m) * math.pi / m
    t = length * np.tan(theta / 2.0)
    f = np.concatenate(([0.0], np.exp(-t * t) * (length * length + t * t)))
    a = np.real(np.fft.fft(np.fft.fftshift(f))) / (2 * m)
    return np.ascontiguousarray(a[1:n + 1][::-1]), length


_WEIDEMAN_A, _WEIDEMAN_L = _weideman_coefficients(FADDEEVA_TERMS)
#: (2n - 1)!! / 2^n for n = 13 .. 0 (Horner order) of the asymptotic series
_ASYMPTOTIC_NEAR = np.array([math.prod(range(1, 2 * n, 2)) / 2.0**n for n in range(13, -1, -1)])
#: the same for n = 13 .. 1 (the series less its leading 1, :func:`boundary_loss_factor`)
_ASYMPTOTIC_NEAR_TAIL = _ASYMPTOTIC_NEAR[:-1].copy()
_INV_SQRT_PI = 1.0 / math.sqrt(math.pi)


@njit(cache=True, fastmath=False)
def faddeeva(z):
    """The Faddeeva function w(z) = exp(-z^2) erfc(-i z) [-], complex z.

    Upper half-plane: for |z| < 8 Weideman's rational series with N = 32 terms
    (J. A. C. Weideman, SIAM J. Numer. Anal. 31(5), 1994, pp. 1497-1518: w(z) =
    2 p(Z) / (L - i z)^2 + 1 / (sqrt(pi) (L - i z)), Z = (L + i z) / (L - i z), p the
    polynomial of the a_n of :func:`_weideman_coefficients`, L = sqrt(N / sqrt 2)),
    beyond it the asymptotic series w(z) ~ i / (sqrt(pi) z) sum_n (2n - 1)!! / (2 z^2)^n
    (Abramowitz & Stegun 7.1.23) to n = 13 for 8 <= |z| < 20 and to n = 6 from |z| = 20
    (truncation error < 1e-15 relative at |z| = 8 and 20);
    lower half-plane by w(z) = 2 exp(-z^2) - w(-z) (A&S 7.1.11).  Against
    scipy.special.wofz: relative error below 1e-12
    (tests/physics/noise/test_ground_compiled.py)."""
    upper = z.imag >= 0.0
    zu = z if upper else -z
    z2 = zu.real * zu.real + zu.imag * zu.imag
    if z2 >= FADDEEVA_ASYMPTOTIC_Z2:
        u = 1.0 / (zu * zu)
        series = 1.0 + u * (0.5 + u * (0.75 + u * (1.875 + u * (6.5625 + u * (
            29.53125 + u * 162.421875)))))
        v = 1j * _INV_SQRT_PI * series / zu
    elif z2 >= FADDEEVA_ASYMPTOTIC_NEAR_Z2:
        u = 1.0 / (zu * zu)
        series = 0.0j
        for c in _ASYMPTOTIC_NEAR:
            series = series * u + c
        v = 1j * _INV_SQRT_PI * series / zu
    else:
        iz = 1j * zu
        den = _WEIDEMAN_L - iz
        big_z = (_WEIDEMAN_L + iz) / den
        p = 0.0j
        for c in _WEIDEMAN_A:
            p = p * big_z + c
        v = 2.0 * p / (den * den) + _INV_SQRT_PI / den
    if upper:
        return v
    return 2.0 * np.exp(-z * z) - v


_SQRT_PI = math.sqrt(math.pi)


@njit(cache=True, fastmath=False, inline="always")
def boundary_loss_factor(w):
    """Boundary-loss factor F(w) = 1 + i sqrt(pi) w w(w) [-] of the numerical distance w
    (Chien & Soroka 1975; enoise.noise.ground_reflection.boundary_loss_factor).

    Upper half-plane from |w| = 8 (:func:`faddeeva`'s asymptotic region): with the
    asymptotic series of w (Abramowitz & Stegun 7.1.23), i sqrt(pi) w w(w) = -sum_n
    (2n - 1)!! / (2 w^2)^n, so F = -sum_{n >= 1} (2n - 1)!! / 2^n u^n with u = 1 / w^2, to the
    same n as :func:`faddeeva` (13 below |w| = 20, 6 from it): the leading 1 cancels exactly
    instead of in rounding, and 1 / w is formed once (conj(w) / |w|^2) instead of dividing
    twice.  Elsewhere from :func:`faddeeva`."""
    z2 = w.real * w.real + w.imag * w.imag
    if w.imag >= 0.0 and z2 >= FADDEEVA_ASYMPTOTIC_NEAR_Z2:
        inverse = complex(w.real / z2, -w.imag / z2)
        u = inverse * inverse
        if z2 >= FADDEEVA_ASYMPTOTIC_Z2:
            tail = u * (0.5 + u * (0.75 + u * (1.875 + u * (6.5625 + u * (
                29.53125 + u * 162.421875)))))
        else:
            series = 0.0j
            for c in _ASYMPTOTIC_NEAR_TAIL:
                series = series * u + c
            tail = series * u
        return -tail
    return 1.0 + 1j * _SQRT_PI * w * faddeeva(w)


#: Points from which :func:`ground_effect_points` runs on numba's threads: fewer (the
#: observers, at most 8) are summed on the calling thread, which then never starts a parallel
#: region beside the kernel's (any threading layer; measured on 4 observers in the take-off:
#: 0.48-0.52 ms serial, 0.68 ms parallel per call).
GROUND_PARALLEL_POINTS = 64


@njit(cache=True, fastmath=False, inline="always")
def _ground_effect_point(i, k_sub, beta_sub, root_k, r1, r2, cos_incidence,
                         half_relative_slice_width, phase_average, out):
    """Row i of :func:`ground_effect_points` (its formulas)."""
    n_sub, n_bands = k_sub.shape
    amplitude = r1[i] / r2[i]
    path_difference = max(r2[i] - r1[i], 0.0)
    sqrt_r2 = math.sqrt(r2[i])
    cos_theta = cos_incidence[i]
    for b in range(n_bands):
        total = 0.0
        for j in range(n_sub):
            k = k_sub[j, b]
            beta = beta_sub[j, b]
            denominator = cos_theta + beta
            w = denominator * root_k[j, b] * sqrt_r2
            boundary = boundary_loss_factor(w)
            if beta == 0.0:
                rp = 1.0 + 0.0j
            else:   # (cos - beta) / (cos + beta), 1 / (cos + beta) = conj / |.|^2
                size = denominator.real * denominator.real + denominator.imag * denominator.imag
                rp = (cos_theta - beta) * complex(denominator.real / size,
                                                  -denominator.imag / size)
            a = (boundary + rp * (1.0 - boundary)) * amplitude           # Q r1 / r2
            phase = k * path_difference
            cross = a * complex(math.cos(phase), math.sin(phase))
            if phase_average:
                x = phase * half_relative_slice_width
                coherence = math.sin(x) / x if x > 1e-8 else 1.0
                term = a.real * a.real + a.imag * a.imag + 1.0 + 2.0 * cross.real * coherence
            else:
                cross += 1.0
                term = cross.real * cross.real + cross.imag * cross.imag
            total += term
        out[i, b] = total / n_sub


@njit(cache=True, parallel=True, nogil=True, fastmath=False)
def _ground_effect_parallel(k_sub, beta_sub, root_k, r1, r2, cos_incidence,
                            half_relative_slice_width, phase_average, out):
    for i in prange(r1.shape[0]):
        _ground_effect_point(i, k_sub, beta_sub, root_k, r1, r2, cos_incidence,
                             half_relative_slice_width, phase_average, out)


@njit(cache=True, nogil=True, fastmath=False)
def _ground_effect_serial(k_sub, beta_sub, root_k, r1, r2, cos_incidence,
                          half_relative_slice_width, phase_average, out):
    for i in range(r1.shape[0]):
        _ground_effect_point(i, k_sub, beta_sub, root_k, r1, r2, cos_incidence,
                             half_relative_slice_width, phase_average, out)


#: Status of :func:`table_source_levels`: evaluated, a source approaching a receiver at or
#: above the speed of sound (Doppler factor <= 0), a non-finite or negative table spectrum.
LEVELS_OK, LEVELS_SUPERSONIC, LEVELS_BAD_SPECTRUM = 0, 1, 2


@njit(cache=True, nogil=True, fastmath=False)
def table_source_levels(rx, ry, receiver_height, source, inlet_axis, down_axis, velocity,
                        sound_speed, far_field_distance, power, theta0, dtheta, term_source,
                        term_node, alpha, a_weight, ground, k_sub, beta_sub, root_k,
                        half_relative_slice_width, phase_average, r_min, floor, p_ref, band_p2,
                        energy, LA, r_out, doppler, near):
    """The exact model of :func:`enoise.noise.kernel.exact_source_levels` at a few receivers
    (the observers), its spectra taken from a source table (linear in mean-square pressure
    between the table's angle nodes, as the noise model's table spectra), in one pass: the
    emission angle, azimuth cosine and Doppler factor of enoise.noise.geometry, the
    near-field clamp (kernel.far_field_horizontal_distance), spherical spreading, ISO 9613-1
    absorption 10^(-alpha r1 / 10), the band-averaged ground effect
    (:func:`_ground_effect_point`), the azimuth weights (kernel.azimuth_weights) and the
    A-weighted energies (``a_weight`` = 10^(W_b / 10)); ``r_min``, ``floor`` (the energy of
    the level floor) and ``p_ref`` as kernel.R_MIN, LEVEL_FLOOR_DB and P_REF.  Fills band_p2
    (n_sources, n, n_bands) [Pa^2], energy (n_sources, n) [-, / p_ref^2], LA (n) [dB], r_out
    (n, direct distance >= r_min) [m], doppler (n) [-], near (n); returns LEVELS_OK,
    LEVELS_SUPERSONIC or LEVELS_BAD_SPECTRUM."""
    n, n_bands = rx.shape[0], alpha.shape[0]
    n_theta = power.shape[1]
    sx, sy, hs = source[0], source[1], source[2]
    hr = receiver_height
    dh2 = (hs - hr) * (hs - hr)
    r1 = np.empty(n)
    r2 = np.empty(n)
    cos_incidence = np.empty(n)
    theta = np.empty(n)
    cos_phi = np.empty(n)
    for k in range(n):
        dx, dy, dh = rx[k] - sx, ry[k] - sy, hr - hs
        r_direct = math.sqrt(dx * dx + dy * dy + dh * dh)
        safe = r_direct if r_direct > 0.0 else 1.0
        along = (inlet_axis[0] * dx + inlet_axis[1] * dy + inlet_axis[2] * dh) / safe
        theta[k] = math.acos(min(max(along, -1.0), 1.0))
        down = (down_axis[0] * dx + down_axis[1] * dy + down_axis[2] * dh) / safe
        sin_theta = math.sqrt(max(1.0 - along * along, 0.0))
        cos_phi[k] = (min(max(down / max(sin_theta, 1e-9), -1.0), 1.0) if sin_theta > 1e-9
                      else 1.0)
        factor = 1.0 - (velocity[0] * dx + velocity[1] * dy + velocity[2] * dh) / (
            safe * sound_speed)
        if factor <= 0.0:
            return LEVELS_SUPERSONIC
        doppler[k] = factor
        d = math.hypot(dx, dy)
        near[k] = math.hypot(d, hs - hr) < far_field_distance
        if d * d + dh2 < far_field_distance * far_field_distance:
            d = math.sqrt(max(far_field_distance * far_field_distance - dh2, 0.0))
        r1[k] = max(math.sqrt(d * d + dh2), r_min)
        r2[k] = math.sqrt(d * d + (hs + hr) * (hs + hr))
        cos_incidence[k] = (hs + hr) / r2[k] if r2[k] > 0.0 else 1.0
        r_out[k] = max(r_direct, r_min)
    gain = np.ones((n, n_bands))
    if ground:
        for k in range(n):
            _ground_effect_point(k, k_sub, beta_sub, root_k, r1, r2, cos_incidence,
                                 half_relative_slice_width, phase_average, gain)
    band_p2[:] = 0.0
    for k in range(n):
        x = min(max((theta[k] - theta0) / dtheta, 0.0), n_theta - 1.0)
        i = min(int(x), n_theta - 2)
        w = x - i
        for j in range(power.shape[0]):
            weight = _azimuth_weight(cos_phi[k], term_node[j])
            for b in range(n_bands):
                p2 = power[j, i, b] * (1.0 - w) + power[j, i + 1, b] * w
                if not (p2 >= 0.0 and p2 < math.inf):
                    return LEVELS_BAD_SPECTRUM
                band_p2[term_source[j], k, b] += p2 * weight
    for k in range(n):
        for b in range(n_bands):   # the propagation factor, in kernel.exact_paths' order
            gain[k, b] = 10.0 ** (-alpha[b] * r1[k] / 10.0) / (r1[k] * r1[k]) * gain[k, b]
        total = 0.0
        for s in range(band_p2.shape[0]):
            e = 0.0
            for b in range(n_bands):
                v = max(band_p2[s, k, b], 0.0) * gain[k, b]
                band_p2[s, k, b] = v
                e += v * a_weight[b]
            energy[s, k] = e / (p_ref * p_ref)
            total += energy[s, k]
        LA[k] = 10.0 * math.log10(max(total, floor))
    return LEVELS_OK


def faddeeva_root_k(k_sub):
    """(1 + i)/2 sqrt(k) of every sub-frequency: the Faddeeva argument of the ground effect is
    w = root_k sqrt(r2) (cos theta + beta) (:func:`_ground_effect_point`)."""
    return (0.5 + 0.5j) * np.sqrt(k_sub)


def ground_effect_points(k_sub, beta_sub, r1, r2, cos_incidence, half_relative_slice_width,
                         phase_average, parallel=True):
    """Ground-effect factor G [-] of points x bands, the sub-frequencies summed in order
    (enoise.noise.ground_reflection.ground_effect_factor, same formulas); on numba's threads
    from GROUND_PARALLEL_POINTS points when ``parallel``, else on the calling thread (the
    same result to the bit: every row depends on its point alone).

    Parameters
    ----------
    k_sub : float64 (n_sub, n_bands)
        Wavenumber 2 pi f_j / c of every sub-frequency [1/m] (> 0).
    beta_sub : complex128 (n_sub, n_bands)
        Normalised admittance 1/Z at every sub-frequency (0: hard ground).
    r1, r2, cos_incidence : float64 (n,)
        Direct and image path [m] (0 < r1 <= r2) and (h_s + h_r) / r2.
    half_relative_slice_width : float
        Half the relative width of a slice, (10^(1/(20 n_sub)) - 10^(-1/(20 n_sub))) / 2.
    phase_average : bool
        Integrate the interference phase over each slice (sinc coherence) or sample it.
    parallel : bool
        False: never on numba's threads (a caller that may run beside another parallel
        region, e.g. the noise model's table thread).

    Returns
    -------
    float64 (n, n_bands)
    """
    out = np.empty((r1.shape[0], k_sub.shape[1]))
    driver = (_ground_effect_parallel if parallel and r1.shape[0] >= GROUND_PARALLEL_POINTS
              else _ground_effect_serial)
    driver(k_sub, beta_sub, faddeeva_root_k(k_sub), r1, r2, cos_incidence,
           float(half_relative_slice_width), bool(phase_average), out)
    return out
