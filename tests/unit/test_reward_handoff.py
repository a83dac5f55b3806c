"""The handoff test (issue #17): from a half-mapped state, finishing the map must earn more
discounted BEE return than parking. A reward change that makes standing still the better
choice fails here. Env-2 is the paper's training world (not a test world of the learned
agents); FD is the finishing policy, zero velocity the parking one; oracle mapping."""

from __future__ import annotations

import copy

import numpy as np
from hydra import compose, initialize_config_dir

from eeslam.factory import build_env, build_policy
from eeslam.paths import CONF_DIR

GAMMA = 0.99          # Table 2's discount
HORIZON = 600         # control steps after the handoff (120 s)


def _discounted(env: object, act: object, steps: int) -> tuple[float, float]:
    ret, disc, comp = 0.0, 1.0, 0.0
    for _ in range(steps):
        _obs, r, term, trunc, info = env.step(act())  # type: ignore[attr-defined]
        ret += disc * float(r)
        disc *= GAMMA
        comp = float(info["completeness"])
        if term or trunc:
            break
    return ret, comp


def test_finishing_the_map_earns_more_than_parking() -> None:
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=["env=env2", "method=FD", "slam=oracle",
                                           "reward=bee", "max_steps=9000"])
    env, fd = build_env(cfg), build_policy(cfg)
    env.reset(seed=0)
    fd.reset(env.world, np.random.default_rng(0))
    info: dict = {"completeness": 0.0}
    while info["completeness"] < 0.80:
        _obs, _r, term, _trunc, info = env.step(np.asarray(fd.act(env.policy_input()).action,
                                                           np.float32))
        assert not term
    parked = copy.deepcopy(env)
    park_ret, park_comp = _discounted(parked, lambda: np.zeros(2, np.float32), HORIZON)
    fin_ret, fin_comp = _discounted(
        env, lambda: np.asarray(fd.act(env.policy_input()).action, np.float32), HORIZON)
    assert fin_comp >= 0.95 > park_comp
    assert fin_ret > park_ret + 5.0, (fin_ret, park_ret)
