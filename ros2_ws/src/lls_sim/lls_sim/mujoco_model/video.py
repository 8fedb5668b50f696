"""MP4 (imageio-ffmpeg) or GIF of a run, rendered offscreen (``MUJOCO_GL=egl`` works here).

The runner stores ``qpos`` snapshots at the video frame rate; this module
replays them into a fresh model of the same design and renders the
``track`` camera (it follows the COM).
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def render_video(design, motors, frames: np.ndarray, path, fps: int = 30, width: int = 640, height: int = 480) -> Path:
    """Write ``frames`` (one qpos per row) as a video; .gif writes a GIF, anything else an MP4."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import imageio.v2 as imageio
    import mujoco

    from .mjcf_builder import build_model

    model = build_model(design, motors)
    data = mujoco.MjData(model)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    renderer = mujoco.Renderer(model, height, width)
    try:
        images = []
        for q in frames:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera="track")
            images.append(renderer.render().copy())
    finally:
        renderer.close()
    if path.suffix.lower() == ".gif":
        imageio.mimsave(path, images, duration=1.0 / fps)
    else:
        imageio.mimsave(path, images, fps=fps, codec="libx264", quality=7, macro_block_size=1)
    return path
