"""CraneParams: the doc's defaults, YAML loading, and validation naming the field."""

import math
from pathlib import Path

import pytest

from crane_gym import CraneParams
from crane_gym.configio import ConfigError

ROOT = Path(__file__).resolve().parents[1]

# Table 1 of shared/docs/crane-model.md
DOC_TABLE = {
    "m_c": 24.9, "m_b": 8.0, "l_c": 1.10, "b_c": 0.70, "l_a": 0.30, "l_a2": 0.28, "h": 0.14,
    "l_b": 1.70, "l_bcom": 0.80, "l_com": 0.12, "b_com": 0.0, "r": 0.14, "l": 1.0, "m1": 1.0,
    "stiff": 250000.0, "damp": 1000.0, "gamma_max": 0.35, "g": 9.81,
}  # fmt: skip


def test_defaults_are_the_lab_apparatus(lab):
    for name, value in DOC_TABLE.items():
        assert getattr(lab, name) == value, name
    assert lab.pendulum == "single"
    assert lab.l_c / math.tan(lab.gamma_max) == pytest.approx(3.0, abs=0.05)  # turning radius ~3 m [3.16]


def test_lab_yaml_equals_defaults(lab):
    assert CraneParams.from_yaml(ROOT / "configs/crane/lab.yaml") == lab


def test_double_pendulum_segments(lab):
    double = lab.replace(pendulum="double", l1=0.3)
    assert double.is_double and double.l2 == pytest.approx(0.7)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"m_c": -1.0}, "m_c"),
        ({"m_b": 0.0}, "m_b"),
        ({"l_b": float("nan")}, "l_b"),
        ({"g": float("inf")}, "g"),
        ({"l": 0.01}, "l"),
        ({"l_a": 0.6}, "l_a"),
        ({"l_a2": 0.5}, "l_a2"),
        ({"l_com": 0.55}, "l_com"),
        ({"b_com": -0.4}, "b_com"),
        ({"l_bcom": 1.8}, "l_bcom"),
        ({"damp": -1.0}, "damp"),
        ({"gamma_max": 1.6}, "gamma_max"),
        ({"pendulum": "triple"}, "pendulum"),
        ({"pendulum": "double", "l1": 1.0}, "l1"),
        ({"m1": "heavy"}, "m1"),
        ({"r": True}, "r"),
    ],
)
def test_bad_values_name_the_field(lab, changes, field):
    with pytest.raises(ConfigError) as err:
        lab.replace(**changes)
    assert err.value.field == field
    assert str(err.value).startswith(field)


def test_yaml_rejects_unknown_keys_and_non_mappings(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("m_c: 20\nboom_mass: 3\n")
    with pytest.raises(ConfigError, match="boom_mass"):
        CraneParams.from_yaml(bad)
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="mapping"):
        CraneParams.from_yaml(bad)
    with pytest.raises(ConfigError, match="cannot read"):
        CraneParams.from_yaml(tmp_path / "missing.yaml")


def test_yaml_values_are_not_evaluated(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("m_c: '2 * 12'\n")
    with pytest.raises(ConfigError, match="expected a number"):
        CraneParams.from_yaml(bad)


def test_params_are_immutable(lab):
    with pytest.raises(AttributeError):
        lab.m_c = 3.0


def test_one_loader_for_every_config(tmp_path):
    """configio.load: unknown and missing keys name the field; from_dict where a class has one."""
    from dataclasses import dataclass

    from crane_gym import configio

    @dataclass(frozen=True)
    class Cfg:
        name: str
        n: int = 1

    path = tmp_path / "c.yaml"
    path.write_text("name: a\nn: 3\n")
    assert configio.load(Cfg, path) == Cfg("a", 3)
    path.write_text("n: 3\n")
    with pytest.raises(ConfigError, match=r"^name: missing"):
        configio.load(Cfg, path)
    path.write_text("name: a\nm: 3\n")
    with pytest.raises(ConfigError, match=r"^m: unknown key"):
        configio.load(Cfg, path)
    path.write_text("l: 1.2\n")
    assert configio.load(CraneParams, path) == CraneParams(l=1.2)  # through CraneParams.from_dict


def test_yaml_reads_scientific_notation_and_rejects_a_crushed_crane(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("stiff: 2.5e5\ndamp: 1E3\n")
    assert CraneParams.from_yaml(path) == CraneParams()
    path.write_text("m_c: 1e9\n")  # YAML 1.1 would read a string here
    with pytest.raises(ConfigError, match=r"^stiff: the crane's weight would press the tyre springs"):
        CraneParams.from_yaml(path)
