"""The delivery task's one logic: a batch of N episodes equals N single episodes."""

import numpy as np
import pytest

from crane_gym.tasks import DeliveryTask, RewardWeights, Step, SuccessCriteria


def task(shape=()):
    return DeliveryTask((3.0, 8.0), RewardWeights(), SuccessCriteria(), 0.02, 1 / 24, shape)


def test_batch_equals_one_by_one():
    rng = np.random.default_rng(0)
    n, steps = 5, 40
    batch, singles = task((n,)), [task() for _ in range(n)]
    start = rng.uniform(-1, 1, (n, 2))
    for i in range(n):
        batch.reset(np.random.default_rng(i), start[i], index=i)
        singles[i].reset(np.random.default_rng(i), start[i])
    np.testing.assert_array_equal(batch.target, [s.target for s in singles])
    # walk each payload onto its target, then hold it there still
    for k in range(steps):
        frac = min(1.0, (k + 1) / 20)
        xy = start + frac * (batch.target - start)
        speed = np.where(frac < 1.0, 0.5, 0.0)
        step = Step(
            xy,
            np.full(n, speed),
            np.full(n, 0.01),
            np.full(n, 1e-4),
            np.full(n, 0.1),
            np.zeros(n, bool),
            np.zeros(n, bool),
        )
        action = rng.uniform(-1, 1, (n, 4))
        terms, delivered = batch.evaluate(step, action)
        cost = batch.cost(step)
        for i, s in enumerate(singles):
            one = Step(xy[i], float(speed), 0.01, 1e-4, 0.1, False, False)
            t1, d1 = s.evaluate(one, action[i])
            assert bool(delivered[i]) == bool(d1)
            # the same formulas; numpy's and math's hypot may differ in the last bit
            assert {k: float(v[i]) for k, v in terms.items()} == pytest.approx(
                {k: float(v) for k, v in t1.items()}, rel=1e-12, abs=1e-15
            )
            assert {k: float(v[i]) for k, v in cost.items()} == {k: float(v) for k, v in s.cost(one).items()}
    assert delivered.all()  # the 0.5 s hold was reached, in every episode at the same step


def test_inactive_episodes_keep_their_state():
    """A batch's just-reset episode (inactive) neither starts its hold timer nor moves its potential."""
    t = task((2,))
    for i in range(2):
        t.reset(np.random.default_rng(i), np.zeros(2), target=(0.0, 0.0), index=i)
    still = Step(
        np.zeros((2, 2)), np.zeros(2), np.zeros(2), np.zeros(2), np.full(2, 0.1), np.zeros(2, bool), np.zeros(2, bool)
    )
    active = np.array([True, False])
    for _ in range(12):  # 0.5 s at 24 Hz
        _, delivered = t.evaluate(still, np.zeros((2, 4)), active=active)
    assert delivered.tolist() == [True, False]


def test_the_reserve_penalty_charges_below_the_shields_default_buffer():
    """``RewardWeights.reserve_level_n`` repeats the shield's default buffer (the task
    layer may not import the wrappers): the two must not drift apart."""
    from crane_gym.wrappers.shield import DEFAULT_THRESHOLD_N

    assert RewardWeights().reserve_level_n == DEFAULT_THRESHOLD_N
