"""Reading YAML configs into typed objects: ``yaml.safe_load``, unknown keys rejected.

Every error is a :class:`ConfigError` that names the offending field, so a typo in a
config file fails loudly instead of silently falling back to a default.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml

from crane_gym.errors import UserError

T = TypeVar("T")


class ConfigError(UserError):
    """A config or parameter value is invalid; ``field`` names it."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``1e9`` and ``2.5E-3`` as floats (YAML 1.2;
    YAML 1.1 wants a dot in the mantissa and reads them as strings)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_mapping(path: str | Path) -> dict[str, Any]:
    """Read a YAML file whose top level must be a mapping."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(str(path), f"cannot read config file ({exc.strerror})") from exc
    try:
        data = yaml.load(text, Loader=_Loader)  # a SafeLoader: no arbitrary objects
    except yaml.YAMLError as exc:
        raise ConfigError(str(path), f"not valid YAML ({exc})") from exc
    if not isinstance(data, Mapping):
        raise ConfigError(str(path), "the top level must be a mapping of keys to values")
    return dict(data)


def load(cls: type[T], path: str | Path) -> T:
    """A typed config from the YAML file ``path``: the one loader of every config.

    The top level must be a mapping; keys that are not fields of the dataclass ``cls``
    are rejected, missing ones take the defaults (a field without a default must be
    there). ``cls.from_dict(data, where)`` builds it where the class has one (nested
    configs), else ``cls(**data)``, whose ``__post_init__`` validates the values."""
    data = load_mapping(path)
    build = getattr(cls, "from_dict", None)
    if build is not None:
        return build(data, where=str(path))
    names = [f.name for f in dataclasses.fields(cls)]
    reject_unknown(data, names, "")
    required = [
        f.name
        for f in dataclasses.fields(cls)
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    for name in required:
        if name not in data:
            raise ConfigError(name, f"missing (a required key of {path})")
    return cls(**data)


def reject_unknown(data: Mapping[str, Any], allowed: Iterable[str], where: str) -> None:
    """Raise if ``data`` has keys outside ``allowed``."""
    allowed = set(allowed)
    unknown = sorted(str(k) for k in data if k not in allowed)
    if unknown:
        raise ConfigError(
            f"{where}.{unknown[0]}" if where else unknown[0],
            f"unknown key (allowed: {', '.join(sorted(allowed))})",
        )


def as_float(value: Any, field: str) -> float:
    """A finite real number (bools and strings are rejected, not coerced)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(field, f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(field, f"must be finite, got {value}")
    return value


def as_int(value: Any, field: str, low: int = 1) -> int:
    """An integer of at least ``low`` (bools and floats are rejected, not coerced)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(field, f"expected an integer >= {low}, got {value!r}")
    return value


def as_mass_range(value: Any, field: str) -> tuple[float, float]:
    """A payload mass range [low, high] in kg with 0 < low <= high."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(field, f"expected [low, high] in kg, got {value!r}")
    lo, hi = (as_float(v, field) for v in value)
    if not 0.0 < lo <= hi:
        raise ConfigError(field, f"need 0 < low <= high, got [{lo}, {hi}]")
    return lo, hi


def as_choice(value: Any, field: str, choices: Iterable[str]) -> str:
    """One of a fixed set of strings."""
    choices = tuple(choices)
    if value not in choices:
        raise ConfigError(field, f"expected one of {', '.join(choices)}, got {value!r}")
    return value
