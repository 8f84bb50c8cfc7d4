"""MobileBoomCraneFast-v0: the delivery task on the batched reduced-order crane model."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from crane_gym.dynamics import ReducedCrane, far_wheel_reserves
from crane_gym.envs.common import (
    OBS_BOUND,
    PHYSICS_DT,
    EnvArgs,
    check_action,
    encode_observation,
    observation_names,
)
from crane_gym.errors import UserError
from crane_gym.stability import StabilityModel
from crane_gym.stability.geometry import boom_tip
from crane_gym.tasks import DeliveryTask, Step, check_options, swing_measures

#: Control steps per episode when the env truncates itself (the registered time limit).
DEFAULT_MAX_EPISODE_STEPS = 720


class MobileBoomCraneFastVecEnv(VectorEnv):
    """N deliveries at once on the reduced-order crane: ``MobileBoomCrane-v0`` without PyBullet.

    ## Description
    The task, spaces, reward, success, cost, start distribution and arguments of
    :class:`~crane_gym.envs.MobileBoomCraneEnv` (its docstring is the spec of each),
    simulated by :class:`~crane_gym.dynamics.ReducedCrane` for all N envs in one batch of
    numpy operations: the specified motion exactly as in the PyBullet sim, the nonlinear
    single or double pendulum (RK4), the cart's heave, pitch and roll on its push-only
    tyre springs, wheel loads from the D'Alembert wrench of every body, at the
    simulation's 1/240 s substep. What it leaves out and how closely it agrees with
    PyBullet: ``crane_gym/dynamics/model.py`` and ``results/fast/``. A state that blows up
    (not finite) raises ``FloatingPointError`` naming the env.

    ## Spaces
    ``single_action_space`` ``Box(-1, 1, (4,), float32)`` and ``single_observation_space``
    ``Box(-10, 10, (n,), float32)`` with the entries of ``observation_names``, both as in
    ``MobileBoomCrane-v0``; ``action_space`` and ``observation_space`` are their batches
    (N, 4) and (N, n). A wrong action shape raises ``ValueError`` naming the expected
    one; a NaN or inf action raises ``ValueError`` naming the env index.

    ## Episode end and autoreset
    Terminated on bucking (``termination_reason`` "bucking": fewer than three loaded
    wheels at any substep), delivery ("delivered") or, with ``terminate_on_wheel_lift``,
    a wheel lift ("wheel_lift"); truncated after ``max_episode_steps`` control steps
    (720 = 30 s; None: never). Gymnasium 1.x next-step autoreset
    (``metadata["autoreset_mode"]``): the ``step`` after an env's episode ended resets
    that env, ignores its action and returns its first observation with reward 0 and
    neither terminated nor truncated; the step that ends an episode returns its last
    observation. ``autoreset=False`` turns this off (the single-env wrapper).

    ## Info
    A dict of arrays with a leading axis of N: the keys of ``MobileBoomCrane-v0``'s info
    (``margin_deg``, ``wheel_forces`` (N, 4), ``wheel_lift``, ``is_success``,
    ``distance``, ``payload_mass``, ``target`` (N, 2); after a step also
    ``action_clipped``, ``reward_<name>``, ``cost`` and its parts) and
    ``termination_reason`` (a str per env, "" where the episode goes on) with its mask
    ``_termination_reason``.

    ## Seeding and reset options
    ``reset(seed=s)`` seeds env i with ``s + i`` (a list seeds each env), each drawing
    from its own generator exactly as ``MobileBoomCrane-v0`` does from ``np_random``, so
    env i starts in the pose the PyBullet env draws for seed ``s + i``. ``options`` takes
    the PyBullet env's keys (``payload_mass``, ``alpha``, ``beta``, ``heading``, each a
    number or one per env; ``target``, (x, y) or (N, 2)) and Gymnasium's ``reset_mask``
    (N booleans: reset only those envs; the others keep their state, and the returned
    observation and info cover all).

    ## Arguments
    ``num_envs`` (N, 1), ``max_episode_steps`` (720), ``autoreset`` (True),
    ``tyre_springs`` (True; False: quasi-static wheel loads), ``swing_stride`` (2: the
    swing and the wrench every second 1/240 s substep; larger is faster and coarser, see
    ``results/fast/``), and every argument of
    ``MobileBoomCrane-v0`` but the rendering ones: ``pendulum``, ``payload_mass_range``,
    ``target_distance_range``, ``crane``, ``frame_skip``, ``limits``, ``reward_weights``,
    ``success``, ``start_luff_range``, ``start_margin_deg``, ``start_reserve_n``,
    ``cost_margin_deg``, ``terminate_on_wheel_lift``.

    >>> import gymnasium, crane_gym
    >>> envs = gymnasium.make_vec("MobileBoomCraneFast-v0", num_envs=8, vectorization_mode="vector_entry_point")
    >>> obs, info = envs.reset(seed=0)
    >>> obs.shape, info["payload_mass"].shape
    ((8, 18), (8,))
    >>> obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    >>> reward.shape, terminated.dtype
    ((8,), dtype('bool'))
    """

    metadata: ClassVar[dict[str, Any]] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
        autoreset: bool = True,
        tyre_springs: bool = True,
        swing_stride: int = 2,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise UserError(f"num_envs: expected a positive integer, got {num_envs!r}")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, int) or max_episode_steps < 1
        ):
            raise UserError(f"max_episode_steps: expected a positive integer or None, got {max_episode_steps!r}")
        args = EnvArgs.parse(**kwargs)
        self.num_envs, self.max_episode_steps, self.autoreset = num_envs, max_episode_steps, bool(autoreset)
        mode = AutoresetMode.NEXT_STEP if self.autoreset else AutoresetMode.DISABLED
        self.metadata = {**self.metadata, "autoreset_mode": mode, "render_fps": round(1.0 / args.dt)}
        self.params, self.limits, self.frame_skip, self.dt = args.params, args.limits, args.frame_skip, args.dt
        self.payload_mass_range, self.target_distance_range = args.payload_mass_range, args.target_distance_range
        self.start, self.terminate_on_wheel_lift = args.start, args.terminate_on_wheel_lift
        self.model = StabilityModel(self.params)
        self.crane = ReducedCrane(
            self.params,
            self.limits.drive_limits(PHYSICS_DT),
            self.limits.steer_max,
            num_envs,
            tyre_springs,
            swing_stride,
        )
        self.task = DeliveryTask(
            args.target_distance_range, args.reward_weights, args.success, args.cost_margin, self.dt, (num_envs,)
        )
        self.observation_names: tuple[str, ...] = observation_names(self.params.is_double)
        n = len(self.observation_names)
        self.single_observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._scale = self.limits.scale
        self._rngs: list[np.random.Generator] = [seeding.np_random()[0] for _ in range(num_envs)]
        self._steps = np.zeros(num_envs, dtype=np.int64)
        self._done = np.zeros(num_envs, dtype=bool)
        self._started = False

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        options = dict(options or {})
        mask = np.asarray(options.pop("reset_mask", np.ones(n, dtype=bool)))
        if mask.shape != (n,) or mask.dtype != bool:
            raise UserError(f"options['reset_mask']: expected {n} booleans, got shape {mask.shape} of {mask.dtype}")
        if not self._started and not mask.all():
            raise UserError("options['reset_mask']: the first reset must reset every env")
        if seed is None or isinstance(seed, int):
            seeds = [None if seed is None else seed + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise UserError(f"seed: expected an int, None or {n} seeds, got {len(seeds)}")
        idx = np.flatnonzero(mask)
        if seed is not None or not self._started:
            for i in idx:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        per_env = self._per_env_options(check_options(options))
        self._reset_envs(idx, [per_env[i] for i in idx])
        self._started = True
        self._done[idx] = False
        r = self.crane.readout()
        info = self._info(r, np.count_nonzero(r.loads.wheel_forces > 0.0, axis=0) == 3)
        return self._observe(r), info

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("MobileBoomCraneFast: call reset() before step()")
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 4):
            raise UserError(f"actions: expected shape ({self.num_envs}, 4), got {a.shape}")
        finite = np.isfinite(a).all(axis=1)
        if not finite.all():
            k = int(np.argmin(finite))
            raise UserError(f"actions: env {k} has a non-finite action {a[k].tolist()}")
        clipped = np.clip(a, -1.0, 1.0)
        resetting = self._done.copy() if self.autoreset else np.zeros(self.num_envs, dtype=bool)
        if resetting.any():  # next-step autoreset: at rest, it stays at rest under a zero command
            self._reset_envs(np.flatnonzero(resetting), [{}] * int(resetting.sum()))
            clipped[resetting] = 0.0
        out = self.crane.step(clipped * self._scale, self.frame_skip)
        r = self.crane.readout()
        angles = r.swing[:2] if not self.params.is_double else (*r.swing[:2], *r.swing[4:6])
        swing, swing_sq = swing_measures(angles, np)
        xy = np.stack(r.payload_position[:2], axis=-1)
        step = Step(
            payload_xy=xy,
            payload_speed=np.sqrt(sum(v * v for v in r.payload_velocity)),
            swing=swing,
            swing_sq=swing_sq,
            margin=r.loads.margin,
            bucked=out.bucked,
            wheel_lift=out.wheel_lift,
            reserve=far_wheel_reserves(r.loads.wheel_forces).min(axis=0),
        )
        terms, delivered = self.task.evaluate(step, clipped, active=~resetting)
        cost = self.task.cost(step)
        terminated = (out.bucked | delivered | (self.terminate_on_wheel_lift & out.wheel_lift)) & ~resetting
        self._steps = np.where(resetting, 0, self._steps + 1)
        limit = math.inf if self.max_episode_steps is None else self.max_episode_steps
        truncated = (self._steps >= limit) & ~terminated & ~resetting
        reward = np.where(resetting, 0.0, sum(terms.values()))
        info = self._info(r, out.wheel_lift)
        info.update({f"reward_{k}": np.where(resetting, 0.0, v) for k, v in terms.items()})
        info.update({k: np.where(resetting, 0.0, v) for k, v in cost.items()})
        info["action_clipped"] = np.count_nonzero(clipped != a, axis=1) * ~resetting
        info["is_success"] = delivered & ~resetting
        reason = np.where(out.bucked, "bucking", np.where(delivered, "delivered", "wheel_lift"))
        info["termination_reason"] = np.where(terminated, reason, "").astype(object)
        info["_termination_reason"] = terminated.copy()
        self._done = terminated | truncated
        return self._observe(r), reward, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release: no simulator, no subprocesses."""

    # ------------------------------------------------------------------ helpers
    def _per_env_options(self, options: dict[str, Any]) -> list[dict[str, Any]]:
        """One options dict per env: numbers broadcast, sequences taken per env."""
        n = self.num_envs
        per_env: list[dict[str, Any]] = [{} for _ in range(n)]
        for key, value in options.items():
            shape = (n, 2) if key == "target" else (n,)
            try:
                values = np.broadcast_to(np.asarray(value, dtype=float), shape)
            except ValueError:
                raise UserError(f"options[{key!r}]: expected one value or {n}, got shape {np.shape(value)}") from None
            if not np.isfinite(values).all():
                raise UserError(f"options[{key!r}]: must be finite")
            for i in range(n):
                per_env[i][key] = tuple(values[i]) if key == "target" else float(values[i])
        return per_env

    def _reset_envs(self, idx: np.ndarray, options: list[dict[str, Any]]) -> None:
        """Draw (or take from ``options``) each env's start as the PyBullet env does, put
        the cranes there at rest and draw the targets."""
        if not len(idx):
            return
        p, lim = self.params, self.limits
        starts = [self.start.sample(self._rngs[i], self.model, o) for i, o in zip(idx, options, strict=True)]
        mass, alpha, beta, heading = (np.array(x) for x in zip(*starts, strict=True))
        if ((alpha < lim.luff_min) | (alpha > lim.luff_max)).any():
            raise UserError(f"alpha: outside the luff range [{lim.luff_min}, {lim.luff_max}] rad")
        p.check_payload_mass(mass)
        self.crane.reset(idx, alpha, beta, heading, mass)
        _, tip = boom_tip(p, alpha, beta, np)  # the payload hangs straight below the tip
        c, s = np.cos(heading), np.sin(heading)
        payload_xy = np.stack([c * tip[0] - s * tip[1], s * tip[0] + c * tip[1]], axis=-1)
        for k, i in enumerate(idx):
            self.task.reset(self._rngs[i], payload_xy[k], options[k].get("target"), index=i)
        self._steps[idx] = 0

    def _observe(self, r: Any) -> np.ndarray:
        d, target = self.crane.drive, self.task.target
        return encode_observation(
            self.limits,
            (d.v, d.gamma, d.psi, r.psi_dot, d.beta, d.beta_dot, d.alpha, d.alpha_dot),
            r.swing,
            (target[:, 0] - r.payload_position[0], target[:, 1] - r.payload_position[1]),
            r.payload_velocity[:2],
            self.crane.payload_mass / self.payload_mass_range[1],
            r.loads.margin,
            np,
        )

    def _info(self, r: Any, wheel_lift: np.ndarray) -> dict[str, Any]:
        return {
            "margin_deg": np.degrees(r.loads.margin),
            "wheel_forces": r.loads.wheel_forces.T.copy(),
            "wheel_lift": np.asarray(wheel_lift, dtype=bool),
            "is_success": np.zeros(self.num_envs, dtype=bool),
            "distance": self.task.distance(np.stack(r.payload_position[:2], axis=-1)),
            "payload_mass": self.crane.payload_mass.copy(),
            "target": self.task.target.copy(),
        }


class MobileBoomCraneFastEnv(gym.Env):
    """One env of :class:`MobileBoomCraneFastVecEnv` (its docstring is the spec) as a
    ``gymnasium.Env``: ``gymnasium.make("MobileBoomCraneFast-v0")``; the registered
    time limit truncates it, and it does not reset itself.

    >>> import gymnasium, crane_gym
    >>> env = gymnasium.make("MobileBoomCraneFast-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> obs.shape, type(reward), info["termination_reason"] if terminated else None
    ((18,), <class 'float'>, None)
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(self, **kwargs: Any) -> None:
        self.vector = MobileBoomCraneFastVecEnv(num_envs=1, max_episode_steps=None, autoreset=False, **kwargs)
        v = self.vector
        self.params, self.limits, self.dt, self.frame_skip = v.params, v.limits, v.dt, v.frame_skip
        self.payload_mass_range, self.observation_names = v.payload_mass_range, v.observation_names
        self.metadata = {**self.metadata, "render_fps": v.metadata["render_fps"]}
        self.observation_space, self.action_space = v.single_observation_space, v.single_action_space

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if options is not None:
            options = {k: (np.asarray(v)[None] if k == "target" else v) for k, v in check_options(options).items()}
        obs, info = self.vector.reset(seed=seed, options=options)
        return obs[0], _first(info)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = check_action(action)
        obs, reward, terminated, truncated, info = self.vector.step(a[None])
        info = _first(info)
        if not terminated[0]:
            info.pop("termination_reason")
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info


def _first(info: dict[str, Any]) -> dict[str, Any]:
    """The info of env 0 of a vector info, with Python scalars."""
    out = {}
    for key, value in info.items():
        if key.startswith("_"):
            continue
        item = value[0]
        out[key] = item.item() if isinstance(item, np.generic) else item
    return out


__all__ = ["MobileBoomCraneFastEnv", "MobileBoomCraneFastVecEnv"]
