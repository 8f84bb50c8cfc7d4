"""Writing result files atomically: a reader (or a crash) never sees half a file.

Each file is written to a temporary name beside it, then renamed over the target
(``os.replace``, atomic on one file system). An exception while writing leaves the old
file, if any, and no temporary behind.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any


@contextlib.contextmanager
def atomic(path: str | Path) -> Iterator[Path]:
    """A temporary path (same folder and suffix, so writers that go by the suffix work)
    to write ``path`` to; renamed onto ``path`` when the block ends without an error."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def save_figure(fig: Any, path: str | Path, dpi: int) -> Path:
    """``fig.savefig(path, dpi=dpi)`` (a matplotlib figure), atomically."""
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=dpi)
    return Path(path)


def write_text(path: str | Path, text: str) -> Path:
    """``path.write_text(text)``, atomically."""
    with atomic(path) as tmp:
        tmp.write_text(text)
    return Path(path)
