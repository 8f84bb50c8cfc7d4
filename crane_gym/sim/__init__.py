"""PyBullet simulation of the crane (the only package that imports pybullet)."""

from crane_gym.dynamics.drive import ZERO_COMMAND, Command
from crane_gym.sim.config import SimConfig
from crane_gym.sim.crane import CraneSim, CraneState, SimulationError, StepReport

__all__ = ["ZERO_COMMAND", "Command", "CraneSim", "CraneState", "SimConfig", "SimulationError", "StepReport"]
