"""The crane-gym command line: JSON keys, exit codes, one-line errors, chart files."""

import json
import math
import subprocess
import sys

import pytest

from crane_gym.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_margin_json(capsys, model):
    code, out, _ = run(capsys, "margin", "--alpha", "0", "--beta", "90", "--payload", "1", "--json")
    data = json.loads(out)
    assert code == 0
    assert set(data) >= {"margin_deg", "axis_angles_deg", "critical_axis"}
    assert data["margin_deg"] == pytest.approx(math.degrees(model.margin_scalar(0.0, math.pi / 2, 1.0)))
    assert len(data["axis_angles_deg"]) == 4 and data["critical_axis"] == 0 and data["critical_axis_name"] == "left"


def test_margin_swing_and_crane_file(capsys, tmp_path):
    crane = tmp_path / "c.yaml"
    crane.write_text("m_c: 40.0\n")
    _, light, _ = run(capsys, "margin", "--alpha", "0", "--beta", "90", "--payload", "1", "--json")
    _, heavy, _ = run(
        capsys, "margin", "--alpha", "0", "--beta", "90", "--payload", "1", "--crane", str(crane), "--json"
    )
    _, swung, _ = run(capsys, "margin", "--alpha", "0", "--beta", "90", "--payload", "1", "--theta", "10", "--json")
    assert json.loads(heavy)["margin_deg"] > json.loads(light)["margin_deg"] > json.loads(swung)["margin_deg"]


def test_max_payload_json(capsys):
    code, out, _ = run(
        capsys, "max-payload", "--alpha", "0", "--beta", "90", "--motion", "straight", "--accel", "1", "--json"
    )
    data = json.loads(out)
    assert code == 0 and data["max_payload_kg"] == pytest.approx(1.4187, abs=1e-3)
    assert data["swing_rad"] == {"phi": pytest.approx(4 / 9.81), "theta": pytest.approx(4 / 9.81)}
    _, out, _ = run(
        capsys, "max-payload", "--alpha", "10", "--worst-beta", "--motion", "slew", "--rate", "0.73", "--json"
    )
    assert json.loads(out)["beta_deg"] in (0.0, 90.0, 270.0)
    _, out, _ = run(capsys, "max-payload", "--alpha", "0", "--beta", "90", "--pendulum", "double", "--json")
    assert json.loads(out)["max_payload_kg"] == pytest.approx(0.7638, abs=1e-3)


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["margin", "--alpha", "0", "--beta", "90", "--payload", "-1"], "--payload"),
        (["margin", "--alpha", "120", "--beta", "0", "--payload", "1"], "--alpha"),
        (["margin", "--alpha", "nan", "--beta", "0", "--payload", "1"], "--alpha"),
        (["max-payload", "--alpha", "0", "--beta", "0", "--motion", "straight"], "accel"),
        (["max-payload", "--alpha", "0", "--motion", "static"], "--beta"),
        (["max-payload", "--alpha", "0", "--beta", "0", "--motion", "slew", "--rate", "5"], "rate"),
        (["chart", "--case", "warp:speed=1", "--out", "x.png"], "motion"),
        (["chart", "--case", "circular:speed", "--out", "x.png"], "--case"),
        (["shield-eval", "--jerk-n-per-kg", "0", "--episodes", "1"], "--jerk-n-per-kg"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err


def test_argparse_errors_are_one_line_too():
    proc = subprocess.run([sys.executable, "-m", "crane_gym", "margin", "--alpha", "x"], capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_chart_writes_a_png(capsys, tmp_path):
    out = tmp_path / "chart.png"
    code, _, _ = run(
        capsys, "chart", "--alpha", "30", "45", "--case", "static", "--case", "straight:accel=1", "--out", str(out)
    )
    assert code == 0 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = tmp_path / "alpha.png"
    code, _, _ = run(capsys, "chart", "--kind", "alpha", "--case", "slew:rate=0.73", "--out", str(out))
    assert code == 0 and out.exists()


def test_charts_from_config(capsys, tmp_path):
    config = tmp_path / "charts.yaml"
    config.write_text(
        "charts:\n  - {name: one, kind: polar, max_kg: 10, step_deg: 10,"
        " curves: [{label: s, motion: static, alpha_deg: 0}]}\n"
    )
    code, _, _ = run(capsys, "charts", "--config", str(config), "--out-dir", str(tmp_path / "out"))
    assert code == 0
    assert (tmp_path / "out/one.png").exists() and (tmp_path / "out/data/one.csv").exists()
    summary = (tmp_path / "out/summary.md").read_text()
    assert "crane-gym charts --config" in summary and "| one | s | 2.35 |" in summary
    config.write_text("charts:\n  - {name: one, kind: polar, max_kg: 10, curves: [{motion: static, alpha: 0}]}\n")
    code, _, err = run(capsys, "charts", "--config", str(config), "--out-dir", str(tmp_path / "out"))
    assert code == 2 and "alpha" in err


def test_bench_prints_figures(capsys):
    code, out, _ = run(capsys, "bench", "stability", "--states", "100", "--repeat", "1", "--json")
    data = json.loads(out)
    assert code == 0 and data["single"]["scalar_us"] > 0 and data["double"]["batched_us_per_state"] > 0


def test_agree_prints_the_issues_keys(capsys):
    code, out, _ = run(
        capsys, "agree", "--policy", "random", "--episodes", "2", "--payload-mass", "1.5", "2.5", "--json"
    )
    data = json.loads(out)
    keys = ("episodes", "payload_position_rmse_m", "swing_rmse_rad", "reserve_rmse_n", "bucking_agreement")
    assert code == 0 and set(keys) | {"bucked_pybullet", "bucked_fast"} <= set(data) and data["episodes"] == 2
    assert 0.0 <= data["bucking_agreement"] <= 1.0 and data["bucked_pybullet"] <= 2 and "records" not in data


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["agree", "--policy", "warp"], "--policy"),
        (["agree", "--episodes", "0"], "--episodes"),
        (["agree", "--payload-mass", "2", "1"], "--payload-mass"),
        (["bench", "fast", "--num-envs", "0", "--states", "1"], "--num-envs"),
        (["bench", "sim", "--num-envs", "8"], "--num-envs"),
        (["bench", "sim", "--shield"], "--shield"),
    ],
)
def test_bad_fast_env_arguments_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and needle in err


def test_agree_all_config_names_the_bad_field(tmp_path):
    from crane_gym import configio
    from crane_gym.configio import ConfigError
    from crane_gym.experiments.agree import AgreeConfig

    path = tmp_path / "agree.yaml"
    path.write_text("cells:\n  - {policy: zv-half, pendulum: triple, episodes: 2}\n")
    with pytest.raises(ConfigError, match=r"cells\[0\].pendulum"):
        configio.load(AgreeConfig, path)
    path.write_text("cells: []\n")
    with pytest.raises(ConfigError, match="cells"):
        configio.load(AgreeConfig, path)


def test_bench_fast_prints_the_ratio(capsys):
    code, out, _ = run(capsys, "bench", "fast", "--num-envs", "8", "--states", "2", "--repeat", "1", "--json")
    data = json.loads(out)
    assert code == 0 and {"fast_env_steps_per_s", "pybullet_env_steps_per_s", "ratio"} <= set(data)
    assert data["ratio"] == pytest.approx(data["fast_env_steps_per_s"] / data["pybullet_env_steps_per_s"])
    assert data["double"]["fast_env_steps_per_s"] > 0
    argv = ("bench", "fast", "--num-envs", "4", "--states", "2", "--repeat", "1", "--shield", "--json")
    code, out, _ = run(capsys, *argv)
    for pendulum in ("single", "double"):  # the batched shield's rate and overhead, in the same run
        d = json.loads(out)[pendulum]
        assert code == 0 and d["shield_overhead_of_env_step"] == pytest.approx(
            d["fast_env_steps_per_s"] / d["shielded_fast_env_steps_per_s"] - 1.0
        )
        assert d["shield_overhead_of_env_step_all_at_once"] == pytest.approx(
            d["fast_env_steps_per_s"] / d["shielded_fast_env_steps_per_s_all_at_once"] - 1.0
        )


def test_only_user_errors_exit_2(capsys, monkeypatch):
    """Bad input is one line and exit 2; a bug (any other exception) keeps its traceback."""
    import crane_gym.cli.stability as stability

    assert main(["margin", "--alpha", "0", "--beta", "0", "--payload", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--payload" in err

    def broken(args):
        raise ValueError("an internal bug")

    monkeypatch.setattr(stability, "cmd_margin", broken)
    from crane_gym.cli import build_parser

    args = build_parser().parse_args(["margin", "--alpha", "0", "--beta", "0", "--payload", "1"])
    assert args.func is broken
    with pytest.raises(ValueError, match="internal bug"):
        main(["margin", "--alpha", "0", "--beta", "0", "--payload", "1"])


def test_record_errors_are_one_line(capsys, tmp_path):
    assert main(["record", "--out", "/proc/x.gif", "--steps", "2"]) == 2
    assert "--out: cannot write /proc/x.gif" in capsys.readouterr().err
    assert main(["record", "--out", str(tmp_path / "x.png")]) == 2
    assert main(["record", "--policy", "greedy", "--out", str(tmp_path / "x.gif")]) == 2
    assert "--policy" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["record", "shield-eval", "shield-trace"])
def test_policy_help_lists_every_named_policy(command, capsys):
    from crane_gym.cli import main
    from crane_gym.experiments.policies import NAMES

    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert all(name in text for name in NAMES)
