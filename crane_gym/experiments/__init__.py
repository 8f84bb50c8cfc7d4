"""Experiment drivers behind the CLI (what writes results/)."""

from __future__ import annotations

import subprocess


def git_commit() -> str:
    """The git commit of the working tree (with ``+dirty`` when it has changes), or unknown."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True)
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
