"""F100 installed thrust against the Stevens & Lewis F-16 thrust tables (a validation figure).

Runs the engine model (enoise.engine.engine.F100Engine, installed) at idle (throttle 0),
military (0.77) and maximum afterburner (1.0) over Mach 0-1 at 0, 10, 20, 30 and 40 kft
(ISA), and draws it against the tables of Stevens & Lewis, Aircraft Control and Simulation,
2nd ed. (2003), as carried by enoise.flight.thrust_table.  Prints the table points with the
model's value and the difference, and writes one figure with a panel per power setting.

The comparison and its tolerances are asserted in tests/physics/engine/test_off_design.py;
this script only shows it.

Run:  python -m examples.engine_vs_stevens_lewis [--out engine_vs_stevens_lewis.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from enoise.atmosphere import state
from enoise.constants import LBF
from enoise.engine.engine import F100Engine
from enoise.flight.thrust_table import stevens_lewis_thrust_tables

SETTINGS = (("idle", 0.0), ("military", 0.77), ("maximum", 1.0))
N_ALTITUDES = 5                      # 0..40 kft of the table
MACH_LINE = np.linspace(0.0, 1.0, 41)


def installed_thrust(engine: F100Engine, throttle: float, mach, altitude: float) -> np.ndarray:
    """Installed thrust [N] at each Mach number of mach, ISA altitude [m] (NaN where the
    engine match fails)."""
    T, p, _, _ = state(altitude)
    out = []
    for m in np.atleast_1d(mach):
        o = engine.steady(throttle, float(m), float(altitude), float(p), float(T),
                          uninstalled=False)
        out.append(o.thrust if o.converged else np.nan)
    return np.array(out)


def comparison():
    """Model lines and table points: dict name -> (F_line (alt, mach), F_model (mach, alt),
    F_table (mach, alt)), plus the table's Mach and altitude axes."""
    ref = stevens_lewis_thrust_tables()
    engine = F100Engine()
    alts = ref["altitude"][:N_ALTITUDES]
    result = {}
    for name, throttle in SETTINGS:
        line = np.array([installed_thrust(engine, throttle, MACH_LINE, h) for h in alts])
        points = np.array([installed_thrust(engine, throttle, ref["mach"], h) for h in alts]).T
        result[name] = (line, points, ref[name][:, :N_ALTITUDES])
    return result, ref["mach"], alts


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("engine_vs_stevens_lewis.png"),
                    help="figure file (default: engine_vs_stevens_lewis.png)")
    args = ap.parse_args(argv)
    result, mach, alts = comparison()
    for name, (_, model, table) in result.items():
        print(f"\n{name}: installed thrust [lbf], model / Stevens & Lewis (rows Mach, columns kft)")
        print("  Mach " + "".join(f"{h / 304.8:>16.0f}" for h in alts))
        for i, m in enumerate(mach):
            print(f"  {m:4.1f} " + "".join(f"{model[i, j] / LBF:8.0f}/{table[i, j] / LBF:7.0f}"
                                          for j in range(len(alts))))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(alts)))
    for ax, (name, (line, _, table)) in zip(axes, result.items()):
        for j, h in enumerate(alts):
            ax.plot(MACH_LINE, line[j] / LBF, color=colours[j], label=f"{h / 304.8:.0f} kft model")
            ax.plot(mach, table[:, j] / LBF, "o", color=colours[j], mfc="none",
                    label=f"{h / 304.8:.0f} kft S&L")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title(f"{name} (installed)")
        ax.set_xlabel("flight Mach number [-]")
        ax.set_ylabel("installed thrust [lbf]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("F100 model (lines) against the Stevens & Lewis F-16 thrust tables (circles)")
    fig.savefig(args.out, dpi=120)
    print(f"\nfigure: {args.out}")


if __name__ == "__main__":
    main()
