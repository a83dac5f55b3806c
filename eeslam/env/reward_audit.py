"""Reward audit (issue #17, item 3): what the BEE reward pays from a half-mapped state.

On a training world (Env-2 or a generated plan; never Env-1/2/3 as test worlds of the learned
agents), FD (explore_lite) drives until completeness reaches ``handoff``; from that state three
behaviours run for ``horizon`` control steps on copies of the env — **park** (zero velocity),
**wander** (a reactive random walk: full speed with random turns, turning on the spot in front of
obstacles — what an untrained policy does) and **finish** (FD goes on). Each step's reward terms
are recorded at ``tau = rho = 1`` (r2 and r3 are then ``±`` the distance driven), so the
discounted return of any ``(alpha, tau, rho, gamma)`` is an exact recombination
(:func:`discounted_return`) without running again. A reward whose parking return beats
finishing cannot teach exploration; one whose finishing return is discounted below wandering
cannot teach finishing.

``python -m eeslam.env.reward_audit [--handoff 0.88] [--out results/reward_audit.json]``
prints a Markdown table (docs/ASSUMPTIONS.md, "Reward audit").
"""

from __future__ import annotations

import argparse
import copy
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

BEHAVIOURS = ("park", "wander", "finish")
#: Env-2 (the paper's training world) and generated plans with training seeds (< 2^30).
WORLDS: tuple[tuple[str, ...], ...] = (
    ("env=env2",),
    ("env=generated", "env.seed=0", "env.area_m2=60"),
    ("env=generated", "env.seed=1", "env.area_m2=90"),
    ("env=generated", "env.seed=2", "env.area_m2=120"),
    ("env=generated", "env.seed=3", "env.area_m2=40"),
)


def discounted_return(terms: np.ndarray, alpha: float, tau: float, rho: float,
                      gamma: float) -> float:
    """``Σ_t γ^t (α r1 + τ r2' + ρ r3')`` of ``terms`` ``(T, ≥3)`` = ``[r1, r2', r3', ...]``
    recorded at ``tau = rho = 1`` (the reward's ``beta`` and ``gamma`` weights 1)."""
    t = np.asarray(terms, dtype=np.float64)
    disc = gamma ** np.arange(t.shape[0])
    return float(np.sum(disc * (alpha * t[:, 0] + tau * t[:, 1] + rho * t[:, 2])))


def wander_policy(env: Any, rng: np.random.Generator) -> Callable[[], np.ndarray]:
    """Full speed with N(0, 0.3) turns; within 0.45 m of an obstacle ahead (±30°), turn on the
    spot for 3–11 steps in a random direction."""
    state = {"turn": 0, "dir": 1.0}

    def act() -> np.ndarray:
        ranges = env.policy_input().scan.ranges_m
        n = ranges.shape[0]
        front = np.r_[ranges[-n // 12:], ranges[: n // 12]]
        if state["turn"] > 0:
            state["turn"] -= 1
            return np.array([0.0, state["dir"]], np.float32)
        if np.min(np.where(np.isfinite(front), front, np.inf)) < 0.45:
            state["turn"], state["dir"] = int(rng.integers(3, 12)), float(rng.choice([-1, 1]))
            return np.array([0.0, state["dir"]], np.float32)
        return np.array([1.0, float(rng.normal(0.0, 0.3))], np.float32)

    return act


def _rollout(env: Any, act: Callable[[], np.ndarray], horizon: int) -> np.ndarray:
    rows = []
    for _ in range(horizon):
        _obs, _r, term, trunc, info = env.step(act())
        t = info["reward_terms"]
        rows.append((t["r1"], t["r2"], t["r3"], info["completeness"]))
        if term or trunc:
            break
    return np.array(rows, dtype=np.float64)


def handoff_terms(overrides: Sequence[str], handoff: float, horizon: int,
                  seed: int = 0) -> dict[str, Any]:
    """Drive FD to ``handoff`` completeness in the world of ``overrides``, then record the
    reward terms ``(T, 4)`` = ``[r1, r2', r3', completeness]`` of each behaviour."""
    from eeslam.factory import build_env, build_policy, compose_config

    cfg = compose_config([*overrides, "method=FD", "slam=oracle", "reward=bee", "max_steps=9000",
                          "reward.tau=1.0", "reward.rho=1.0"])
    env, fd = build_env(cfg), build_policy(cfg)
    env.reset(seed=seed)
    fd.reset(env.world, np.random.default_rng(seed))

    def fd_act() -> np.ndarray:
        return np.asarray(fd.act(env.policy_input()).action, np.float32)

    completeness = 0.0
    while completeness < handoff:
        _obs, _r, term, trunc, info = env.step(fd_act())
        completeness = float(info["completeness"])
        if term or trunc:
            raise RuntimeError(f"{' '.join(overrides)}: FD ended before {handoff:.2f}")
    parked, wandering = copy.deepcopy(env), copy.deepcopy(env)
    return {"world": " ".join(overrides), "handoff": completeness,
            "park": _rollout(parked, lambda: np.zeros(2, np.float32), horizon),
            "wander": _rollout(wandering, wander_policy(wandering, np.random.default_rng(seed + 1)),
                               horizon),
            "finish": _rollout(env, fd_act, horizon)}


def audit_table(records: Sequence[dict[str, Any]], alpha: float,
                settings: Sequence[tuple[float, float]]) -> str:
    """Markdown: per world and ``(tau = rho, gamma)`` the three returns, and when each behaviour
    first reached 95 %."""
    lines = ["| world | handoff | τ = ρ | γ | park | wander | finish | step of 95 % (wander / "
             "finish) |", "|---|---|---|---|---|---|---|---|"]
    for rec in records:
        first = [int(np.argmax(rec[b][:, 3] >= 0.95)) if (rec[b][:, 3] >= 0.95).any() else None
                 for b in ("wander", "finish")]
        for tau, gamma in settings:
            vals = [discounted_return(rec[b], alpha, tau, tau, gamma) for b in BEHAVIOURS]
            lines.append(f"| {rec['world']} | {rec['handoff']:.3f} | {tau:g} | {gamma:g} | "
                         + " | ".join(f"{v:.2f}" for v in vals)
                         + f" | {first[0] if first[0] is not None else '—'} / "
                           f"{first[1] if first[1] is not None else '—'} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m eeslam.env.reward_audit", description=__doc__)
    p.add_argument("--handoff", type=float, default=0.88)
    p.add_argument("--horizon", type=int, default=600)
    p.add_argument("--alpha", type=float, default=100.0)
    p.add_argument("--out", type=Path, default=Path("results/reward_audit.json"))
    a = p.parse_args(argv)
    records = [handoff_terms(w, a.handoff, a.horizon) for w in WORLDS]
    from eeslam.atomic import atomic_write_json

    a.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(a.out, [{k: (v.tolist() if isinstance(v, np.ndarray) else v)
                               for k, v in r.items()} for r in records])
    print(audit_table(records, a.alpha, [(0.5, 0.99), (0.1, 0.99), (0.5, 0.995),
                                         (0.5, 0.998)]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
