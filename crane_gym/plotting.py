"""Figures (matplotlib's object API: no pyplot state, no display needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crane_gym.stability.load_chart import ChartSpec, Curve


def plot_load_chart(
    spec: ChartSpec, curves: Sequence[Curve], out: str | Path, footer: str = "", points: Sequence[np.ndarray] = ()
) -> Path:
    """Polar chart (beta counter-clockwise from the cart's front, at the top) or
    max payload over alpha; payloads above ``spec.max_kg`` are clipped to the rim.
    ``points[i]``, if given, are (angle_deg, kg) rows drawn as markers in curve i's colour
    (simulated values beside a predicted line)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    polar = spec.kind == "polar"
    fig = Figure(figsize=(6.4, 6.4) if polar else (7.0, 4.8))
    ax = fig.add_subplot(projection="polar" if polar else None)
    for i, curve in enumerate(curves):
        kg = np.minimum(curve.result.max_payload_kg, spec.max_kg)
        x = np.radians(curve.angle_deg) if polar else curve.angle_deg
        (line,) = ax.plot(x, kg, label=curve.spec.label, linewidth=1.6)
        if i < len(points) and len(points[i]):
            angle, sim_kg = np.asarray(points[i]).T
            px = np.radians(angle) if polar else angle
            ax.plot(px, np.minimum(sim_kg, spec.max_kg), "o", color=line.get_color(), markersize=5, markeredgecolor="k")
    if polar:
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(1)
        ax.set_rlim(0.0, spec.max_kg)
        ax.set_xticks(np.radians(np.arange(0, 360, 45)))
        ax.set_xticklabels(["0° front", "45°", "90° left", "135°", "180° rear", "225°", "270° right", "315°"])
        ax.text(np.radians(202), spec.max_kg * 1.22, "max payload [kg]", fontsize=8)
    else:
        ax.set_xlabel("luff angle alpha [deg]")
        ax.set_ylabel("max payload [kg]")
        ax.set_ylim(0.0, spec.max_kg)
        ax.grid(True, alpha=0.4)
    ax.set_title(spec.title, pad=18 if polar else 6)
    ax.legend(loc="upper right", bbox_to_anchor=(1.12, 1.1) if polar else None, fontsize=8)
    if footer:
        fig.text(0.01, 0.01, footer, fontsize=7, color="0.4")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    return out
