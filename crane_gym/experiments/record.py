"""Recording an episode of a policy as an animated GIF (Pillow) or MP4 (needs ffmpeg)."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.experiments.policies import make
from crane_gym.experiments.rollout import play
from crane_gym.fileio import atomic


def record(
    policy: str,
    out: Path,
    seed: int,
    max_steps: int,
    width: int,
    height: int,
    pendulum: str | None = None,
    shield_n: float | None = None,
) -> dict[str, Any]:
    """Play one episode of ``policy`` (a spec of :mod:`crane_gym.experiments.policies`)
    with ``render_mode="rgb_array"``, at most ``max_steps`` steps, and write its frames to
    ``out``; the episode record with ``out`` added."""
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise UserError(f"--out: expected a .gif or .mp4 file, got {out.name!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise UserError("--out: writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    env, act = make(policy, pendulum, shield_n, {"render_mode": "rgb_array", "width": width, "height": height}, seed)
    frames: list[np.ndarray] = []
    try:
        episode = play(env, act, seed, frames, max_steps)
        fps = env.metadata["render_fps"]
    finally:
        env.close()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_frames(frames, out, fps)
    except OSError as exc:
        raise UserError(f"--out: cannot write {out} ({exc.strerror or exc})") from exc
    return {"out": str(out), **episode.as_dict()}


def write_frames(frames: list[np.ndarray], out: Path, fps: int) -> None:
    """Frames (RGB arrays) as an animated GIF (Pillow) or an MP4 (ffmpeg)."""
    if out.suffix.lower() == ".gif":
        from PIL import Image

        images = [Image.fromarray(f) for f in frames]
        with atomic(out) as tmp:
            images[0].save(tmp, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
        return
    from matplotlib.animation import FFMpegWriter
    from matplotlib.figure import Figure

    fig = Figure(figsize=(frames[0].shape[1] / 100, frames[0].shape[0] / 100), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    image = ax.imshow(frames[0])
    writer = FFMpegWriter(fps=fps)
    with writer.saving(fig, str(out), dpi=100):
        for frame in frames:
            image.set_data(frame)
            writer.grab_frame()
