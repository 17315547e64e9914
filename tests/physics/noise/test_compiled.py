"""The compiled noise kernel (enoise.noise.compiled, NoiseParameters.kernel = "compiled")
against the numpy reference path (kernel = "reference") and the exact model.

References: the exact model of enoise.noise.kernel (every receiver and band evaluated
directly); the reference path, which the compiled one must reproduce up to float32 rounding
(the reference works in float32, the compiled one in float64: differences of order 1e-5 dB);
determinism (each receiver's result depends on that receiver only).
"""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from enoise.errors import ModelRangeError
from enoise.noise import kernel
from enoise.noise.model import JetState, NoiseModel, NoiseParameters, SourceState
from enoise.noise.receivers import Observers, ReceiverGrid
from enoise.noise.sources import AirframeState, EngineNoiseState
from .test_kernel import C, F, directive
from .test_kernel_sources import _setup, airframe_terms, forward, grass

#: Agreement of the compiled and the reference path [dB].
AGREEMENT_DB = 1e-3
#: F100 engine noise states at throttle 0.74, sea-level static (enoise.engine.noise_states, as
#: in tests/fmus/test_JetNoise.py); the nozzle is slightly under-expanded, so jet shock noise
#: is not silent and all seven kernel terms are active.
ENGINE = EngineNoiseState(
    fan_mass_flow=91.77, fan_stage_temperature_rise=42.82, fan_tip_relative_Mach=1.556,
    fan_tip_tangential_Mach=1.492, fan_design_tip_relative_Mach=1.58, fan_shaft_speed=1073.7,
    combustor_mass_flow=44.22, combustor_T_in=798.7, combustor_T_out=1677.3,
    combustor_pressure=2.186e6, turbine_design_temperature_drop=665.2, nozzle_design_Mach=1.15,
    jet_fully_expanded_Mach=1.21)
JET = JetState(jet_velocity=700.0, jet_T_total=900.0, jet_T_static=750.0, jet_density=0.47,
               jet_area=0.35)
AIRFRAME = AirframeState(flap=0.35, gear=1.0)
ALL_SOURCES = "jet_mixing, jet_shock, fan, core, airframe"


@pytest.mark.parametrize("hs", [0.0, 30.0, 300.0, 1500.0])
def test_compiled_levels_match_reference_and_exact(hs):
    """compiled_source_levels vs grid_source_levels (same tables): total LA within 1e-3 dB,
    per-source levels within 1e-3 dB where the source is within 60 dB of the total, r1 within
    1e-3 m, Doppler factor within 1e-6, same near-field flags; vs the exact model within
    0.2 dB (the tabulated kernels' tolerance, tests/physics/noise/test_kernel_sources.py)."""
    prop = grass()
    rx, ry, pos, ax, az, vel = _setup(hs)
    terms = [(0, None, directive), (1, None, forward)] + airframe_terms(2)
    st = kernel.tabulate_source_terms(terms, 3, F.size)
    pt = kernel.tabulate_propagation(hs, 1.2, np.hypot(rx - pos[0], ry - pos[1]).max(), prop,
                                     far_field_distance=30.0)
    ref = kernel.grid_source_levels(rx, ry, 1.2, pos, ax, az, vel, C, st, pt,
                                    far_field_distance=30.0)
    fast = kernel.compiled_source_levels(rx, ry, 1.2, pos, ax, az, vel, C, st, pt,
                                         far_field_distance=30.0)
    assert np.max(np.abs(fast.LA - ref.LA)) <= AGREEMENT_DB
    level = (lambda e: 10.0 * np.log10(np.maximum(e, 1e-10)))
    relevant = level(ref.energy) > ref.LA[None, :] - 60.0
    assert np.max(np.abs(level(fast.energy) - level(ref.energy))[relevant]) <= AGREEMENT_DB
    assert np.max(np.abs(fast.r1 - ref.r1)) <= 1e-3
    assert np.max(np.abs(fast.doppler - ref.doppler)) <= 1e-6
    assert np.array_equal(fast.near_field, ref.near_field)
    ex = kernel.exact_source_levels(rx, ry, 1.2, pos, ax, az, vel, terms, 3, prop,
                                    far_field_distance=30.0)
    assert np.max(np.abs(fast.LA - ex.LA)) <= 0.2


def _pass(kernel_name, grid_spacing=200.0, steps=60, sampling="every_step"):
    """A climbing pass over the grid (h 50 -> 350 m at 150 m/s), all five sources, two
    phases, a receiver line and a footprint, every receiver in every step (the kernels
    compared here; adaptive sampling: tests/physics/noise/test_adaptive_sampling.py);
    returns NoiseModel.result()."""
    grid = ReceiverGrid(-4000.0, 12000.0, -4000.0, 4000.0, grid_spacing)
    params = NoiseParameters(grid=grid, observers=Observers((2000.0, 6000.0), (0.0, 450.0)),
                             sources=ALL_SOURCES, receiver_lines=(1000.0,),
                             footprint_times=(10.0,), kernel=kernel_name,
                             receiver_sampling=sampling)
    model = NoiseModel(params)
    dt = 0.5
    for k in range(steps):
        t = k * dt
        src = SourceState(x=-3000.0 + 150.0 * t, y=20.0, h=50.0 + 10.0 * t, vx=150.0, vy=0.0,
                          vh=10.0, phi=0.05, theta=0.12, psi=0.0, Mach=0.44, p_amb=99000.0,
                          T_amb=286.0)
        model.step(t, dt, src, JET, phase=1 + (k >= steps // 2), engine=ENGINE,
                   airframe=AIRFRAME)
    return model.result()


@pytest.fixture(scope="module")
def passes():
    return {k: _pass(k) for k in ("compiled", "reference")}


LEVEL_KEYS = ("LA_max", "SEL", "Lden", "source_LA_max", "source_SEL", "phase_LA_max",
              "phase_SEL", "line_LA_max", "line_SEL", "line_phase_LA_max", "line_phase_SEL",
              "footprint_LA", "LA_step_max")


def test_compiled_pass_matches_reference(passes):
    """A realistic climbing pass (60 steps of 0.5 s, all five sources, 200 m grid): every
    level grid of the result -- total, per source, per phase, receiver line, footprint --
    within 1e-3 dB of the reference path; the times of LA,max within 1e-3 s at >= 99 % of the
    receivers (elsewhere two steps' levels tie to within the rounding); observers and track
    identical (the same exact model)."""
    a, b = passes["compiled"], passes["reference"]
    for key in LEVEL_KEYS:
        assert a[key].shape == b[key].shape and a[key].size, key
        assert np.max(np.abs(a[key] - b[key])) <= AGREEMENT_DB, key
    assert a["LA_max"].max() > 90.0  # a loud pass: the comparison covers 30..100+ dB
    for key in ("t_LA_max", "line_t_LA_max"):
        assert np.mean(np.abs(a[key] - b[key]) <= 1e-3) >= 0.99, key
    for key in ("obs_LA_max", "obs_SEL", "obs_source_SEL", "source_x", "source_h"):
        assert np.array_equal(a[key], b[key]), key
    assert np.array_equal(a["near_field"], b["near_field"])


def test_compiled_pass_is_deterministic(passes):
    """Run to run the compiled path gives bit-identical results (each receiver's update
    depends on that receiver alone; chunk maxima reduced in order)."""
    again = _pass("compiled")
    for key in LEVEL_KEYS + ("t_LA_max", "near_field"):
        assert np.array_equal(again[key], passes["compiled"][key]), key


def test_bad_kernel_named_with_allowed_values():
    grid = ReceiverGrid(0.0, 1000.0, 0.0, 1000.0, 100.0)
    with pytest.raises(ModelRangeError, match=r"kernel = 'fast' not one of \('compiled', "
                                              r"'reference'\)"):
        NoiseParameters(grid=grid, kernel="fast")


_CHILD = textwrap.dedent("""
    import json, sys
    import numpy as np
    from enoise.flight import aero_hifi
    from enoise.noise import compiled, fink_airframe, heidmann_fan, kernel, stone_jet_mixing
    from tests_child_setup import run
    run(kernel)
    aero_hifi.coefficients(0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 100.0, 0.1)
    f, theta = np.array([500.0, 1000.0]), np.array([0.5, 2.0])
    fink_airframe.fink_airframe_spectrum(f, theta, fink_airframe.f16_geometry(), 0.3, 288.15,
                                         101325.0, 0.3, 1.0)
    stone_jet_mixing.stone_mean_square_pressure(f, theta, 500.0, 700.0, 0.5, 0.3, 0.3, 288.15,
                                                1.225, 340.3)
    heidmann_fan.heidmann_fan_spectrum(f, theta, heidmann_fan.FanState(
        mass_flow=100.0, temperature_rise=60.0, shaft_frequency=160.0, tip_relative_mach=1.2,
        tip_tangential_mach=1.1, design_tip_relative_mach=1.3, blade_count=32, vane_count=60,
        rotor_stator_spacing=100.0, inlet_guide_vanes=False), 0.3, 288.15, 101325.0)
    stats = {name: [len(f.stats.cache_hits), len(f.stats.cache_misses)]
             for name, f in (("source_levels", compiled.source_levels),
                             ("aero", aero_hifi._scalar_compiled),
                             ("airframe", fink_airframe._spectra_compiled),
                             ("jet", stone_jet_mixing._band_mean_square),
                             ("fan", heidmann_fan._spectra_compiled))}
    print(json.dumps({"file": compiled.__file__, "cache": compiled.cache_dir(), "stats": stats}))
""")

_SETUP = textwrap.dedent("""
    import numpy as np

    def run(kernel):
        f = np.array([500.0, 1000.0, 2000.0])
        terms = [(0, None, lambda th: np.ones((np.size(th), 3)) * 1e6)]
        st = kernel.tabulate_source_terms(terms, 1, 3)
        prop = kernel.Propagation(f=f, alpha=np.zeros(3), impedance=None, sound_speed=340.0,
                                  weighting=np.zeros(3))
        pt = kernel.tabulate_propagation(100.0, 1.2, 2000.0, prop)
        x = np.linspace(-1000.0, 1000.0, 50)
        lv = kernel.compiled_source_levels(x, x * 0.5, 1.2, (0.0, 0.0, 100.0), (1.0, 0.0, 0.0),
                                           (0.0, 0.0, -1.0), (100.0, 0.0, 0.0), 340.0, st, pt)
        assert np.all(np.isfinite(lv.LA))
""")


def _files(root: Path) -> set:
    return {p.relative_to(root) for p in root.rglob("*")}


def test_compile_cache_outside_a_read_only_package(tmp_path):
    """The package copied to two fresh folders, made read-only (as an extracted FMU without
    write access); the noise kernel, the compiled airframe, jet-mixing and fan spectra and
    the flight model's compiled aerodynamics: the first process compiles and writes its
    cache only into the cache folder
    ($ENOISE_NUMBA_CACHE_DIR/...), nothing into the package; the second, from the other
    folder, loads from that cache (cache hits, no compilation)."""
    repo = Path(__file__).resolve().parents[3]
    cache = tmp_path / "cache"
    outs = []
    for name in ("first", "second"):
        root = tmp_path / name
        shutil.copytree(repo / "enoise", root / "enoise",
                        ignore=shutil.ignore_patterns("__pycache__"))
        (root / "tests_child_setup.py").write_text(_SETUP)
        for p in sorted(root.rglob("*"), reverse=True):
            p.chmod(0o555 if p.is_dir() else 0o444)
        root.chmod(0o555)
        before = _files(root)
        env = {**os.environ, "ENOISE_NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(root),
               "PYTHONDONTWRITEBYTECODE": "1"}
        r = subprocess.run([sys.executable, "-c", _CHILD], cwd=str(tmp_path), env=env,
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        import json

        outs.append(json.loads(r.stdout.strip().splitlines()[-1]))
        assert outs[-1]["file"].startswith(str(root))
        assert _files(root) == before, "something was written into the package folder"
        root.chmod(0o755)
        for p in root.rglob("*"):
            p.chmod(0o755)
    first, second = outs
    assert first["cache"] == second["cache"] and first["cache"].startswith(str(cache))
    assert any(p.suffix == ".nbi" for p in Path(first["cache"]).iterdir())
    for name in ("source_levels", "aero", "airframe", "jet", "fan"):
        hits, misses = second["stats"][name]
        assert hits >= 1 and misses == 0, second["stats"]
