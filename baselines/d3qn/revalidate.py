"""``python -m baselines.d3qn.revalidate POLICY.pt ...``: DDS policies on the validation worlds
from many random starts, to choose between runs.

The validation inside training runs each world once from its start pose: four episodes, enough
to keep a run's best checkpoint, too few to rank close runs (docs/ASSUMPTIONS.md, "DDS as a
trained baseline"). This runs every policy from ``--starts`` explorable start poses per
validation world (reset seeds ``first_seed …``, at least ``--clearance-m`` from obstacles; the
same poses for every policy) with :func:`eeslam.training.evaluate.evaluate` and prints one
Markdown row per policy: mean completeness with its standard error, collisions, the score
``completeness − eval_collision_penalty × collision share`` and the per-world means. Env-1/2/3
are refused as validation worlds, as in training. ``--epsilon E`` acts ε-greedily (a uniformly
random action with probability E, from a stream seeded by ``first_seed``: the same draws for
every policy), as the DDS agent does with ``agent.epsilon=E``, to choose that setting on the
validation worlds.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baselines.d3qn.algorithm import D3qn, config_of
from baselines.d3qn.checkpoint import load_qnet
from eeslam.cli.argtypes import OneLineParser
from eeslam.errors import EeslamInputError


class _EpsilonGreedy:
    """``algo`` acting ε-greedily with a fixed ε (what :func:`evaluate` calls)."""

    def __init__(self, algo: D3qn, epsilon: float, rng: np.random.Generator) -> None:
        self.algo, self.epsilon, self.rng = algo, float(epsilon), rng

    def act(self, obs: dict[str, np.ndarray], explore: bool, global_step: int) -> np.ndarray:
        del explore, global_step
        return self.algo.act_epsilon(obs, self.epsilon, self.rng)


def revalidate(policies: Sequence[Path], starts: int = 8, clearance_m: float = 0.3,
               first_seed: int = 1000, overrides: Sequence[str] = (),
               epsilon: float = 0.0) -> list[dict[str, Any]]:
    """One summary dict per policy file (see the module docstring)."""
    import torch

    from eeslam.factory import build_sim_config, compose_config
    from eeslam.training.evaluate import evaluate
    from eeslam.training.run import build_eval_envs, split_train_config

    torch.set_num_threads(1)
    ecfg, knobs, algo_node = split_train_config(
        compose_config(["agent=d3qn_dopt", *overrides], "train"))
    envs = build_eval_envs(ecfg, knobs, random_start_clearance_m=clearance_m)
    sim = build_sim_config(ecfg)
    seeds = tuple(range(first_seed, first_seed + starts))
    learners: dict[str, D3qn] = {}     # one per network shape: acting as in training's validation
    out = []
    for path in policies:
        net, mc, _ = load_qnet(path)
        key = repr(mc.to_dict())
        if key not in learners:
            learners[key] = D3qn(config_of(algo_node)[0], mc, sim.v_max_m_s, sim.w_max_rad_s, 0)
        algo = learners[key]
        algo.q.load_state_dict(net.state_dict())
        actor = _EpsilonGreedy(algo, epsilon, np.random.default_rng(  # ε = 0: greedy
            np.random.SeedSequence([first_seed, 0xE5])))
        rows = evaluate(actor, envs, knobs.eval_collision_penalty, seeds)  # type: ignore[arg-type]
        runs, total = rows[:-1], rows[-1]
        comp = np.array([r["completeness"] for r in runs], dtype=float)
        out.append({
            "policy": str(path), "epsilon": epsilon, "episodes": len(runs),
            "completeness": float(comp.mean()),
            "completeness_se": float(comp.std(ddof=1) / math.sqrt(len(comp))) if len(comp) > 1
            else math.nan,
            "collided": int(sum(r["collided"] for r in runs)), "score": float(total["score"]),
            "worlds": {name: _world_means(runs, name) for name, _ in envs},
        })
    return out


def _world_means(runs: list[dict[str, Any]], name: str) -> tuple[float, int]:
    mine = [r for r in runs if r["world"] == name]
    return float(np.mean([r["completeness"] for r in mine])), int(sum(r["collided"] for r in mine))


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; 0 on success, 2 on bad input."""
    p = OneLineParser(prog="python -m baselines.d3qn.revalidate",
                      description=(__doc__ or "").split("\n")[0])
    p.add_argument("policies", nargs="+", type=Path, help="eeslam-d3qn-v1 policy files")
    p.add_argument("--starts", type=int, default=8, help="start poses per world (default 8)")
    p.add_argument("--clearance-m", type=float, default=0.3,
                   help="a start's distance from obstacles (default 0.3 m, as in training)")
    p.add_argument("--first-seed", type=int, default=1000, help="first reset seed (default 1000)")
    p.add_argument("--epsilon", type=float, default=0.0,
                   help="probability of a random action (default 0: greedy)")
    args = p.parse_args(argv)
    if args.starts < 1 or not args.clearance_m > 0.0 or not 0.0 <= args.epsilon <= 1.0:
        print(f"{p.prog}: error: --starts must be >= 1, --clearance-m > 0 and --epsilon in "
              "[0, 1]", file=sys.stderr)
        return 2
    try:
        results = revalidate(args.policies, args.starts, args.clearance_m, args.first_seed,
                             epsilon=args.epsilon)
    except EeslamInputError as exc:
        print(f"{p.prog}: error: {exc}", file=sys.stderr)
        return 2
    print("| policy | ε | episodes | completeness (± s.e.) | collided | score | per world "
          "(completeness / collided) |\n|---|---|---|---|---|---|---|")
    for r in results:
        worlds = ", ".join(f"{n} {c:.2f} / {k}" for n, (c, k) in r["worlds"].items())
        print(f"| {r['policy']} | {r['epsilon']:g} | {r['episodes']} | {r['completeness']:.3f} ± "
              f"{r['completeness_se']:.3f} | {r['collided']} | {r['score']:.3f} | {worlds} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
