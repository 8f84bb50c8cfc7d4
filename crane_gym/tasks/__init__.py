"""Tasks: what the crane should do, independent of the simulator."""

from crane_gym.tasks.delivery import DeliveryTask, RewardWeights, Step, SuccessCriteria

__all__ = ["DeliveryTask", "RewardWeights", "Step", "SuccessCriteria"]
