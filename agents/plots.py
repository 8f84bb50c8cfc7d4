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


def outcome_bars(data: dict[str, Any], path: Path) -> Path:
    """Success and bucking rate per policy, shield off and on (whiskers: min-max over training seeds)."""
    labels = list(data["cells"])
    x = np.arange(len(labels))
    fig = Figure(figsize=(2.0 * len(labels) + 3, 4.0))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, key, title in zip(axes, ("success_rate", "bucking_rate"), ("delivered", "bucked"), strict=True):
        for k, (arm, color) in enumerate((("off", "tab:red"), ("on", "tab:green"))):
            cells = [data["cells"][n][arm] for n in labels]
            rate = np.array([100.0 * c[key] for c in cells])
            lo = np.array(
                [100.0 * c["spread"][key]["min"] if len(c["per_seed"]) > 1 else 100.0 * c[key] for c in cells]
            )
            hi = np.array(
                [100.0 * c["spread"][key]["max"] if len(c["per_seed"]) > 1 else 100.0 * c[key] for c in cells]
            )
            bars = ax.bar(x + (k - 0.5) * 0.38, rate, 0.38, label=f"shield {arm}", color=color)
            ax.errorbar(x + (k - 0.5) * 0.38, rate, yerr=[rate - lo, hi - rate], fmt="none", ecolor="black", lw=1)
            ax.bar_label(bars, fmt="%.0f", fontsize=7)
        ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=8)
        ax.set_title(f"episodes {title} [%]", fontsize=10)
        ax.set_ylim(0, 110)
    axes[0].legend(fontsize=8)
    fig.text(0.01, 0.01, data["command"], fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    save_figure(fig, path, 120)
    return path


def margin_histograms(data: dict[str, Any], path: Path) -> Path:
    """Per-episode minimum force-angle margin, shield off against on, one panel per policy."""
    labels = list(data["cells"])
    fig = Figure(figsize=(2.6 * len(labels) + 1, 3.2))
    axes = fig.subplots(1, len(labels), sharey=True, squeeze=False)
    bins = np.linspace(-10.0, 40.0, 51)
    for ax, label in zip(axes[0], labels, strict=True):
        for arm, color in (("off", "tab:red"), ("on", "tab:green")):
            margins = [e["min_margin_deg"] for e in data["cells"][label][arm]["records"]]
            values = np.clip(margins, bins[0], bins[-1])
            ax.hist(values, bins, color=color, alpha=0.55, label=f"shield {arm}")
        ax.axvline(0.0, color="black", lw=0.8)
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("lowest margin in the episode [deg]", fontsize=8)
    axes[0][0].set_ylabel("episodes")
    axes[0][0].legend(fontsize=7)
    fig.text(0.01, 0.01, data["command"], fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    save_figure(fig, path, 120)
    return path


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
    """Rolling (``window`` episodes) success and bucking rate against training steps;
    one thin line per training seed, one colour per training config."""
    fig = Figure(figsize=(13, 3.6))
    axes = fig.subplots(1, 3)
    colors = mpl.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, (label, dirs) in enumerate(runs.items()):
        for k, d in enumerate(dirs):
            ep = read_episodes(d)
            w = min(window, max(len(ep["timesteps"]) // 4, 1))
            t = ep["timesteps"][w - 1 :]
            for ax, key in zip(axes, ("success", "bucking", "return"), strict=True):
                ax.plot(t, _rolling(ep[key], w), color=colors[c % len(colors)], lw=1, label=label if k == 0 else None)
    for ax, title in zip(axes, ("success rate", "bucking rate", "return"), strict=True):
        ax.set_xlabel("training steps")
        ax.set_title(f"{title} (rolling mean, up to {window} episodes)", fontsize=9)
    axes[0].legend(fontsize=8)
    fig.text(0.01, 0.01, command, fontsize=6, color="gray")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    save_figure(fig, path, 120)
    return path
