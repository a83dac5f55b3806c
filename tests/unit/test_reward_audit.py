"""The reward audit (issue #17): its recombination of recorded terms is exact."""

from __future__ import annotations

import numpy as np

from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.reward import BeeReward
from eeslam.env.reward_audit import audit_table, discounted_return, wander_policy
from eeslam.sim.testing import box_room_world

GAMMA = 0.99


def _run(tau: float, steps: int = 120) -> tuple[float, np.ndarray]:
    reward = BeeReward(tau=tau, rho=tau, shaping_until=1.0)
    env = ActiveSlamEnv(box_room_world(5.0, 4.0), reward=reward, max_episode_steps=steps)
    env.reset(seed=3)
    act = wander_policy(env, np.random.default_rng(0))
    ret, disc, rows = 0.0, 1.0, []
    for _ in range(steps):
        _obs, r, term, trunc, info = env.step(act())
        t = info["reward_terms"]
        rows.append((t["r1"], t["r2"], t["r3"], info["completeness"]))
        ret += disc * float(r)
        disc *= GAMMA
        if term or trunc:
            break
    return ret, np.array(rows)


def test_terms_recorded_at_unit_tau_rho_give_the_return_of_any_tau_rho() -> None:
    _, unit = _run(1.0)
    direct, terms = _run(0.3)
    assert np.abs(unit[:, 1]).sum() > 1.0           # the wanderer drove, so r2 and r3 count
    assert abs(discounted_return(unit, 100.0, 0.3, 0.3, GAMMA) - direct) < 1e-6
    assert abs(discounted_return(unit, 100.0, 1.0, 1.0, GAMMA)
               - discounted_return(terms, 100.0, 1 / 0.3, 1 / 0.3, GAMMA)) < 1e-6
    table = audit_table([{"world": "box", "handoff": 0.5, "park": unit, "wander": unit,
                          "finish": unit}], 100.0, [(0.5, 0.99)])
    assert table.count("\n") == 2 and "| box | 0.500 | 0.5 | 0.99 |" in table
