"""Figures (matplotlib's object API: no pyplot state, no display needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crane_gym.fileio import save_figure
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
    save_figure(fig, out, 110)
    return out


def plot_agreement_overlays(series: dict[str, list[dict]], dt: float, out: str | Path, footer: str = "") -> Path:
    """One row per cell (``"pendulum/policy"``) and episode: payload x, y [m], swing phi,
    theta [rad] and least wheel reserve [N] against time, PyBullet solid, fast dashed;
    a bucking marked with a cross."""
    out = Path(out)
    rows = [(cell, ep) for cell, eps in series.items() for ep in eps]
    fig = Figure(figsize=(12.0, 2.1 * len(rows) + 0.6))
    axes = fig.subplots(len(rows), 3, squeeze=False)
    for (cell, ep), row in zip(rows, axes, strict=True):
        for model, style in (("pybullet", "-"), ("fast", "--")):
            s = ep[model]
            t = dt * np.arange(len(s["payload_xy"]))
            xy, swing = np.asarray(s["payload_xy"]), np.asarray(s["swing"])
            row[0].plot(t, xy[:, 0] - xy[0, 0], style, color="tab:blue", label=f"x {model}")
            row[0].plot(t, xy[:, 1] - xy[0, 1], style, color="tab:orange", label=f"y {model}")
            row[1].plot(t, swing[:, 0], style, color="tab:blue", label=f"phi {model}")
            row[1].plot(t, swing[:, 1], style, color="tab:orange", label=f"theta {model}")
            row[2].plot(t, s["reserve_n"], style, color="tab:green", label=model)
            if s["bucked_step"] is not None:
                row[2].plot(dt * s["bucked_step"], 0.0, "x", color="tab:red", markersize=8)
        row[0].set_ylabel(f"{cell}\nseed {ep['seed']}", fontsize=8)
        for ax, title in zip(row, ("payload displacement [m]", "swing [rad]", "least wheel reserve [N]"), strict=True):
            ax.set_title(title, fontsize=8)
            ax.grid(True, alpha=0.3)
            ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6, ncol=2)
    axes[0][2].legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=8)
    if footer:
        fig.text(0.01, 0.003, footer, fontsize=7, color="0.4")
    fig.tight_layout(rect=(0, 0.01, 1, 1))
    save_figure(fig, out, 100)
    return out


def plot_agreement_bucking(cells: Sequence[dict], out: str | Path, footer: str = "") -> Path:
    """Per cell and wheel-load model: episodes bucked in PyBullet and in the fast model,
    with the bucking agreement written above."""
    out = Path(out)
    names = [f"{c['pendulum']}\n{c['policy']}\n{'springs' if c['tyre_springs'] else 'quasi-static'}" for c in cells]
    x = np.arange(len(cells))
    fig = Figure(figsize=(1.3 * len(cells) + 2.0, 4.0))
    ax = fig.add_subplot()
    for k, (key, label, colour) in enumerate(
        (("bucked_pybullet", "PyBullet", "tab:gray"), ("bucked_fast", "fast", "tab:purple"))
    ):
        ax.bar(x + (k - 0.5) * 0.38, [100.0 * c[key] / c["episodes"] for c in cells], 0.38, label=label, color=colour)
    for xi, c in zip(x, cells, strict=True):
        ax.text(xi, 103, f"{c['bucking_agreement']:.3f}", ha="center", fontsize=8)
    ax.set_xticks(x, names, fontsize=7)
    ax.set_ylim(0, 112)
    ax.set_ylabel("episodes that buck [%]")
    ax.set_title("Bucking, PyBullet against the fast model on the same actions (agreement above)", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    if footer:
        fig.text(0.01, 0.01, footer, fontsize=7, color="0.4")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save_figure(fig, out, 110)
    return out
