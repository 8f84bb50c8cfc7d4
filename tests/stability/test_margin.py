"""Force-angle measure [2.1]-[2.10]: hand-computed cases, a literal transcription,
invariances, and the sign change at a support edge."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crane_gym.stability import force_angle_margin

BOX = np.array([[-0.55, 0.35, 0.0], [0.55, 0.35, 0.0], [0.55, -0.35, 0.0], [-0.55, -0.35, 0.0]])
W = 300.0


def literal_fasm(support, p_c, f_r, n_r):
    """[2.4]-[2.10] step by step, as written in the model doc (arccos and sigma)."""
    n = len(support)
    angles = []
    for i in range(n):
        p, q = support[i], support[(i + 1) % n]
        a = (q - p) / np.linalg.norm(q - p)
        proj = np.eye(3) - np.outer(a, a)
        l_i = proj @ (q - p_c)
        f_i = proj @ f_r
        n_i = np.outer(a, a) @ n_r
        l_hat = l_i / np.linalg.norm(l_i)
        f_star = f_i + np.cross(l_hat, n_i) / np.linalg.norm(l_i)
        f_hat = f_star / np.linalg.norm(f_star)
        sigma = 1.0 if np.dot(np.cross(l_hat, f_hat), a) < 0 else -1.0
        angles.append(sigma * math.acos(np.clip(np.dot(f_hat, l_hat), -1.0, 1.0)))
    return np.array(angles)


def random_polygon(rng, n):
    """A convex polygon, clockwise seen from above, points on an ellipse, z near 0."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))[::-1]
    ang = ang + np.arange(n)[::-1] * 1e-3  # keep points distinct
    rx, ry = rng.uniform(0.3, 2.0, 2)
    return np.column_stack([rx * np.cos(ang), ry * np.sin(ang), rng.uniform(-0.05, 0.05, n)])


def test_hand_computed_box():
    z = 0.5
    res = force_angle_margin(BOX, [0, 0, z], [0, 0, -W])
    expected = [math.atan(0.35 / z), math.atan(0.55 / z), math.atan(0.35 / z), math.atan(0.55 / z)]
    np.testing.assert_allclose(res.axis_angles, expected, atol=1e-12)
    assert res.margin == pytest.approx(math.atan(0.35 / z))


def test_horizontal_force_tilts_the_effective_force():
    tilt = math.radians(10.0)
    res = force_angle_margin(BOX, [0, 0, 0.5], [W * math.tan(tilt), 0, -W])
    front = math.atan(0.55 / 0.5)
    assert res.axis_angles[1] == pytest.approx(front - tilt)  # pushed toward the front axis
    assert res.axis_angles[3] == pytest.approx(front + tilt)


def test_moment_about_an_axis_is_an_equivalent_couple():
    moment = 40.0  # about +x: lifts the left side, pivoting on the right edge
    res = force_angle_margin(BOX, [0, 0, 0.5], [0, 0, -W], [moment, 0, 0])
    assert res.axis_angles[0] == pytest.approx(math.atan2(W * 0.35 + moment, W * 0.5))
    assert res.axis_angles[2] == pytest.approx(math.atan2(W * 0.35 - moment, W * 0.5))


def test_matches_literal_transcription_on_random_cases():
    rng = np.random.default_rng(7)
    for _ in range(300):
        support = random_polygon(rng, int(rng.integers(3, 8)))
        p_c = np.array([*rng.uniform(-1.5, 1.5, 2), rng.uniform(0.1, 2.0)])
        f_r = np.array([*rng.normal(0, 80, 2), -rng.uniform(50, 500)])
        n_r = rng.normal(0, 60, 3)
        res = force_angle_margin(support, p_c, f_r, n_r)
        np.testing.assert_allclose(res.axis_angles, literal_fasm(support, p_c, f_r, n_r), atol=1e-7)
        assert res.margin == pytest.approx(min(res.axis_angles))
        assert res.critical_axis == int(np.argmin(res.axis_angles))


def test_batch_equals_loop_and_broadcasts():
    rng = np.random.default_rng(3)
    p_c = np.column_stack([rng.uniform(-1, 1, (50, 2)), rng.uniform(0.2, 1, 50)])
    f_r = np.column_stack([rng.normal(0, 50, (50, 2)), -rng.uniform(100, 300, 50)])
    n_r = rng.normal(0, 20, (50, 3))
    batch = force_angle_margin(BOX, p_c, f_r, n_r)
    assert batch.margin.shape == (50,) and batch.axis_angles.shape == (50, 4)
    for k in range(50):
        one = force_angle_margin(BOX, p_c[k], f_r[k], n_r[k])
        assert one.margin == batch.margin[k]
        assert one.critical_axis == batch.critical_axis[k]
    grid = force_angle_margin(BOX, p_c[:, None, :], f_r[None, :5, :])  # (50, 5) by broadcasting
    assert grid.margin.shape == (50, 5)
    assert grid.margin[4, 2] == force_angle_margin(BOX, p_c[4], f_r[2]).margin


@settings(max_examples=60, deadline=None)
@given(
    psi=st.floats(-math.pi, math.pi),
    tx=st.floats(-50, 50),
    ty=st.floats(-50, 50),
    seed=st.integers(0, 2**16),
)
def test_invariant_under_planar_rotation_and_translation(psi, tx, ty, seed):
    rng = np.random.default_rng(seed)
    support = random_polygon(rng, 5)
    p_c = np.array([*rng.uniform(-1, 1, 2), 0.8])
    f_r = np.array([*rng.normal(0, 50, 2), -200.0])
    n_r = rng.normal(0, 30, 3)
    c, s = math.cos(psi), math.sin(psi)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    shift = np.array([tx, ty, 0.0])
    base = force_angle_margin(support, p_c, f_r, n_r)
    moved = force_angle_margin(support @ rot.T + shift, rot @ p_c + shift, rot @ f_r, rot @ n_r)
    np.testing.assert_allclose(moved.axis_angles, base.axis_angles, atol=1e-9)


def test_sign_changes_exactly_when_the_centre_of_mass_crosses_an_edge():
    edge = 0.35
    ys = edge + np.array([-1e-6, -1e-9, 0.0, 1e-9, 1e-6])
    p_c = np.column_stack([np.zeros(5), ys, np.full(5, 0.6)])
    res = force_angle_margin(BOX, p_c, [0, 0, -W])
    assert res.margin[0] > 0 and res.margin[1] > 0
    assert abs(res.margin[2]) < 1e-12
    assert res.margin[3] < 0 and res.margin[4] < 0
    assert set(res.critical_axis.tolist()) == {0}  # the left edge, w1 -> w2


@pytest.mark.parametrize(
    "support",
    [BOX[::-1], BOX[:2], np.array([[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]]), np.full((4, 3), np.nan)],
    ids=["counter-clockwise", "two-points", "self-crossing", "nan"],
)
def test_bad_support_polygons_are_rejected(support):
    with pytest.raises(ValueError, match="support"):
        force_angle_margin(support, [0, 0, 0.5], [0, 0, -W])


def test_bad_vector_shapes_are_rejected():
    with pytest.raises(ValueError, match="f_r"):
        force_angle_margin(BOX, [0, 0, 0.5], [0, -W])
