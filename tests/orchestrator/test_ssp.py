"""SSP 1.0 export/import (orchestrator/ssp.py): round trip, literal prefixes, schema validity,
fmpy's SSP simulator as a smoke test, and malformed packages.

References: SSP 1.0 schema files as shipped with fmpy (fmpy/ssp/schema/*.xsd); the
demonstration system (fmus/demo/*.py, built with orchestrator.build by
the session fixture ``demo_fmus`` of tests/conftest.py).
"""

from __future__ import annotations

import io
import math
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from enoise.errors import ScenarioError
from orchestrator.build import build_fmu
from orchestrator.demo import demo_system as make_demo_system
from orchestrator.ssp import NS_SSD, SSD_NAME, read_ssp, write_ssp
from orchestrator.system import Component, Connection, Settings, System


# A test-only FMU with one parameter of each SSP type, echoing them to outputs, so that a
# master's handling of Real/Integer/Boolean/String parameters can be observed from outside.
PROBE_SCRIPT = '''
import zlib
from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String


class SspTypesProbe(Fmi2Slave):
    """Echoes its parameters: y = gain * u, count_out = count, flag_out = flag,
    label_crc = crc32(label) & 0x7fffffff."""

    author = "E-NoiSE tests"
    description = "SSP parameter-type probe (tests only)"
    units = {"gain": "1", "count": "1", "flag": "", "label": "", "u": "m", "y": "m",
             "count_out": "1", "flag_out": "", "label_crc": "1"}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.gain, self.count, self.flag, self.label = 1.0, 0, False, ""
        self.u, self.y, self.count_out, self.flag_out, self.label_crc = 0.0, 0.0, 0, False, 0
        par, tun = Fmi2Causality.parameter, Fmi2Variability.tunable
        out, exact = Fmi2Causality.output, Fmi2Initial.exact
        self.register_variable(Real("gain", causality=par, variability=tun, description="gain"))
        self.register_variable(Integer("count", causality=par, variability=tun, description="an integer"))
        self.register_variable(Boolean("flag", causality=par, variability=tun, description="a flag"))
        self.register_variable(String("label", causality=par, variability=tun, description="a text"))
        self.register_variable(Real("u", causality=Fmi2Causality.input, description="input"))
        self.register_variable(Real("y", causality=out, initial=exact, description="gain * u"))
        self.register_variable(Integer("count_out", causality=out, variability=Fmi2Variability.discrete,
                                       initial=exact, description="count"))
        self.register_variable(Boolean("flag_out", causality=out, variability=Fmi2Variability.discrete,
                                       initial=exact, description="flag"))
        self.register_variable(Integer("label_crc", causality=out, variability=Fmi2Variability.discrete,
                                       initial=exact, description="crc32 of label"))

    def exit_initialization_mode(self):
        self.count_out, self.flag_out = self.count, self.flag
        self.label_crc = zlib.crc32(self.label.encode("utf-8")) & 0x7FFFFFFF

    def do_step(self, current_time, step_size):
        self.y = self.gain * self.u
        return True
'''

PROBE_LABEL = 'a <b> & "c" \u00e9\u2013\u00b5'


@pytest.fixture(scope="session")
def probe_fmu(tmp_path_factory) -> Path:
    src = tmp_path_factory.mktemp("probe_src") / "SspTypesProbe.py"
    src.write_text(PROBE_SCRIPT)
    return build_fmu(src, tmp_path_factory.mktemp("probe_fmu"))


# Non-default Real and String parameters: a master that drops the ParameterSet disagrees.
DEMO_PARAMETERS = {
    "plant": {"mass": 1.5, "stiffness": 4.0, "damping": 0.8, "x0": 0.1, "v0": -0.2},
    "actuator": {"gain": 3.0, "time_constant": 0.25, "x_ref": 1.0, "F0": 0.5, "fault": "none"},
    "observer": {"x_target": 0.4, "settle_band": 0.02, "settle_rate": 0.02},
}
DEMO_OUTPUTS = ("observer.position_error", "observer.ise", "observer.max_overshoot",
                "observer.settled", "observer.samples")


def demo_system(fmus: dict[str, Path], **settings) -> System:
    """The demonstration system of orchestrator.demo, Jacobi, 3 s at 10 ms, with
    DEMO_PARAMETERS and every observer output recorded (Real, Boolean, Integer)."""
    kwargs = dict(scheme="jacobi", stop=3.0, step=0.01, parameters=DEMO_PARAMETERS,
                  outputs=DEMO_OUTPUTS)
    kwargs.update(settings)
    return make_demo_system(fmus, **kwargs)


def probe_system(fmus: dict[str, Path], probe: Path) -> System:
    """Demo loop plus the probe (fed by plant.x), every settings field non-default."""
    base = demo_system(fmus)
    probe_c = Component("probe", probe, {"gain": 1.0 / 3.0, "count": -123456, "flag": True,
                                         "label": PROBE_LABEL}, step_multiple=1)
    assert [c.name for c in base.components] == ["plant", "actuator", "observer"]
    plant = replace(base.components[0], step_multiple=2)
    return replace(
        base,
        name="demo_probe",
        components=(plant,) + base.components[1:] + (probe_c,),
        connections=base.connections + (Connection("plant", "x", "probe", "u"),),
        settings=Settings(start=0.5, stop=2.5, step=0.005, scheme="gauss-seidel",
                          stop_when="observer.settled",
                          cut=(Connection("actuator", "force", "plant", "force"),),
                          outputs=("probe.y", "probe.count_out", "probe.flag_out",
                                   "probe.label_crc", "observer.samples")),
    )


def rewrite_member(ssp: Path, out: Path, member: str, transform=None, extra=None) -> Path:
    """Copy ``ssp`` to ``out`` with ``member`` passed through ``transform(bytes) -> bytes``
    (None: dropped) and ``extra`` {name: bytes} members added."""
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == member:
                if transform is None:
                    continue
                data = transform(data)
            dst.writestr(info, data)
        for name, data in (extra or {}).items():
            dst.writestr(name, data)
    return out


def without_fmu_paths(system: System) -> System:
    """The system with FMU paths cut to file names and no record of the file it came from."""
    stripped = replace(system, components=tuple(replace(c, fmu=Path(c.fmu.name)) for c in system.components))
    if hasattr(system, "source"):
        stripped = replace(stripped, source=None)
    return stripped


# ---------------------------------------------------------------------------------------


def test_round_trip_demo(demo_fmus, tmp_path):
    """write -> read gives the same System (FMU paths now under workdir, same bytes);
    write again gives a byte-identical package. Exact equality, no tolerance."""
    system = demo_system(demo_fmus)
    first = write_ssp(system, tmp_path / "a.ssp")
    back = read_ssp(first, tmp_path / "work")
    assert without_fmu_paths(back) == without_fmu_paths(system)
    assert getattr(back, "source", first) == first
    for c_back, c in zip(back.components, system.components):
        assert c_back.fmu.is_relative_to((tmp_path / "work").resolve())
        assert c_back.fmu.read_bytes() == c.fmu.read_bytes()
    second = write_ssp(back, tmp_path / "b.ssp")
    assert second.read_bytes() == first.read_bytes()


def test_round_trip_every_type_and_setting(demo_fmus, probe_fmu, tmp_path):
    """Real (1/3, not a short decimal), Integer (negative), Boolean, String (XML specials,
    non-ASCII); step multiple, cut edge, stop_when, outputs, start, Gauss-Seidel: all
    exactly equal after the round trip (types too: int stays int, float stays float)."""
    system = probe_system(demo_fmus, probe_fmu)
    back = read_ssp(write_ssp(system, tmp_path / "p.ssp"), tmp_path / "w")
    assert without_fmu_paths(back) == without_fmu_paths(system)
    params = back.component("probe").parameters
    assert params == {"gain": 1.0 / 3.0, "count": -123456, "flag": True, "label": PROBE_LABEL}
    assert [type(v) for v in params.values()] == [float, int, bool, str]
    assert back.component("plant").step_multiple == 2
    assert write_ssp(back, tmp_path / "p2.ssp").read_bytes() == (tmp_path / "p.ssp").read_bytes()


def test_literal_namespace_prefixes(demo_fmus, tmp_path):
    """Ecos looks elements up by prefixed name: the SSD and SSV must use ssd:/ssc:/ssv:."""
    ssp = write_ssp(demo_system(demo_fmus), tmp_path / "d.ssp")
    with zipfile.ZipFile(ssp) as zf:
        ssd = zf.read(SSD_NAME).decode()
        ssv = zf.read("resources/plant.ssv").decode()
        names = zf.namelist()
    assert "<ssd:SystemStructureDescription" in ssd and f'xmlns:ssd="{NS_SSD}"' in ssd
    assert ssd.count("<ssd:Component ") == 3 and "<ssc:Real" in ssd and "<ssd:Connection " in ssd
    assert "<ssv:ParameterSet" in ssv and '<ssv:Real value="1.5"' in ssv
    assert "ns0:" not in ssd + ssv
    assert sorted(n for n in names if n.endswith(".fmu")) == [
        "resources/DemoActuator.fmu", "resources/DemoObserver.fmu", "resources/DemoPlant.fmu"]


def test_schema_valid(demo_fmus, probe_fmu, tmp_path):
    """SSD and every SSV validate against the SSP 1.0 XSDs shipped with fmpy."""
    from lxml import etree
    import fmpy.ssp

    schema_dir = Path(fmpy.ssp.__file__).parent / "schema"
    ssd_schema = etree.XMLSchema(file=str(schema_dir / "SystemStructureDescription.xsd"))
    ssv_schema = etree.XMLSchema(file=str(schema_dir / "SystemStructureParameterValues.xsd"))
    ssp = write_ssp(probe_system(demo_fmus, probe_fmu), tmp_path / "p.ssp")
    with zipfile.ZipFile(ssp) as zf:
        doc = etree.parse(io.BytesIO(zf.read(SSD_NAME)))
        assert ssd_schema.validate(doc), ssd_schema.error_log
        ssvs = [n for n in zf.namelist() if n.endswith(".ssv")]
        assert len(ssvs) == 4
        for n in ssvs:
            doc = etree.parse(io.BytesIO(zf.read(n)))
            assert ssv_schema.validate(doc), (n, ssv_schema.error_log)


def test_fmpy_simulate_ssp_smoke(demo_fmus, tmp_path):
    """fmpy's own SSP simulator runs our package to the end with finite outputs (it ignores
    ParameterBindings and starts inputs at 0, so values are not compared)."""
    from fmpy.ssp.simulation import simulate_ssp

    ssp = write_ssp(demo_system(demo_fmus), tmp_path / "d.ssp")
    result = simulate_ssp(str(ssp), stop_time=1.0, step_size=0.01)
    assert len(result) == 100 and math.isclose(result["time"][-1], 0.99, rel_tol=1e-9)
    for name in ("plant.x", "plant.v", "actuator.force", "observer.ise"):
        values = np.asarray(result[name], dtype=float)
        assert np.all(np.isfinite(values)), name
    assert np.ptp(result["plant.x"]) > 0.01  # the loop moved the mass


# --- export errors ------------------------------------------------------------------------


def test_export_rejects_bad_systems(demo_fmus, tmp_path):
    """Every problem of the system is listed at once: missing FMU, unknown parameter,
    value of the wrong type, connection to a variable the FMU lacks or to an unknown
    component, requested outputs that do not exist."""
    base = demo_system(demo_fmus)
    plant, actuator, observer = base.components
    bad = replace(base, components=(
        replace(plant, parameters={**plant.parameters, "mas": 1.0}),
        replace(actuator, parameters={**actuator.parameters, "gain": "high"}),
        replace(observer, fmu=tmp_path / "missing.fmu"),
    ), connections=base.connections + (Connection("plant", "y", "actuator", "x"),
                                       Connection("plant", "x", "pilot", "x")),
       settings=replace(base.settings, outputs=("plant.z", "ground.x")))
    with pytest.raises(ScenarioError) as info:
        write_ssp(bad, tmp_path / "bad.ssp")
    text = str(info.value)
    assert len(info.value.problems) == 7, text
    assert "'mas'" in text and "actuator.gain (Real)" in text and "missing.fmu" in text
    assert "'y'" in text and "no component named 'pilot'" in text
    assert "output 'plant.z'" in text and "output 'ground.x': no component named 'ground'" in text
    assert not (tmp_path / "bad.ssp").exists()


# --- malformed packages -------------------------------------------------------------------


def _edit(old: str, new: str):
    def transform(data: bytes) -> bytes:
        text = data.decode()
        assert old in text, old
        return text.replace(old, new, 1).encode()
    return transform


MALFORMED = [
    # (id, member, transform, extra members, expected text in the message)
    ("missing-ssd", SSD_NAME, None, None, "SystemStructure.ssd: archive: missing"),
    ("not-well-formed", SSD_NAME, _edit("</ssd:System>", "</ssd:Sys>"), None, "not well-formed"),
    ("wrong-root", SSD_NAME, _edit(f'xmlns:ssd="{NS_SSD}"', 'xmlns:ssd="urn:other"'), None,
     "root element"),
    ("version", SSD_NAME, _edit('version="1.0"', 'version="2.0"'), None, "version='2.0'"),
    ("source-escapes", SSD_NAME, _edit('source="resources/DemoPlant.fmu"', 'source="../DemoPlant.fmu"'),
     None, "ssd:Component name='plant': source='../DemoPlant.fmu'"),
    ("source-absolute", SSD_NAME, _edit('source="resources/DemoPlant.fmu"', 'source="/etc/passwd"'),
     None, "relative path inside the package"),
    ("source-uri", SSD_NAME, _edit('source="resources/DemoPlant.fmu"', 'source="file:///x.fmu"'),
     None, "no scheme"),
    ("fmu-not-in-package", "resources/DemoPlant.fmu", None, None,
     "source 'resources/DemoPlant.fmu' is not in the package"),
    ("unknown-element", SSD_NAME,
     _edit('startElement="plant" startConnector="x" endElement="actuator"',
           'startElement="plnt" startConnector="x" endElement="actuator"'), None,
     "no component named 'plnt'"),
    ("undeclared-connector", SSD_NAME,
     _edit('startConnector="v" endElement="observer"', 'startConnector="vv" endElement="observer"'),
     None, "has no ssd:Connector 'vv'"),
    ("connector-not-in-fmu", SSD_NAME, _edit('<ssd:Connector name="v"', '<ssd:Connector name="w"'),
     None, "has no variable 'w'"),
    ("missing-attribute", SSD_NAME, _edit('endConnector="force"', ''), None,
     "needs attribute(s) endConnector"),
    ("ssv-missing", "resources/plant.ssv", None, None, "source 'resources/plant.ssv' is not in the package"),
    ("ssv-bad-real", "resources/plant.ssv", _edit('value="1.5"', 'value="1,5"'), None,
     "resources/plant.ssv: ssv:Parameter[1] name='mass'/ssv:Real: value='1,5'"),
    ("ssv-unknown-parameter", "resources/plant.ssv", _edit('name="mass"', 'name="mas"'), None,
     "resources/plant.ssv: ssv:Parameter[1] name='mas': FMU 'plant' has no parameter 'mas'"),
    ("ssv-wrong-type", "resources/actuator.ssv",
     _edit('<ssv:Real value="3.0" />', '<ssv:String value="3" />'), None,
     "resources/actuator.ssv: ssv:Parameter[1] name='gain' = '3': 'actuator.gain' is a Real"),
    ("ssv-wrong-root", "resources/plant.ssv", lambda d: d.replace(b"ssv:ParameterSet", b"ssv:Wrong"),
     None, "must be ssv:ParameterSet"),
    ("bad-scheme", SSD_NAME, _edit('scheme="jacobi"', 'scheme="newton"'), None, "scheme='newton'"),
    ("bad-step", SSD_NAME, _edit('step="0.01"', 'step="fast"'), None, "step='fast' is not a number"),
    ("cut-not-a-connection", SSD_NAME, _edit('<en:StepMultiple component="plant"',
     '<en:Cut startElement="plant" startConnector="v" endElement="actuator" endConnector="x" />'
     '<en:StepMultiple component="plant"'), None, "not one of the ssd:Connections"),
    ("output-unknown-component", SSD_NAME, _edit('<en:Output name="observer.ise"',
     '<en:Output name="pilot.ise"'), None, "'pilot.ise'"),
    ("bad-multiple", SSD_NAME, _edit('component="plant" value="1"', 'component="plant" value="0"'),
     None, "must be an integer >= 1"),
    ("zip-slip-dotdot", "resources/plant.ssv", lambda d: d, {"../../evil.txt": b"x"},
     "bad.ssp: ../../evil.txt: zip member: path escapes the working directory"),
    ("zip-slip-absolute", "resources/plant.ssv", lambda d: d, {"/tmp/enoise_evil.txt": b"x"},
     "bad.ssp: /tmp/enoise_evil.txt: zip member: path escapes the working directory"),
]


@pytest.mark.parametrize("case", MALFORMED, ids=[c[0] for c in MALFORMED])
def test_malformed_package(case, demo_fmus, tmp_path):
    """Each defect gives a ScenarioError naming the package, the member and the element;
    nothing is written outside the working directory."""
    _, member, transform, extra, expected = case
    good = write_ssp(demo_system(demo_fmus), tmp_path / "good.ssp")
    bad = rewrite_member(good, tmp_path / "bad.ssp", member, transform, extra)
    workdir = tmp_path / "deep" / "work"
    with pytest.raises(ScenarioError) as info:
        read_ssp(bad, workdir)
    text = str(info.value)
    assert expected in text, text
    assert all(p.startswith(str(bad)) for p in info.value.problems), text
    assert not (tmp_path / "evil.txt").exists() and not Path("/tmp/enoise_evil.txt").exists()


def test_malformed_reports_every_problem(demo_fmus, tmp_path):
    """Three independent defects are reported together, not one at a time."""
    good = write_ssp(demo_system(demo_fmus), tmp_path / "good.ssp")

    def transform(data: bytes) -> bytes:
        text = data.decode().replace('scheme="jacobi"', 'scheme="x"')
        text = text.replace('startConnector="v" endElement="observer"', 'startConnector="q" endElement="observer"')
        return text.replace('startTime="0.0"', 'startTime="soon"').encode()

    bad = rewrite_member(good, tmp_path / "bad.ssp", SSD_NAME, transform)
    with pytest.raises(ScenarioError) as info:
        read_ssp(bad, tmp_path / "w")
    assert len(info.value.problems) == 3, info.value.problems


def test_not_a_zip(tmp_path):
    """A file that is not a zip archive, and a missing file, are ScenarioErrors."""
    junk = tmp_path / "junk.ssp"
    junk.write_text("<ssd:SystemStructureDescription/>")
    with pytest.raises(ScenarioError, match="not an SSP \\(zip\\) archive"):
        read_ssp(junk, tmp_path / "w")
    with pytest.raises(ScenarioError, match="does not exist"):
        read_ssp(tmp_path / "nothing.ssp", tmp_path / "w")


def test_reads_foreign_ssp_without_annotation(demo_fmus, tmp_path):
    """An SSP without our settings annotation (as other tools write it, here with other
    namespace prefixes and inline parameter values) reads with Jacobi and default step."""
    system = demo_system(demo_fmus)
    good = write_ssp(system, tmp_path / "good.ssp")

    def transform(data: bytes) -> bytes:
        text = data.decode()
        start = text.index("<ssd:Annotations>")
        end = text.index("</ssd:Annotations>") + len("</ssd:Annotations>")
        text = text[:start] + text[end:]
        inline = ('<ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" '
                  'name="p"><ssv:Parameters><ssv:Parameter name="x_target"><ssv:Real value="0.25"/>'
                  '</ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>'
                  '</ssd:ParameterBinding>')
        text = text.replace('<ssd:ParameterBinding type="application/x-ssp-parameter-set" '
                            'source="resources/observer.ssv" />', inline)
        return text.replace("ssd:", "d:").replace("xmlns:ssd=", "xmlns:d=").encode()

    back = read_ssp(rewrite_member(good, tmp_path / "foreign.ssp", SSD_NAME, transform), tmp_path / "w")
    assert back.settings == Settings(start=0.0, stop=3.0, scheme="jacobi")
    assert back.component("observer").parameters == {"x_target": 0.25}
    assert back.connections == system.connections
