"""Figures of the agent evaluation: outcomes per cell, minimum-margin histograms, and
learning curves (success and bucking rate against training steps) from ``episodes.csv``."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from crane_gym.fileio import save_figure

ARMS = (("off", "tab:red"), ("on", "tab:green"))


def _finish(fig: Figure, command: str, path: Path) -> Path:
    """The command in the footer, the layout, and the file written atomically."""
    fig.text(0.01, 0.005, command, fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    save_figure(fig, path, 110)
    return path


def outcome_bars(data: dict[str, Any], path: Path) -> Path:
    """Success and bucking rate per policy, shield off and on, one row per block
    (pendulum and regime); whiskers: min-max over training seeds."""
    blocks = data["cells"]
    width = max(len(cells) for cells in blocks.values())
    fig = Figure(figsize=(1.6 * width + 3, 3.2 * len(blocks) + 0.4))
    axes = fig.subplots(len(blocks), 2, sharey=True, squeeze=False)
    for row, (key, cells) in zip(axes, blocks.items(), strict=True):
        labels = list(cells)
        x = np.arange(len(labels))
        for ax, stat, title in zip(row, ("success_rate", "bucking_rate"), ("delivered", "bucked"), strict=True):
            for k, (arm, color) in enumerate(ARMS):
                arms = [cells[n][arm] for n in labels]
                rate = np.array([100.0 * c[stat] for c in arms])
                spread = [c["spread"][stat] if len(c["per_seed"]) > 1 else None for c in arms]
                lo = np.array([100.0 * sp["min"] if sp else r for sp, r in zip(spread, rate, strict=True)])
                hi = np.array([100.0 * sp["max"] if sp else r for sp, r in zip(spread, rate, strict=True)])
                bars = ax.bar(x + (k - 0.5) * 0.38, rate, 0.38, label=f"shield {arm}", color=color)
                ax.errorbar(x + (k - 0.5) * 0.38, rate, yerr=[rate - lo, hi - rate], fmt="none", ecolor="black", lw=1)
                ax.bar_label(bars, fmt="%.0f", fontsize=6)
            ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=7)
            ax.set_title(f"{key}: episodes {title} [%]", fontsize=9)
            ax.set_ylim(0, 115)
    axes[0][0].legend(fontsize=7)
    return _finish(fig, data["command"], path)


def delivery_times(data: dict[str, Any], path: Path) -> Path:
    """Distribution of the delivery times (delivered episodes only) per policy, shield
    off and on, one panel per block (pendulum and regime)."""
    blocks = data["cells"]
    width = max(len(cells) for cells in blocks.values())
    fig = Figure(figsize=(1.5 * width + 2, 2.9 * len(blocks) + 0.4))
    axes = fig.subplots(len(blocks), 1, squeeze=False)
    for ax, (key, cells) in zip(axes[:, 0], blocks.items(), strict=True):
        labels = list(cells)
        for k, (arm, color) in enumerate(ARMS):
            times = [[e["time_s"] for e in cells[n][arm]["records"] if e["outcome"] == "delivered"] for n in labels]
            pos = np.arange(len(labels)) + (k - 0.5) * 0.38
            shown = [(p, t) for p, t in zip(pos, times, strict=True) if t]
            if shown:
                parts = ax.boxplot(
                    [t for _, t in shown],
                    positions=[p for p, _ in shown],
                    widths=0.32,
                    patch_artist=True,
                    showfliers=False,
                )
                for box in parts["boxes"]:
                    box.set(facecolor=color, alpha=0.6)
            ax.plot([], [], color=color, lw=6, alpha=0.6, label=f"shield {arm}")
        ax.set_xticks(np.arange(len(labels)), labels, rotation=15, ha="right", fontsize=7)
        ax.set_ylabel("delivery time [s]", fontsize=8)
        ax.set_title(f"{key}: delivered episodes (box: quartiles, whiskers: 1.5 IQR)", fontsize=9)
    axes[0][0].legend(fontsize=7)
    return _finish(fig, data["command"], path)


def margin_histograms(data: dict[str, Any], path: Path) -> Path:
    """Per-episode lowest force-angle margin, shield off against on: one row per block,
    one panel per policy."""
    blocks = data["cells"]
    width = max(len(cells) for cells in blocks.values())
    fig = Figure(figsize=(2.3 * width + 1, 2.5 * len(blocks) + 0.4))
    axes = fig.subplots(len(blocks), width, sharey="row", squeeze=False)
    bins = np.linspace(-10.0, 40.0, 51)
    for row, (key, cells) in zip(axes, blocks.items(), strict=True):
        for ax in row[len(cells) :]:
            ax.set_visible(False)
        for ax, label in zip(row, cells, strict=False):
            for arm, color in ARMS:
                margins = [e["min_margin_deg"] for e in cells[label][arm]["records"]]
                ax.hist(np.clip(margins, bins[0], bins[-1]), bins, color=color, alpha=0.55, label=f"shield {arm}")
            ax.axvline(0.0, color="black", lw=0.8)
            ax.set_title(f"{key}: {label}", fontsize=7)
            ax.tick_params(labelsize=6)
        row[0].set_ylabel("episodes", fontsize=7)
    axes[-1][0].set_xlabel("lowest margin in the episode [deg]", fontsize=7)
    axes[0][0].legend(fontsize=6)
    return _finish(fig, data["command"], path)


def read_episodes(run_dir: Path) -> dict[str, np.ndarray]:
    """``episodes.csv`` of a training run as arrays (timesteps, success, bucking, return)."""
    with (Path(run_dir) / "episodes.csv").open() as f:
        rows = list(csv.DictReader(f))
    return {
        "timesteps": np.array([int(r["timesteps"]) for r in rows]),
        "success": np.array([r["end"] == "delivered" for r in rows], dtype=float),
        "bucking": np.array([r["end"] == "bucking" for r in rows], dtype=float),
        "return": np.array([float(r["return"]) for r in rows]),
    }


def _rolling(values: np.ndarray, window: int) -> np.ndarray:
    kernel = np.ones(window) / window
    return np.convolve(values, kernel, mode="valid") if len(values) >= window else np.array([])


def learning_curves(runs: dict[str, list[Path]], path: Path, command: str, window: int = 50) -> Path:
    """Rolling (``window`` episodes) success and bucking rate and return against
    training steps, and the safety during training: cumulative buckings against
    training steps (one line per training run: seed and pendulum; one colour per label)."""
    fig = Figure(figsize=(17, 3.6))
    axes = fig.subplots(1, 4)
    colors = mpl.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, (label, dirs) in enumerate(runs.items()):
        for k, d in enumerate(dirs):
            ep = read_episodes(d)
            w = min(window, max(len(ep["timesteps"]) // 4, 1))
            t = ep["timesteps"][w - 1 :]
            color = colors[c % len(colors)]
            for ax, key in zip(axes[:3], ("success", "bucking", "return"), strict=True):
                ax.plot(t, _rolling(ep[key], w), color=color, lw=1, label=label if k == 0 else None)
            axes[3].plot(ep["timesteps"], np.cumsum(ep["bucking"]), color=color, lw=1)
    for ax, title in zip(axes[:3], ("success rate", "bucking rate", "return"), strict=True):
        ax.set_xlabel("training steps")
        ax.set_title(f"{title} (rolling mean, up to {window} episodes)", fontsize=9)
    axes[3].set_xlabel("training steps")
    axes[3].set_title("safety during training: cumulative buckings", fontsize=9)
    axes[0].legend(fontsize=8)
    fig.text(0.01, 0.01, command, fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    save_figure(fig, path, 120)
    return path
