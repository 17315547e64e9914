"""Off-design matching of the F100 gas generator: residuals and a warm-started Newton solver.

Unknowns (steady state), all O(1):
    x = [Nc1, R1, Nc2, R2, BPR/BPR_d, PR_HPT, PR_LPT, T4/T4_d, Ps_mix/Pt13]
    Nc1, Nc2: relative corrected speeds of fan and HPC (map speed lines); R1, R2: map R-lines.
Matching equations (normalised by design values):
    e0  HPC map flow      = core flow W2/(1+BPR)                     (continuity)
    e1  HPT map flow      = W41                                      (turbine flow capacity)
    e2  eta_m P_HPT       = P_HPC + P_extraction                     (HP spool power balance)
    e3  LPT map flow      = W45
    e4  eta_m P_LPT       = P_fan                                    (LP spool power balance)
    e5  bypass flow through A16 at the common static pressure Ps_mix = W13  (mixer static-
    e8  core flow through A_core at Ps_mix = W5                               pressure balance)
    e6  nozzle throat flow (A8, Pt7, Tt7) = W6                       (nozzle flow)
    e7  control: Nc1 = Nc1_cmd (fan-speed schedule), or T4 = T4_max (temperature limit), or
        Pt3 = Pt3_min (minimum burner pressure, the altitude idle limit), or R1 = 2.5 (fan
        R-line, choke side): the fan-speed demand unless a limit is violated (schedules.py)
In the transient form the spool speeds are states: Nc1, Nc2 follow from N1, N2, the power
balances e2, e4 become outputs (the accelerating powers) and e7 is W_f = W_f,actuator.

Turbines: flow capacity W sqrt(Tt)/Pt and adiabatic efficiency from the scaled generic maps
(maps.TurbineMap) at the expansion ratio and the turbine's corrected speed relative to
design, N2/sqrt(Tt41/Tt41_d) for the HPT and N1/sqrt(Tt45/Tt45_d) for the LPT (N1, N2
physical speeds relative to design; in the transient form the state speeds).

The gas generator does not see the afterburner: as in the F100's DEEC, the nozzle throat is
opened with augmentor fuel so that the flow function at the mixer exit is unchanged
(Fenrich 2015 after Childre 1989: gas-generator fuel controls the fan operating point, nozzle
area controls the engine pressure ratio).  The nozzle equation e6 is therefore written for
the dry-equivalent throat, and the lit nozzle area follows explicitly (engine.py).

Solver: Newton with a Jacobian that is kept from the previous solution (warm start) and
improved by Broyden's rank-one update; finite-difference Jacobian only on a cold start or
when the line search fails; step limits and backtracking; continuation from the design
point in the operating condition when the direct solve fails.  No scipy.optimize, no
objects in the inner loop: the residual is straight-line scalar code, compiled with the
Newton-Broyden iteration into the kernels evaluate_kernel and newton_kernel (numba, _jit.py;
newton_kernel is the compiled transcription of :func:`newton`, with Gaussian elimination
with partial pivoting for the 7x7 or 9x9 Newton step).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import ConvergenceError, ModelRangeError
from ._jit import jitable, kernel
from .combustor import fuel_air_increment_s, mix_s
from .compressor import compress_s
from .cycle import P_SLS, T_SLS, DesignPoint
from .duct import duct_s
from .gas_properties import T_MAX, T_MIN, R_s, gamma_s
from .maps import compressor_lookup, turbine_lookup
from .mixer import constant_area_mixer_s, flow_function_s, mach_from_pressure_ratio_s
from .nozzle import throat_flow_s
from .turbine import expand_s

#: Index of the control equation's modes.
CONTROL_FAN_SPEED = 0
CONTROL_T4_LIMIT = 1
CONTROL_FAN_R_LIMIT = 2
CONTROL_PT3_MINIMUM = 3

#: Positions in the tuple returned by GasGenerator.evaluate (after the flow and power
#: residuals e0..e6).
I_T4, I_NC1, I_WF, I_SURPLUS_HP, I_SURPLUS_LP, I_R1, I_CORE_MIXER, I_PT3 = range(7, 15)


#: Fan R-line limit (choke side) held by the control at high-ram idle (map edge is 2.6).
FAN_R_MAX = 2.5

#: Convergence tolerance on the max-norm of the normalised residuals.
TOLERANCE = 1e-10

#: Per-iteration step limits for x = [Nc1, R1, Nc2, R2, bpr, PR_HPT, PR_LPT, T4, Ps_mix/Pt13].
_MAX_STEP = np.array([0.08, 0.4, 0.08, 0.4, 0.3, 0.6, 0.6, 0.15, 0.1])
_LOWER = np.array([0.30, 0.3, 0.30, 0.3, 0.05, 1.05, 1.02, 0.25, 0.2])
_UPPER = np.array([1.25, 3.3, 1.25, 3.3, 5.0, 8.0, 8.0, 1.35, 1.2])


@jitable
def mixer_entry_flow_s(A, Pt, Ps, Tt, far):
    """Flow [kg/s] and Mach number of a mixer entry stream at static pressure Ps (scalar).

    Isentropic from Pt to Ps through area A (gamma frozen at Tt).  Below the critical
    pressure the entry is choked: the flow is the choked flow and M = 1 (the stream enters
    the mixer under-expanded, see mixer.constant_area_mixer_s).  For the Newton iterates
    only, the function is continued to reverse flow (negative W and M) for Ps > Pt; a
    converged point must have 0 <= M <= 1 (checked by GasGenerator.check_range).
    """
    g = gamma_s(Tt, far)
    R = R_s(far)
    if Ps >= Pt:
        M = mach_from_pressure_ratio_s(Ps / Pt, g)
        return -A * Ps * flow_function_s(M, g, R) / math.sqrt(Tt), -M
    pr = Pt / Ps
    prc = (0.5 * (g + 1.0)) ** (g / (g - 1.0))
    if pr <= prc:
        M = mach_from_pressure_ratio_s(pr, g)
        return A * Pt * flow_function_s(M, g, R) / math.sqrt(Tt), M
    return A * Pt * flow_function_s(1.0, g, R) / math.sqrt(Tt), 1.0


class OperatingCondition(tuple):
    """(Tt2 [K], Pt2 [Pa], p_amb [Pa], Nc1_cmd [-], A8_rel [-], T4_max [K], bleed [-], P_ext [W],
    Pt3_min [Pa]).

    A plain tuple for speed; build with :func:`operating_condition`.
    """

    __slots__ = ()


_CONTROL_INDEX = {CONTROL_FAN_SPEED: I_NC1, CONTROL_T4_LIMIT: I_T4, CONTROL_FAN_R_LIMIT: I_R1,
                  CONTROL_PT3_MINIMUM: I_PT3}
_LOWER_MODES = ((CONTROL_FAN_R_LIMIT, I_R1, 1.0), (CONTROL_PT3_MINIMUM, I_PT3, -1.0))


def select_control(r, control, tol=1e-7):
    """Next control mode given the residual tuple r of a solution in mode control.

    The fuel control follows the fan-speed demand, raised to keep the fan R-line <= FAN_R_MAX
    and Pt3 >= Pt3_min (minimum-fuel limits) and lowered to keep T4 <= T4_max (the maximum-fuel limit, which has priority).
    Returns control itself when the solution is consistent.
    """
    if control != CONTROL_T4_LIMIT and r[I_T4] > tol:
        return CONTROL_T4_LIMIT
    if control == CONTROL_T4_LIMIT:
        return CONTROL_FAN_SPEED if r[I_NC1] > tol else control
    for mode, i, sign in _LOWER_MODES:
        if mode != control and sign * r[i] > tol:
            return mode
    if control != CONTROL_FAN_SPEED and r[I_NC1] < -tol:
        return CONTROL_FAN_SPEED
    return control


def operating_condition(Tt2, Pt2, p_amb, nc1_cmd, a8_rel, t4_max, bleed=0.0, p_ext=0.0, pt3_min=0.0):
    """Pack the gas generator's boundary conditions and control demands (see OperatingCondition).

    pt3_min is the minimum burner (HPC exit) total pressure [Pa].
    """
    return OperatingCondition((float(Tt2), float(Pt2), float(p_amb), float(nc1_cmd),
                               float(a8_rel), float(t4_max), float(bleed), float(p_ext),
                               float(pt3_min)))


class GasGenerator:
    """Matching equations of a sized engine (:class:`~enoise.engine.cycle.DesignPoint`)."""

    def __init__(self, design: DesignPoint):
        self.design = design
        p = design.p
        s = design.state
        self.x_design = np.array([1.0, design.fan.R_design, 1.0, design.hpc.R_design, 1.0,
                                  s["pr_hpt"], s["pr_lpt"], 1.0, s["Ps5"] / s["Pt13"]])
        consts = np.array([p.bpr, p.T4, p.ngv_share * p.cool_hpt, (1.0 - p.ngv_share) * p.cool_hpt,
                           p.cool_lpt, p.eff_burner, p.lhv, design.lam_burner, p.eff_mech,
                           s["Tt41"], s["Tt45"], design.lam_lpt_exit, design.lam_bypass, design.A16,
                           design.A5, p.mix_loss, p.ab_dp_dry, design.A8, p.nozzle_cd, design.Tt13,
                           *design.norms, s["Pt3"]], dtype=float)
        #: Arguments of the compiled kernels: constants (layout of evaluate_kernel) and maps.
        self.kernel_data = (consts, *design.fan.arrays, *design.hpc.arrays, *design.hpt.arrays,
                            *design.lpt.arrays)

    # ------------------------------------------------------------------------------------
    def evaluate(self, x, oc, n_physical=None, full=False):
        """Residuals of the matching equations at x for operating condition oc.

        Parameters
        ----------
        x : sequence of 9 floats
            [Nc1, R1, Nc2, R2, BPR/BPR_d, PR_HPT, PR_LPT, T4/T4_d, Ps_mix/Pt13].
        oc : OperatingCondition
        n_physical : (N1_rel, N2_rel) or None
            In the transient form, relative physical spool speeds; Nc1 and Nc2 of x are then
            ignored and computed from them.
        full : bool
            Also return a dict of every station value (names: STATION_NAMES).

        Returns
        -------
        (e0..e6, e_T4, e_nc1, Wf, P_surplus_HP [W], P_surplus_LP [W], e_R1max, e_core_mixer,
        e_Pt3min), positions I_T4..I_PT3, or, with full, plus dict.
        """
        xa = np.array(x, dtype=float)
        oa = np.array(oc, dtype=float)
        r = np.empty(N_RESIDUALS + N_STATIONS if full else N_RESIDUALS)
        if n_physical is None:
            evaluate_kernel(xa, oa, False, 0.0, 0.0, self.kernel_data, r)
        else:
            evaluate_kernel(xa, oa, True, float(n_physical[0]), float(n_physical[1]),
                            self.kernel_data, r)
        if not full:
            return tuple(r.tolist())
        return residuals_and_stations(r)

    # ------------------------------------------------------------------------------------
    def steady_residual(self, x, oc, control):
        """The 9 steady-state residuals (list of floats) in control mode control (0..3)."""
        r = self.evaluate(x, oc)
        return [r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[_CONTROL_INDEX[control]], r[I_CORE_MIXER]]

    def check_range(self, x, oc):
        """Raise ModelRangeError when a converged point lies outside the four maps or the mixer
        entry flows are not forward flows at Mach 0..1 (1: choked)."""
        _, st = self.evaluate(x, oc, full=True)
        self.check_stations(x, st, oc)

    def check_stations(self, x, st, oc):
        """:meth:`check_range` with the station values st already evaluated at x."""
        self.design.fan.check(st["Nc1"], st["R1"])
        self.design.hpc.check(st["Nc2"], st["R2"])
        self.design.hpt.check(st["Np_hpt"], st["pr_hpt"])
        self.design.lpt.check(st["Np_lpt"], st["pr_lpt"])
        for name in ("Tt2", "Tt13", "Tt3", "T4", "Tt41", "Tt44", "Tt45", "Tt5", "Tt6"):
            if not T_MIN <= st[name] <= T_MAX:
                raise ModelRangeError(f"{name} = {st[name]:.1f} K outside the gas-property range "
                                      f"{T_MIN:.0f}..{T_MAX:.0f} K at {tuple(oc)}")
        for name in ("M16", "M5"):
            if not 0.0 <= st[name] <= 1.0:
                raise ModelRangeError(f"mixer entry Mach number {name} = {st[name]:.3f} outside "
                                      f"0..1 (reversed flow) at {tuple(oc)}")


# ----------------------------------------------------------------------------------------
# Compiled kernels (numba, see _jit.py): the residuals and the Newton-Broyden solver.
# ----------------------------------------------------------------------------------------
#: Number of values before the station values in the array of evaluate_kernel.
N_RESIDUALS = 15
#: Station values of GasGenerator.evaluate(full=True), in the order of evaluate_kernel.
STATION_NAMES = ("Nc1", "R1", "Nc2", "R2", "bpr", "pr_hpt", "pr_lpt", "T4", "Tt2", "Pt2",
                 "p_amb", "W2", "fan_pr", "fan_eff", "Tt13", "Pt13", "W25", "W13", "W25_map",
                 "hpc_pr", "hpc_eff", "Tt3", "Pt3", "W3", "W_bleed", "W_ngv", "W_rot", "W_lpt",
                 "Wf", "far4", "Pt4", "W41", "Tt41", "far41", "Tt44", "Pt44", "W45", "Tt45",
                 "far45", "Tt5", "Pt5", "W5", "far5", "Pt16", "M16", "Ps16", "M5", "M6", "Ps5",
                 "W6", "Tt6", "Pt6", "far6", "Pt7_dry", "W8_dry", "A8_dry", "P_fan", "P_hpc",
                 "P_hpt", "P_lpt", "P_ext", "surplus_hp", "surplus_lp", "eta_mech",
                 "overall_pr", "Np_hpt", "hpt_eff", "Np_lpt", "lpt_eff")
N_STATIONS = len(STATION_NAMES)
#: Systems solved by newton_kernel: 0..3 steady state in control mode 0..3 (CONTROL_*), and
SYSTEM_TRANSIENT = 4   # the transient gas path (7 unknowns at given spool speeds and W_f)


@kernel
def evaluate_kernel(x, oc, transient, n1, n2, data, out):
    """Matching residuals at x (9,) for the operating condition oc (9,) (GasGenerator.evaluate).

    transient: Nc1, Nc2 from the relative physical speeds n1, n2 (else from x); data:
    GasGenerator.kernel_data.  Writes into out the N_RESIDUALS values of evaluate and, when
    out is longer (N_RESIDUALS + N_STATIONS), the STATION_NAMES values.
    """
    (c, fan_nc, fan_r0, fan_dr, fan_tab, hpc_nc, hpc_r0, hpc_dr, hpc_tab, hpt_n, hpt_p, hpt_poly,
     lpt_n, lpt_p, lpt_poly) = data
    bpr_d, T4d, c_ngv, c_rot, c_lpt, eta_b, lhv, lam_b = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
    eta_m, Tt41d, Tt45d, lam_5, lam_byp, A16, A5 = c[8], c[9], c[10], c[11], c[12], c[13], c[14]
    mix_loss, ab_dp, A8d, cd, Tt13d = c[15], c[16], c[17], c[18], c[19]
    nW25, nW41, nPhpc, nW45, nPfan, nW6, Pt3d = c[20], c[21], c[22], c[23], c[24], c[25], c[27]
    Tt2, Pt2, p_amb, nc1_cmd, a8_rel, t4_max, bleed, p_ext, pt3_min = (
        oc[0], oc[1], oc[2], oc[3], oc[4], oc[5], oc[6], oc[7], oc[8])
    nc1, r1, nc2, r2, bprr, prh, prl, t4r, psr = x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]
    sq_th2 = math.sqrt(Tt2 / T_SLS)
    if transient:
        nc1 = n1 / sq_th2
    # fan
    wc2, prf, ef = compressor_lookup(fan_nc, fan_r0, fan_dr, fan_tab, nc1, r1)
    W2 = wc2 * (Pt2 / P_SLS) / sq_th2
    Tt13, dh_f = compress_s(Tt2, prf, ef)
    Pt13 = Pt2 * prf
    bpr = bprr * bpr_d
    W25 = W2 / (1.0 + bpr)
    W13 = W2 - W25
    # HPC
    sq_th13 = math.sqrt(Tt13 / Tt13d)
    if transient:
        nc2 = n2 / sq_th13
    wc25, prc, ec = compressor_lookup(hpc_nc, hpc_r0, hpc_dr, hpc_tab, nc2, r2)
    W25m = wc25 * (Pt13 / P_SLS) / math.sqrt(Tt13 / T_SLS)
    e0 = (W25m - W25) / nW25
    Tt3, dh_c = compress_s(Tt13, prc, ec)
    Pt3 = Pt13 * prc
    W_ngv = c_ngv * W25
    W_rot = c_rot * W25
    W_lpt = c_lpt * W25
    W3 = W25 - W_ngv - W_rot - W_lpt - bleed * W25
    # combustor
    T4 = t4r * T4d
    df = fuel_air_increment_s(Tt3, 0.0, T4, eta_b, lhv)
    Wf = df * W3
    Pt4 = duct_s(lam_b, W3, Tt3, Pt3)
    W41, Tt41, far41 = mix_s(W3 + Wf, T4, df, W_ngv, Tt3, 0.0)
    # HPT: map at the corrected speed N2 / sqrt(Tt41 / Tt41_d)
    np_h = (n2 if transient else nc2 * sq_th13) / math.sqrt(Tt41 / Tt41d)
    wp_h, e_hpt = turbine_lookup(hpt_n, hpt_p, hpt_poly, np_h, prh)
    e1 = (wp_h * Pt4 / math.sqrt(Tt41) - W41) / nW41
    Tt44, dh_h = expand_s(Tt41, prh, e_hpt, far41)
    P_hpc = W25 * dh_c
    surplus_hp = eta_m * W41 * dh_h - P_hpc - p_ext
    e2 = surplus_hp / nPhpc
    Pt44 = Pt4 / prh
    W45, Tt45, far45 = mix_s(W41, Tt44, far41, W_rot, Tt3, 0.0)
    # LPT: map at the corrected speed N1 / sqrt(Tt45 / Tt45_d)
    np_l = (n1 if transient else nc1 * sq_th2) / math.sqrt(Tt45 / Tt45d)
    wp_l, e_lpt = turbine_lookup(lpt_n, lpt_p, lpt_poly, np_l, prl)
    e3 = (wp_l * Pt44 / math.sqrt(Tt45) - W45) / nW45
    Tt5, dh_l = expand_s(Tt45, prl, e_lpt, far45)
    P_fan = W2 * dh_f
    surplus_lp = eta_m * W45 * dh_l - P_fan
    e4 = surplus_lp / nPfan
    Pt5 = Pt44 / prl
    W5, Tt5m, far5 = mix_s(W45, Tt5, far45, W_lpt, Tt3, 0.0)
    Pt5m = duct_s(lam_5, W5, Tt5m, Pt5)
    # bypass duct and mixer
    Pt16 = duct_s(lam_byp, W13, Tt13, Pt13)
    Ps = psr * Pt13
    W16, M16 = mixer_entry_flow_s(A16, Pt16, Ps, Tt13, 0.0)
    e5 = (W16 - W13) / nW6
    W5a, M5 = mixer_entry_flow_s(A5, Pt5m, Ps, Tt5m, far5)
    e8m = (W5a - W5) / nW6
    W6, Tt6, far6 = mix_s(W13, Tt13, 0.0, W5, Tt5m, far5, 0.5 * (Tt13 + Tt5m))
    Pt6, M6 = constant_area_mixer_s(A16, Pt16, Tt13, A5, Pt5m, Tt5m, far5, Ps, W6, Tt6, far6)
    Pt6 *= 1.0 - mix_loss
    Pt7 = Pt6 * (1.0 - ab_dp)
    W8 = throat_flow_s(A8d * a8_rel, Pt7, Tt6, far6, p_amb, cd)
    e6 = (W8 - W6) / nW6
    e_t4 = (T4 - t4_max) / T4d
    e_nc1 = nc1 - nc1_cmd
    e_r1 = r1 - FAN_R_MAX
    e_pt3 = (Pt3 - pt3_min) / Pt3d
    full = out.size > N_RESIDUALS
    out[0] = e0
    out[1] = e1
    out[2] = e2
    out[3] = e3
    out[4] = e4
    out[5] = e5
    out[6] = e6
    out[7] = e_t4
    out[8] = e_nc1
    out[9] = Wf
    out[10] = surplus_hp
    out[11] = surplus_lp
    out[12] = e_r1
    out[13] = e8m
    out[14] = e_pt3
    if full:
        out[15] = nc1
        out[16] = r1
        out[17] = nc2
        out[18] = r2
        out[19] = bpr
        out[20] = prh
        out[21] = prl
        out[22] = T4
        out[23] = Tt2
        out[24] = Pt2
        out[25] = p_amb
        out[26] = W2
        out[27] = prf
        out[28] = ef
        out[29] = Tt13
        out[30] = Pt13
        out[31] = W25
        out[32] = W13
        out[33] = W25m
        out[34] = prc
        out[35] = ec
        out[36] = Tt3
        out[37] = Pt3
        out[38] = W3
        out[39] = bleed * W25
        out[40] = W_ngv
        out[41] = W_rot
        out[42] = W_lpt
        out[43] = Wf
        out[44] = df
        out[45] = Pt4
        out[46] = W41
        out[47] = Tt41
        out[48] = far41
        out[49] = Tt44
        out[50] = Pt44
        out[51] = W45
        out[52] = Tt45
        out[53] = far45
        out[54] = Tt5m
        out[55] = Pt5m
        out[56] = W5
        out[57] = far5
        out[58] = Pt16
        out[59] = M16
        out[60] = Ps
        out[61] = M5
        out[62] = M6
        out[63] = Ps
        out[64] = W6
        out[65] = Tt6
        out[66] = Pt6
        out[67] = far6
        out[68] = Pt7
        out[69] = W8
        out[70] = A8d * a8_rel
        out[71] = P_fan
        out[72] = P_hpc
        out[73] = W41 * dh_h
        out[74] = W45 * dh_l
        out[75] = p_ext
        out[76] = surplus_hp
        out[77] = surplus_lp
        out[78] = eta_m
        out[79] = Pt3 / Pt2
        out[80] = np_h
        out[81] = e_hpt
        out[82] = np_l
        out[83] = e_lpt


@jitable
def _evaluate_system(x, system, oc, n1, n2, data, r):
    """evaluate_kernel at the unknowns x of ``system`` into r: the 9 of the steady state, or
    the transient system's 7 gas-path unknowns placed among them (the corrected speeds, which
    the transient form computes from n1 and n2, at 0)."""
    transient = system == SYSTEM_TRANSIENT   # a run-time value: one compiled evaluate_kernel
    if transient:
        x9 = np.array([0.0, x[0], 0.0, x[1], x[2], x[3], x[4], x[5], x[6]])
    else:
        x9 = x
    evaluate_kernel(x9, oc, transient, n1, n2, data, r)


@jitable
def _system(x, system, oc, n1, n2, wf, data):
    """Residual vector of the system solved by newton_kernel (see SYSTEM_TRANSIENT)."""
    r = np.empty(N_RESIDUALS)
    _evaluate_system(x, system, oc, n1, n2, data, r)
    if system == SYSTEM_TRANSIENT:
        return np.array([r[0], r[1], r[3], r[5], r[6], (r[I_WF] - wf) / data[0][26], r[I_CORE_MIXER]])
    if system == CONTROL_FAN_SPEED:
        e7 = r[I_NC1]
    elif system == CONTROL_T4_LIMIT:
        e7 = r[I_T4]
    elif system == CONTROL_FAN_R_LIMIT:
        e7 = r[I_R1]
    else:
        e7 = r[I_PT3]
    return np.array([r[0], r[1], r[2], r[3], r[4], r[5], r[6], e7, r[I_CORE_MIXER]])


@jitable
def _finite(f):
    for v in f:
        if not math.isfinite(v):
            return False
    return True


@jitable
def _fd_jacobian_system(x, f0, system, oc, n1, n2, wf, data, rel_step):
    """Forward-difference Jacobian of _system at x (f0 its value), as fd_jacobian."""
    n = x.size
    J = np.empty((f0.size, n))
    for i in range(n):
        h = rel_step * max(1.0, abs(x[i]))
        xp = x.copy()
        xp[i] += h
        fp = _system(xp, system, oc, n1, n2, wf, data)
        for k in range(f0.size):
            J[k, i] = (fp[k] - f0[k]) / h
    return J


@jitable
def _solve_linear(A, b):
    """Solution of A x = b by Gaussian elimination with partial pivoting, and False when a
    pivot is exactly zero (a singular matrix, where numpy.linalg.solve raises)."""
    n = b.size
    M = A.copy()
    y = b.copy()
    for k in range(n):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, n):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                p = i
        if M[p, k] == 0.0:
            return y, False
        if p != k:
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            y[k], y[p] = y[p], y[k]
        for i in range(k + 1, n):
            m = M[i, k] / M[k, k]
            if m != 0.0:
                for j in range(k + 1, n):
                    M[i, j] -= m * M[k, j]
                y[i] -= m * y[k]
    for k in range(n - 1, -1, -1):
        acc = y[k]
        for j in range(k + 1, n):
            acc -= M[k, j] * y[j]
        y[k] = acc / M[k, k]
    return y, True


@kernel
def newton_kernel(system, x0, J0, has_J, oc, n1, n2, wf, data, tol, max_iter, max_step, lower,
                  upper):
    """:func:`newton` on the engine's system (compiled; same steps, tests and limits).

    system: 0..3 steady state in that control mode (x: 9 unknowns of GasGenerator.evaluate),
    SYSTEM_TRANSIENT: the transient gas path (x: 7 unknowns, spool speeds n1, n2 and fuel
    flow wf given); J0: the starting Jacobian when has_J.  A residual with a non-finite value
    is a failed evaluation.  Returns (x, J, has_J, converged, max-norm residual, n_evaluations).
    With max_iter < 0, returns instead the forward-difference Jacobian at x0 (relative step
    1e-6, as fd_jacobian) as J, with the residual there.
    """
    x = x0.copy()
    n = x.size
    n_eval = 1
    f = _system(x, system, oc, n1, n2, wf, data)
    if max_iter < 0:
        J = _fd_jacobian_system(x, f, system, oc, n1, n2, wf, data, 1e-6)
        return x, J, True, False, np.max(np.abs(f)), n_eval + n
    if not _finite(f):
        return x, J0, has_J, False, math.inf, n_eval
    norm = np.max(np.abs(f))
    if norm < tol:
        return x, J0, has_J, True, norm, n_eval
    ssq = np.dot(f, f)
    J = J0.copy()
    fresh = False
    if not has_J:
        J = _fd_jacobian_system(x, f, system, oc, n1, n2, wf, data, 1e-6)
        n_eval += n
        fresh = True
    for _ in range(max_iter):
        dx, regular = _solve_linear(J, f)
        if not regular:
            if fresh:
                return x, J, True, False, norm, n_eval
            J = _fd_jacobian_system(x, f, system, oc, n1, n2, wf, data, 1e-6)
            n_eval += n
            fresh = True
            continue
        dx = -dx
        scale = np.max(np.abs(dx) / max_step)
        if scale > 1.0:
            dx /= scale
        alpha = 1.0
        accepted = False
        xn = x
        fn = f
        ssq_n = ssq
        for _ls in range(8):
            xn = np.minimum(np.maximum(x + alpha * dx, lower), upper)
            fn = _system(xn, system, oc, n1, n2, wf, data)
            n_eval += 1
            if _finite(fn):
                ssq_n = np.dot(fn, fn)
                if ssq_n < (1.0 - 1e-4 * alpha) * ssq:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            if fresh:
                return x, J, True, False, norm, n_eval
            J = _fd_jacobian_system(x, f, system, oc, n1, n2, wf, data, 1e-6)
            n_eval += n
            fresh = True
            continue
        s = xn - x
        y = fn - f
        ss = np.dot(s, s)
        if ss > 0.0:
            Js = J @ s
            for i in range(n):
                d = y[i] - Js[i]
                for k in range(n):
                    J[i, k] += d * s[k] / ss
        fresh = False
        x, f, ssq = xn, fn, ssq_n
        norm = np.max(np.abs(f))
        if norm < tol:
            return x, J, True, True, norm, n_eval
    return x, J, True, False, norm, n_eval


@kernel
def newton_with_stations_kernel(system, x0, J0, has_J, oc, n1, n2, wf, data, tol, max_iter,
                                max_step, lower, upper, out):
    """:func:`newton_kernel`, then evaluate_kernel at the returned x into ``out`` (the full
    output: residuals and stations)."""
    x, J, has_J, ok, res, n_eval = newton_kernel(system, x0, J0, has_J, oc, n1, n2, wf, data,
                                                 tol, max_iter, max_step, lower, upper)
    _evaluate_system(x, system, oc, n1, n2, data, out)
    return x, J, has_J, ok, res, n_eval


def solve_system(gg, system, x0, J0, oc, n1=0.0, n2=0.0, wf=0.0, max_step=None, lower=None,
                 upper=None):
    """Newton on gg's system from x0 (and J0, None for none); returns (x, J or None,
    converged, max-norm residual, n_evaluations), as :func:`newton` (the first five results
    of :func:`solve_system_with_stations`)."""
    return solve_system_with_stations(gg, system, x0, J0, oc, n1, n2, wf, max_step, lower,
                                      upper)[:5]


def residuals_and_stations(full):
    """(residuals tuple, {station name: value}) of a full output array of evaluate_kernel
    (N_RESIDUALS residuals, then the N_STATIONS station values)."""
    r = full.tolist()
    return tuple(r[:N_RESIDUALS]), dict(zip(STATION_NAMES, r[N_RESIDUALS:]))


def solve_system_with_stations(gg, system, x0, J0, oc, n1=0.0, n2=0.0, wf=0.0, max_step=None,
                               lower=None, upper=None):
    """:func:`solve_system`, and the matching equations evaluated at its last iterate, as
    GasGenerator.evaluate(..., full=True) gives them there (in the transient system at the
    gas-path unknowns with the spool speeds n1, n2): (x, J or None, converged, residual,
    n_evaluations, residuals, stations), in one compiled call."""
    has_J = J0 is not None
    n = len(x0)
    full = np.empty(N_RESIDUALS + N_STATIONS)
    x, J, has_J, ok, res, n_eval = newton_with_stations_kernel(
        system, np.array(x0, dtype=float), J0 if has_J else np.zeros((n, n)), has_J,
        np.array(oc, dtype=float), float(n1), float(n2), float(wf), gg.kernel_data, TOLERANCE, 40,
        max_step, lower, upper, full)
    r, st = residuals_and_stations(full)
    return x, (J if has_J else None), bool(ok), float(res), int(n_eval), r, st


# ----------------------------------------------------------------------------------------
def fd_jacobian(fun, x, f0, rel_step=1e-6):
    """Forward-difference Jacobian of fun at x (f0 = fun(x))."""
    n = x.size
    J = np.empty((len(f0), n))
    for i in range(n):
        h = rel_step * max(1.0, abs(x[i]))
        xp = x.copy()
        xp[i] += h
        J[:, i] = (np.asarray(fun(xp)) - f0) / h
    return J


def _safe(fun, x):
    try:
        f = fun(x)
    except (ValueError, ZeroDivisionError, OverflowError):
        return None
    f = np.asarray(f)
    if not np.all(np.isfinite(f)):
        return None
    return f


def newton(fun, x0, J0=None, tol=TOLERANCE, max_iter=40, max_step=None, lower=None, upper=None):
    """Damped Newton-Broyden solve of fun(x) = 0.

    Convergence: max |f_i| < tol.  Step acceptance (backtracking line search): decrease of
    the sum of squares.  The Jacobian J0 (e.g. from the previous solve) is updated by Broyden's
    rank-one formula after every accepted step and recomputed by forward differences when a
    step fails.  Returns (x, J, converged, max-norm residual, n_evaluations).
    """
    x = np.array(x0, dtype=float)
    n_eval = 1
    f = _safe(fun, x)
    if f is None:
        return x, J0, False, math.inf, n_eval
    norm = float(np.max(np.abs(f)))
    if norm < tol:
        return x, J0, True, norm, n_eval
    ssq = float(f @ f)
    J = J0
    fresh = False
    if J is None:
        J = fd_jacobian(fun, x, f)
        n_eval += x.size
        fresh = True
    for _ in range(max_iter):
        try:
            dx = -np.linalg.solve(J, f)
        except np.linalg.LinAlgError:
            if fresh:
                return x, J, False, norm, n_eval
            J = fd_jacobian(fun, x, f)
            n_eval += x.size
            fresh = True
            continue
        if max_step is not None:
            scale = float(np.max(np.abs(dx) / max_step))
            if scale > 1.0:
                dx /= scale
        alpha = 1.0
        accepted = False
        for _ls in range(8):
            xn = x + alpha * dx
            if lower is not None:
                xn = np.minimum(np.maximum(xn, lower), upper)
            fn = _safe(fun, xn)
            n_eval += 1
            if fn is not None:
                ssq_n = float(fn @ fn)
                if ssq_n < (1.0 - 1e-4 * alpha) * ssq:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            if fresh:
                return x, J, False, norm, n_eval
            J = fd_jacobian(fun, x, f)
            n_eval += x.size
            fresh = True
            continue
        s = xn - x
        y = fn - f
        ss = float(s @ s)
        if ss > 0.0:
            J = J + np.outer(y - J @ s, s) / ss
        fresh = False
        x, f, ssq = xn, fn, ssq_n
        norm = float(np.max(np.abs(f)))
        if norm < tol:
            return x, J, True, norm, n_eval
    return x, J, False, norm, n_eval


class SteadySolver:
    """Warm-started steady-state solver with the active-set control (fan speed, T4
    limit, fan R-line limit, minimum burner pressure).

    The last solution and Jacobian are kept (this object's mutable state); every solve
    starts from them.  A failed solve falls back to continuation from the design point.
    """

    def __init__(self, gg: GasGenerator):
        self.gg = gg
        self.x = gg.x_design.copy()
        self.J = None
        self.control = CONTROL_FAN_SPEED
        self.last_evaluations = 0

    def reset(self):
        self.x = self.gg.x_design.copy()
        self.J = None
        self.control = CONTROL_FAN_SPEED

    def _solve_mode(self, oc, control, x0, J0):
        """solve_system_with_stations in control mode ``control``."""
        return solve_system_with_stations(self.gg, control, x0, J0, oc, max_step=_MAX_STEP,
                                          lower=_LOWER, upper=_UPPER)

    def _solve_active_set(self, oc, x0, J0, control):
        """Solve with the control mode switched until consistent (max 6 switches).

        Returns (x, J, ok, residual, control, n_evaluations, stations).
        """
        total = 0
        st = None
        for _ in range(6):
            x, J, ok, res, n, r, st = self._solve_mode(oc, control, x0, J0)
            total += n
            if not ok:
                return x, J, ok, res, control, total, None
            total += 1   # the evaluation at the solution, for the stations
            new = select_control(r, control)
            if new == control:
                return x, J, ok, res, control, total, st
            control = new
            x0, J0 = x, None
        return x, J, False, res, control, total, None

    def solve(self, oc):
        """Solve for the operating point at oc; returns (x, converged, residual); the
        station values of the solution are in last_stations.

        On success the solution becomes the next warm start; when the solve needed many
        iterations the Jacobian is refreshed by finite differences at the solution so that the
        next warm start converges in a few Broyden steps.  Non-convergence is returned, not
        raised; ModelRangeError if the converged point is outside the maps or the mixer.
        """
        t_start = time.perf_counter()
        x, J, ok, res, control, n, st = self._solve_active_set(oc, self.x, self.J, self.control)
        if not ok:   # cold start from the design point
            x, J, ok, res, control, n2, st = self._solve_active_set(oc, self.gg.x_design, None,
                                                                    CONTROL_FAN_SPEED)
            n += n2
        if not ok:   # continuation from the design point
            x, J, ok, res, control, n2, st = self._continuation(oc)
            n += n2
        if ok:
            self.gg.check_stations(x, st, oc)
            if n > 10:
                J = newton_kernel(control, x, np.zeros((x.size, x.size)), False,
                                  np.array(oc, dtype=float), 0.0, 0.0, 0.0, self.gg.kernel_data,
                                  TOLERANCE, -1, _MAX_STEP, _LOWER, _UPPER)[1]
            self.x, self.J, self.control = x, J, control
        self.last_evaluations = n
        self.last_stations = st
        self.last_solve_time = time.perf_counter() - t_start
        return x, ok, res

    def _continuation(self, oc):
        """Continuation in the operating condition from the design point (2, 4, ... 32 steps)."""
        d = self.gg.design
        oc_d = operating_condition(T_SLS, P_SLS, P_SLS, 1.0, 1.0, d.p.T4, 0.0, 0.0, 0.0)
        total = 0
        for n_steps in (2, 4, 8, 16, 32):
            x, J, control = self.gg.x_design.copy(), None, CONTROL_FAN_SPEED
            ok = True
            res = math.inf
            for k in range(1, n_steps + 1):
                lam = k / n_steps
                ock = OperatingCondition(tuple(
                    a + lam * (b - a) if i != 1 else a * (b / a) ** lam
                    for i, (a, b) in enumerate(zip(oc_d, oc))))
                x, J, ok, res, control, n, st = self._solve_active_set(ock, x, J, control)
                total += n
                if not ok:
                    break
            if ok:
                return x, J, ok, res, control, total, st
        return x, J, False, res, control, total, None


def solve_or_raise(solver: SteadySolver, oc):
    """Solve and raise ConvergenceError with the residual when it fails."""
    x, ok, res = solver.solve(oc)
    if not ok:
        raise ConvergenceError(f"engine match did not converge at {tuple(oc)}: residual {res:.3e}", res)
    return x


__all__ = ["GasGenerator", "SteadySolver", "newton", "operating_condition", "OperatingCondition",
           "CONTROL_FAN_SPEED", "CONTROL_T4_LIMIT", "TOLERANCE", "ModelRangeError"]
