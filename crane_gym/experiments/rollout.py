"""Episodes: the one loop, record, runner and summary of every experiment driver.

* :func:`play` runs one episode of a policy in an env and returns an :class:`Episode`;
  ``shield-eval``, ``shield-calibrate``, ``agents.evaluate``, ``record`` and the GIFs of
  a grid all play through it; :func:`play_vector` is the same for a vector env (the fast
  env), one episode per seed (``shield-eval --fast-envs``).
* :func:`run_parallel` maps a module-level function over jobs in a process pool with a
  progress bar, in order (the same job gives the same result whatever the pool size);
  the episode drivers and the validation sweep run on it.
* :func:`summarize` is the one summary of a batch of episodes (the same keys in every
  JSON); :func:`paired_times` the one comparison of delivery times on shared seeds,
  :func:`outcome_agreement` of how the episodes ended.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass, field, fields
from multiprocessing import get_context
from typing import Any, Literal, TypeVar, get_args

import numpy as np

from crane_gym.dynamics.model import far_wheel_reserves
from crane_gym.errors import UserError

#: How an episode ended: the payload delivered, the crane bucked, a wheel lifted (only
#: with the env's ``terminate_on_wheel_lift``), or the time ran out (the env's time
#: limit, or ``max_steps`` of :func:`play`).
Outcome = Literal["delivered", "bucking", "wheel_lift", "time_limit"]
OUTCOMES: tuple[str, ...] = get_args(Outcome)

J = TypeVar("J")
R = TypeVar("R")


@dataclass(frozen=True)
class Episode:
    """One played episode. In JSON (:meth:`as_dict`) ``return_`` is ``"return"``."""

    seed: int
    outcome: Outcome
    steps: int  #: control steps
    time_s: float  #: steps times the control period [s]
    return_: float  #: sum of rewards
    min_margin_deg: float  #: lowest force-angle margin seen, the start included [deg]
    payload_mass: float  #: [kg]
    interventions: int = 0  #: steps at which the stability shield changed the action
    infeasible: int = 0  #: steps at which the shield found no predicted-safe action
    model: int = 0  #: which of a policy's models played it (one per training seed)
    longest_infeasible: int = 0  #: the longest run of consecutive infeasible steps
    #: lowest holding-load reserve [N] of the simulated wheel loads (``dynamics.model.
    #: far_wheel_reserves``), the start included; None where the env reports no wheel forces
    min_reserve_n: float | None = None
    #: the payload's horizontal distance to the target when the episode ended [m]
    #: (``info["distance"]``; a time limit far from it: the policy stopped short)
    final_distance_m: float | None = None
    #: per check of ``wrappers.shield.REFUSALS``, the steps at which the shield refused
    #: the proposal on it (``info["shield"]["refused"]``; empty unshielded)
    refusals: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome: expected one of {', '.join(OUTCOMES)}, got {self.outcome!r}")

    def as_dict(self, digits: int | None = None) -> dict[str, Any]:
        """The JSON record; floats rounded to ``digits`` if given."""
        data = asdict(self)
        data["return"] = data.pop("return_")
        if digits is not None:
            data = {k: round(v, digits) if isinstance(v, float) else v for k, v in data.items()}
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Episode:
        """The inverse of :meth:`as_dict`."""
        names = {f.name for f in fields(cls)}
        values = {("return_" if k == "return" else k): v for k, v in data.items()}
        return cls(**{k: v for k, v in values.items() if k in names})


def play(
    env: Any,
    policy: Callable[[np.ndarray], Any],
    seed: int,
    frames: list | None = None,
    max_steps: int | None = None,
    model: int = 0,
    trace: list[dict[str, Any]] | None = None,
) -> Episode:
    """One episode from ``env.reset(seed=seed)`` until it terminates, is truncated, or
    ``max_steps`` control steps have run. ``policy`` maps an observation to an action; a
    ``policy.reset()`` is called after the env's reset where the policy has one. With
    ``frames``, ``env.render()`` after the reset and each step is appended to it; with
    ``trace``, each step's row (:func:`trace_row`)."""
    obs, info = env.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset()
    if frames is not None:
        frames.append(env.render())
    steps = interventions = infeasible = run = longest = 0
    ret, lowest, done = 0.0, info["margin_deg"], False
    refusals: Counter[str] = Counter()
    least = _reserve(info)
    while not done and (max_steps is None or steps < max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        if frames is not None:
            frames.append(env.render())
        steps += 1
        ret += float(reward)
        lowest = min(lowest, info["margin_deg"])
        now = _reserve(info)
        least = now if least is None else least if now is None else min(least, now)
        if trace is not None:
            trace.append(trace_row(steps, info, now))
        if "shield" in info:
            interventions += bool(info["shield"]["intervened"])
            infeasible += bool(info["shield"]["infeasible"])
            run = run + 1 if info["shield"]["infeasible"] else 0
            longest = max(longest, run)
            _count_refusals(refusals, info["shield"].get("refused", ""))
        done = terminated or truncated
    return Episode(
        seed=seed,
        outcome=info.get("termination_reason", "time_limit"),
        steps=steps,
        time_s=steps * env.unwrapped.dt,
        return_=ret,
        min_margin_deg=float(lowest),
        payload_mass=float(info["payload_mass"]),
        interventions=interventions,
        infeasible=infeasible,
        longest_infeasible=longest,
        model=model,
        min_reserve_n=least,
        final_distance_m=float(info["distance"]) if "distance" in info else None,
        refusals=dict(sorted(refusals.items())),
    )


#: The shield report's fields a trace row keeps (``ShieldReport``).
TRACED = (
    "intervened",
    "refused",
    "recovering",
    "replay",
    "push",
    "infeasible",
    "backup",
    "predicted_reserve_n",
    "level_n",
)


def trace_row(step: int, info: dict[str, Any], reserve_n: float | None) -> dict[str, Any]:
    """One step of :func:`play`'s ``trace``: the step (from 1), the distance to the target
    [m], the simulated holding-load reserve [N] and, shielded, ``TRACED`` of the shield's
    report with the proposed and executed actions (normalized)."""
    row: dict[str, Any] = {"step": step, "distance_m": info.get("distance"), "reserve_n": reserve_n}
    report = info.get("shield")
    if report is not None:
        row.update({k: report[k] for k in TRACED})
        for k in ("proposed", "executed"):
            row[k] = [round(float(x), 4) for x in report[k]]
    return row


def _count_refusals(counts: Counter[str], refused: str) -> None:
    """Add one step's ``info["shield"]["refused"]`` ("level+swing", "" where it passed)."""
    if refused:
        counts.update(refused.split("+"))


def play_vector(
    envs: Any,
    policy: Callable[[np.ndarray], Any],
    seeds: Sequence[int],
    desc: str = "episodes",
    progress: bool = True,
    trace: list[dict[str, Any]] | None = None,
) -> list[Episode]:
    """:func:`play` for a vector env without autoreset (the fast env,
    ``autoreset=False``, shielded or not): one episode per seed of ``seeds``, in order,
    each env reset with the next seed (``options["reset_mask"]``) when its episode ends,
    so an episode depends on its seed alone (through ``VectorStabilityShield`` too: it
    predicts each crane over its own horizon and sample times). ``policy`` maps the
    (N, obs) observations to (N, 4) actions; ``policy.reset(mask, seeds)`` is called after each reset where the
    policy has one (``seeds``: one per env, None where not reset). Returns the episodes in
    the order of ``seeds``. With ``trace``, the rows of the first seed's episode
    (:func:`trace_row`)."""
    from tqdm import tqdm

    n = envs.num_envs
    if n > len(seeds):
        raise UserError(f"num_envs: {n} envs for {len(seeds)} episodes")
    dt = envs.unwrapped.dt
    current, queue = [int(s) for s in seeds[:n]], [int(s) for s in seeds[n:]]
    active = np.ones(n, dtype=bool)  # envs with no seed left replay one, ignored, so that each stays valid
    obs, info = envs.reset(seed=list(current))
    if hasattr(policy, "reset"):
        policy.reset(np.ones(n, dtype=bool), list(current))
    steps, interventions, infeasible, run, longest = (np.zeros(n, dtype=int) for _ in range(5))
    ret = np.zeros(n)
    lowest = np.asarray(info["margin_deg"], dtype=float).copy()
    least = _least_reserves(info)
    mass = np.asarray(info["payload_mass"], dtype=float).copy()
    refusals: list[Counter[str]] = [Counter() for _ in range(n)]
    done: dict[int, Episode] = {}
    with tqdm(total=len(seeds), desc=desc, unit="episode", disable=not progress, leave=False) as bar:
        while active.any():
            obs, reward, terminated, truncated, info = envs.step(np.asarray(policy(obs), dtype=float))
            steps += 1
            ret += np.asarray(reward, dtype=float)
            lowest = np.minimum(lowest, info["margin_deg"])
            now = _least_reserves(info)
            least = np.minimum(least, now)
            if trace is not None and current[0] == seeds[0] and active[0]:
                first = {"distance": float(info["distance"][0])}
                if "shield" in info:
                    first["shield"] = {k: np.asarray(v)[0].tolist() for k, v in info["shield"].items()}
                trace.append(trace_row(int(steps[0]), first, float(now[0])))
            if "shield" in info:
                flag = np.asarray(info["shield"]["infeasible"], dtype=bool)
                interventions += np.asarray(info["shield"]["intervened"], dtype=bool)
                infeasible += flag
                run = np.where(flag, run + 1, 0)
                longest = np.maximum(longest, run)
                refused = np.asarray(info["shield"].get("refused", np.zeros(n, dtype=str)))
                for i in np.flatnonzero(refused != ""):
                    _count_refusals(refusals[i], str(refused[i]))
            ended = np.asarray(terminated) | np.asarray(truncated)
            if not ended.any():
                continue
            for i in np.flatnonzero(ended & active):
                done[current[i]] = Episode(
                    seed=current[i],
                    outcome=info["termination_reason"][i] if terminated[i] else "time_limit",
                    steps=int(steps[i]),
                    time_s=float(steps[i] * dt),
                    return_=float(ret[i]),
                    min_margin_deg=float(lowest[i]),
                    payload_mass=float(mass[i]),
                    interventions=int(interventions[i]),
                    infeasible=int(infeasible[i]),
                    longest_infeasible=int(longest[i]),
                    min_reserve_n=float(least[i]),
                    final_distance_m=float(info["distance"][i]),
                    refusals=dict(sorted(refusals[i].items())),
                )
                bar.update()
                if queue:
                    current[i] = queue.pop(0)
                else:
                    active[i] = False
            fresh = [current[i] if ended[i] else None for i in range(n)]
            obs, info = envs.reset(seed=fresh, options={"reset_mask": ended})
            if hasattr(policy, "reset"):
                policy.reset(ended, fresh)
            lowest[ended] = np.asarray(info["margin_deg"], dtype=float)[ended]
            least[ended] = _least_reserves(info)[ended]
            mass[ended] = np.asarray(info["payload_mass"], dtype=float)[ended]
            for x in (steps, interventions, infeasible, run, longest, ret):
                x[ended] = 0
            for i in np.flatnonzero(ended):
                refusals[i] = Counter()
    return [done[s] for s in seeds]


def _least_reserves(info: dict[str, Any]) -> np.ndarray:
    """(N,) the least holding-load reserve [N] of a vector env's ``info["wheel_forces"]`` (N, 4)."""
    return far_wheel_reserves(np.asarray(info["wheel_forces"], dtype=float).T).min(axis=0)


def _reserve(info: dict[str, Any]) -> float | None:
    """The least holding-load reserve [N] of ``info["wheel_forces"]``, if there."""
    forces = info.get("wheel_forces")
    return None if forces is None else float(far_wheel_reserves(np.asarray(forces, dtype=float)[:, None]).min())


def run_parallel(
    fn: Callable[[J], R],
    jobs: Sequence[J],
    workers: int,
    desc: str,
    progress: bool = True,
    unit: str = "episode",
    stop: Callable[[R], bool] | None = None,
) -> list[R]:
    """``fn(job)`` for each of ``jobs``, in order, on ``workers`` processes (1: in this
    process; ``fn`` must then still be a module-level function to run in a pool), with a
    tqdm bar. With ``stop``, the batch ends at the first result for which it is true and
    returns the results so far (that one included). A worker process that dies (killed,
    out of memory) raises :class:`WorkerDied` naming the job; nothing partial is returned."""
    from tqdm import tqdm

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise UserError(f"--workers: expected at least 1, got {workers!r}")
    out: list[R] = []
    with tqdm(total=len(jobs), desc=desc, unit=unit, disable=not progress, leave=False) as bar:
        if workers == 1 or len(jobs) <= 1:
            for job in jobs:
                out.append(fn(job))
                bar.update()
                if stop is not None and stop(out[-1]):
                    break
            return out
        pool = ProcessPoolExecutor(workers, mp_context=get_context("fork"))
        try:
            futures = [pool.submit(fn, job) for job in jobs]
            for k, future in enumerate(futures):
                try:
                    out.append(future.result())
                except BrokenProcessPool:
                    raise WorkerDied(
                        f"{desc}: a worker process died running job {k} of {len(jobs)}: {jobs[k]!r}"
                    ) from None
                bar.update()
                if stop is not None and stop(out[-1]):
                    break
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    return out


class WorkerDied(RuntimeError):
    """A process of :func:`run_parallel`'s pool died; the message names the job."""


def summarize(episodes: Sequence[Episode]) -> dict[str, Any]:
    """Counts and means of a batch: ``episodes``, ``successes`` (delivered), ``buckings``,
    delivery times (mean, median), rates, ``time_limits`` (the rest: time limits and
    wheel lifts), mean return, the lowest margin
    (min, 5th percentile, median over the episodes) and the shield's interventions and
    infeasible steps per step (0 unshielded), the longest run of infeasible steps in
    any one episode [s], the median distance to the target [m] at which the time-limit
    episodes ended (None: none, or not recorded), and per check the steps at which the
    shield refused the proposal on it, per step (``refusals_per_step``; empty
    unshielded or where the records predate it)."""
    n = len(episodes)
    times = [e.time_s for e in episodes if e.outcome == "delivered"]
    buckings = sum(e.outcome == "bucking" for e in episodes)
    steps = max(sum(e.steps for e in episodes), 1)
    margins = np.array([e.min_margin_deg for e in episodes])
    short = [e.final_distance_m for e in episodes if e.outcome == "time_limit" and e.final_distance_m is not None]
    refusals: Counter[str] = Counter()
    for e in episodes:
        refusals.update(e.refusals)
    return {
        "episodes": n,
        "successes": len(times),
        "buckings": buckings,
        "mean_time_s": float(np.mean(times)) if times else None,
        "median_time_s": float(np.median(times)) if times else None,
        "success_rate": len(times) / n if n else None,
        "bucking_rate": buckings / n if n else None,
        "time_limits": n - len(times) - buckings,
        "mean_return": float(np.mean([e.return_ for e in episodes])) if n else None,
        "min_margin_deg": {
            "min": float(margins.min()),
            "p5": float(np.percentile(margins, 5)),
            "median": float(np.median(margins)),
        }
        if n
        else None,
        "interventions_per_step": sum(e.interventions for e in episodes) / steps,
        "infeasible_per_step": sum(e.infeasible for e in episodes) / steps,
        "longest_infeasible_s": max((e.longest_infeasible * e.time_s / max(e.steps, 1) for e in episodes), default=0.0),
        "time_limit_distance_m": float(np.median(short)) if short else None,
        "refusals_per_step": {k: v / steps for k, v in sorted(refusals.items())},
    }


def by_seed(e: Episode) -> Hashable:
    return e.seed


def by_model_and_seed(e: Episode) -> Hashable:
    return e.model, e.seed


def outcome_agreement(
    first: Sequence[Episode], second: Sequence[Episode], key: Callable[[Episode], Hashable] = by_seed
) -> dict[str, Any]:
    """How often two batches of the same episodes (paired by ``key``, default the seed:
    one policy in two simulators, say) end the same way: ``episodes`` paired, ``same``
    outcome, its ``rate``, and ``pairs`` counting each "first/second" outcome pair."""
    ends = {key(e): e.outcome for e in first}
    pairs = [(ends[key(e)], e.outcome) for e in second if key(e) in ends]
    same = sum(a == b for a, b in pairs)
    counts = dict(sorted(Counter(f"{a}/{b}" for a, b in pairs).items()))
    return {"episodes": len(pairs), "same": same, "rate": same / len(pairs) if pairs else None, "pairs": counts}


def paired_times(
    first: Sequence[Episode], second: Sequence[Episode], key: Callable[[Episode], Hashable] = by_seed
) -> dict[str, Any]:
    """Mean delivery times over the episodes delivered in both batches, paired by ``key``
    (default: the seed; each of ``second`` meets the ``first`` episode with its key), and
    the median and 90th percentile of the pairs' differences (second - first): a mean
    cost carried by a few pairs shows as a median far below it."""
    done = {key(e): e.time_s for e in first if e.outcome == "delivered"}
    pairs = np.array(
        [(done[key(e)], e.time_s) for e in second if e.outcome == "delivered" and key(e) in done], dtype=float
    ).reshape(-1, 2)
    if not len(pairs):
        return {"episodes": 0, "first_mean_time_s": None, "second_mean_time_s": None}
    a, b = pairs.T
    return {
        "episodes": len(pairs),
        "first_mean_time_s": float(a.mean()),
        "second_mean_time_s": float(b.mean()),
        "median_difference_s": float(np.median(b - a)),
        "p90_difference_s": float(np.percentile(b - a, 90)),
    }
