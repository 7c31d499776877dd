"""Nothing is overwritten or lost silently: existing outputs are kept (exit 2), interrupts exit 130 with one line and
leave no partial directory, an unreachable scheduler fails fast and leaves the directory as it was; the CLI explains
itself (help lines, examples, abbreviations) and accepts the documented spellings."""

import argparse
import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mjtestbed.cli import build_parser, main
from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.scenario import apply_overrides

ROOT = Path(__file__).resolve().parents[1]


def snapshot(d: Path) -> dict:
    return {p.relative_to(d): (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.fixture
def existing(tmp_path):
    d = tmp_path / "old"
    d.mkdir()
    (d / "config.json").write_text('{"name": "another scenario"}\n')
    (d / "metrics.json").write_text("{}\n")
    return d


@pytest.mark.parametrize("argv", [
    ["run", "quadrotor-tuned", "--plant", "analytic", "--duration", "0.05", "--quiet"],
    ["crosscheck", "uuv", "--no-closed-loop", "--open-loop-duration", "0.05"],
])
def test_out_onto_an_existing_directory_exits_2_and_leaves_it_byte_identical(argv, existing, capsys):
    before = snapshot(existing)
    assert main(argv + ["--out", str(existing)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert snapshot(existing) == before and sorted(p.name for p in existing.parent.iterdir()) == ["old"]


def test_force_replaces_an_existing_run(existing):
    assert main(["run", "quadrotor-tuned", "--plant", "analytic", "--duration", "0.05", "--quiet", "--out",
                 str(existing), "--force"]) == 0
    assert (existing / "timeseries.npz").is_file() and '"quadrotor-tuned"' in (existing / "config.json").read_text()


def _cli(*args) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "mjtestbed.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_run_exits_130_with_one_line_and_leaves_nothing(tmp_path, sig):
    out = tmp_path / "run"
    proc = _cli("run", "quadrotor-tuned", "--plant", "analytic", "--duration", "600", "--out", str(out), "--quiet")
    deadline = time.monotonic() + 120
    while not any(p.name.startswith(".run.partial") for p in tmp_path.iterdir()):   # inside the loop
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.1)
    time.sleep(0.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert err.strip() == "interrupted; nothing written" and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("exists", [True, False])
def test_an_unreachable_scheduler_fails_fast_and_leaves_the_directory_as_it_was(tmp_path, capsys, exists):
    pytest.importorskip("distributed")
    out = tmp_path / "sweep"
    if exists:
        out.mkdir()
    t0 = time.monotonic()
    rc = main(["sweep", "quadrotor-tuned", "--plant", "analytic", "--samples", "2", "--duration", "0.05", "--quiet",
               "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "2", "--out", str(out)])
    assert rc == 2 and time.monotonic() - t0 < 10
    assert "cannot connect within 2 s" in capsys.readouterr().err
    assert (list(out.iterdir()) == []) if exists else not out.exists()


def test_a_scalar_set_on_a_vector_field_broadcasts():
    scn = apply_overrides(get_scenario("quadrotor"), ["scheme_params.sigma=0.05"])
    assert scn.scheme_params.sigma == (0.05,) * 6
    with pytest.raises(ConfigError, match="expected 6 values"):
        apply_overrides(get_scenario("quadrotor"), ["scheme_params.sigma=0.05,0.1"])


def test_analytic_and_fossen_name_the_same_uuv_twin():
    a = dataclasses.replace(get_scenario("uuv-s1"), plant="analytic")
    assert a.plant == "fossen" and a == dataclasses.replace(get_scenario("uuv-s1"), plant="fossen")
    with pytest.raises(ConfigError, match="not available"):
        dataclasses.replace(get_scenario("quadrotor"), plant="fossen")


def test_real_time_factor_counts_the_loop_and_a_short_run_warns(capsys):
    from mjtestbed.experiments.metrics import compute_metrics
    from mjtestbed.experiments.runner import simulate

    scn = dataclasses.replace(get_scenario("quadrotor-tuned"), plant="analytic", duration=0.1)
    res = simulate(scn, frame_callback=lambda *a: time.sleep(0.05), frame_dt=0.01)
    assert res.callback_s >= 0.5 and res.wall_time_s < res.callback_s
    m = compute_metrics(res)
    assert res.timed_s == pytest.approx(0.1 - scn.dt)        # the first tick, loading the kernels, is set-up
    assert m["real_time_factor"] == pytest.approx(res.timed_s / res.wall_time_s)
    assert m["warnings"] and "transient" in m["warnings"][0]


def _subparsers(parser):
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_every_option_has_help_and_every_command_shows_examples():
    parser = build_parser()
    assert "COMMAND_MODULES" not in parser.format_help() and "examples:" in parser.format_help()
    for name, sub in _subparsers(parser).items():
        missing = [a.dest for a in sub._actions if not a.help]
        assert not missing, f"{name}: options without help: {missing}"
        examples = sub.epilog.split("examples:")[-1].strip().splitlines()
        assert 2 <= len(examples) <= 3 and all(e.strip().startswith("mjtestbed ") for e in examples), name


def test_list_spells_out_its_abbreviations(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    legend = out.split("abbreviations:")[1]
    for abbr in ("TP", "RS", "ZYK", "PYw"):
        assert f"\n  {abbr} " in legend


@pytest.mark.slow
def test_an_interrupted_sweep_keeps_its_finished_samples_and_says_how_many(tmp_path):
    out = tmp_path / "sweep"
    proc = _cli("sweep", "quadrotor-tuned", "--plant", "analytic", "--samples", "200", "--duration", "0.2",
                "--workers", "1", "--quiet", "--out", str(out))
    deadline = time.monotonic() + 180
    while not (out / "samples").is_dir() or not any((out / "samples").glob("*/sample.json")):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    kept = len(list((out / "samples").glob("*/sample.json")))
    assert proc.returncode == 130 and "Traceback" not in err
    assert err.strip().splitlines()[-1] == f"sweep interrupted; {kept} samples kept, rerun to resume"
    assert not [p for p in (out / "samples").iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_an_interrupt_whose_raise_was_swallowed_still_stops_the_run_and_leaves_nothing(tmp_path, plant):
    """A signal's KeyboardInterrupt raised inside a ctypes callback (through which llvmlite hands numba its cached
    kernels) is lost there, as a SIGTERM run that exited 0 suggested; the handler's flag makes the loop raise it
    again at its next check, so the run directory is never written. The compiled loop (analytic) and the Python loop
    (a frame callback) both check."""
    from mjtestbed.errors import INTERRUPTED
    from mjtestbed.experiments.registry import get_scenario
    from mjtestbed.experiments.runner import simulate
    from mjtestbed.experiments.scenario import apply_overrides
    from mjtestbed.studies.execute import run_to_directory

    scn = apply_overrides(get_scenario("quadrotor-tuned"), ["duration=0.2", f"plant={plant}"])
    INTERRUPTED.set()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_to_directory(scn, tmp_path / "run")
        with pytest.raises(KeyboardInterrupt):
            simulate(scn, frame_callback=lambda *a: None, frame_dt=0.1)
    finally:
        INTERRUPTED.clear()
    assert list(tmp_path.iterdir()) == []
