"""Training configs (``configs/train/*.yaml``): ``yaml.safe_load`` into typed, validated
dataclasses; unknown keys and wrong types fail naming the field."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from agents.baselines import BASELINES
from agents.envs import ACTIONS, PHASES
from crane_gym.configio import ConfigError, as_choice, as_float, as_int, as_mass_range, load, reject_unknown
from crane_gym.params import PENDULUMS
from crane_gym.tasks import RewardWeights
from crane_gym.wrappers.shield import (
    DEFAULT_BACKUPS,
    DEFAULT_PUSHES,
    DEFAULT_RECOVER,
    DEFAULT_THRESHOLD_N,
    JERK_N_PER_KG,
    backup_names,
    check_jerk,
)

RESIDUALS = ("none", *BASELINES)


def _positive(value: Any, name: str, high: float | None = None) -> float:
    x = as_float(value, name)
    if x <= 0.0 or (high is not None and x > high):
        raise ConfigError(name, f"expected a number in (0, {high if high is not None else 'inf'}], got {x}")
    return x


@dataclass(frozen=True)
class PPOConfig:
    """stable-baselines3 PPO hyperparameters (the same names as its constructor)."""

    learning_rate: float = 3e-4
    n_steps: int = 512  #: per env and rollout
    batch_size: int = 128
    n_epochs: int = 10
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float | None = None  #: stop an update's epochs early past this KL divergence (None: never)
    log_std_init: float = 0.0  #: initial log standard deviation of the Gaussian policy
    net_arch: tuple[int, ...] = (64, 64)  #: hidden layers of the policy and value nets

    def __post_init__(self) -> None:
        for name in ("learning_rate", "clip_range", "vf_coef", "max_grad_norm"):
            object.__setattr__(self, name, _positive(getattr(self, name), f"ppo.{name}"))
        for name in ("gamma", "gae_lambda"):
            object.__setattr__(self, name, _positive(getattr(self, name), f"ppo.{name}", 1.0))
        for name in ("n_steps", "batch_size", "n_epochs"):
            as_int(getattr(self, name), f"ppo.{name}", 2 if name == "n_steps" else 1)
        ent = as_float(self.ent_coef, "ppo.ent_coef")
        if ent < 0.0:
            raise ConfigError("ppo.ent_coef", f"must not be negative, got {ent}")
        object.__setattr__(self, "ent_coef", ent)
        object.__setattr__(self, "log_std_init", as_float(self.log_std_init, "ppo.log_std_init"))
        if self.target_kl is not None:
            object.__setattr__(self, "target_kl", _positive(self.target_kl, "ppo.target_kl"))
        arch = self.net_arch
        if isinstance(arch, (str, bytes)) or not isinstance(arch, (list, tuple)) or not arch:
            raise ConfigError("ppo.net_arch", f"expected a list of layer widths, got {arch!r}")
        object.__setattr__(self, "net_arch", tuple(as_int(w, f"ppo.net_arch[{k}]") for k, w in enumerate(arch)))


@dataclass(frozen=True)
class TrainConfig:
    """One training run: the env, the shield, the residual baseline, PPO, logging."""

    pendulum: str = "single"
    fast: bool = False  #: train on the batched fast env (``MobileBoomCraneFast-v0``), n_envs in one process
    shield: bool = False  #: train through the stability shield
    shield_threshold_n: float = DEFAULT_THRESHOLD_N  #: its holding-load buffer [N]
    #: with ``shield``, the learner stores the action the shield executed, not the one the
    #: policy proposed (``agents.callbacks.StoreExecutedActions``)
    store_executed: bool = False
    #: the shield's recovery below the buffer (``SafetyFilter``'s ``recover``; with ``shield``)
    shield_recover: bool = DEFAULT_RECOVER
    #: the shield's held pushes (``SafetyFilter``'s ``pushes``; with ``shield``): the runs
    #: trained through the shield before them say false
    shield_pushes: bool = DEFAULT_PUSHES
    #: the shield's backups (``SafetyFilter``'s ``backups``, ``BACKUPS``; with ``shield``)
    shield_backups: tuple[str, ...] = DEFAULT_BACKUPS
    #: the shield's step limit's constant [N/kg] (``SafetyFilter``'s ``jerk_n_per_kg``; with ``shield``)
    shield_jerk_n_per_kg: float = JERK_N_PER_KG
    residual: str = "zv"  #: baseline the agent corrects (residual learning), or "none"
    residual_scale: float = 0.5  #: executed = clip(baseline + scale * agent)
    residual_actions: tuple[str, ...] = ACTIONS  #: the action entries the agent corrects
    residual_phase: str = "all"  #: when: "all" steps or only the baseline's "settle" phase
    payload_mass: tuple[float, float] = (0.5, 2.5)  #: training payload range [kg]
    start_reserve_n: float = 0.0  #: env start poses keep this static holding-load reserve [N]
    reward_weights: dict[str, float] = field(default_factory=dict)  #: RewardWeights fields to change
    total_timesteps: int = 100_000
    seed: int = 0
    n_envs: int = 2  #: SubprocVecEnv workers (1: in-process DummyVecEnv); with ``fast``, the batch size
    torch_threads: int = 1  #: threads of the learner (the PyBullet env workers need the other cores)
    normalize: bool = True  #: VecNormalize observations and rewards (stats saved beside the model)
    eval_freq: int = 10_000  #: timesteps between periodic evaluations (0: none)
    eval_episodes: int = 5
    checkpoint_freq: int = 50_000  #: timesteps between checkpoints (0: none)
    #: a run directory whose policy weights and normalization statistics this run starts
    #: from (fine-tuning; "" trains from scratch): its pendulum and net_arch must match
    init_from: str = ""
    #: with ``init_from``: set the loaded policy's log standard deviation (every action)
    #: to this, re-opening the exploration its training narrowed (None: keep the loaded one)
    init_log_std: float | None = None
    ppo: PPOConfig = field(default_factory=PPOConfig)

    def __post_init__(self) -> None:
        as_choice(self.pendulum, "pendulum", PENDULUMS)
        if not isinstance(self.shield, bool):
            raise ConfigError("shield", f"expected true or false, got {self.shield!r}")
        for name in ("fast", "normalize", "store_executed", "shield_recover", "shield_pushes"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(name, f"expected true or false, got {getattr(self, name)!r}")
        if self.store_executed and not self.shield:
            raise ConfigError("store_executed", "stores the shield's executed action: needs shield: true")
        object.__setattr__(self, "shield_threshold_n", _positive(self.shield_threshold_n, "shield_threshold_n", 1e3))
        object.__setattr__(self, "shield_backups", backup_names(self.shield_backups, "shield_backups"))
        object.__setattr__(self, "shield_jerk_n_per_kg", check_jerk(self.shield_jerk_n_per_kg, "shield_jerk_n_per_kg"))
        as_choice(self.residual, "residual", RESIDUALS)
        object.__setattr__(self, "residual_scale", _positive(self.residual_scale, "residual_scale", 2.0))
        acts = self.residual_actions
        if isinstance(acts, str) or not isinstance(acts, (list, tuple)) or not acts:
            raise ConfigError("residual_actions", f"expected a list of distinct action names, got {acts!r}")
        for k, a in enumerate(acts):
            as_choice(a, f"residual_actions[{k}]", ACTIONS)
        if len(set(acts)) != len(acts):
            raise ConfigError("residual_actions", f"expected a list of distinct action names, got {acts!r}")
        object.__setattr__(self, "residual_actions", tuple(acts))
        as_choice(self.residual_phase, "residual_phase", PHASES)
        reserve = as_float(self.start_reserve_n, "start_reserve_n")
        if reserve < 0.0:
            raise ConfigError("start_reserve_n", f"must not be negative, got {reserve}")
        object.__setattr__(self, "start_reserve_n", reserve)
        weights = self.reward_weights
        if not isinstance(weights, dict):
            raise ConfigError("reward_weights", f"expected a mapping of term to weight, got {weights!r}")
        reject_unknown(weights, [f.name for f in fields(RewardWeights)], "reward_weights")
        RewardWeights(**weights)  # validates the values
        object.__setattr__(self, "payload_mass", as_mass_range(self.payload_mass, "payload_mass"))
        as_int(self.total_timesteps, "total_timesteps")
        as_int(self.seed, "seed", 0)
        as_int(self.n_envs, "n_envs")
        as_int(self.torch_threads, "torch_threads")
        if self.fast and self.residual != "none":
            raise ConfigError("residual", "the residual wrapper runs per PyBullet env: fast: true needs residual: none")
        for name in ("eval_freq", "checkpoint_freq"):
            as_int(getattr(self, name), name, 0)
        as_int(self.eval_episodes, "eval_episodes")
        if isinstance(self.ppo, dict):
            reject_unknown(self.ppo, [f.name for f in fields(PPOConfig)], "ppo")
            object.__setattr__(self, "ppo", PPOConfig(**self.ppo))
        elif not isinstance(self.ppo, PPOConfig):
            raise ConfigError("ppo", f"expected a mapping, got {self.ppo!r}")
        if not isinstance(self.init_from, str):
            raise ConfigError("init_from", f'expected a run directory or "", got {self.init_from!r}')
        if self.init_log_std is not None:
            if not self.init_from:
                raise ConfigError("init_log_std", "sets the log std of a loaded policy: needs init_from")
            object.__setattr__(self, "init_log_std", as_float(self.init_log_std, "init_log_std"))

    def check_init_from(self) -> Path | None:
        """The run directory ``init_from`` names (None: from scratch), checked: it holds a
        model whose config has this run's pendulum, net_arch and normalization."""
        if not self.init_from:
            return None
        run = Path(self.init_from)
        needed = ["model.zip", "config.yaml", *(["vecnormalize.pkl"] if self.normalize else [])]
        missing = [name for name in needed if not (run / name).is_file()]
        if missing:
            raise ConfigError("init_from", f"{run} is not a run directory: no {missing[0]}")
        base = load_train_config(run / "config.yaml")
        for name, mine, theirs in (
            ("pendulum", self.pendulum, base.pendulum),
            ("ppo.net_arch", self.ppo.net_arch, base.ppo.net_arch),
            ("normalize", self.normalize, base.normalize),
        ):
            if mine != theirs:
                raise ConfigError("init_from", f"{run} was trained with {name} {theirs!r}, this run has {mine!r}")
        return run

    @property
    def env_kwargs(self) -> dict[str, Any]:
        return {
            "payload_mass_range": self.payload_mass,
            "start_reserve_n": self.start_reserve_n,
            "reward_weights": dict(self.reward_weights),
        }

    @property
    def shield_n(self) -> float | None:
        return self.shield_threshold_n if self.shield else None

    @property
    def residual_name(self) -> str | None:
        return None if self.residual == "none" else self.residual

    def replace(self, **changes: Any) -> TrainConfig:
        data = {**asdict(self), **changes}
        return TrainConfig(**data)

    def as_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["payload_mass"] = list(self.payload_mass)
        data["residual_actions"] = list(self.residual_actions)
        data["shield_backups"] = list(self.shield_backups)
        data["ppo"]["net_arch"] = list(self.ppo.net_arch)
        return data


def load_train_config(path: str | Path) -> TrainConfig:
    """Read ``path`` (YAML) into a :class:`TrainConfig` (:func:`crane_gym.configio.load`)."""
    return load(TrainConfig, path)
