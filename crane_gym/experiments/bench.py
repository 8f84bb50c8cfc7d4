"""Speed figures (``crane-gym bench``): best of ``repeat`` timings, printed, never asserted."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.params import PENDULUMS, CraneParams
from crane_gym.sim import Command
from crane_gym.stability import StabilityModel, Straight, max_payload

#: Physics steps per control step in ``bench sim`` (the environment's default frame skip).
FRAME_SKIP = 10


def _best(fn: Callable[[], Any], number: int, repeat: int) -> float:
    """Seconds per call, best of ``repeat`` runs of ``number`` calls."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def _bench_margin(model: StabilityModel, states: int, repeat: int) -> dict[str, float]:
    rng = np.random.default_rng(0)
    alpha, beta = rng.uniform(0, 1.4, states), rng.uniform(-np.pi, np.pi, states)
    m_p, phi, theta = rng.uniform(0, 3, states), rng.uniform(-0.3, 0.3, states), rng.uniform(-0.3, 0.3, states)
    one = (float(alpha[0]), float(beta[0]), float(m_p[0]), float(phi[0]), float(theta[0]))
    return {
        "scalar_us": 1e6 * _best(lambda: model.margin_scalar(*one), 20_000, repeat),
        "numpy_one_state_us": 1e6 * _best(lambda: model.margin(*one), 2_000, repeat),
        "batched_us_per_state": 1e6 * _best(lambda: model.margin(alpha, beta, m_p, phi, theta), 5, repeat) / states,
    }


def bench_stability(states: int, repeat: int) -> dict[str, Any]:
    """Margin cost: one state in plain floats, one state through numpy, a batch."""
    out: dict[str, Any] = {"states": states}
    for pendulum in PENDULUMS:
        out[pendulum] = _bench_margin(StabilityModel(CraneParams(pendulum=pendulum)), states, repeat)
    model = StabilityModel(CraneParams())
    betas = np.radians(np.arange(0.0, 360.0, 1.0))
    out["max_payload_chart_360_ms"] = 1e3 * _best(lambda: max_payload(model, 0.5, betas, Straight(1.0)), 3, repeat)
    return out


def _bench_one_sim(sim: Any, cmd: Any, steps: int, repeat: int) -> dict[str, float]:
    """Each timed run starts from the same rest pose (boom over the rear, light payload),
    so the gentle command never tips the crane however long the run."""

    def timed(run: Callable[[], Any]) -> float:
        best = math.inf
        for _ in range(repeat):
            sim.reset(0.5, math.pi, payload_mass=0.5, phi=0.1)
            t0 = time.perf_counter()
            run()
            best = min(best, time.perf_counter() - t0)
        return best

    raw = timed(lambda: sim.step(cmd, steps, check_contacts=False)) / steps
    checked = timed(lambda: sim.step(cmd, steps)) / steps
    n_control = max(1, steps // FRAME_SKIP)

    def control_steps() -> None:
        for _ in range(n_control):
            sim.step(cmd, FRAME_SKIP)
            sim.margin(sim.state())

    control = timed(control_steps) / n_control
    readout = _best(sim.state, 2_000, repeat)
    state = sim.state()
    margin = _best(lambda: sim.margin(state), 2_000, repeat)
    return {
        "physics_steps_per_s": 1.0 / raw,
        "physics_steps_per_s_contact_check": 1.0 / checked,
        "readout_us": 1e6 * readout,
        "margin_of_state_us": 1e6 * margin,
        "control_steps_per_s": 1.0 / control,
        "control_step_over_raw_physics": control / (FRAME_SKIP * raw),
    }


def bench_sim(steps: int, repeat: int) -> dict[str, Any]:
    """Physics rate, readout and margin cost, and a control step of ``FRAME_SKIP``
    substeps with readout and margin against the same substeps alone."""
    from crane_gym.sim import CraneSim

    out: dict[str, Any] = {"frame_skip": FRAME_SKIP}
    for pendulum in PENDULUMS:
        with CraneSim(CraneParams(pendulum=pendulum)) as sim:
            out["physics_rate_hz"] = 1.0 / sim.config.dt
            out[pendulum] = _bench_one_sim(sim, Command(0.3, 0.05, 0.2, 0.05), steps, repeat)
    return out


def _env_rate(env: Any, actions: np.ndarray, repeat: int) -> tuple[float, float]:
    """Steps/s over ``actions`` (resets included) and the shield's interventions per step."""
    counts = {"steps": 0, "interventions": 0}

    def run_env() -> None:
        env.reset(seed=0)
        for a in actions:
            _, _, terminated, truncated, info = env.step(a)
            counts["steps"] += 1
            counts["interventions"] += bool(info.get("shield", {}).get("intervened"))
            if terminated or truncated:
                env.reset()

    return len(actions) / _best(run_env, 1, repeat), counts["interventions"] / counts["steps"]


def _bench_one_env(env_id: str, steps: int, repeat: int, shield: bool) -> dict[str, float]:
    import gymnasium

    env = gymnasium.make(env_id)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps, 4)).astype(np.float32)  # drawn outside the timing
    env_rate, _ = _env_rate(env, actions, repeat)
    shielded = {}
    if shield:
        from crane_gym.experiments.shield import UNNAMED_BACKUPS
        from crane_gym.wrappers import StabilityShield

        shielded_env = StabilityShield(gymnasium.make(env_id))
        shielded_rate, interventions = _env_rate(shielded_env, actions, repeat)
        # the prediction alone, from the state the run ended in: one action (every step)
        # and the 81-action grid (the second stage of a search)
        state, mass = shielded_env.unwrapped.crane_state(), shielded_env.unwrapped.payload_mass
        predict, grid = shielded_env.shield.predict, actions[:81]
        without = StabilityShield(gymnasium.make(env_id), pushes=False)
        without_rate, _ = _env_rate(without, actions, repeat)
        without.close()
        old = StabilityShield(gymnasium.make(env_id), backups=UNNAMED_BACKUPS)
        old_rate, old_interventions = _env_rate(old, actions, repeat)
        old.close()
        shielded = {
            "shielded_env_steps_per_s": shielded_rate,
            "shield_overhead_of_env_step": env_rate / shielded_rate - 1.0,
            # the same shield without its held pushes (``pushes``), timed in this run
            "shielded_env_steps_per_s_without_pushes": without_rate,
            "shield_overhead_of_env_step_without_pushes": env_rate / without_rate - 1.0,
            # the same shield with half and full braking only (the default before the quarter brake)
            "shielded_env_steps_per_s_half_full": old_rate,
            "shield_overhead_of_env_step_half_full": env_rate / old_rate - 1.0,
            "shield_interventions_per_step_half_full": old_interventions,
            "shield_interventions_per_step": interventions,
            "shield_predict_one_action_us": 1e6 * _best(lambda: predict(state, mass, actions[0]), 20, repeat),
            "shield_predict_81_actions_us": 1e6 * _best(lambda: predict(state, mass, grid), 5, repeat),
        }
        shielded_env.close()
    frame_skip, sim = env.unwrapped.frame_skip, env.unwrapped.sim
    sim.reset(0.5, math.pi, payload_mass=0.5)
    raw = _best(lambda: [sim.client.stepSimulation() for _ in range(steps)], 1, repeat) / steps  # bare PyBullet
    env.close()
    vec = gymnasium.make_vec(env_id, num_envs=2, vectorization_mode="async")
    vec.reset(seed=0)
    half = max(1, steps // 2)
    pairs = actions[: 2 * half].reshape(half, 2, 4) if steps >= 2 else np.zeros((1, 2, 4), np.float32)
    vec_rate = 2 * half / _best(lambda: [vec.step(a) for a in pairs], 1, repeat)
    vec.close()
    return {
        "env_steps_per_s": env_rate,
        "async_2_envs_steps_per_s": vec_rate,
        "raw_physics_steps_per_s": 1.0 / raw,
        "env_rate_over_physics_rate_per_frame_skip": env_rate * frame_skip * raw,
        **shielded,
    }


def bench_env(steps: int, repeat: int, shield: bool = False) -> dict[str, Any]:
    """Env steps/s (random actions, resets included): one env, and two in subprocesses
    (gymnasium's AsyncVectorEnv), beside the raw physics rate of the same crane; with
    ``shield`` also through :class:`~crane_gym.wrappers.StabilityShield`."""
    import crane_gym

    return {env_id: _bench_one_env(env_id, steps, repeat, shield) for env_id in crane_gym.ENV_IDS}


def _fast_rate(
    env_id: str, num_envs: int, steps: int, repeat: int, shield: bool = False, all_at_once: bool = False
) -> float:
    """Env steps/s of the fast vector env under random actions (autoresets included);
    with ``shield``, through :class:`~crane_gym.wrappers.VectorStabilityShield`
    (``all_at_once``: its search predicting every candidate at once, ``search_first``)."""
    import gymnasium

    from crane_gym.wrappers import VectorStabilityShield

    envs = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    if shield:
        envs = VectorStabilityShield(envs)
        if all_at_once:
            envs.shield.search_first = None
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps, num_envs, 4)).astype(np.float32)
    envs.reset(seed=0)

    def run_steps() -> None:
        for a in actions:
            envs.step(a)

    rate = num_envs * steps / _best(run_steps, 1, repeat)
    envs.close()
    return rate


def _pybullet_rate(env_id: str, steps: int, repeat: int) -> float:
    import gymnasium

    env = gymnasium.make(env_id)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps, 4)).astype(np.float32)
    rate, _ = _env_rate(env, actions, repeat)
    env.close()
    return rate


def _ppo_fps(env_id: str, num_envs: int, steps: int) -> dict[str, Any]:
    """SB3 PPO training samples/s on the fast env through the adapter, 2 torch threads,
    with few epochs and large batches (the learner's update is the ceiling otherwise)."""
    import gymnasium
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from crane_gym.wrappers.sb3_vec_env import SB3VecEnvAdapter

    torch.set_num_threads(2)
    settings = {"n_steps": 64, "batch_size": 8192, "n_epochs": 2}
    envs = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset=False)
    venv = VecNormalize(VecMonitor(SB3VecEnvAdapter(envs)))
    model = PPO("MlpPolicy", venv, device="cpu", seed=0, verbose=0, **settings)
    model.learn(settings["n_steps"] * num_envs)  # warm-up: first rollout and update
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    fps = steps / (time.perf_counter() - t0)
    venv.close()
    return {"ppo_train_fps": fps, "ppo_torch_threads": 2, **{f"ppo_{k}": v for k, v in settings.items()}}


def bench_fast(steps: int, repeat: int, num_envs: int, ppo_steps: int = 0, shield: bool = False) -> dict[str, Any]:
    """The fast vector env's steps/s at ``num_envs`` envs beside the PyBullet env's,
    same run, random actions; the ratio; per pendulum (the top-level keys: single).
    Both run in this one process, on one core (the fast env's hot path is elementwise
    numpy, no threads). With ``ppo_steps``, PPO's training fps on the fast env; with
    ``shield``, the fast env's steps/s through the batched shield and its overhead."""
    import crane_gym

    out: dict[str, Any] = {"num_envs": num_envs}
    pybullet_ids = {kwargs.get("pendulum", "single"): env_id for env_id, kwargs in crane_gym.ENV_IDS.items()}
    for fast_id, kwargs in crane_gym.FAST_ENV_IDS.items():
        pendulum = kwargs.get("pendulum", "single")
        fast = _fast_rate(fast_id, num_envs, steps, repeat)
        slow = _pybullet_rate(pybullet_ids[pendulum], 480, repeat)
        out[pendulum] = {
            "fast_env_steps_per_s": fast,
            "pybullet_env_steps_per_s": slow,
            "ratio": fast / slow,
        }
        if shield:
            shielded = _fast_rate(fast_id, num_envs, steps, repeat, shield=True)
            out[pendulum]["shielded_fast_env_steps_per_s"] = shielded
            out[pendulum]["shield_overhead_of_env_step"] = fast / shielded - 1.0
            # the same shield's search without its tiers (``search_first``), timed in this run
            every = _fast_rate(fast_id, num_envs, steps, repeat, shield=True, all_at_once=True)
            out[pendulum]["shielded_fast_env_steps_per_s_all_at_once"] = every
            out[pendulum]["shield_overhead_of_env_step_all_at_once"] = fast / every - 1.0
    out.update(out["single"])
    if ppo_steps:
        out.update(_ppo_fps(next(iter(crane_gym.FAST_ENV_IDS)), num_envs, ppo_steps))
    return out


def run(
    target: str, states: int, repeat: int, shield: bool = False, num_envs: int = 1024, ppo_steps: int = 0
) -> dict[str, Any]:
    if states < 1 or repeat < 1:
        raise UserError(f"--states and --repeat must be at least 1, got {states} and {repeat}")
    if num_envs < 1 or ppo_steps < 0:
        raise UserError(f"--num-envs must be at least 1 and --ppo-steps not negative, got {num_envs}, {ppo_steps}")
    if target == "stability":
        return bench_stability(states, repeat)
    if target == "sim":
        return bench_sim(states, repeat)
    if target == "env":
        return bench_env(states, repeat, shield)
    if target == "fast":
        return bench_fast(states, repeat, num_envs, ppo_steps, shield)
    raise ValueError(f"unknown bench target {target!r}")


def format_results(results: dict[str, Any]) -> str:
    lines = []
    for key, value in results.items():
        if isinstance(value, dict):
            lines += [f"{key}:"] + [f"  {k:24s} {v:10.3f}" for k, v in value.items()]
        else:
            lines.append(f"{key:26s} {value:10.3f}" if isinstance(value, float) else f"{key:26s} {value}")
    return "\n".join(lines)
