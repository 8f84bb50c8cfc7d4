"""Long runs that must stay flat (``crane-gym soak``): memory, finiteness, clients.

A soak steps one env (PyBullet, or the fast vector env with ``num_envs`` envs) under
seeded random actions for ``steps`` env steps, resetting where episodes end, and samples
the process's resident memory; then it makes, steps and closes the env ``cycles`` times.
It reports the memory at the start, after the warm-up (the first ``WARMUP`` of the steps,
where caches and allocator pools fill), at the end (before the close) and at its highest, the growth after
the warm-up, every non-finite observation or reward seen, and the PyBullet clients left
connected after the cycles.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from crane_gym.errors import UserError

#: Share of the steps counted as warm-up.
WARMUP = 0.1
#: Highest PyBullet client id probed for connections left open.
MAX_CLIENT_ID = 4096


def rss_mb() -> float:
    """Resident memory of this process [MB] (Linux ``/proc/self/status``)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def connected_clients() -> int:
    """PyBullet physics clients connected in this process."""
    import pybullet

    return sum(pybullet.isConnected(physicsClientId=k) for k in range(MAX_CLIENT_ID))


def _make(env_id: str, num_envs: int, shield: bool) -> Any:
    import gymnasium

    import crane_gym

    if env_id in crane_gym.FAST_ENV_IDS:
        if shield:
            raise UserError("--shield: the stability shield wraps the PyBullet envs only")
        return gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    if env_id not in crane_gym.ENV_IDS:
        raise UserError(f"--env: expected one of {', '.join([*crane_gym.ENV_IDS, *crane_gym.FAST_ENV_IDS])}")
    if num_envs != 1:
        raise UserError("--num-envs: only with a fast env (the PyBullet env runs one)")
    env = gymnasium.make(env_id)
    if shield:
        from crane_gym.wrappers import StabilityShield

        env = StabilityShield(env)
    return env


def soak(
    env_id: str = "MobileBoomCrane-v0",
    steps: int = 100_000,
    num_envs: int = 1,
    shield: bool = False,
    cycles: int = 0,
    seed: int = 0,
    progress: bool = True,
) -> dict[str, Any]:
    """The soak's figures (module docstring); ``steps`` counts env steps (a vector step
    of the fast env is ``num_envs`` of them; rounded up to whole vector steps)."""
    from tqdm import tqdm

    for name, value, low in (("--steps", steps, 1), ("--num-envs", num_envs, 1), ("--cycles", cycles, 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise UserError(f"{name}: expected an integer >= {low}, got {value!r}")
    env = _make(env_id, num_envs, shield)
    vector = hasattr(env, "num_envs")
    rng = np.random.default_rng(seed)
    start = rss_mb()
    calls = -(-steps // num_envs)  # vector steps: at least ``steps`` env steps
    warm_at = max(1, int(WARMUP * calls))
    sample_every = max(1, calls // 200)
    samples: list[float] = [start]
    warm = start
    episodes = bad_obs = bad_rewards = 0
    t0 = time.perf_counter()
    obs, _ = env.reset(seed=seed)
    with tqdm(total=calls * num_envs, desc=f"soak {env_id}", unit="step", disable=not progress, leave=False) as bar:
        for k in range(calls):
            action = rng.uniform(-1.0, 1.0, (num_envs, 4) if vector else 4).astype(np.float32)
            obs, reward, terminated, truncated, _ = env.step(action)
            bad_obs += int(np.count_nonzero(~np.isfinite(obs)))
            bad_rewards += int(np.count_nonzero(~np.isfinite(reward)))
            done = np.logical_or(terminated, truncated)
            episodes += int(np.count_nonzero(done))
            if not vector and done:
                obs, _ = env.reset()
            if k + 1 == warm_at:
                warm = rss_mb()
            if k % sample_every == 0:
                samples.append(rss_mb())
                bar.update(sample_every * num_envs)
    seconds = time.perf_counter() - t0
    end = rss_mb()
    samples.append(end)
    env.close()
    out: dict[str, Any] = {
        "env": env_id,
        "shield": shield,
        "num_envs": num_envs,
        "steps": calls * num_envs,
        "episodes": episodes,
        "steps_per_s": calls * num_envs / seconds,
        "rss_start_mb": start,
        "rss_after_warmup_mb": warm,
        "rss_end_mb": end,
        "rss_max_mb": max(samples),
        "growth_after_warmup_mb": end - warm,
        "rss_after_close_mb": rss_mb(),
        "nonfinite_observations": bad_obs,
        "nonfinite_rewards": bad_rewards,
    }
    if cycles:
        out.update(_cycles(env_id, num_envs, shield, cycles, seed))
    return out


def _cycles(env_id: str, num_envs: int, shield: bool, cycles: int, seed: int) -> dict[str, Any]:
    """``cycles`` times make, reset, 10 steps, close; memory and clients around them."""
    import crane_gym

    pybullet_env = env_id in crane_gym.ENV_IDS

    def once(k: int) -> None:
        env = _make(env_id, num_envs, shield)
        env.reset(seed=seed + k)
        shape = (num_envs, 4) if hasattr(env, "num_envs") else (4,)
        for _ in range(10):
            env.step(np.zeros(shape, np.float32))
        env.close()

    warm = max(1, cycles // 10)
    for k in range(warm):
        once(k)
    before = rss_mb()
    clients_before = connected_clients() if pybullet_env else 0
    for k in range(warm, cycles):
        once(k)
    after = rss_mb()
    return {
        "cycles": cycles,
        "cycles_rss_after_warmup_mb": before,
        "cycles_rss_end_mb": after,
        "cycles_growth_after_warmup_mb": after - before,
        "clients_connected_before": clients_before,
        "clients_connected_after": connected_clients() if pybullet_env else 0,
    }
