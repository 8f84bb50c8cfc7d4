"""Recording an episode of a policy as an animated GIF (Pillow) or MP4 (needs ffmpeg)."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import gymnasium
import numpy as np

Policy = Callable[[np.ndarray], np.ndarray]


def load_policy(spec: str, env: gymnasium.Env, seed: int) -> Policy:
    """``random`` (seeded), ``aggressive`` (:class:`~crane_gym.policies.AggressivePolicy`),
    or ``model:PATH`` (a stable-baselines3 PPO zip; loading unpickles it, so only load
    models from sources you trust)."""
    if spec == "random":
        env.action_space.seed(seed)
        return lambda obs: env.action_space.sample()
    if spec == "aggressive":
        from crane_gym.policies import AggressivePolicy

        return AggressivePolicy.for_env(env)
    if spec.startswith("model:"):
        path = Path(spec.removeprefix("model:"))
        if not path.exists():
            raise ValueError(f"--policy: no model file {path}")
        from stable_baselines3 import PPO

        model = PPO.load(path, device="cpu")
        return lambda obs: model.predict(obs, deterministic=True)[0]
    raise ValueError(f"--policy: expected 'random', 'aggressive' or 'model:PATH', got {spec!r}")


def record(env_id: str, policy_spec: str, out: Path, seed: int, max_steps: int, width: int, height: int) -> dict:
    """Play one episode with ``render_mode="rgb_array"`` and write its frames to ``out``."""
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out: expected a .gif or .mp4 file, got {out.name!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("--out: writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    env = gymnasium.make(env_id, render_mode="rgb_array", width=width, height=height)
    policy = load_policy(policy_spec, env, seed)
    obs, info = env.reset(seed=seed)
    frames, total, steps = [env.render()], 0.0, 0
    terminated = truncated = False
    while not (terminated or truncated) and steps < max_steps:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        frames.append(env.render())
        total += float(reward)
        steps += 1
    fps = env.metadata["render_fps"]
    env.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    write_frames(frames, out, fps)
    return {
        "out": str(out),
        "steps": steps,
        "return": total,
        "end": info.get("termination_reason", "time limit" if truncated else "max steps"),
    }


def write_frames(frames: list[np.ndarray], out: Path, fps: int) -> None:
    """Frames (RGB arrays) as an animated GIF (Pillow) or an MP4 (ffmpeg)."""
    if out.suffix.lower() == ".gif":
        from PIL import Image

        images = [Image.fromarray(f) for f in frames]
        images[0].save(out, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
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
