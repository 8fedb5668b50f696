"""``lls_sim_run run --gif``: a short, small, looping GIF of part of the run (read back with Pillow)."""
import os

import numpy as np
import pytest
from PIL import Image

os.environ.setdefault("MUJOCO_GL", "egl")

from lls_sim.cli.sim_run import main  # noqa: E402
from lls_sim.mujoco_model.video import gif_window  # noqa: E402


def gif_facts(path):
    with Image.open(path) as im:
        durations = []
        for i in range(im.n_frames):
            im.seek(i)
            durations.append(im.info["duration"])
        return im.n_frames, im.size, durations, im.info.get("loop")


def test_the_window_takes_every_kth_frame_from_the_start():
    index, fps = gif_window(n_frames=600, frames_fps=30, start=6.0, seconds=4.0, fps=10)
    assert fps == 10
    assert index[0] == 180 and index[-1] == 297 and np.all(np.diff(index) == 3) and len(index) == 40


def test_the_window_is_clipped_to_the_run_and_rejects_a_start_outside_it():
    index, fps = gif_window(n_frames=100, frames_fps=25, start=3.0, seconds=4.0, fps=12)
    assert fps == 12.5 and index[0] == 75 and index[-1] == 99
    with pytest.raises(ValueError, match="outside the run"):
        gif_window(n_frames=100, frames_fps=25, start=4.0, seconds=1.0, fps=10)
    with pytest.raises(ValueError, match="> 0"):
        gif_window(n_frames=100, frames_fps=25, start=0.0, seconds=0.0, fps=10)


def test_cli_writes_a_looping_gif_of_the_chosen_seconds(tmp_path):
    path = tmp_path / "run.gif"
    code = main(["run", "--duration", "1.2", "--gif", str(path), "--gif-start", "0.2",
                 "--gif-seconds", "0.5", "--gif-fps", "10", "--gif-width", "64"])
    assert code == 0
    n_frames, size, durations, loop = gif_facts(path)
    # 0.5 s at 10 frames/s from frames stored at 30/s: 5 frames of 100 ms, 64 x 48 px, looping
    assert n_frames == 5 and size == (64, 48)
    assert durations == [100] * 5 and loop == 0


def test_cli_refuses_a_gif_start_after_the_run(tmp_path, capsys):
    code = main(["run", "--duration", "1.0", "--gif", str(tmp_path / "x.gif"), "--gif-start", "5"])
    assert code == 2
    assert "--gif-start 5.0 s is outside the run" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()
