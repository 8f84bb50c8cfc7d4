"""Validation machinery: manoeuvre profiles, the simulated max payload search, reports, CLI."""

import json
import math
from pathlib import Path

import pytest

from crane_gym.cli import main
from crane_gym.configio import ConfigError
from crane_gym.dynamics.drive import Drive
from crane_gym.sim import CraneSim
from crane_gym.stability.swing import bang_coast_bang_timed_swing
from crane_gym.validation import manoeuvres as mv
from crane_gym.validation.cases import VALIDATION_SIM, Case
from crane_gym.validation.report import load_validation_specs, write_validation
from crane_gym.validation.runner import run, simulated_max_payload

ROOT = Path(__file__).resolve().parents[2]
DT = VALIDATION_SIM.dt


def play(manoeuvre, params, drive=None):
    """Integrate the specified motion alone (no physics)."""
    drive = drive or Drive(alpha=manoeuvre.start_alpha or 0.0)
    for n, command in manoeuvre.segments:
        for _ in range(n):
            drive.advance(command, VALIDATION_SIM, params.gamma_max, params.l_c)
    return drive


def test_in_phase_coast(lab):
    period = 2 * math.pi * math.sqrt(lab.l / lab.g)
    # accelerating for half a period leaves the payload at the rear extreme: brake at once
    assert mv.bang_coast_bang_coast_time(1.0, period / 2, lab.l, lab.g) % period == pytest.approx(0.0, abs=1e-9)
    # after 3/2 periods it is at the rear extreme again
    assert mv.bang_coast_bang_coast_time(1.0, 1.5 * period, lab.l, lab.g) % period == pytest.approx(0.0, abs=1e-9)


def test_timed_swing_formula_against_the_linear_pendulum(lab):
    """(2 |sin(w t_a / 2)| + 2) M / g for accel steps of any length, braking in phase."""
    cable, accel, t_a = 0.5, 1.0, 1.0
    w = math.sqrt(lab.g / cable)
    coast = mv.bang_coast_bang_coast_time(accel, accel * t_a, cable, lab.g)
    dt, phi, rate, peak, t = 1e-4, 0.0, 0.0, 0.0, 0.0
    while t < 2 * t_a + coast + 2 * (2 * math.pi / w):
        a = accel if t < t_a else 0.0 if t < t_a + coast else -accel if t < 2 * t_a + coast else 0.0
        rate += (-(w**2) * phi - a / cable) * dt  # semi-implicit Euler of phi'' = -w^2 phi - a / l
        phi += rate * dt
        peak, t = max(peak, abs(phi)), t + dt
    assert peak == pytest.approx(bang_coast_bang_timed_swing(accel, t_a, cable, lab.g), rel=2e-3)


def test_profiles_reach_their_targets(lab):
    d = play(mv.bang_coast_bang(1.0, 1.0, lab.l, lab.g, DT, settle=1.0), lab)
    assert d.v == pytest.approx(0.0, abs=1e-12)
    d = play(mv.slew(0.5, 0.73, DT, settle=0.5), lab)
    assert d.beta == pytest.approx(2 * math.pi, abs=0.01) and d.beta_dot == pytest.approx(0.0, abs=1e-12)
    for accel in (0.05, 0.25, 0.5):
        m = mv.luff_down(accel, 0.59, math.pi / 2, math.radians(20), DT, settle=0.5)
        d = play(m, lab)
        assert d.alpha == pytest.approx(math.radians(20), abs=2e-3) and d.alpha_dot == pytest.approx(0.0, abs=1e-12)
    d = play(mv.circular(2.0, lab.gamma_max, DT, hold_s=1.0), lab)
    assert (d.v, d.gamma) == (pytest.approx(2.0), pytest.approx(lab.gamma_max))
    with pytest.raises(ValueError, match="luff"):
        mv.luff_down(0.1, 0.5, 0.2, 0.5, DT)


def test_simulated_static_max_payload_matches_the_analytic_one(lab):
    case = Case("static", 0.0, 90.0)
    predicted = case.predicted_kg(lab)
    with CraneSim(lab, VALIDATION_SIM) as sim:
        simulated = simulated_max_payload(sim, case.manoeuvre(lab, DT), 0.0, math.pi / 2, predicted)
        assert simulated == pytest.approx(predicted, rel=0.03)
        assert not run(sim, case.manoeuvre(lab, DT), 0.0, math.pi / 2, 0.9 * simulated).bucked


def test_case_validation_and_slew_prediction(lab, model):
    with pytest.raises(ValueError, match="motion"):
        Case("hover", 0.0, 0.0)
    with pytest.raises(ValueError, match="accel"):
        Case("straight", 0.0, 0.0, accel=-1.0)
    with pytest.raises(ValueError, match="alpha"):
        Case("static", 85.0, 0.0)
    assert Case("straight", 30.0, 0.0).speed == 1.0  # defaults of the thesis cases
    slew = Case("slew", 10.0, 0.0, rate=0.73)
    worst = min(Case("luff", 10.0, b, rate=0.0001).predicted_kg(lab) for b in (0.0, 90.0, 270.0))  # ~static
    assert slew.predicted_kg(lab) < worst


def test_committed_config_loads_and_bad_configs_are_rejected(tmp_path):
    charts = load_validation_specs(ROOT / "configs/validation/thesis.yaml")
    assert {c.pendulum for c in charts} == {"single", "double"}
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "charts:\n  - {name: a, kind: polar, max_kg: 5, sweep_deg: [0], curves: [{motion: static, alpha_deg: 0, warp: 1}]}\n"
    )
    with pytest.raises(ConfigError, match="warp"):
        load_validation_specs(bad)
    bad.write_text(
        "charts:\n  - {name: a, kind: polar, max_kg: 5, sweep_deg: [0], curves: [{motion: straight, accel: -2, alpha_deg: 0}]}\n"
    )
    with pytest.raises(ConfigError, match="accel"):
        load_validation_specs(bad)


def test_write_validation_report(tmp_path, lab):
    config = tmp_path / "v.yaml"
    config.write_text(
        "charts:\n  - {name: tiny, kind: polar, max_kg: 5, sweep_deg: [90, 270],"
        " curves: [{label: static, motion: static, alpha_deg: 0}]}\n"
    )
    written = write_validation(lab, load_validation_specs(config), tmp_path / "out", "test", workers=1)
    assert {p.name for p in written} == {"tiny.png", "validation.json", "summary.md"}
    cases = json.loads((tmp_path / "out/validation.json").read_text())["cases"]
    assert [c["beta_deg"] for c in cases] == [90.0, 270.0]
    assert cases[0]["simulated_kg"] == pytest.approx(cases[1]["simulated_kg"], rel=0.01)  # the crane is symmetric


def test_cli_validate_json(capsys):
    assert main(["validate", "static", "--alpha", "30", "--beta", "60", "--json", "--workers", "1"]) == 0
    case = json.loads(capsys.readouterr().out)["cases"][0]
    assert set(case) == {"alpha_deg", "beta_deg", "predicted_kg", "simulated_kg"}
    assert case["simulated_kg"] == pytest.approx(case["predicted_kg"], rel=0.03)


def test_cli_validate_swing(capsys):
    assert main(["validate", "swing", "--accel", "1", "--speed", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["max_swing_rad"] == pytest.approx(4 / 9.81, rel=0.1)
    assert data["linear_prediction_rad"] == pytest.approx(4 / 9.81, rel=0.01)  # 1 s is half a period for l = 1 m
    # l = 0.5 m: accelerating for 1 s is 0.70 periods, out of phase: (2 |sin(w t / 2)| + 2) M / g
    assert main(["validate", "swing", "--accel", "1", "--speed", "1", "--cable", "0.5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["linear_prediction_rad"] < 0.95 * data["four_m_over_g_rad"]
    assert data["max_swing_rad"] == pytest.approx(data["linear_prediction_rad"], rel=0.05)


@pytest.mark.parametrize(
    "argv",
    [
        ["validate", "swing", "--accel", "1"],
        ["validate", "straight", "--accel", "-1"],
        ["validate", "static", "--alpha", "85"],
    ],
)
def test_cli_validate_bad_arguments(capsys, argv):
    assert main(argv) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
