"""Shared fixtures."""

import pytest

from crane_gym import CraneParams
from crane_gym.stability import StabilityModel


@pytest.fixture
def lab() -> CraneParams:
    return CraneParams()


@pytest.fixture
def model(lab: CraneParams) -> StabilityModel:
    return StabilityModel(lab)


@pytest.fixture
def double_model(lab: CraneParams) -> StabilityModel:
    return StabilityModel(lab.replace(pendulum="double"))
