"""MP4 (imageio-ffmpeg) or GIF of a run, rendered offscreen (``MUJOCO_GL=egl`` works here).

The runner stores ``qpos`` snapshots at the video frame rate; this module
replays them into a fresh model of the same design and renders the
``track`` camera (it follows the COM). ``render_gif`` makes the small looping
GIF at the top of the README: a few seconds of the run, fewer frames, smaller.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def _render(design, motors, frames: np.ndarray, width: int, height: int) -> list:
    """One RGB image (height x width x 3, uint8) per qpos row, from the ``track`` camera."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    from .mjcf_builder import build_model

    model = build_model(design, motors)
    data = mujoco.MjData(model)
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
    return images


def _write_gif(images: list, path: Path, fps: float) -> None:
    import imageio.v2 as imageio

    # imageio 2.38 (pillow) takes a GIF frame's duration in milliseconds; loop=0: forever
    imageio.mimsave(path, images, duration=1000.0 / fps, loop=0)


def render_video(design, motors, frames: np.ndarray, path, fps: int = 30, width: int = 640, height: int = 480) -> Path:
    """Write ``frames`` (one qpos per row) as a video; .gif writes a GIF, anything else an MP4."""
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images = _render(design, motors, frames, width, height)
    if path.suffix.lower() == ".gif":
        _write_gif(images, path, fps)
    else:
        imageio.mimsave(path, images, fps=fps, codec="libx264", quality=7, macro_block_size=1)
    return path


def gif_window(n_frames: int, frames_fps: float, start: float, seconds: float, fps: float):
    """Indices of the stored frames a GIF shows, and its frame rate.

    ``seconds`` of robot time from ``start`` (clipped to the run), every k-th
    stored frame with k = round(frames_fps / fps), so the GIF plays at
    frames_fps / k frames per second, in real time.
    """
    if seconds <= 0 or fps <= 0 or frames_fps <= 0:
        raise ValueError("the GIF's seconds and frame rates must be > 0")
    first = int(round(start * frames_fps))
    if not 0 <= first < n_frames:
        raise ValueError(f"the GIF starts at {start} s, outside the run's {n_frames / frames_fps:.1f} s")
    k = max(1, int(round(frames_fps / fps)))
    stop = min(n_frames, first + int(round(seconds * frames_fps)))
    return np.arange(first, stop, k), frames_fps / k


def render_gif(design, motors, frames: np.ndarray, frames_fps: float, path, start: float = 6.0,
               seconds: float = 4.0, fps: float = 10.0, width: int = 480, height: int = 360) -> Path:
    """A small looping GIF: ``seconds`` of the run from ``start``, at about ``fps``, width x height."""
    index, gif_fps = gif_window(len(frames), frames_fps, start, seconds, fps)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _write_gif(_render(design, motors, frames[index], width, height), path, gif_fps)
    return path
