"""`mjtestbed render`: bad input gives exit code 2 with a message; stills; camera choice in the loop."""

import json

import imageio.v2 as imageio
import numpy as np
import pytest

from mjtestbed.cli import main


@pytest.fixture(scope="module")
def quad_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("quad") / "run"
    assert main(["run", "quadrotor-tuned", "--duration", "0.5", "--out", str(out), "--quiet", "--video", "--fps", "10",
                 "--size", "160x128", "--camera", "fixed"]) == 0
    return out


def test_in_loop_camera_choice_is_recorded(quad_run):
    m = json.loads((quad_run / "manifest.json").read_text())
    assert m["video"]["camera"] == "fixed" and m["video"]["frames"] == 5 and m["video"]["s_per_frame"] > 0


@pytest.mark.parametrize("args,message", [
    (["--camera", "nope"], "unknown camera"),
    (["--size", "161x128"], "multiples of 16"),
    (["--fps", "0"], "--fps"),
    (["--out", "x.avi"], ".mp4"),
])
def test_bad_render_options_exit_2(quad_run, tmp_path, capsys, args, message):
    args = [a if a != "x.avi" else str(tmp_path / "x.avi") for a in args]
    assert main(["render", str(quad_run), "--quiet", *args]) == 2
    assert message in capsys.readouterr().err


def test_render_of_a_directory_that_is_not_a_run_exits_2(tmp_path, capsys):
    assert main(["render", str(tmp_path), "--quiet"]) == 2
    assert "config.json" in capsys.readouterr().err


def test_still_is_a_png_of_the_requested_size(quad_run, tmp_path):
    out = tmp_path / "still.png"
    assert main(["render", str(quad_run), "--still", "0.3", "--size", "160x128", "--out", str(out)]) == 0
    img = imageio.imread(out)
    assert img.shape[:2] == (128, 160) and np.asarray(img).std() > 10


def test_render_default_output_and_other_camera(quad_run):
    assert main(["render", str(quad_run), "--camera", "chase", "--quiet"]) == 0
    mp4 = quad_run / "video-quadrotor-chase-160x128.mp4"
    reader = imageio.get_reader(str(mp4))
    frames = [f for f in reader]
    reader.close()
    assert len(frames) == 5
    assert json.loads(mp4.with_suffix(".json").read_text())["camera"] == "quadrotor/chase"
