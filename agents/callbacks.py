"""stable-baselines3 callbacks of the training runs.

:class:`SafetyStats`: per finished episode, how it ended, its cost, the shield's
interventions and the lowest margin; logged to TensorBoard (``safety/*``) at each rollout
end and written to ``episodes.csv`` in the run directory (the learning curves of
``agents.evaluate`` are drawn from it).

:class:`StoreExecutedActions`: training on the action the stability shield executed.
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

import csv
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

COLUMNS = ("timesteps", "return", "length", "end", "cost", "interventions", "min_margin_deg")


class SafetyStats(BaseCallback):
    """Accumulates per-env episode statistics from ``infos`` (works through VecNormalize:
    the returns are the env's own rewards)."""

    def __init__(self, csv_path: Path, append: bool = False) -> None:
        super().__init__()
        self.csv_path = Path(csv_path)
        self.append = append  #: a resumed run adds to the file it has
        self._file = None
        self._writer = None
        self._recent: list[dict] = []

    def _on_training_start(self) -> None:
        n = self.training_env.num_envs
        self._ret, self._len, self._cost = np.zeros(n), np.zeros(n, int), np.zeros(n)
        self._inter, self._low = np.zeros(n, int), np.full(n, np.inf)
        resuming = self.append and self.csv_path.is_file()
        self._file = self.csv_path.open("a" if resuming else "w", newline="")
        self._writer = csv.writer(self._file)
        if not resuming:
            self._writer.writerow(COLUMNS)

    def _on_step(self) -> bool:
        rewards = self.training_env.get_original_reward() if hasattr(self.training_env, "get_original_reward") else None
        if rewards is None:
            rewards = self.locals["rewards"]
        for k, (info, done) in enumerate(zip(self.locals["infos"], self.locals["dones"], strict=True)):
            self._ret[k] += float(rewards[k])
            self._len[k] += 1
            self._cost[k] += float(info.get("cost", 0.0))
            self._inter[k] += int(info.get("shield", {}).get("intervened", 0))
            self._low[k] = min(self._low[k], float(info.get("margin_deg", np.inf)))
            if done:
                end = info.get("termination_reason", "time_limit")
                row = (self.num_timesteps, self._ret[k], self._len[k], end, self._cost[k], self._inter[k], self._low[k])
                self._writer.writerow(row)
                self._recent.append(dict(zip(COLUMNS, row, strict=True)))
                self._ret[k], self._len[k], self._cost[k], self._inter[k], self._low[k] = 0.0, 0, 0.0, 0, np.inf
        return True

    def _on_rollout_end(self) -> None:
        if not self._recent:
            return
        eps = self._recent
        steps = sum(e["length"] for e in eps)
        self.logger.record("safety/bucking_rate", np.mean([e["end"] == "bucking" for e in eps]))
        self.logger.record("safety/success_rate", np.mean([e["end"] == "delivered" for e in eps]))
        self.logger.record("safety/cost_per_episode", np.mean([e["cost"] for e in eps]))
        self.logger.record("safety/interventions_per_step", sum(e["interventions"] for e in eps) / max(steps, 1))
        self.logger.record("safety/min_margin_deg", min(e["min_margin_deg"] for e in eps))
        self._file.flush()
        self._recent = []

    def _on_training_end(self) -> None:
        if self._file is not None:
            self._file.close()


class StoreExecutedActions(BaseCallback):
    """Replace each stored action by ``info["shield"]["executed"]`` (every env of the
    VecEnv must be a :class:`~crane_gym.wrappers.StabilityShield`, or the fast vector env
    through :class:`~crane_gym.wrappers.VectorStabilityShield` and ``SB3VecEnvAdapter``) and
    its log-probability by the policy's for that action. For on-policy algorithms; pass as
    ``callback=``, or set ``store_executed: true`` in a training config."""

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
