"""Shielded against unshielded: the same policy on the same seeds (``crane-gym shield-eval``)."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from crane_gym.recording import load_policy
from crane_gym.wrappers.shield import DEFAULT_THRESHOLD_DEG, StabilityShield


def run_arm(
    env_id: str,
    policy: str,
    episodes: int,
    env_kwargs: dict[str, Any],
    shielded: bool,
    threshold_deg: float,
    seed: int,
    bar: Any,
) -> dict[str, Any]:
    """Episodes on seeds ``seed .. seed + episodes - 1``; tip-overs, successes, times."""
    env = gymnasium.make(env_id, **env_kwargs)
    if shielded:
        env = StabilityShield(env, threshold_deg)
    act = load_policy(policy, env, seed)
    tipovers = successes = steps = interventions = infeasible = 0
    times = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        done, n = False, 0
        while not done:
            obs, _, terminated, truncated, info = env.step(act(obs))
            n += 1
            if shielded:
                interventions += info["shield"]["intervened"]
                infeasible += info["shield"]["infeasible"]
            done = terminated or truncated
        tipovers += info.get("termination_reason") == "bucking"
        if info.get("termination_reason") == "delivered":
            successes += 1
            times.append(n * env.unwrapped.dt)
        steps += n
        bar.update()
    env.close()
    out = {
        "episodes": episodes,
        "tipovers": tipovers,
        "successes": successes,
        "mean_time_s": float(np.mean(times)) if times else None,
    }
    if shielded:
        out.update(
            interventions_per_step=interventions / steps, infeasible_steps=infeasible, threshold_deg=threshold_deg
        )
    return out


def shield_eval(
    env_id: str,
    policy: str,
    episodes: int,
    env_kwargs: dict[str, Any],
    threshold_deg: float = DEFAULT_THRESHOLD_DEG,
    seed: int = 0,
    progress: bool = True,
) -> dict[str, Any]:
    from tqdm import tqdm

    with tqdm(total=2 * episodes, desc="shield-eval", unit="episode", disable=not progress, leave=False) as bar:
        return {
            "unshielded": run_arm(env_id, policy, episodes, env_kwargs, False, threshold_deg, seed, bar),
            "shielded": run_arm(env_id, policy, episodes, env_kwargs, True, threshold_deg, seed, bar),
        }
