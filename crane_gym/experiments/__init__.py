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


def code_tree(commit: str, path: str = "crane_gym") -> str | None:
    """The git tree of ``path`` at ``commit`` (a result's recorded commit): two commits with
    the same tree ran the same package code. None where that is not known (a ``+dirty`` or
    ``unknown`` commit, a commit this clone lacks, no git)."""
    if not commit or commit == "unknown" or commit.endswith("+dirty"):
        return None
    try:
        out = subprocess.run(["git", "rev-parse", f"{commit}:{path}"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip() or None
