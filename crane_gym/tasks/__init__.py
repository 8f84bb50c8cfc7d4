"""Tasks: what the crane should do, independent of the simulator."""

from crane_gym.tasks.delivery import DeliveryTask, RewardWeights, Step, SuccessCriteria, swing_measures
from crane_gym.tasks.start import RESET_OPTIONS, StartDistribution, check_options, static_reserve

__all__ = [
    "RESET_OPTIONS",
    "DeliveryTask",
    "RewardWeights",
    "StartDistribution",
    "Step",
    "SuccessCriteria",
    "check_options",
    "static_reserve",
    "swing_measures",
]
