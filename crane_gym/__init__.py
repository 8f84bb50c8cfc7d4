"""crane_gym: safe and fast control of a mobile boom crane (Gymnasium + PyBullet).

Importing the package registers the environments (so ``"crane_gym:MobileBoomCrane-v0"``
works in subprocess workers too):

* ``MobileBoomCrane-v0``: single pendulum;
* ``MobileBoomCraneDoublePendulum-v0``: hook and payload (``pendulum="double"``);
* ``MobileBoomCraneFast-v0``, ``MobileBoomCraneFastDoublePendulum-v0``: the same task on
  the batched reduced-order model, no PyBullet; ``gymnasium.make`` gives one env,
  ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` a native vector env.
"""

import gymnasium

from crane_gym.errors import UserError
from crane_gym.params import PENDULUMS, CraneParams

__all__ = ["ENV_IDS", "FAST_ENV_IDS", "PENDULUMS", "CraneParams", "env_id", "pendulum_of"]
__version__ = "0.1.0"

#: Every registered id, with its keyword arguments.
ENV_IDS = {"MobileBoomCrane-v0": {}, "MobileBoomCraneDoublePendulum-v0": {"pendulum": "double"}}
#: The fast (reduced-order) twins, with their keyword arguments.
FAST_ENV_IDS = {"MobileBoomCraneFast-v0": {}, "MobileBoomCraneFastDoublePendulum-v0": {"pendulum": "double"}}
#: Control steps per episode: 30 s at the default 24 Hz.
MAX_EPISODE_STEPS = 720

for _id, _kwargs in ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            _id,
            entry_point="crane_gym.envs.mobile_boom_crane:MobileBoomCraneEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs=_kwargs,
        )
for _id, _kwargs in FAST_ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            _id,
            entry_point="crane_gym.envs.fast:MobileBoomCraneFastEnv",
            vector_entry_point="crane_gym.envs.fast:MobileBoomCraneFastVecEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs=_kwargs,
        )


def env_id(pendulum: str, fast: bool = False) -> str:
    """The registered id of the ``pendulum`` env (``PENDULUMS``), PyBullet or fast."""
    ids = FAST_ENV_IDS if fast else ENV_IDS
    for name, kwargs in ids.items():
        if kwargs.get("pendulum", "single") == pendulum:
            return name
    raise UserError(f"pendulum: expected one of {', '.join(PENDULUMS)}, got {pendulum!r}")


def pendulum_of(env: str) -> str:
    """The pendulum of a registered id (``ENV_IDS`` or ``FAST_ENV_IDS``)."""
    ids = {**ENV_IDS, **FAST_ENV_IDS}
    if env not in ids:
        raise UserError(f"env: expected one of {', '.join(ids)}, got {env!r}")
    return ids[env].get("pendulum", "single")
