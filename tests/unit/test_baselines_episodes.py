"""Episodes of the three baselines through the one loop (eeslam.rollout.run_episode)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from baselines.d3qn.checkpoint import FORMAT, save_atomic
from baselines.d3qn.networks import D3QNModelConfig, build_qnet
from baselines.frontier.policy import FrontierExplorer
from baselines.mc.policy import ManualControlPolicy
from eeslam.errors import EeslamInputError
from eeslam.factory import build_env, build_policy
from eeslam.paths import CHECKPOINTS_DIR
from eeslam.rollout import run_episode
from eeslam.types import GridSpec, Pose2D
from eeslam.world.base import World

CONF = Path(__file__).resolve().parents[2] / "eeslam" / "conf"


def _cfg(*overrides: str):  # type: ignore[no-untyped-def]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def _box_world(gap_m: float) -> World:
    """Rooms 1.5 m and 3.5 m wide joined by a door of width ``gap_m``; start in the small one."""
    spec = GridSpec(0.05, 0.0, 0.0, 100, 40)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = True
    occ[:, :2] = occ[:, -2:] = True
    occ[:, 30:32] = True
    lo = 20 - int(round(gap_m / 0.1))
    occ[lo : 40 - lo, 30:32] = False
    return World("box", spec, occ, Pose2D(0.75, 1.0, 0.0), 10.0, None, "test:box")


def _episode(agent: str, *extra: str) -> tuple[object, float]:
    cfg = _cfg("env=env1", f"agent={agent}", "max_steps=4000", *extra)
    rec = run_episode(build_env(cfg), build_policy(cfg), np.random.default_rng(0), 4000)
    assert not any(s.collided for s in rec.steps)
    assert {s.phase for s in rec.steps} == {"explore"}
    v = np.array([s.action[0] for s in rec.steps])
    assert v.min() >= 0.0 and v.max() <= 1.0
    return rec, float(v.max())


def test_fd_completes_env1() -> None:
    rec, _ = _episode("frontier")
    assert rec.termination == "no_frontier"  # type: ignore[attr-defined]
    assert rec.steps[-1].completeness >= 0.95  # type: ignore[attr-defined]


def test_mc_single_fast_lap_completes_env1() -> None:
    rec, vmax = _episode("mc", "agent.n_laps=1", "agent.speed_m_s=0.22")
    assert rec.termination == "route_done"  # type: ignore[attr-defined]
    assert rec.steps[-1].completeness >= 0.95  # type: ignore[attr-defined]
    assert vmax == pytest.approx(1.0)


@pytest.mark.slow
def test_mc_default_lap_at_constant_speed_env1() -> None:
    rec, vmax = _episode("mc")
    assert rec.termination == "route_done"  # type: ignore[attr-defined]
    assert rec.steps[-1].completeness >= 0.95  # type: ignore[attr-defined]
    assert vmax == pytest.approx(0.09 / 0.22, rel=1e-5)  # constant 0.09 m/s (conf/agent/mc.yaml)


def test_fd_stops_when_the_only_frontier_is_behind_a_narrow_door() -> None:
    cfg = _cfg("agent=frontier", "max_steps=600")
    env = build_env(cfg, world=_box_world(gap_m=0.25))  # narrower than 2 x lethal radius
    rec = run_episode(env, build_policy(cfg), np.random.default_rng(0), 600)
    assert rec.termination == "no_frontier"
    assert len(rec.steps) < 600
    assert not any(s.collided for s in rec.steps)


def test_fd_stops_in_a_closed_room_with_no_frontier() -> None:
    spec = GridSpec(0.05, 0.0, 0.0, 24, 24)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    world = World("cell", spec, occ, Pose2D(0.6, 0.6, 0.0), 1.0, None, "test:cell")
    cfg = _cfg("agent=frontier", "max_steps=200")
    rec = run_episode(build_env(cfg, world=world), build_policy(cfg), np.random.default_rng(0), 200)
    assert rec.termination == "no_frontier" and len(rec.steps) < 50


def test_mc_rejects_a_start_inside_a_wall() -> None:
    w = _box_world(0.8)
    bad = World("bad", w.spec, w.occupied, Pose2D(0.02, 0.02, 0.0), 1.0, None, "test:bad.json")
    with pytest.raises(EeslamInputError) as e:
        ManualControlPolicy().reset(bad, np.random.default_rng(0))
    assert e.value.field == "start" and e.value.path == "test:bad.json"


def test_fd_ignores_world_and_mc_route_is_closed() -> None:
    w = _box_world(0.8)
    mc = ManualControlPolicy(n_laps=2)
    mc.reset(w, np.random.default_rng(0))
    lap = (mc.route_xy_m.shape[0] - 1) // 2
    np.testing.assert_allclose(mc.route_xy_m[1], mc.route_xy_m[1 + lap])
    assert mc.planned_coverage > 0.98
    assert mc.viewpoints_xy_m[:, 0].max() > 1.6  # the route goes through the door
    fd = FrontierExplorer()
    fd.reset(w, np.random.default_rng(0))
    assert fd.blacklist == [] and fd.path_xy is None


def test_d3qn_episode_is_bounded(tmp_path: Path) -> None:
    ckpt = tmp_path / "policy.pt"
    mc = D3QNModelConfig(hidden=(8,))
    save_atomic({"format": FORMAT, "model_config": mc.to_dict(),
                 "q_net": build_qnet(mc).state_dict()}, ckpt)
    cfg = _cfg("env=env1", "agent=d3qn_dopt", f"agent.checkpoint={ckpt}", "max_steps=60")
    env, policy = build_env(cfg), build_policy(cfg)
    rec = run_episode(env, policy, np.random.default_rng(0), 60)
    assert 0 < len(rec.steps) <= 60
    assert rec.termination in {"collision", "step_limit", "max_steps"}
    table = {(1.0, 0.0), (round(0.05 / 0.22, 6), round(0.3 / 2.84, 6)),
             (round(0.05 / 0.22, 6), round(-0.3 / 2.84, 6))}
    assert {(round(a, 6), round(b, 6)) for a, b in (s.action for s in rec.steps)} <= table


def test_bad_d3qn_checkpoint_is_a_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "broken.pt"
    bad.write_bytes(b"not a checkpoint")
    cfg = _cfg("agent=d3qn_dopt", f"agent.checkpoint={bad}")
    with pytest.raises(EeslamInputError) as e:
        build_policy(cfg)
    assert "broken.pt" in str(e.value) and e.value.field == "checkpoint"


def test_shipped_checkpoint_loads_and_acts() -> None:
    cfg = _cfg("env=env1", "agent=d3qn_dopt", "max_steps=20")
    policy = build_policy(cfg)
    assert policy.checkpoint == CHECKPOINTS_DIR / "d3qn_dopt" / "policy.pt"  # type: ignore[attr-defined]
    assert policy.model_cfg == D3QNModelConfig()  # type: ignore[attr-defined]
    rec = run_episode(build_env(cfg), policy, np.random.default_rng(0), 20)
    assert 0 < len(rec.steps) <= 20
