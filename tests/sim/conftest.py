import pytest

from crane_gym.sim import CraneSim


@pytest.fixture
def sim(lab):
    with CraneSim(lab) as s:
        yield s
