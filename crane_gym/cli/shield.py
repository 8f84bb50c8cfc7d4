"""``shield-eval``, ``shield-trace``, ``shield-eval-all``, ``shield-compare``, ``shield-cost``,
``shield-safety``, ``shield-calibrate``: the stability shield's experiments."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

from crane_gym.cli.common import add_batch_args, at_least, batch_command, emit, footer
from crane_gym.errors import UserError
from crane_gym.fileio import write_text
from crane_gym.params import PENDULUMS


def _shield_flags(args: argparse.Namespace) -> dict[str, Any]:
    """The shield's settings of ``_add_shield_args``' flags, each checked (the defaults
    where a flag is not given): ``threshold_n``, ``recover``, ``pushes``, ``backups``,
    ``jerk_n_per_kg``."""
    from crane_gym.wrappers.shield import (
        DEFAULT_BACKUPS,
        DEFAULT_PUSHES,
        DEFAULT_RECOVER,
        DEFAULT_THRESHOLD_N,
        JERK_N_PER_KG,
        backup_names,
        check_jerk,
    )

    return {
        "threshold_n": DEFAULT_THRESHOLD_N if args.threshold is None else args.threshold,
        "recover": DEFAULT_RECOVER if args.recover is None else args.recover,
        "pushes": DEFAULT_PUSHES if args.pushes is None else args.pushes,
        "backups": backup_names(args.backups or DEFAULT_BACKUPS, "--backups"),
        "jerk_n_per_kg": check_jerk(
            JERK_N_PER_KG if args.jerk_n_per_kg is None else args.jerk_n_per_kg, "--jerk-n-per-kg"
        ),
    }


def cmd_shield_eval(args: argparse.Namespace) -> None:
    from crane_gym.experiments.shield import shield_eval

    at_least(args.episodes, "--episodes")
    at_least(args.workers, "--workers")
    if args.fast_envs is not None:
        at_least(args.fast_envs, "--fast-envs")
    if args.max_steps is not None:
        at_least(args.max_steps, "--max-steps")
    mass = tuple(args.payload_mass) if args.payload_mass else None
    shield = _shield_flags(args)
    result = shield_eval(
        args.pendulum,
        args.policy,
        args.episodes,
        mass,
        seed=args.seed,
        workers=args.workers,
        progress=not args.json,
        fast_envs=args.fast_envs,
        stochastic=args.stochastic,
        max_steps=args.max_steps,
        **shield,
    )
    lines = []
    for arm, r in result.items():
        shown = {k: v for k, v in r.items() if k != "records"}
        lines.append(f"{arm:16s} " + ", ".join(f"{k} {v}" for k, v in shown.items()))
    emit(args, result, "\n".join(lines))


def cmd_shield_trace(args: argparse.Namespace) -> None:
    from crane_gym.experiments.policies import check_policy
    from crane_gym.experiments.shield import Job, describe_trace, shield_trace

    at_least(args.every, "--every")
    if args.max_steps is not None:
        at_least(args.max_steps, "--max-steps")
    check_policy(args.policy, "--policy")
    mass = tuple(args.payload_mass) if args.payload_mass else None
    if mass is not None and not 0 < mass[0] <= mass[1]:
        raise UserError(f"--payload-mass: need 0 < LO <= HI, got {list(mass)}")
    shield = _shield_flags(args)
    job = Job(args.pendulum, args.policy, mass, seed=args.seed, **shield)
    result = shield_trace(job, args.fast, args.max_steps)
    emit(args, result, describe_trace(result, args.every))


def cmd_shield_eval_all(args: argparse.Namespace) -> None:
    from crane_gym import configio
    from crane_gym.experiments.shield import EvalConfig, evaluate_all

    cfg = configio.load(EvalConfig, args.config)
    command = batch_command(args)
    if args.fast_envs is not None:  # the config's cells and seeds, screened on the fast env
        cfg = dataclasses.replace(cfg, fast_envs=at_least(args.fast_envs, "--fast-envs"))
        command += f" --fast-envs {args.fast_envs}"
    cache = Path("runs") / "shield_cache" / Path(args.config).stem if args.cache is None else args.cache
    cache = None if str(cache) == "none" else Path(cache)
    for path in evaluate_all(cfg, Path(args.out_dir), command, args.workers, cache=cache):
        print(f"wrote {path}")


def cmd_shield_compare(args: argparse.Namespace) -> None:
    from crane_gym.experiments.shield import compare_cells, read_cells

    cells = []
    for flag, (path, name) in (("--first", args.first), ("--second", args.second)):
        found = read_cells(path, flag)
        if name not in found:
            raise UserError(f"{flag}: {path} has no cell {name!r}; it has {', '.join(found)}")
        cells.append(found[name])
    result = compare_cells(*cells)
    lines = [f"first: {args.first[1]} ({args.first[0]}); second: {args.second[1]} ({args.second[0]})"]
    for arm, r in result.items():
        t = r["time_both_delivered"]
        time = (
            f"{t['first_mean_time_s']:.2f} vs {t['second_mean_time_s']:.2f} s ({t['episodes']})"
            if t["episodes"]
            else "-"
        )
        lines.append(
            f"{arm}: {r['episodes']} seeds paired, delivered {r['first_delivered']} -> {r['second_delivered']} "
            f"(+{r['gained']} -{r['lost']}), same outcome {r['same']}; time both delivered {time}"
        )
    emit(args, result, "\n".join(lines))


def cmd_shield_cost(args: argparse.Namespace) -> None:
    from crane_gym.experiments.shield import (
        cell_refusals,
        cell_time_cost,
        describe_refusals,
        describe_time_cost,
        read_cells,
    )

    cells = read_cells(args.file, "FILE.json")
    names = args.cell or list(cells)
    for name in names:
        if name not in cells:
            raise UserError(f"--cell: {args.file} has no cell {name!r}; it has {', '.join(cells)}")
    result = {name: {**cell_time_cost(cells[name]), "refusals_per_step": cell_refusals(cells[name])} for name in names}
    lines = [
        f"{name}: {describe_time_cost(result[name], cells[name]['shielded'].get('threshold_n'))}; "
        f"{describe_refusals(result[name]['refusals_per_step'])}"
        for name in names
    ]
    emit(args, result, "\n".join(lines))


def cmd_shield_safety(args: argparse.Namespace) -> None:
    from crane_gym.experiments import code_version
    from crane_gym.experiments.shield import plot_safety, read_result, safety_count

    result = safety_count([(path, read_result(path, "FILE.json")) for path in args.files], code_version)
    if args.plot:
        result["plot"] = str(plot_safety(result, args.plot, footer(args)))
    lines = [
        f"{r['file']} {r['cell']} (seeds {r['seeds']}): shielded {r['tipped_shielded']} of {r['episodes']} tipped, "
        f"unshielded {r['tipped_unshielded']}"
        for r in result["files"]
    ]
    for pool, t in result["pools"].items():
        repeated = f" ({t['repeated']} repeated episodes counted once)" if t["repeated"] else ""
        lines.append(
            f"{pool}: {t['tipped_shielded']} of {t['episodes']} shielded episodes tipped, "
            f"{t['tipped_unshielded']} of the same unshielded{repeated}; "
            f"{t['kept']} of {t['delivered_unshielded']} unshielded deliveries kept"
        )
    lines += [
        f"tipped shielded: {t['file']} {t['cell']} seed {t['seed']} at step {t['step']}" for t in result["tipped"]
    ]
    emit(args, result, "\n".join(lines))


def cmd_shield_calibrate(args: argparse.Namespace) -> None:
    from crane_gym import configio
    from crane_gym.experiments.shield import CalibrationConfig, calibrate

    cfg = configio.load(CalibrationConfig, args.config)
    result = calibrate(cfg, args.workers)
    result["command"] = f"crane-gym shield-calibrate --config {Path(args.config).as_posix()}" + (
        f" --out {Path(args.out).as_posix()}" if args.out else ""
    )
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        write_text(args.out, json.dumps(result, indent=1) + "\n")
    lines = [
        f"{t['threshold_n']:g} N: first bucking in episode {t['episodes']} of {t['of']}"
        if t["bucked"]
        else f"{t['threshold_n']:g} N: no bucking in {t['of']} episodes"
        for t in result["tried"]
    ]
    lines.append(f"chosen: {result['chosen_threshold_n']} N")
    lines += [f"held-out {cell}: {r}" for cell, r in result.get("held_out", {}).items()]
    emit(args, result, "\n".join(lines))


def _add_policy_arg(p: argparse.ArgumentParser) -> None:
    """``--policy``, as ``shield-eval`` and ``shield-trace`` take it."""
    p.add_argument(
        "--policy",
        default="aggressive",
        help="random, aggressive, bang-coast-bang, zv, zv-half, zvd, or model:RUN_DIR|ZIP (trusted files only)",
    )


def _add_shield_args(p: argparse.ArgumentParser) -> None:
    """The episode's payloads and pendulum and the shield's settings (``_shield_flags``)."""
    p.add_argument("--payload-mass", type=float, nargs=2, metavar=("LO", "HI"), help="payload mass range [kg]")
    p.add_argument("--pendulum", choices=PENDULUMS, default="single")
    p.add_argument("--threshold", type=float, help="shield buffer [N] (default: the shield's, DEFAULT_THRESHOLD_N)")
    p.add_argument(
        "--recover",
        action=argparse.BooleanOptionalAction,
        help="the shield's recovery below the buffer (default: on)",
    )
    p.add_argument(
        "--pushes",
        action=argparse.BooleanOptionalAction,
        help="the shield's held pushes, a later switch to the backup (default: on)",
    )
    p.add_argument(
        "--backups",
        nargs="+",
        metavar="NAME",
        help="the shield's backups, gentlest certifying first (names of crane_gym.wrappers.shield.BACKUPS; "
        "default: the shield's, DEFAULT_BACKUPS)",
    )
    p.add_argument(
        "--jerk-n-per-kg",
        type=float,
        metavar="N_PER_KG",
        help="the shield's step limit's constant: the action may change by R_rest / (N_PER_KG (m + JERK_MASS_KG)) per "
        "step (default: the shield's, JERK_N_PER_KG)",
    )


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("shield-eval", help="the same policy and seeds with and without the stability shield")
    _add_policy_arg(p)
    p.add_argument("--episodes", type=int, default=20)
    _add_shield_args(p)
    p.add_argument("--seed", type=int, default=0, help="first episode seed")
    p.add_argument("--workers", type=int, default=1, help="processes (PyBullet)")
    p.add_argument(
        "--fast-envs",
        type=int,
        metavar="N",
        help="on the fast env (reduced model), N envs at a time: random, aggressive or a full-action model",
    )
    p.add_argument(
        "--stochastic",
        action="store_true",
        help="fast env: a model's actions sampled as in training (torch seeded with --seed), not its deterministic ones",
    )
    p.add_argument(
        "--max-steps", type=int, metavar="N", help="fast env: episodes truncated after N control steps (default 720)"
    )
    p.add_argument("--json", action="store_true", help="the summaries and per-episode records as one JSON line")
    p.set_defaults(func=cmd_shield_eval)

    p = sub.add_parser(
        "shield-trace",
        help="one episode step by step without and with the shield: where the shield passes or changes the "
        "proposal, why, and what it executes",
    )
    _add_policy_arg(p)
    p.add_argument("--seed", type=int, default=0, help="the episode's seed")
    _add_shield_args(p)
    p.add_argument("--every", type=int, default=1, metavar="N", help="print every N-th step (and the last)")
    p.add_argument(
        "--fast", action="store_true", help="on the fast env (reduced model): random, aggressive or a full-action model"
    )
    p.add_argument("--max-steps", type=int, metavar="N", help="only the first N control steps (default: the episode)")
    p.add_argument("--json", action="store_true", help="both arms' records and every step's row as one JSON line")
    p.set_defaults(func=cmd_shield_trace)

    p = sub.add_parser("shield-eval-all", help="every cell of a config with and without the shield (results/shield)")
    add_batch_args(p, "configs/shield/eval.yaml", "results/shield")
    p.add_argument(
        "--fast-envs",
        type=int,
        metavar="N",
        help="screen the config's cells and seeds on the fast env (reduced model), N envs at a time",
    )
    p.add_argument(
        "--cache",
        help="each finished cell is saved here and reused by a later run of the same cell, seeds and shield "
        "(default runs/shield_cache/<config name>; 'none': no cache)",
    )
    p.set_defaults(func=cmd_shield_eval_all)

    p = sub.add_parser(
        "shield-compare", help="two cells of shield_eval.json files seed by seed: deliveries gained and lost"
    )
    p.add_argument("--first", nargs=2, required=True, metavar=("FILE.json", "CELL"), help="e.g. single/zv")
    p.add_argument("--second", nargs=2, required=True, metavar=("FILE.json", "CELL"))
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_shield_compare)

    p = sub.add_parser(
        "shield-cost",
        help="where a shield_eval.json's shield acts and what it costs, per cell from its records: the time cost "
        "(mean, median; clear of / close to the buffer), the unshielded episodes below the buffer, why it refused",
    )
    p.add_argument("file", metavar="FILE.json", help="a shield_eval.json (shield-eval-all)")
    p.add_argument("--cell", action="append", help="e.g. single/zv (repeatable; default: every cell)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_shield_cost)

    p = sub.add_parser(
        "shield-safety",
        help="tip-overs with and without the shield over shield_eval.json files, pooled by simulator, payloads, "
        "buffer, backups and the crane and shield code they ran (commits whose code differs at most in comments "
        "and docstrings together; each cell and seed once), and each shielded tip-over",
    )
    p.add_argument("files", nargs="+", metavar="FILE.json", help="shield_eval.json files (shield-eval-all)")
    p.add_argument("--plot", metavar="FILE.png", help="also draw the counts per cell (tip-overs, deliveries kept)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_shield_safety)

    p = sub.add_parser("shield-calibrate", help="choose the shield's buffer: the smallest with no bucking")
    p.add_argument("--config", default="configs/shield/calibrate.yaml")
    p.add_argument("--out", metavar="FILE.json", help="also write the result here")
    p.add_argument("--workers", type=int, default=2, help="processes")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_shield_calibrate)
