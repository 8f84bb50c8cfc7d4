"""Shared fixtures, and hypothesis's profile: derandomized under CI (the same examples
every run, so a red CI is reproducible); random with its example database elsewhere."""

import os

import pytest
from hypothesis import settings

from crane_gym import CraneParams
from crane_gym.stability import StabilityModel

settings.register_profile("default", max_examples=50)
settings.register_profile("ci", max_examples=50, derandomize=True, database=None)
settings.register_profile("long", max_examples=1000)
settings.load_profile("ci" if os.environ.get("CI") else "default")


@pytest.fixture
def lab() -> CraneParams:
    return CraneParams()


@pytest.fixture
def model(lab: CraneParams) -> StabilityModel:
    return StabilityModel(lab)


@pytest.fixture
def double_model(lab: CraneParams) -> StabilityModel:
    return StabilityModel(lab.replace(pendulum="double"))
