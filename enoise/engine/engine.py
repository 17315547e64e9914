"""The F100-PW-220 engine object wrapped by fmus/F100Engine.py.

:class:`F100Engine` holds the sized engine (design point), two warm-started solvers — the
installed engine (behind the F-16 inlet, with bleed and power extraction; its jet is the
real jet) and the uninstalled engine (test-stand definition: MIL-E-5008B recovery, no
bleed, no extraction) — and, in transient mode, the spool and actuator states of the
installed engine (the uninstalled thrust stays the steady one of the demanded throttle).

Use:
    eng = F100Engine()
    out = eng.steady(throttle=0.77, mach=0.0, altitude=0.0, p_amb=101325.0, T_amb=288.15)
    out = eng.match_thrust(thrust_demand=50e3, mach=..., ...)      # thrust mode
    eng.start_transient(throttle, mach, altitude, p_amb, T_amb)     # transient mode
    out = eng.advance(dt, throttle, mach, altitude, p_amb, T_amb)
Every result is an :class:`EngineOutput`; a point that does not converge has converged False
and its residual (the engine keeps the last good operating point as warm start).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..constants import R_AIR
from ..errors import ConvergenceError, ModelRangeError
from .afterburner import afterburner_s
from .cycle import SFC_CONVERSION, T_SLS, DesignPoint, F100Parameters, design_point
from .gas_properties import gamma_s
from .inlet import freestream_total_compiled, ram_recovery_s
from .installation import F16Installation
from .nozzle import exhaust_s, throat_flow_s
from .off_design import GasGenerator, SteadySolver, operating_condition
from .schedules import THROTTLE_MILITARY, ThrottleSchedule
from .transient import SpoolDynamics, TransientParameters, limited_fuel_command

#: Validity ranges of the inputs.
ALTITUDE_RANGE = (0.0, 15000.0)
#: Altitudes between -ALTITUDE_TOLERANCE and 0 are accepted as 0 m: the coupled flight model's
#: height above the runway dips a few millimetres below zero at lift-off (integration noise).
ALTITUDE_TOLERANCE = 1.0
MACH_RANGE = (0.0, 1.2)


@dataclass(frozen=True)
class EngineOutput:
    """One operating point (SI units; N1, N2 in % of design)."""

    thrust: float
    thrust_uninstalled: float
    fuel_flow: float
    N1: float
    N2: float
    T4: float
    afterburner: float
    jet_velocity: float
    jet_T_total: float
    jet_T_static: float
    jet_Mach: float
    jet_area: float
    jet_density: float
    jet_mass_flow: float
    nozzle_exit_area: float
    nozzle_throat_area: float
    nozzle_exit_pressure: float
    nozzle_pressure_ratio: float
    converged: bool
    residual: float
    throttle: float
    airflow: float
    sfc: float
    message: str = ""
    saturated: bool = False   # thrust mode: demand outside idle..max, throttle held at 0 or 1
    notes: tuple = ()         # stated model extensions in use at this point (soft limits)
    stations: dict = field(default_factory=dict, repr=False, compare=False)


def check_inputs(throttle, mach, altitude, p_amb, T_amb):
    """Raise ModelRangeError naming every input outside its range (NaN included).

    h in [-ALTITUDE_TOLERANCE, 0) is accepted (treated as 0 m by the callers' schedules).
    """
    problems = []
    if isinstance(altitude, (int, float, np.floating)) and -ALTITUDE_TOLERANCE <= altitude < 0.0:
        altitude = 0.0
    for name, v, lo, hi in (("throttle", throttle, 0.0, 1.0), ("Mach", mach, *MACH_RANGE),
                            ("h", altitude, *ALTITUDE_RANGE), ("p_amb", p_amb, 5000.0, 110000.0),
                            ("T_amb", T_amb, 180.0, 330.0)):
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)):
            problems.append(f"{name} = {v} is not a finite number")
        elif not (lo <= v <= hi):
            problems.append(f"{name} = {v} outside {lo}..{hi}")
    if problems:
        raise ModelRangeError("F100 engine input out of range: " + "; ".join(problems))


class _Branch:
    """One engine (installed or uninstalled): its warm-started solver and installation terms."""

    def __init__(self, gg: GasGenerator, installed: bool, inst: F16Installation):
        self.gg = gg
        self.installed = installed
        self.inst = inst
        self.solver = SteadySolver(gg)
        self.solver_oc = None  # operating condition of the last steady solve

    def boundary(self, mach, p_amb, T_amb):
        Tt0, Pt0, V0 = freestream_total_compiled(T_amb, p_amb, mach)
        rec = ram_recovery_s(mach)
        if self.installed:
            rec *= self.inst.inlet_recovery(mach)
            return Tt0, Pt0 * rec, V0, self.inst.bleed_fraction, self.inst.power_extraction
        return Tt0, Pt0 * rec, V0, 0.0, 0.0


class F100Engine:
    """F100-PW-220 0-D cycle with installation, throttle/thrust modes and transient."""

    def __init__(self, params: F100Parameters = F100Parameters(),
                 schedule: ThrottleSchedule = ThrottleSchedule(),
                 installation: F16Installation = F16Installation(),
                 transient: TransientParameters = TransientParameters()):
        self.params = params
        self.schedule = schedule
        self.installation = installation
        self.transient_params = transient
        self.design: DesignPoint = design_point(params)
        self.gg = GasGenerator(self.design)
        self.installed = _Branch(self.gg, True, installation)
        self.uninstalled = _Branch(self.gg, False, installation)
        self.dynamics = SpoolDynamics(self.gg, transient)  # of the installed engine
        self.transient_state = None   # (N1, N2, Wf, A8_rel, afterburner) of the installed engine
        self._last_throttle = THROTTLE_MILITARY
        self._altitude = 0.0
        self._T_amb = T_SLS

    # -------------------------------------------------------------------------------------
    def _demand(self, throttle, Tt2=T_SLS, mach=0.0, altitude=0.0):
        s = self.schedule
        return (float(s.fan_speed_demand(throttle, Tt2)),
                float(s.nozzle_area_demand(throttle, mach, altitude)),
                float(s.afterburner_fraction(throttle)))

    def _condition(self, Tt2, Pt2, p_amb, nc1, a8, bleed, pext):
        """Operating condition of the gas generator with the control's limits: T4_max
        (F100Parameters), the burner-pressure floor (ThrottleSchedule); the fan R-line limit
        is off_design.FAN_R_MAX."""
        return operating_condition(Tt2, Pt2, p_amb, nc1, a8, self.params.T4_max, bleed, pext,
                                   self.schedule.burner_pressure_min)

    def _finish(self, branch, x, oc, V0, ab_frac, st=None):
        """Station values, afterburner, nozzle and thrust of a solved gas generator."""
        p = self.params
        if st is None:
            _, st = self.gg.evaluate(x, oc, full=True)
        st = dict(st)
        W6, Tt6, Pt7d, far6 = st["W6"], st["Tt6"], st["Pt7_dry"], st["far6"]
        p_amb = oc[2]
        if ab_frac > 0.0:
            Tt7 = Tt6 + ab_frac * (p.Tt7_max - Tt6)
            wf_ab, Pt7, far7 = afterburner_s(W6, Tt6, st["Pt6"], far6, Tt7, p.ab_eff, p.ab_dp_dry,
                                             p.ab_mach_in, gamma_s(Tt6, far6))
            W7 = W6 + wf_ab
            # DEEC: throat opened so that the gas generator is unchanged (module off_design)
            A8 = W7 / throat_flow_s(1.0, Pt7, Tt7, far7, p_amb, p.nozzle_cd)
        else:
            Tt7, wf_ab, Pt7, far7, W7 = Tt6, 0.0, Pt7d, far6, W6
            A8 = st["A8_dry"]
        ex = exhaust_s(W7, Tt7, Pt7, far7, p_amb, A8, p.nozzle_cv, p.nozzle_area_ratio_max)
        Fn = ex["gross_thrust"] - st["W2"] * V0
        if branch.installed:
            rho0 = p_amb / (R_AIR * self._T_amb)
            Fn -= (branch.inst.aft_body_drag(0.5 * rho0 * V0 * V0)
                   + branch.inst.spillage_drag(st["W2"], V0, p_amb, self._T_amb))
        st.update(Tt7=Tt7, Pt7=Pt7, far7=far7, W7=W7, Wf_ab=wf_ab, A8=A8, V0=V0, Fn=Fn,
                  ab_fraction=ab_frac, **ex)
        return st

    def _steady_branch(self, branch, throttle, mach, p_amb, T_amb, finish=True):
        """(stations, residual, operating condition) of the branch's steady match at throttle
        (stations None when it did not converge); with ``finish`` False the gas generator's
        stations only, without the afterburner, nozzle and thrust of :meth:`_finish`."""
        Tt2, Pt2, V0, bleed, pext = branch.boundary(mach, p_amb, T_amb)
        nc1, a8, ab = self._demand(throttle, Tt2, mach, self._altitude)
        oc = self._condition(Tt2, Pt2, p_amb, nc1, a8, bleed, pext)
        x, ok, res = branch.solver.solve(oc)
        branch.solver_oc = oc
        if not ok:
            return None, res, oc
        if not finish:
            return branch.solver.last_stations, res, oc
        return self._finish(branch, x, oc, V0, ab, branch.solver.last_stations), res, oc

    def _output(self, st_i, Fn_u, throttle, res, converged=True, message=""):
        d = self.design
        wf = st_i["Wf"] + st_i["Wf_ab"]
        return EngineOutput(
            thrust=st_i["Fn"], thrust_uninstalled=Fn_u, fuel_flow=wf,
            N1=100.0 * st_i["Nc1"] * math.sqrt(st_i["Tt2"] / T_SLS),
            N2=100.0 * st_i["Nc2"] * math.sqrt(st_i["Tt13"] / d.Tt13),
            T4=st_i["T4"], afterburner=st_i["ab_fraction"], jet_velocity=st_i["jet_velocity"],
            jet_T_total=st_i["Tt7"], jet_T_static=st_i["jet_T_static"], jet_Mach=st_i["jet_Mach"],
            jet_area=st_i["jet_area"], jet_density=st_i["jet_density"], jet_mass_flow=st_i["W7"],
            nozzle_exit_area=st_i["nozzle_exit_area"], nozzle_throat_area=st_i["A8"],
            nozzle_exit_pressure=st_i["nozzle_exit_pressure"],
            nozzle_pressure_ratio=st_i["nozzle_pressure_ratio"], converged=converged,
            residual=res, throttle=throttle, airflow=st_i["W2"],
            sfc=wf / st_i["Fn"] * SFC_CONVERSION if st_i["Fn"] > 0 else math.inf,
            message=message, notes=self._notes(st_i), stations=st_i)

    def _notes(self, st):
        """Soft-limit notes of an operating point: the LPT on its map's low-PR continuation."""
        lpt = self.design.lpt
        if not lpt.below_table(st["pr_lpt"]):
            return ()
        return (f"LPT expansion ratio {st['pr_lpt']:.3f} below its map's lowest "
                f"{lpt.pr_table_min:.3f}: choked-flow continuation of the map "
                f"(F100Parameters.lpt_pr_map_min, a stated assumption)",)

    # -------------------------------------------------------------------------------------
    def steady(self, throttle, mach, altitude, p_amb, T_amb, uninstalled=True):
        """Steady operating point at a throttle (0 idle, 0.77 military, 1 max AB).

        Parameters
        ----------
        throttle : float  0..1
        mach : float      flight Mach number 0..1.2
        altitude : float  [m] 0..15000 (range check only; the cycle uses p_amb, T_amb)
        p_amb, T_amb : float  ambient static pressure [Pa] and temperature [K]
        uninstalled : bool  also solve the uninstalled engine (else thrust_uninstalled = NaN-free 0)

        Returns
        -------
        EngineOutput (converged False with the residual when the match failed).
        """
        check_inputs(throttle, mach, altitude, p_amb, T_amb)
        self._T_amb = T_amb
        self._altitude = max(altitude, 0.0)
        st_i, res, oc = self._steady_branch(self.installed, throttle, mach, p_amb, T_amb)
        if st_i is None:
            return self._failed(throttle, res, f"installed engine match did not converge "
                                f"(residual {res:.3e}) at throttle {throttle}, Mach {mach}, h {altitude}")
        Fn_u = 0.0
        if uninstalled:
            st_u, res_u, _ = self._steady_branch(self.uninstalled, throttle, mach, p_amb, T_amb)
            if st_u is None:
                return self._failed(throttle, res_u, f"uninstalled engine match did not converge "
                                    f"(residual {res_u:.3e}) at throttle {throttle}, Mach {mach}")
            Fn_u = st_u["Fn"]
        self._last_throttle = throttle
        return self._output(st_i, Fn_u, throttle, res)

    def _failed(self, throttle, res, message):
        self._last_good = getattr(self, "_last_good", None)
        return EngineOutput(*([0.0] * 18), converged=False, residual=res, throttle=throttle,
                            airflow=0.0, sfc=0.0, message=message)

    # -------------------------------------------------------------------------------------
    def match_thrust(self, thrust_demand, mach, altitude, p_amb, T_amb, tol=1.0, guess=None):
        """Throttle whose installed thrust equals thrust_demand [N] (thrust mode).

        With a ``guess`` (e.g. the previous step's matched throttle) a secant started at the
        guess and 0.005 from it is tried first (at most 6 iterations, kept inside 0..1: two or
        three operating points near the previous one, each solved from its warm start);
        otherwise, or when that does not converge, a safeguarded secant (regula falsi,
        Illinois variant) on the throttle, bracketed by idle and maximum. When the demand is
        outside idle..max the throttle saturates and the returned message says so (the
        output's throttle is 0 or 1).
        """
        if not (isinstance(thrust_demand, (int, float)) and math.isfinite(thrust_demand)):
            raise ModelRangeError(f"thrust_demand = {thrust_demand} is not a finite number")
        check_inputs(0.5, mach, altitude, p_amb, T_amb)

        def F(t):
            o = self.steady(t, mach, altitude, p_amb, T_amb, uninstalled=False)
            if not o.converged:
                raise ConvergenceError(o.message, o.residual)
            return o

        if guess is not None and math.isfinite(guess):
            o = self._secant_from(F, thrust_demand, min(max(float(guess), 0.0), 1.0), tol)
            if o is not None:
                return self._with_uninstalled(o, mach, altitude, p_amb, T_amb, "")

        lo, hi = 0.0, 1.0
        o_lo = F(lo)
        if thrust_demand <= o_lo.thrust:
            return self._with_uninstalled(o_lo, mach, altitude, p_amb, T_amb,
                                          f"thrust demand {thrust_demand:.0f} N below idle thrust "
                                          f"{o_lo.thrust:.0f} N: throttle held at idle")
        o_hi = F(hi)
        if thrust_demand >= o_hi.thrust:
            return self._with_uninstalled(o_hi, mach, altitude, p_amb, T_amb,
                                          f"thrust demand {thrust_demand:.0f} N above maximum thrust "
                                          f"{o_hi.thrust:.0f} N: throttle held at maximum")
        f_lo, f_hi = o_lo.thrust - thrust_demand, o_hi.thrust - thrust_demand
        side = 0
        o = o_hi
        for _ in range(60):
            t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            o = F(t)
            f = o.thrust - thrust_demand
            if abs(f) <= tol or hi - lo < 1e-12:
                break
            if f > 0.0:
                hi, f_hi = t, f
                if side == 1:
                    f_lo *= 0.5
                side = 1
            else:
                lo, f_lo = t, f
                if side == -1:
                    f_hi *= 0.5
                side = -1
        return self._with_uninstalled(o, mach, altitude, p_amb, T_amb, "")

    @staticmethod
    def _secant_from(F, demand, t0, tol, step=0.005, iterations=6):
        """Secant iteration on the throttle from t0 and t0 +- step (match_thrust); the matched
        operating point, or None when it leaves 0..1 or does not reach tol."""
        o0 = F(t0)
        f0 = o0.thrust - demand
        if abs(f0) <= tol:
            return o0
        t1 = t0 - step if (f0 > 0.0) == (t0 - step >= 0.0) else t0 + step
        t1 = min(max(t1, 0.0), 1.0)
        if t1 == t0:
            return None
        o1 = F(t1)
        f1 = o1.thrust - demand
        for _ in range(iterations):
            if abs(f1) <= tol:
                return o1
            if f1 == f0:
                return None
            t2 = t1 - f1 * (t1 - t0) / (f1 - f0)
            if not 0.0 <= t2 <= 1.0:
                return None
            t0, f0 = t1, f1
            o1 = F(t2)
            t1, f1 = t2, o1.thrust - demand
        return o1 if abs(f1) <= tol else None

    def _with_uninstalled(self, o, mach, altitude, p_amb, T_amb, message):
        st_u, res_u, _ = self._steady_branch(self.uninstalled, o.throttle, mach, p_amb, T_amb)
        if st_u is None:
            return replace(o, converged=False, residual=res_u,
                           message=f"uninstalled engine match did not converge ({res_u:.3e})")
        return replace(o, thrust_uninstalled=st_u["Fn"], message=message, saturated=bool(message))

    # -------------------------------------------------------------------------------------
    def start_transient(self, throttle, mach, altitude, p_amb, T_amb):
        """Initialise the transient states at the steady point of throttle (returns it)."""
        out = self.steady(throttle, mach, altitude, p_amb, T_amb)
        if not out.converged:
            return out
        br = self.installed
        x = br.solver.x
        Tt2, Pt2, V0, bleed, pext = br.boundary(mach, p_amb, T_amb)
        nc1, a8, ab = self._demand(throttle, Tt2, mach, self._altitude)
        oc = self._condition(Tt2, Pt2, p_amb, nc1, a8, bleed, pext)
        _, st = self.gg.evaluate(x, oc, full=True)
        n1 = st["Nc1"] * math.sqrt(Tt2 / T_SLS)
        n2 = st["Nc2"] * math.sqrt(st["Tt13"] / self.design.Tt13)
        self.transient_state = [n1, n2, st["Wf"], a8, ab]
        self.dynamics.start(x)
        return out

    def advance(self, dt, throttle, mach, altitude, p_amb, T_amb):
        """Integrate the installed engine's transient over dt [s] towards the steady point of
        throttle.

        Only the installed engine (the airframe's) has dynamics; thrust_uninstalled is the
        steady test-stand thrust at the demanded throttle, a reference figure that leads the
        installed thrust during a throttle transient and equals its steady value after it.
        """
        check_inputs(throttle, mach, altitude, p_amb, T_amb)
        self._T_amb = T_amb
        self._altitude = max(altitude, 0.0)
        br = self.installed
        if self.transient_state is None:
            raise ConvergenceError("transient not started (call start_transient first)")
        st_u, res_u, _ = self._steady_branch(self.uninstalled, throttle, mach, p_amb, T_amb)
        if st_u is None:
            return self._failed(throttle, res_u, f"uninstalled engine match did not converge "
                                f"(residual {res_u:.3e}) at throttle {throttle}, Mach {mach}")
        # controller targets: the gas generator's steady point at the demanded throttle
        st_target, res, _ = self._steady_branch(br, throttle, mach, p_amb, T_amb, finish=False)
        if st_target is None:
            return self._failed(throttle, res, f"steady target did not converge ({res:.3e})")
        n_sub = max(1, int(math.ceil(dt / self.transient_params.max_substep - 1e-9)))
        h = dt / n_sub
        Tt2, Pt2, V0, bleed, pext = br.boundary(mach, p_amb, T_amb)
        nc1, a8_cmd, ab_cmd = self._demand(throttle, Tt2, mach, self._altitude)
        tp = self.transient_params
        n1, n2, wf, a8, ab = self.transient_state
        dyn = self.dynamics
        for _ in range(n_sub):
            oc = self._condition(Tt2, Pt2, p_amb, nc1, a8, bleed, pext)
            x8, ok, res, s_hp, s_lp, st = dyn.solve_gas_path(oc, n1, n2, wf)
            if not ok:
                return self._failed(throttle, res, f"transient gas path did not converge "
                                    f"(residual {res:.3e}) at N1 {100*n1:.1f} %, N2 {100*n2:.1f} %")
            dn1, dn2 = dyn.speed_derivatives(n1, n2, s_hp, s_lp)
            wf_cmd = limited_fuel_command(st_target["Wf"], st_target["Pt3"], st["Pt3"], tp)
            n1 += h * dn1
            n2 += h * dn2
            wf += h * (wf_cmd - wf) / tp.tau_fuel
            a8 += h * (a8_cmd - a8) / tp.tau_nozzle
            ab += h * (ab_cmd - ab) / tp.tau_ab
        self.transient_state = [n1, n2, wf, a8, ab]
        oc = self._condition(Tt2, Pt2, p_amb, nc1, a8, bleed, pext)
        x8, ok, res, s_hp, s_lp, st = dyn.solve_gas_path(oc, n1, n2, wf)
        if not ok:
            return self._failed(throttle, res, f"transient gas path did not converge ({res:.3e})")
        st_i = self._finish(br, x8, oc, V0, max(0.0, ab))
        return self._output(st_i, st_u["Fn"], throttle, res)
