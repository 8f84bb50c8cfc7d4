"""Maximum payload: the mass m_p at which the margin theta* reaches zero (section 3).

For a fixed configuration and motion the worst-case swing and body accelerations do
not depend on m_p, so the loading is computed once and only the masses change. Each
axis angle is monotone in m_p and those about the payload's side fall through zero
once, so theta*(m_p) changes sign exactly once: a bracket grown by doubling from 1 kg
(up to ``cap``) and then bisection, vectorized over any batch of configurations.
For the double pendulum m_p is the lower mass, below a hook of mass m1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.stability.model import StabilityModel
from crane_gym.stability.pseudo_dynamic import STATIC, Motion, worst_case

#: Payload [kg] reported when the crane never tips (with ``capped`` set).
DEFAULT_CAP_KG = 1000.0
#: Slew angles [rad] of the thesis's conservative slewing prediction (0, 90, 270 deg).
WORST_BETAS = (0.0, math.pi / 2, 3 * math.pi / 2)


@dataclass(frozen=True)
class MaxPayload:
    """``max_payload_kg`` (0 when the crane tips even empty, ``cap`` where ``capped``);
    the worst-case swing used (rad); the axis that tips first; the slew angle (rad)."""

    max_payload_kg: Any
    capped: Any
    phi: Any
    theta: Any
    critical_axis: Any
    beta: Any


def max_payload(
    model: StabilityModel,
    alpha: Any,
    beta: Any,
    motion: Motion = STATIC,
    cap: float = DEFAULT_CAP_KG,
    xtol: float = 1e-6,
) -> MaxPayload:
    """Largest payload [kg] with theta* > 0 at luff ``alpha``, slew ``beta`` [rad],
    within ``xtol`` kg below the root (the value returned is still stable)."""
    if not (cap > 0.0 and xtol > 0.0):
        raise UserError(f"cap and xtol must be positive, got cap={cap}, xtol={xtol}")
    loading = worst_case(model, alpha, beta, motion)

    def stable(m: np.ndarray) -> np.ndarray:
        return model.evaluate(loading.configuration, m, loading.accelerations).margin > 0.0

    shape = np.broadcast_shapes(*(np.shape(c) for c in loading.configuration.tip), np.shape(loading.phi))
    empty_ok = stable(np.zeros(shape))
    lo, hi = np.zeros(shape), np.full(shape, min(1.0, cap))
    while True:  # grow the bracket: lo stable, hi unstable or at the cap
        grow = empty_ok & stable(hi) & (hi < cap)
        if not grow.any():
            break
        lo = np.where(grow, hi, lo)
        hi = np.where(grow, np.minimum(2.0 * hi, cap), hi)
    capped = empty_ok & stable(hi)
    for _ in range(max(0, math.ceil(math.log2(float(np.max(hi - lo)) / xtol)))):
        mid = 0.5 * (lo + hi)
        ok = stable(mid)
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    result = np.where(empty_ok, np.where(capped, cap, lo), 0.0)
    critical = model.evaluate(loading.configuration, hi, loading.accelerations).critical_axis
    phi, theta = np.broadcast_arrays(loading.phi, loading.theta, result)[:2]
    return MaxPayload(result, capped, phi, theta, critical, np.broadcast_to(beta, shape))


def worst_beta_max_payload(
    model: StabilityModel, alpha: Any, motion: Motion = STATIC, betas: tuple[float, ...] = WORST_BETAS, **kwargs: Any
) -> MaxPayload:
    """The smallest max payload over ``betas`` (the thesis's slewing prediction)."""
    alpha = np.asarray(alpha, dtype=float)[..., None]
    each = max_payload(model, alpha, np.asarray(betas), motion, **kwargs)
    k = np.argmin(each.max_payload_kg, axis=-1)[..., None]

    def pick(a: Any) -> Any:
        return np.take_along_axis(np.broadcast_to(a, each.max_payload_kg.shape), k, axis=-1)[..., 0]

    return MaxPayload(
        *(pick(getattr(each, f)) for f in ("max_payload_kg", "capped", "phi", "theta", "critical_axis", "beta"))
    )
