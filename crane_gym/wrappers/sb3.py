"""stable-baselines3 side of the stability shield: training on the executed action.

By default an on-policy learner (PPO, A2C) stores the action its policy *proposed*: the
shield sits inside the env, so the learner credits the proposed action with the return
of the one the shield executed. The policy then never learns that it was corrected; it
can keep proposing unsafe actions and lean on the shield, which is fine while the shield
is deployed and tips the crane when it is not. :class:`StoreExecutedActions` makes it
store the *executed* action instead, with its log-probability recomputed under the
current policy, so the update is about what the crane actually did; the price is that a
heavily corrected action can be improbable under the policy, which PPO's ratio clipping
then damps. Requires the ``train`` extra (stable-baselines3, torch).
"""

from __future__ import annotations

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback


class StoreExecutedActions(BaseCallback):
    """Replace each stored action by ``info["shield"]["executed"]`` (every env of the
    VecEnv must be a :class:`~crane_gym.wrappers.StabilityShield`) and its log-probability
    by the policy's for that action. For on-policy algorithms; pass as ``callback=``."""

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        missing = [k for k, info in enumerate(infos) if "shield" not in info]
        if missing:
            raise RuntimeError(f"StoreExecutedActions: env {missing[0]} is not wrapped in a StabilityShield")
        actions = self.locals["actions"]
        actions[:] = np.array([info["shield"]["executed"] for info in infos], dtype=actions.dtype)
        with th.no_grad():
            _, log_prob, _ = self.model.policy.evaluate_actions(
                self.locals["obs_tensor"], th.as_tensor(actions, device=self.model.device)
            )
        self.locals["log_probs"].copy_(log_prob)
        return True
