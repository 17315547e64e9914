"""The noise sources in the coupled 250 KCAS take-off (scenarios/takeoff.toml, 250 m grid,
run until the footprint is complete; tests/coupled/conftest.py STUDY_CASES "retrim" and
"jet_only"): all five sources (the default) against jet mixing only.

References (independent of the source methods themselves):
- the flight and engine do not depend on the noise FMU, so the jet-mixing part of the
  all-sources run must equal the jet-only run: LA,max to 1e-6 dB at the observers; SEL to
  1e-3 dB (each run stops when its own footprint is complete, so the runs end a few steps
  apart and the far observers' SEL differ by what is emitted in between, ~2e-5 dB here); on
  the grid SEL to 0.1 dB where it is >= 65 dB(A) (the footprint-completion guarantee);
- incoherent sources add in energy: the total SEL at each observer is the energy sum of the
  sources' SELs (1e-6 dB), the total LA,max is at least each source's and at most their
  energy sum;
- the take-off's variable nozzle is at its ideal exit area (A9/A8 below the 1.4 limit of the
  F100 nozzle model, enoise.engine.nozzle), so the fully expanded Mach number equals the design
  Mach number and the shock-associated noise is absent: its levels stay at the -100 dB floor;
- adding non-negative sources cannot lower a level: every all-sources contour area is at
  least the jet-only one.
The differences in LA,max at the observers and in the contour areas are printed.
"""

from __future__ import annotations

import numpy as np
import pytest

from enoise.contours import contour_areas
from enoise.noise.kernel import LEVEL_FLOOR_DB
from enoise.noise.sources import SOURCE_NAMES


@pytest.fixture(scope="module")
def pair(study_runs):
    all_, jet = study_runs["retrim"], study_runs["jet_only"]
    for run in (all_, jet):
        assert run.result.status == "done", run.result.message
    return all_.noise, jet.noise


def _energy_sum(levels, axis=0):
    return 10.0 * np.log10(np.sum(10.0 ** (np.asarray(levels) / 10.0), axis=axis))


def test_all_sources_against_jet_mixing_only(pair):
    nz, jet = pair
    names = tuple(nz["source_names"])
    assert names == SOURCE_NAMES and tuple(jet["source_names"]) == ("jet_mixing",)
    k_jet = names.index("jet_mixing")
    # the jet-mixing part of the all-sources run is the jet-only run
    np.testing.assert_allclose(nz["obs_source_LA_max"][k_jet], jet["obs_LA_max"], atol=1e-6)
    np.testing.assert_allclose(nz["obs_source_SEL"][k_jet], jet["obs_SEL"], atol=1e-3)
    # on the grid where it matters: each run stops once no sound still to come changes SEL by
    # more than 0.1 dB above 65 dB(A) (the footprint-completion test), so there the two agree
    # within 0.1 dB; below 65 dB(A) the shorter run may lack a few tenths of a dB
    heard = jet["SEL"] >= 65.0
    assert heard.sum() > 20
    np.testing.assert_allclose(nz["source_SEL"][k_jet][heard], jet["SEL"][heard], atol=0.1)
    # energy additivity of incoherent sources at the observers
    np.testing.assert_allclose(_energy_sum(nz["obs_source_SEL"]), nz["obs_SEL"], atol=1e-6)
    assert np.all(nz["obs_LA_max"] >= nz["obs_source_LA_max"].max(axis=0) - 1e-6)
    assert np.all(nz["obs_LA_max"] <= _energy_sum(nz["obs_source_LA_max"]) + 1e-6)
    # the ideally expanded jet has no shock-associated noise
    k_shock = names.index("jet_shock")
    assert np.all(nz["source_LA_max"][k_shock] == pytest.approx(LEVEL_FLOOR_DB))
    # the other sources are heard
    for name in ("fan", "core", "airframe"):
        assert nz["obs_source_LA_max"][names.index(name)].max() > 40.0, name

    print(f"\nend of the runs: all sources {nz['t_emission'][-1]:.1f} s, jet only "
          f"{jet['t_emission'][-1]:.1f} s (emission time of the last step)")
    d_obs = nz["obs_LA_max"] - jet["obs_LA_max"]
    d_sel = nz["obs_SEL"] - jet["obs_SEL"]
    print("\nobserver (x, y) m: LA,max all / jet only / difference; SEL difference [dB(A)]")
    for k in range(4):
        print(f"  obs{k + 1} ({nz['obs_x'][k]:g}, {nz['obs_y'][k]:g}): {nz['obs_LA_max'][k]:.2f} / "
              f"{jet['obs_LA_max'][k]:.2f} / {d_obs[k]:+.2f}; SEL {d_sel[k]:+.2f}")
    print("per source at the observers, LA,max / SEL [dB(A)]:")
    print("  " + " " * 6 + "".join(f"{n:>16s}" for n in names))
    for k in range(4):
        print(f"  obs{k + 1}  " + "".join(f"{nz['obs_source_LA_max'][i, k]:7.1f} /{nz['obs_source_SEL'][i, k]:6.1f}"
                                          for i in range(len(names))))
    assert np.all(d_obs >= -1e-6) and np.all(d_sel >= -1e-6)
    x, y = nz["x"], nz["y"]
    print("contour areas [km2] all / jet only / difference:")
    for metric, levels in (("SEL", (80.0, 85.0, 90.0)), ("LA_max", (70.0, 75.0, 80.0))):
        a_all = contour_areas(x, y, nz[metric], list(levels))
        a_jet = contour_areas(x, y, jet[metric], list(levels))
        for L in levels:
            print(f"  {metric} {L:g} dB(A): {a_all[L] / 1e6:.3f} / {a_jet[L] / 1e6:.3f} / "
                  f"{(a_all[L] - a_jet[L]) / 1e6:+.3f} ({100 * (a_all[L] / a_jet[L] - 1):+.1f} %)")
            assert a_all[L] >= a_jet[L] - 1e-6 * a_jet[L]
