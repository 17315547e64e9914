"""F100-PW-220 design point: sea-level static ISA, military (maximum dry) power, uninstalled.

Stations (SAE ARP755 style): 0 free stream, 2 fan face, 13 fan exit (both streams),
16 bypass duct exit, 25 HPC entry, 3 HPC exit, 4 combustor exit, 41 HPT rotor entry (after
vane cooling), 44 HPT exit, 45 LPT entry (after rotor cooling), 5 LPT exit (after LPT
cooling, after the exit duct), 6 mixed flow, 7 augmentor exit, 8 nozzle throat, 9 nozzle exit.

The design computation is the usual "design-point" cycle (Walsh & Fletcher 2004, Chapter 6):
given airflow, bypass ratio, pressure ratios, T4 and component efficiencies it marches
station by station, sizes the mixer entry areas (design entry Mach number and static-pressure
balance) and the nozzle throat (choked flow), and fixes the scale factors of the generic
fan, HPC, HPT and LPT maps (the turbine maps through the design flow capacities
W sqrt(Tt)/Pt at the HPT and LPT entries).  Every constant of :class:`F100Parameters` states its
source: a published F100-PW-220 figure, a textbook typical value, or a calibration to a named
published figure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ModelRangeError
from .combustor import fuel_air_increment_s, mix_s
from .compressor import compress_s, corrected_flow
from .duct import loss_factor
from .gas_properties import LHV_KEROSENE, R_s, gamma_s
from .maps import CompressorMap, TurbineMap
from .mixer import (constant_area_mixer_s, flow_function_s, mach_from_pressure_ratio_s,
                    static_pressure_s)
from .nozzle import exhaust_s, throat_flow_s
from .turbine import pressure_ratio_for_work_s

from ..constants import G0, P0, T0

#: ISA sea level (ISO 2533)
T_SLS = T0
P_SLS = P0
#: lbm/(lbf h) per kg/(N s)
SFC_CONVERSION = 3600.0 * G0


@dataclass(frozen=True)
class F100Parameters:
    """F100-PW-220 cycle constants (SI). Source of each in the comment on its line.

    Published figures: R. W. Fenrich, "F100-PW-220 Engine Model", Stanford 2015, Table
    "F100-PW-220 specifications from literature" (enoise/data/f100/f100_pw220_published.csv).
    Typical values: Walsh & Fletcher, Gas Turbine Performance, 2nd ed. 2004 (W&F), Chapter 5
    tables of typical component performance; Fenrich 2015 "Variables" report ranges (from
    Lee's paper) where stated.
    """

    W2: float = 102.5            # airflow [kg/s]: mid of published 101.6-103.4 (Fenrich)
    bpr: float = 0.62            # bypass ratio: Fenrich "Variables" nominal 0.62 (range 0.59-0.64)
    fpr: float = 3.06            # fan pressure ratio: published (Jane's via Fenrich)
    opr: float = 24.5            # overall pressure ratio: published (Jane's via Fenrich)
    T4: float = 1672.15          # turbine inlet (combustor exit) temperature [K]: published
    T4_max: float = 1750.0       # T4 limit of the control [K]: CALIBRATED (round value) to the S&L military
                                 #   lapse at Mach 0.6-0.8 sea level; ~80 K temperature margin over the
                                 #   standard-day rating, i.e. flat-rated to hot inlet temperatures
    eff_fan: float = 0.82        # fan adiabatic efficiency: W&F typical 0.80-0.86 for multi-stage fans
    eff_hpc: float = 0.83        # HPC adiabatic efficiency: W&F typical 0.82-0.88
    eff_hpt: float = 0.87        # HPT design adiabatic efficiency (map scaled to it): W&F typical 0.86-0.90 (cooled)
    eff_lpt: float = 0.88        # LPT design adiabatic efficiency (map scaled to it): W&F typical 0.88-0.92
    eff_mech: float = 0.99       # spool mechanical efficiency: W&F typical 0.99-0.995
    eff_burner: float = 0.995    # combustion efficiency: W&F typical >= 0.995 at high power
    dp_burner: float = 0.05      # combustor total-pressure loss: Fenrich nominal 0.95 ratio
    dp_bypass: float = 0.03      # bypass duct loss: W&F typical 2-5 %
    dp_lpt_exit: float = 0.01    # LPT exit guide vanes / struts: W&F typical 1-2 %
    mix_loss: float = 0.0        # wall-friction loss of the mixing duct on top of the mixing loss of the
                                 #   impulse balance (mixer.py): neglected (assumption)
    mach_mixer_core: float = 0.20  # mixer (augmentor-entry confluence) core Mach number at design:
                                   #   assumption, the augmentor entry Mach ~0.2 of ab_mach_in
    cool_hpt: float = 0.1752     # HPT cooling + leakage, fraction of W25: CALIBRATED to 64.9 kN dry thrust
                                 #   (W&F: 15-20 % of core flow for T4 ~ 1650-1700 K)
    ngv_share: float = 0.55      # share of cool_hpt that cools the vanes (joins before the rotor, does
                                 #   HPT work); the rest joins at the HPT exit: assumption
    cool_lpt: float = 0.03       # LPT cooling, fraction of W25 (joins at LPT exit): assumption
    nozzle_cd: float = 0.98      # throat discharge coefficient: W&F typical 0.97-0.99
    nozzle_cv: float = 0.985     # velocity coefficient: W&F typical 0.98-0.99
    nozzle_area_ratio_max: float = 1.4  # A9/A8 limit: Fenrich 2015 (from a P&W drawing)
    ab_dp_dry: float = 0.03      # augmentor dry loss (flameholders, liner): W&F typical 2-5 %
    ab_mach_in: float = 0.20     # augmentor entry Mach number for the hot loss: W&F typical 0.2
    ab_eff: float = 0.797        # augmentor combustion efficiency: CALIBRATED to the published max-AB SFC
                                 #   2.1 lb/(lbf h) (W&F typical 0.85-0.95; lower near stoichiometric)
    Tt7_max: float = 1949.7      # max-AB exit temperature [K]: CALIBRATED to 105.72 kN max thrust
    N1_design_rpm: float = 10400.0  # fan speed at 100 % [rpm]: assumption (used only with the inertias)
    N2_design_rpm: float = 13450.0  # core speed at 100 % [rpm]: assumption (used only with the inertias)
    lhv: float = LHV_KEROSENE    # fuel lower heating value [J/kg] (W&F kerosene 43.124 MJ/kg)
    fan_map: str = "fan_map_axi3_2.csv"   # NPSS axi-3_2 generic map (pyCycle), scaled
    hpc_map: str = "hpc_map_axi5.csv"     # NPSS axi-5 generic map (pyCycle), scaled
    hpt_map: str = "hpt_map_1269.csv"     # NPSS hpt1269 generic turbine map (pyCycle), scaled
    lpt_map: str = "lpt_map_2269.csv"     # NPSS lpt2269 generic turbine map (pyCycle), scaled
    lpt_pr_map_min: float = 2.0  # lowest LPT map PR accepted at a converged point: ASSUMPTION (a model
                                 #   extension, not data).  The table starts at PR_map = 3.0 (engine PR
                                 #   1.49); near ground idle (throttle 0-0.04, Mach 0-0.4, 0-3 km: 89 of
                                 #   the 52,520 matches of the full envelope grid) the LPT runs below it,
                                 #   down to PR_map 2.52 (engine PR 1.371, SLS idle), where the map's C1
                                 #   linear continuation is used: at those speeds (Np 0.64-0.71) the
                                 #   map's 60 % and 70 % lines are choked down to their lowest PR (the
                                 #   80 % line within 0.2 %), so the continued flow capacity is that of
                                 #   choked vanes (such a point carries a note, EngineOutput.notes, that the
                                 #   F100Engine FMU logs as a warning).  Round value 2.0 = engine PR 1.245


@dataclass(frozen=True)
class DesignPoint:
    """Sized engine: maps, areas, loss factors and the design state."""

    p: F100Parameters
    fan: CompressorMap
    hpc: CompressorMap
    hpt: TurbineMap       # scaled turbine maps (flow capacity, efficiency)
    lpt: TurbineMap
    A8: float             # nozzle throat area (dry) [m2]
    A16: float            # mixer bypass entry area [m2]
    A5: float             # mixer core entry area [m2]
    lam_burner: float     # loss factors (see duct.py)
    lam_bypass: float
    lam_lpt_exit: float
    Tt13: float           # design fan exit temperature [K] (for corrected HPC speed)
    state: dict = field(repr=False)   # design station values
    norms: tuple = field(repr=False)  # normalisation of the residuals


def design_point(p: F100Parameters = F100Parameters()) -> DesignPoint:
    """Run the design-point cycle (SLS ISA, M0 = 0, uninstalled, dry) and size the engine."""
    Tt2, Pt2, p_amb = T_SLS, P_SLS, P_SLS
    W2 = p.W2
    Tt13, dh_f = compress_s(Tt2, p.fpr, p.eff_fan)
    Pt13 = Pt2 * p.fpr
    W25 = W2 / (1.0 + p.bpr)
    W13 = W2 - W25
    hpc_pr = p.opr / p.fpr
    Tt3, dh_c = compress_s(Tt13, hpc_pr, p.eff_hpc)
    Pt3 = Pt13 * hpc_pr
    W_ngv, W_rot, W_lpt = p.ngv_share * p.cool_hpt * W25, (1.0 - p.ngv_share) * p.cool_hpt * W25, p.cool_lpt * W25
    W3 = W25 - W_ngv - W_rot - W_lpt
    df = fuel_air_increment_s(Tt3, 0.0, p.T4, p.eff_burner, p.lhv)
    Wf = df * W3
    W4 = W3 + Wf
    Pt4 = Pt3 * (1.0 - p.dp_burner)
    lam_b = loss_factor(p.dp_burner, W3, Tt3, Pt3)
    W41, Tt41, far41 = mix_s(W4, p.T4, df, W_ngv, Tt3, 0.0)
    P_hpc = W25 * dh_c
    pr_hpt, Tt44 = pressure_ratio_for_work_s(Tt41, P_hpc / p.eff_mech / W41, p.eff_hpt, far41)
    Pt44 = Pt4 / pr_hpt
    W45, Tt45, far45 = mix_s(W41, Tt44, far41, W_rot, Tt3, 0.0)
    P_fan = W2 * dh_f
    pr_lpt, Tt5 = pressure_ratio_for_work_s(Tt45, P_fan / p.eff_mech / W45, p.eff_lpt, far45)
    Pt5 = Pt44 / pr_lpt
    W5, Tt5m, far5 = mix_s(W45, Tt5, far45, W_lpt, Tt3, 0.0)
    lam_5 = loss_factor(p.dp_lpt_exit, W5, Tt5m, Pt5)
    Pt5m = Pt5 * (1.0 - p.dp_lpt_exit)
    lam_byp = loss_factor(p.dp_bypass, W13, Tt13, Pt13)
    Pt16 = Pt13 * (1.0 - p.dp_bypass)
    # mixer areas: core entry Mach fixed, bypass Mach from Ps16 = Ps5
    g5, R5 = gamma_s(Tt5m, far5), R_s(far5)
    Ps5 = static_pressure_s(Pt5m, p.mach_mixer_core, g5)
    A5 = W5 * math.sqrt(Tt5m) / (Pt5m * flow_function_s(p.mach_mixer_core, g5, R5))
    if Pt16 <= Ps5 * 1.001:
        raise ModelRangeError(f"design: bypass Pt16 = {Pt16:.0f} Pa below core static {Ps5:.0f} Pa")
    g16, R0 = gamma_s(Tt13, 0.0), R_s(0.0)
    M16 = mach_from_pressure_ratio_s(Pt16 / Ps5, g16)
    A16 = W13 * math.sqrt(Tt13) / (Pt16 * flow_function_s(M16, g16, R0))
    W6, Tt6, far6 = mix_s(W13, Tt13, 0.0, W5, Tt5m, far5)
    Pt6 = constant_area_mixer_s(A16, Pt16, Tt13, A5, Pt5m, Tt5m, far5, Ps5, W6, Tt6, far6)[0]
    Pt6 *= 1.0 - p.mix_loss
    Pt7 = Pt6 * (1.0 - p.ab_dp_dry)
    A8 = W6 / throat_flow_s(1.0, Pt7, Tt6, far6, p_amb, p.nozzle_cd)
    ex = exhaust_s(W6, Tt6, Pt7, far6, p_amb, A8, p.nozzle_cv, p.nozzle_area_ratio_max)
    Fn = ex["gross_thrust"]
    fan = CompressorMap(p.fan_map, corrected_flow(W2, Tt2, Pt2), p.fpr, p.eff_fan)
    hpc = CompressorMap(p.hpc_map, corrected_flow(W25, Tt13, Pt13), hpc_pr, p.eff_hpc)
    hpt = TurbineMap(p.hpt_map, W41 * math.sqrt(Tt41) / Pt4, pr_hpt, p.eff_hpt)
    lpt = TurbineMap(p.lpt_map, W45 * math.sqrt(Tt45) / Pt44, pr_lpt, p.eff_lpt,
                     PR_map_min_checked=p.lpt_pr_map_min)
    state = dict(W2=W2, W25=W25, W13=W13, Tt13=Tt13, Pt13=Pt13, Tt3=Tt3, Pt3=Pt3, W3=W3, Wf=Wf,
                 T4=p.T4, W41=W41, Tt41=Tt41, pr_hpt=pr_hpt, Tt44=Tt44, W45=W45, Tt45=Tt45,
                 pr_lpt=pr_lpt, Tt5=Tt5m, Pt5=Pt5m, W5=W5, Pt16=Pt16, M16=M16, Ps5=Ps5, W6=W6,
                 Tt6=Tt6, Pt6=Pt6, Pt7=Pt7, far6=far6, A8=A8, P_hpc=P_hpc, P_fan=P_fan,
                 thrust=Fn, sfc=Wf / Fn * SFC_CONVERSION, hpc_pr=hpc_pr, **ex)
    norms = (W25, W41, P_hpc, W45, P_fan, W6, Wf)
    return DesignPoint(p=p, fan=fan, hpc=hpc, hpt=hpt, lpt=lpt, A8=A8, A16=A16, A5=A5,
                       lam_burner=lam_b, lam_bypass=lam_byp, lam_lpt_exit=lam_5, Tt13=Tt13,
                       state=state, norms=norms)
