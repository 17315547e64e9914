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
bit-identical for any thread count.

Compile cache.  The functions are compiled on first use and cached on disk
(``cache=True``).  numba's own cache locators key the cache on the source file's folder,
which changes with every extraction of an FMU (and is read-only in an installed FMU), so
this module registers :class:`_ContentCacheLocator` for itself only: the cache lives under
:func:`enoise.compile_cache.cache_root` (``$ENOISE_NUMBA_CACHE_DIR``, else
``$XDG_CACHE_HOME/enoise/numba``), in a subfolder named by the SHA-256 of this file's
content, and never in the package folder.  A source change thus gets a new cache, an unchanged source
found at any path reuses it.  Where no cache folder is writable numba's default locators
apply (recompilation in every process).
"""

from __future__ import annotations

import hashlib
import math
import os

import numpy as np

# The adaptive kernel runs on numba's threads (OpenMP layer where present): waiting worker
# threads sleep instead of spinning, so they take no CPU from the co-simulation's own thread
# between the kernel's parallel loops (measured: the same wall time, 20 % less CPU).  Set
# before numba starts its thread pool; a value the user set is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from numba import njit, prange  # noqa: E402
from numba.core import caching as _caching

from ..compile_cache import cache_root

#: Receivers per chunk (the step's maxima are reduced per chunk, then over chunks in order).
CHUNK = 2048
#: Node marker of an azimuth-independent term (the azimuth nodes are -1, 0, 1).
NO_AZIMUTH = 2.0


def cache_dir() -> str:
    """Folder of this module's compile cache (module docstring), not created here."""
    with open(__file__, "rb") as fh:
        digest = hashlib.sha256(fh.read()).hexdigest()[:16]
    return os.path.join(cache_root(), f"compiled-{digest}")


class _ContentCacheLocator(_caching._SourceFileBackedLocatorMixin, _caching._CacheLocator):
    """numba cache locator of this module's functions: the cache folder depends on the file's
    content, not on where the file lies (module docstring)."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = cache_dir()

    def get_cache_path(self):
        return self._cache_path

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.path.abspath(py_file) != os.path.abspath(__file__):
            return None
        return super().from_function(py_func, py_file)


if _ContentCacheLocator not in _caching.CacheImpl._locator_classes:
    _caching.CacheImpl._locator_classes.insert(0, _ContentCacheLocator)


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
        i00 = it * n_nodes + iu
        i10 = i00 + n_nodes
        w0 = 1.0 - wu
        a0 = 1.0 - wt
        for j in range(table.shape[1]):
            v = ((table[i00, j] * w0 + table[i00 + 1, j] * wu) * a0
                 + (table[i10, j] * w0 + table[i10 + 1, j] * wu) * wt)
            e = math.exp(v) * spread
            node = term_node[j]
            if node == 0.0:
                e *= 1.0 - cos_phi * cos_phi
            elif node != NO_AZIMUTH:
                e *= 0.5 * cos_phi * (cos_phi + node)
            es[term_source[j]] += e
            total += e
    for s in range(es.shape[0]):
        if es[s] < 0.0:
            es[s] = 0.0
    if total < 0.0:
        total = 0.0
    return total, r1, doppler, near, ft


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
    table : float32 (n_theta * n_nodes, n_terms)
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
            if is_near:
                near[k] = True
            if store:
                la_out[k] = la
            if la > la_hi:
                la_hi = la
            if doppler < dop_lo:
                dop_lo = doppler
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
# rectangle rule of every-step sampling).  The bound, per receiver k and step i (emission
# step dt_i, source speed V_i, direct distance r_k,i):
#
#   - the source moves V_i dt_i, so the direction from the receiver to the source turns by at
#     most V_i dt_i / r_k,i (rad) and ln r changes by at most the same amount (first order in
#     V dt / r);
#   - the body axes turn by beta_i (rad), which changes every emission angle by at most beta_i;
#   - the source's A-weighted level at 1 m changes by at most dL_i (dB) at every emission angle.
#
# The sweep  s_k = sum over steps since the last evaluation of
#   (V_i dt_i / r_k,i + beta_i) / angle_step_k + dL_i / level_step
# is kept per receiver; the receiver is evaluated at the step after which one more step like
# the present one would take s_k above 1.  Between two evaluations, therefore, the emission
# angle changes by at most angle_step_k, the distance by at most a factor exp(angle_step_k)
# and the source level by at most level_step (to first order in the change of the rates over
# one step).  A jump (the body axes or the source changing by much in one step, e.g. a
# re-trim) would leave the last sample before it unevaluated: the receivers whose sweep the
# jump takes above 1 are first evaluated at the previous step, with its inputs (catch-up).
# angle_step_k is set at each evaluation from the source's directivity around the
# receiver's emission angle (enoise.noise.sampling.angle_steps: the interpolation error of a
# parabolic peak stays within a set budget).  A forced step evaluates every receiver
# (flight-phase changes, kept footprints, the end of the run).
# ---------------------------------------------------------------------------------------------


@njit(cache=True, parallel=True, fastmath=False)
def adaptive_step(rx, ry, geo, table, n_theta, n_nodes, term_source, term_node, silent,
                  n_sources, t, dt, inv_c, floor, total_acc, phase_acc, skipped_phase_acc,
                  source_acc, near, la_out, step_index, prefix_dt, prefix_tdt, step_time,
                  last_step, last_g, sweep, inverse_step, inverse_step_table, v_dt, beta,
                  level_sweep, force, catch_up):
    """One emission step with adaptive receiver sampling (section comment above).

    Arguments as :func:`source_step` up to ``la_out`` (``la_out`` is written only for the
    receivers evaluated in this step), and

    skipped_phase_acc : float64 (3, n)
        Accumulator of the flight phase of the skipped steps (the phase of the previous step:
        a phase change forces every receiver, so skipped steps never span two phases).
    step_index : int
        Index b of this step (0 for the first).
    prefix_dt, prefix_tdt : float64 (>= b + 1,)
        Running sums over steps 0..i of dt_i and t_i dt_i [s, s^2].
    step_time : float64 (>= b + 1,)
        Emission time of every step so far [s].
    last_step : int64 (n,)
        Step of each receiver's last evaluation (-1: none yet); updated.
    last_g : float64 (1 + n_sources, n)
        Doppler-weighted energies of the last evaluation (total, then each source); updated.
    sweep : float64 (n,)
        The sweep s_k since the last evaluation; updated.
    inverse_step : float64 (n,)
        1 / angle_step of each receiver [1/rad], set at its evaluation from
        ``inverse_step_table`` at its emission angle; updated.
    inverse_step_table : float64 (n_theta,)
        1 / angle_step [1/rad] at the table's emission-angle nodes.
    v_dt : float
        V_b dt_b [m]: the geometric sweep of this step is v_dt / r_k (rad).
    beta : float
        Turn of the body axes in this step [rad].
    level_sweep : float
        dL_b / level_step [-] of this step.
    force : bool
        Evaluate every receiver not yet evaluated in this step.
    catch_up : bool
        This is the previous step b - 1 again, before step b, whose increments (``v_dt``,
        ``beta``, ``level_sweep``) are given: evaluate the receivers whose sweep that step
        would take above 1 at once (a jump of the body axes or the source: the last sample
        before it is kept), the others untouched.

    Returns
    -------
    float64 (3,)
        Largest LA [dB] and smallest Doppler factor of the evaluated receivers (floor and 1
        when none), number of receivers evaluated.
    """
    n = rx.shape[0]
    n_chunks = (n + CHUNK - 1) // CHUNK
    stats = np.empty((max(n_chunks, 1), 3))
    floor_db = 10.0 * math.log10(floor)
    stats[:, 0] = floor_db
    stats[:, 1] = 1.0
    stats[:, 2] = 0.0
    keep_sources = source_acc.shape[1] > 0
    store = la_out.shape[0] == n
    sx, sy, dh = geo[0], geo[1], geo[2]
    r_min = geo[17]
    for c in prange(n_chunks):
        es = np.empty(n_sources, dtype=np.float64)
        la_hi = floor_db
        dop_lo = 1.0
        count = 0.0
        for k in range(c * CHUNK, min((c + 1) * CHUNK, n)):
            a = last_step[k]
            if a == step_index:
                continue
            if not force and a >= 0:
                dx = np.float64(rx[k]) - sx
                dy = np.float64(ry[k]) - sy
                r = max(math.sqrt(dx * dx + dy * dy + dh * dh), r_min)
                inc = (v_dt / r + beta) * inverse_step[k] + level_sweep
                s = sweep[k] + inc
                if catch_up:
                    if s <= 1.0:
                        continue
                elif s + inc <= 1.0:
                    sweep[k] = s
                    continue
            total, r1, doppler, is_near, ft = _receiver(k, rx, ry, geo, table, n_theta,
                                                        n_nodes, term_source, term_node, silent,
                                                        es)
            inverse_step[k] = inverse_step_table[min(int(ft + 0.5), n_theta - 1)]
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
            sweep[k] = 0.0
            if is_near:
                near[k] = True
            if store:
                la_out[k] = la
            if la > la_hi:
                la_hi = la
            if doppler < dop_lo:
                dop_lo = doppler
            count += 1.0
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
