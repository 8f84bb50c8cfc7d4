"""Fuzzing with hypothesis: bad input gets a clear error (a ``ValueError``, the library's
:class:`~crane_gym.errors.UserError` and ``ConfigError`` among them) or a finite result,
never another exception, a silent NaN or a crash inside PyBullet. Examples per test: 50
(the default run and CI, derandomized there), 1000 with ``--hypothesis-profile=long``
(results/reliability/README.md)."""

import json
import math

import gymnasium
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import crane_gym  # noqa: F401
from crane_gym import configio
from crane_gym.cli import main
from crane_gym.errors import UserError

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
#: Floats as a careless caller passes them: ordinary, huge, tiny, infinite, NaN.
wild = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, -1.0, 1e30, -1e30, 1e-30, 1e308, math.nan, math.inf]),
    st.integers(-(10**6), 10**6),
)
#: Anything an action could be passed as.
actions = st.one_of(
    hnp.arrays(
        st.sampled_from([np.float32, np.float64]),
        hnp.array_shapes(min_dims=0, max_dims=3, max_side=5),
        elements=st.floats(allow_nan=True, allow_infinity=True, width=32),
    ),
    hnp.arrays(np.int64, hnp.array_shapes(min_dims=0, max_dims=2, max_side=5)),
    st.lists(wild, max_size=6),
    wild,
    st.sampled_from([None, "accelerate", [[0.1, 0.2, 0.3, 0.4]], (0.1, 0.2, 0.3, 0.4)]),
)


@pytest.fixture(scope="module")
def envs():
    made = {"pybullet": gymnasium.make("MobileBoomCrane-v0"), "fast": gymnasium.make("MobileBoomCraneFast-v0")}
    for env in made.values():  # Gymnasium's PassiveEnvChecker breaks for good if the very first reset raises
        env.reset(seed=0)
    yield made
    for env in made.values():
        env.close()


def _finite(obs, reward):
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


@FAST
@given(action=actions, which=st.sampled_from(["pybullet", "fast"]))
def test_step_with_anything(envs, action, which):
    env = envs[which]
    env.reset(seed=0)
    try:
        obs, reward, *_ = env.step(action)
    except ValueError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    _finite(obs, reward)


option_values = st.one_of(wild, st.text(max_size=3), st.lists(wild, max_size=3), st.none())


@FAST
@given(
    options=st.dictionaries(
        st.sampled_from(["payload_mass", "alpha", "beta", "heading", "target", "payload", "seed"]),
        option_values,
        max_size=3,
    ),
    which=st.sampled_from(["pybullet", "fast"]),
)
def test_reset_options(envs, options, which):
    env = envs[which]
    try:
        obs, _ = env.reset(seed=1, options=options)
    except (ValueError, TypeError) as exc:
        assert isinstance(exc, ValueError), f"{type(exc).__name__}: {exc}"
        return
    assert np.all(np.isfinite(obs))
    obs, reward, *_ = env.step(np.zeros(4, np.float32))
    _finite(obs, reward)


kwarg_values = st.one_of(
    wild,
    st.tuples(wild, wild),
    st.lists(wild, max_size=3),
    st.text(max_size=4),
    st.booleans(),
    st.none(),
    st.dictionaries(st.sampled_from(["accel", "speed_max", "progress", "tolerance", "bogus"]), wild, max_size=2),
)
KWARGS = [
    "payload_mass_range",
    "target_distance_range",
    "frame_skip",
    "limits",
    "reward_weights",
    "success",
    "start_luff_range",
    "start_margin_deg",
    "start_reserve_n",
    "cost_margin_deg",
    "pendulum",
]


@settings(deadline=None)
@given(
    name=st.sampled_from(KWARGS),
    value=kwarg_values,
    env_id=st.sampled_from(["MobileBoomCrane-v0", "MobileBoomCraneFast-v0"]),
)
def test_every_kwarg(name, value, env_id):
    try:
        env = gymnasium.make(env_id, **{name: value})
    except ValueError as exc:
        assert name in str(exc) or "payload_mass_range" in str(exc), str(exc)
        return
    try:
        obs, _ = env.reset(seed=0)
        obs, reward, *_ = env.step(np.zeros(4, np.float32))
        _finite(obs, reward)
    except ValueError as exc:  # a start distribution no pose meets: named at reset
        assert "\n" not in str(exc)
    finally:
        env.close()


numbers = st.one_of(wild.map(str), st.sampled_from(["1e400", "-0", "nan", "inf", "x", ""]))
COMMANDS = {
    "margin": ["--alpha", "--beta", "--payload", "--phi", "--theta", "--slope-pitch"],
    "max-payload": ["--alpha", "--beta", "--accel", "--speed", "--rate", "--steer"],
}


@settings(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    command=st.sampled_from(sorted(COMMANDS)),
    data=st.data(),
    motion=st.sampled_from(["static", "straight", "circular", "slew", "luff"]),
)
def test_cli_numbers(command, data, motion, capsys):
    flags = data.draw(st.lists(st.sampled_from(COMMANDS[command]), min_size=1, max_size=4, unique=True))
    argv = [command, "--json"]
    for flag in flags:
        argv += [flag, data.draw(numbers)]
    if command == "max-payload":
        argv += ["--motion", motion]
    for required in ("--alpha", "--beta", "--payload") if command == "margin" else ("--alpha",):
        if required not in flags:
            argv += [required, "10"]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse: a value that is not a number
        code = exc.code
    out = capsys.readouterr()
    assert code in (0, 2), argv
    if code == 2:
        assert out.err.count("\n") == 1, out.err
    else:
        values = json.loads(out.out)
        assert all(math.isfinite(v) for v in _numbers(values)), (argv, values)


def _numbers(data):
    if isinstance(data, dict):
        for v in data.values():
            yield from _numbers(v)
    elif isinstance(data, list):
        for v in data:
            yield from _numbers(v)
    elif isinstance(data, float):
        yield data


def _config_classes():
    from agents.config import TrainConfig
    from agents.evaluate import GridConfig
    from crane_gym.experiments.agree import AgreeConfig
    from crane_gym.experiments.shield import CalibrationConfig, EvalConfig
    from crane_gym.params import CraneParams
    from crane_gym.sim import SimConfig

    return [TrainConfig, GridConfig, AgreeConfig, CalibrationConfig, EvalConfig, CraneParams, SimConfig]


yaml_values = st.recursive(
    st.one_of(wild, st.text(max_size=5), st.booleans(), st.none()),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=2),
    max_leaves=6,
)


@settings(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data(), index=st.integers(0, 6))
def test_config_files(tmp_path, data, index):
    import dataclasses

    cls = _config_classes()[index]
    names = [f.name for f in dataclasses.fields(cls)] + ["bogus"]
    content = data.draw(st.dictionaries(st.sampled_from(names), yaml_values, max_size=3))
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(content) if data.draw(st.booleans()) else data.draw(st.text(max_size=20)))
    try:
        configio.load(cls, path)
    except ValueError as exc:
        assert isinstance(exc, UserError), f"{type(exc).__name__}: {exc}"
        assert "\n" not in str(exc).strip() or "YAML" in str(exc)


BAD_ARGS = [
    ["margin", "--alpha", "0", "--beta", "90", "--payload", "1e308"],
    ["margin", "--alpha", "nan", "--beta", "90", "--payload", "1"],
    ["max-payload", "--alpha", "0", "--beta", "0", "--motion", "straight", "--accel", "1e300"],
    ["max-payload", "--alpha", "0", "--motion", "slew", "--rate", "1e300", "--worst-beta"],
    ["max-payload", "--alpha", "0", "--beta", "0", "--motion", "circular", "--speed", "1e300"],
    ["max-payload", "--alpha", "0", "--beta", "0", "--motion", "luff", "--rate", "1e200"],
    ["chart", "--alpha", "200", "--case", "static", "--out", "/tmp/never.png"],
    ["chart", "--case", "straight:accel=x", "--out", "/tmp/never.png"],
    ["charts", "--config", "/nonexistent.yaml"],
    ["validate", "static", "--alpha", "85", "--beta", "0"],
    ["validate", "swing", "--accel", "1"],
    ["validate-all", "--config", "/nonexistent.yaml"],
    ["shield-eval", "--policy", "greedy", "--episodes", "1"],
    ["shield-eval", "--episodes", "0"],
    ["shield-eval", "--policy", "random", "--episodes", "1", "--payload-mass", "2", "1"],
    ["shield-eval-all", "--config", "/nonexistent.yaml"],
    ["shield-calibrate", "--config", "/nonexistent.yaml"],
    ["record", "--out", "/proc/x.gif", "--steps", "2"],
    ["record", "--out", "x.txt"],
    ["record", "--policy", "model:/nonexistent", "--out", "x.gif"],
    ["agree", "--policy", "model:x", "--episodes", "1"],
    ["agree", "--episodes", "0"],
    ["agree-all", "--config", "/nonexistent.yaml"],
    ["bench", "sim", "--states", "0"],
    ["bench", "stability", "--shield"],
    ["soak", "--steps", "0"],
    ["soak", "--env", "MobileBoomCraneFast-v0", "--shield", "--steps", "10"],
    ["margin", "--alpha", "0", "--beta", "0", "--payload", "1", "--crane", "/nonexistent.yaml"],
]


@pytest.mark.parametrize("argv", BAD_ARGS, ids=[" ".join(a[:2]) + f" #{k}" for k, a in enumerate(BAD_ARGS)])
def test_every_subcommand_rejects_bad_input_in_one_line(argv, capsys):
    import warnings

    warnings.simplefilter("error")  # a RuntimeWarning on the way would be a second line
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
