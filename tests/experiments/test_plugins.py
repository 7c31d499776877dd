"""Schemes and plants from outside the package: user objects, module:Factory references, entry-point plug-ins,
and metrics that skip what a scheme does not provide."""

import json
import textwrap

import numpy as np
import pytest

import mjtestbed
from mjtestbed.cli import main
from mjtestbed.errors import ConfigError
from mjtestbed.studies.sweep_spec import parse_variation
from tests import toyplugin

RUN_FILES = {"config.json", "metrics.json", "timeseries.npz", "manifest.json", "tracking.png", "errors.png",
             "inputs.png", "path3d.png"}


class Hover:
    """Holds altitude with a PD on z and levels the attitude; no signals() at all."""

    def __init__(self, scenario):
        self.m, self.g = scenario.nominal.mass, scenario.nominal.gravity

    def reset(self, t0, y0):
        pass

    def step(self, t, y, ref):
        return np.array([self.m * (self.g - 4.0 * (y[2] - ref[2]) - 4.0 * (y[8] - ref[6])),
                         -1.0 * y[3] - 0.3 * y[9], -1.0 * y[4] - 0.3 * y[10], -0.3 * y[11]])


def test_a_scheme_without_signals_gives_a_complete_run_directory(tmp_path):
    run = mjtestbed.run(mjtestbed.scenario("quadrotor-tuned", duration=0.3), scheme=Hover, out=tmp_path / "r")
    assert RUN_FILES <= {p.name for p in run.dir.iterdir()}
    m = run.metrics
    assert m["status"] == "ok" and m["scheme"].endswith(":Hover")
    # phi/theta tracking needs the paper scheme's attitude commands: skipped and named, the rest computed
    assert set(m["tracking"]["rmse"]) == {"x", "y", "z", "psi"}
    assert m["skipped"]["tracking"] == ["sig/r_att"] and "sig/events" in m["skipped"]["events"]
    assert m["estimation"]["mse_after_transient"] == {} and m["events"]["count"] == {}
    assert run.manifest["plugins"]["scheme"]["module"] == __name__
    assert json.loads((run.dir / "config.json").read_text())["scheme"] == m["scheme"]


def test_scheme_contract_violations_are_config_errors(tmp_path):
    class NoStep:
        def reset(self, t0, y0):
            pass

    class WrongShape(Hover):
        def step(self, t, y, ref):
            return np.zeros(3)

    scn = mjtestbed.scenario("quadrotor-tuned", duration=0.05)
    with pytest.raises(ConfigError, match="missing step"):
        mjtestbed.run(scn, scheme=NoStep(), out=tmp_path / "a")
    with pytest.raises(ConfigError, match=r"returned shape \(3,\); the plant input needs \(4,\)"):
        mjtestbed.run(scn, scheme=WrongShape, out=tmp_path / "b")
    assert not (tmp_path / "b").exists()


def test_module_factory_reference_on_the_command_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "userctl.py").write_text(textwrap.dedent("""
        import numpy as np
        def hover(scenario):
            class S:
                def reset(self, t0, y0): pass
                def step(self, t, y, ref): return np.array([19.6, 0.0, 0.0, 0.0])
            return S()
        class BadPlant:
            def __init__(self, scenario): pass
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "run"
    assert main(["run", "quadrotor-tuned", "--scheme", "userctl:hover", "--duration", "0.1", "--out", str(out),
                 "--quiet"]) == 0
    assert json.loads((out / "manifest.json").read_text())["plugins"]["scheme"]["name"] == "userctl:hover"
    for argv, needle in ((["--scheme", "nosuchpkg.mod:F"], "cannot import module 'nosuchpkg.mod'"),
                         (["--scheme", "userctl:nothing"], "has no attribute 'nothing'"),
                         (["--plant", "userctl:BadPlant"], "not a Plant; missing reset")):
        capsys.readouterr()
        assert main(["run", "quadrotor-tuned", *argv, "--duration", "0.1", "--out", str(tmp_path / "x"),
                     "--quiet"]) == 2
        assert needle in capsys.readouterr().err


def _install_dist(where, monkeypatch, name: str, version: str, entry_point: str) -> None:
    """A distribution visible only on this test's sys.path, with one entry point in mjtestbed.plugins (what it
    registers stays with the test)."""
    toyplugin.isolate(monkeypatch)
    dist = where / f"{name.replace('-', '_')}-{version}.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (dist / "entry_points.txt").write_text(f"[mjtestbed.plugins]\n{entry_point}\n")
    monkeypatch.syspath_prepend(str(where))


@pytest.fixture
def entry_point_plugin(tmp_path, monkeypatch):
    """A distribution 'mjt-demo-plugin' 1.2.3 installed only on this test's sys.path, with an entry point in the
    mjtestbed.plugins group that registers a scenario and a scheme."""
    (tmp_path / "mjt_demo_plugin.py").write_text(textwrap.dedent("""
        import dataclasses
        import numpy as np
        import mjtestbed

        class Level:
            def __init__(self, scenario): pass
            def reset(self, t0, y0): pass
            def step(self, t, y, ref): return np.array([19.6, 0.0, 0.0, 0.0])

        def register():
            mjtestbed.register_scheme("quadrotor", "demo-level", Level, label="level hover", source="demo")

            @mjtestbed.register_scenario("demo-hover")
            def demo_hover():
                return dataclasses.replace(mjtestbed.scenario("quadrotor"), name="demo-hover", duration=0.1)
    """))
    _install_dist(tmp_path, monkeypatch, "mjt-demo-plugin", "1.2.3", "demo = mjt_demo_plugin:register")
    return tmp_path


def test_an_entry_point_plugin_is_listed_and_runs_with_its_version(entry_point_plugin, capsys, tmp_path):
    assert main(["list"]) == 0
    listed = capsys.readouterr().out
    assert "demo-hover" in listed and "demo-level" in listed
    out = tmp_path / "run"
    assert main(["run", "demo-hover", "--scheme", "demo-level", "--out", str(out), "--quiet"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())["plugins"]
    assert manifest["scheme"]["distribution"] == "mjt-demo-plugin" and manifest["scheme"]["version"] == "1.2.3"
    assert manifest["scenario"] == {"name": "demo-hover", "distribution": "mjt-demo-plugin", "version": "1.2.3"}
    with pytest.raises(ConfigError, match="registered twice"):
        mjtestbed.register_scheme("quadrotor", "demo-level", Hover)


def test_a_broken_entry_point_is_named(tmp_path, monkeypatch, capsys):
    _install_dist(tmp_path, monkeypatch, "broken-plugin", "0.1", "broken = no_such_module_xyz:register")
    assert main(["list"]) == 2
    assert "plug-in 'broken' (no_such_module_xyz:register" in capsys.readouterr().err


def test_sweep_can_vary_the_scheme():
    scn = mjtestbed.scenario("quadrotor-tuned")
    v = parse_variation("scheme=choice(actor-critic-nndo-etc,cascaded-pid)", scn)
    assert v.args == ("actor-critic-nndo-etc", "cascaded-pid")
    with pytest.raises(ConfigError, match="'nope' is not available"):
        parse_variation("scheme=choice(cascaded-pid,nope)", scn)
    with pytest.raises(ConfigError, match="takes choice"):
        parse_variation("scheme=uniform(0,1)", scn)


class PaperPlugin(Hover):
    """A plug-in that declares the paper it implements: that paper's readings apply to it."""

    paper = "quadrotor"


def test_readings_are_recorded_for_the_paper_scheme_only(tmp_path, monkeypatch):
    """config.json records the readings of the paper the scheme implements: Wang et al.'s for the paper scheme (as
    before), none for a baseline (registered) or a plug-in scheme (object or module:Factory), Wang et al.'s again
    for a plug-in that declares that paper."""
    from mjtestbed.experiments.registry import holes, scenario_dict
    from mjtestbed.render.painters import Painters

    monkeypatch.setattr(Painters, "draw", lambda self, result, out: [])      # figures are not the point here
    scn = mjtestbed.scenario("quadrotor-tuned", duration=0.05)
    wang = {name: h.default for name, h in holes("quadrotor").items()}

    def recorded(out, **kw):
        mjtestbed.run(scn, out=tmp_path / out, **kw)
        return json.loads((tmp_path / out / "config.json").read_text())["readings"]

    assert recorded("paper") == wang and len(wang) == 5
    assert recorded("baseline", scheme="cascaded-pid") == {}
    assert recorded("object", scheme=Hover) == {}
    assert recorded("reference", scheme=f"{__name__}:Hover") == {}
    assert recorded("declared", scheme=PaperPlugin) == wang
    # a sweep's record (from the scenario's names alone) says the same
    assert scenario_dict(mjtestbed.scenario("quadrotor-tuned", scheme="cascaded-pid"))["readings"] == {}
    assert scenario_dict(mjtestbed.scenario("uuv-s1", scheme="los-pid"))["readings"] == {}
    assert scenario_dict(mjtestbed.scenario("uuv-s1"))["readings"] == {"nn_init": "phi0", "norm": "spectral",
                                                                        "varpi": "on"}
