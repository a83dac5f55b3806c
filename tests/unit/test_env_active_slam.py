"""ActiveSlamEnv: Gymnasium checker, determinism, pickling, terminations, observation contract."""

from __future__ import annotations

import pickle
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import eeslam.env  # noqa: F401  (registers eeslam/ActiveSlam-v0)
from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.observation import ObsConfig, map_crop
from eeslam.policy import PolicyInput
from eeslam.sim.simulator import SimConfig
from eeslam.sim.testing import box_room_world
from eeslam.slam.oracle import OracleSlam
from eeslam.types import OccupancyGrid, Pose2D
from eeslam.world.base import World
from eeslam.world.coverage import completeness


def _env(**kw) -> ActiveSlamEnv:  # type: ignore[no-untyped-def]
    return ActiveSlamEnv(box_room_world(4.0, 3.0), **kw)


def _actions(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform([0.0, -1.0], [1.0, 1.0], (n, 2)).astype(np.float32)


def _rollout(env: ActiveSlamEnv, acts: np.ndarray) -> list[tuple]:  # type: ignore[type-arg]
    out = []
    for a in acts:
        obs, r, te, tr, info = env.step(a)
        out.append((obs, r, te, tr, info["completeness"]))
        if te or tr:
            break
    return out


def _same(a: list[tuple], b: list[tuple]) -> bool:  # type: ignore[type-arg]
    if len(a) != len(b):
        return False
    for (oa, *ra), (ob, *rb) in zip(a, b, strict=True):
        if ra != rb or any(not np.array_equal(oa[k], ob[k]) for k in oa):
            return False
    return True


def test_check_env_and_make() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(_env())
        env = gymnasium.make("eeslam/ActiveSlam-v0")
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert isinstance(env.unwrapped, ActiveSlamEnv)


def test_deterministic_under_seed() -> None:
    acts = _actions(40)
    e1, e2 = _env(), _env()
    o1, _ = e1.reset(seed=11)
    o2, _ = e2.reset(seed=11)
    assert all(np.array_equal(o1[k], o2[k]) for k in o1)
    r1, r2 = _rollout(e1, acts), _rollout(e2, acts)
    assert _same(r1, r2)
    e2.reset(seed=12)
    assert not _same(_rollout(e2, acts), r1)  # the seed matters (noise)


def test_pickle_roundtrip_continues_identically() -> None:
    env = _env()
    env.reset(seed=3)
    _rollout(env, _actions(5, 1))
    clone = pickle.loads(pickle.dumps(env))
    acts = _actions(10, 2)
    assert _same(_rollout(env, acts), _rollout(clone, acts))


def test_observation_contract() -> None:
    env = _env(obs_cfg=ObsConfig(map_crop_cells=32, map_crop_resolution_m=0.1))
    obs, info = env.reset(seed=0)
    assert obs["scan"].shape == (180,) and obs["scan"].dtype == np.float32
    assert obs["map"].shape == (1, 32, 32) and obs["map"].dtype == np.float32
    assert np.array_equal(obs["prev_action"], np.zeros(2, np.float32))
    assert set(np.unique(obs["map"])) <= {0.0, 0.5, 1.0}
    ranges = env.policy_input().scan.ranges_m
    assert obs["scan"] == pytest.approx(np.minimum(ranges[::2] / 3.5, 1.0), abs=1e-6)
    obs, *_ = env.step(np.array([0.5, -0.25], np.float32))
    assert obs["prev_action"].tolist() == [0.5, -0.25]
    assert info["pose_true"] == env.world.start and info["completeness"] > 0


def test_map_crop_is_robot_centred_and_heading_aligned() -> None:
    world = box_room_world(4.0, 3.0)
    data = np.where(world.occupied, 100, 0).astype(np.int8)
    grid = OccupancyGrid(data, world.spec)
    c = 40  # 4 m × 4 m crop at 0.1 m; wall 1 m ahead of the robot
    crop = map_crop(grid.data, grid.spec, Pose2D(3.0, 1.5, 0.0), c, 0.1)[0]
    assert crop[c // 2 + 9, c // 2] == 0.0 and crop[c // 2 + 10, c // 2] == 1.0
    turned = map_crop(grid.data, grid.spec, Pose2D(3.0, 1.5, np.pi / 2), c, 0.1)[0]
    assert turned[c // 2, c // 2 - 11] == 1.0 and turned[c // 2, c // 2 - 10] == 0.0  # on the right
    outside = map_crop(grid.data, grid.spec, Pose2D(-10.0, 0.0, 0.0), 8, 0.1)
    assert (outside == 0.5).all()


def test_collision_terminates() -> None:
    world = box_room_world(4.0, 3.0)
    near = World("near", world.spec, world.occupied, Pose2D(3.8, 1.5, 0.0), world.area_m2,
                 world.segments_m)
    env = ActiveSlamEnv(near, SimConfig(range_noise_std_m=0.0))
    env.reset(seed=0)
    for _ in range(20):
        _, r, te, tr, info = env.step(np.array([1.0, 0.0], np.float32))
        if te:
            break
    assert te and not tr and info["termination"] == "collision" and info["collided"]
    assert r == -1.0


def test_step_limit_and_map_done() -> None:
    env = _env(max_episode_steps=3)
    env.reset(seed=0)
    res = [env.step(np.array([0.0, 0.5], np.float32)) for _ in range(3)]
    assert [r[3] for r in res] == [False, False, True] and res[2][4]["termination"] == "step_limit"
    done = _env(map_done_threshold=0.0)
    done.reset(seed=0)
    _, _, te, tr, info = done.step(np.array([0.0, 0.5], np.float32))
    assert te and info["termination"] == "map_done"


def test_fast_completeness_equals_generic_and_policy_input() -> None:
    env = _env()
    env.reset(seed=4)
    _rollout(env, _actions(30, 4))
    assert env.completeness_now == pytest.approx(completeness(env.slam.occupancy(), env.mask))
    pi = env.policy_input()
    assert isinstance(pi, PolicyInput) and pi.dt_s == 0.2 and pi.v_max_m_s == 0.22
    assert pi.completeness == env.completeness_now and pi.pose_cov.shape == (3, 3)
    assert isinstance(env.slam, OracleSlam)


def test_random_start_is_explorable_clear_seeded_and_varied() -> None:
    from eeslam.world.start import clearance_m

    world = box_room_world(4.0, 3.0)
    env = ActiveSlamEnv(world, random_start_clearance_m=0.4)
    clear = clearance_m(world.occupied, world.spec)
    starts = []
    for seed in range(6):
        p = env.reset(seed=seed)[1]["pose_true"]
        starts.append((round(p.x_m, 6), round(p.y_m, 6), round(p.yaw_rad, 6)))
        col = int((p.x_m - world.spec.origin_x_m) / world.spec.resolution_m)
        row = int((p.y_m - world.spec.origin_y_m) / world.spec.resolution_m)
        assert env.mask[row, col] and clear[row, col] >= 0.4
    assert len(set(starts)) == 6                       # every seed a different pose
    again = env.reset(seed=3)[1]["pose_true"]
    assert (round(again.x_m, 6), round(again.y_m, 6), round(again.yaw_rad, 6)) == starts[3]
    assert ActiveSlamEnv(world).reset(seed=3)[1]["pose_true"] == world.start  # default: fixed


def test_random_start_without_room_is_an_input_error() -> None:
    from eeslam.errors import EeslamInputError

    with pytest.raises(EeslamInputError, match="random_start_clearance_m"):
        ActiveSlamEnv(box_room_world(4.0, 3.0), random_start_clearance_m=5.0)
