"""In-loop offscreen video of the quadrotor (EGL; Mesa llvmpipe without a GPU)."""

import json

import imageio.v2 as imageio
import numpy as np

from mjtestbed.cli import main


def test_run_with_video_writes_a_decodable_mp4(tmp_path):
    out = tmp_path / "run"
    rc = main(["run", "quadrotor-tuned", "--duration", "1.0", "--fps", "10", "--size", "320x240", "--out", str(out),
               "--video", "--quiet"])
    assert rc == 0
    reader = imageio.get_reader(str(out / "video.mp4"))
    frames = [f for f in reader]
    reader.close()
    assert len(frames) == 10
    assert frames[0].shape == (240, 320, 3)
    for f in frames:
        assert f.std() > 10                    # not blank
    diffs = [np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(frames[:-1], frames[1:])]
    assert min(diffs) > 0.1                    # consecutive frames differ (the vehicle moves, the clock runs)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["video"]["frames"] == 10
    assert "renderer" in manifest["gl"]
