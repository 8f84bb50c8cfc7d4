"""Shared fixtures, and hypothesis's profile: derandomized under CI (the same examples
every run, so a red CI is reproducible); random with its example database elsewhere."""

import os

import pytest
from hypothesis import settings

from crane_gym import CraneParams
from crane_gym.stability import StabilityModel

settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture
def lab() -> CraneParams:
    return CraneParams()


@pytest.fixture
def model(lab: CraneParams) -> StabilityModel:
    return StabilityModel(lab)


@pytest.fixture
def double_model(lab: CraneParams) -> StabilityModel:
    return StabilityModel(lab.replace(pendulum="double"))
