"""The BEE reward terms (paper §3.2, Algorithms 1–2), built from the algorithms' cases."""

from __future__ import annotations

import numpy as np
import pytest

from eeslam.env.reward import (
    BeeReward,
    heading_beam_index,
    inf_beam_set,
    phase_of,
    r1_completeness,
    r2_exploration,
    r3_exploitation,
)
from eeslam.env.reward_base import RewardContext, RewardFn
from eeslam.types import Pose2D, Scan


def _scan(inf_deg: list[int] | range, n: int = 360) -> Scan:
    ranges = np.full(n, 1.0)
    ranges[list(inf_deg)] = np.inf
    return Scan(ranges, 0.0, 2 * np.pi / n, 0.12, 3.5)


def _ctx(pose_prev: Pose2D, pose: Pose2D, scan_prev: Scan, w: float = 0.0, m0: float = 0.1,
         m1: float = 0.12, collided: bool = False, step: int = 1) -> RewardContext:
    return RewardContext(
        scan_prev=scan_prev, scan=scan_prev, pose_prev=pose_prev, pose=pose,
        action_prev=np.array([1.0, w]), dt_s=0.2, completeness_prev=m0, completeness=m1,
        collided=collided, min_obstacle_m=1.0, pose_cov=np.eye(3), step=step,
    )


# --- r1 (Eq. 16) -----------------------------------------------------------------------------
def test_r1_cases() -> None:
    assert r1_completeness(0.30, 0.25, False, False, 1.0, -1.0) == pytest.approx(0.05)
    assert r1_completeness(0.96, 0.94, False, True, 2.0, -1.0) == 2.0
    assert r1_completeness(0.30, 0.25, True, False, 1.0, -3.0) == -3.0
    # a collision takes precedence over map completion
    assert r1_completeness(0.96, 0.94, True, True, 2.0, -3.0) == -3.0


# --- r2 (Eq. 17, Algorithm 1) ----------------------------------------------------------------
def test_inf_beam_set_and_heading_index() -> None:
    s = _scan([0, 1, 88, 359])
    assert np.flatnonzero(inf_beam_set(s)).tolist() == [0, 1, 88, 359]
    assert heading_beam_index(s, 0.0) == 0
    assert heading_beam_index(s, np.deg2rad(30.2)) == 30
    assert heading_beam_index(s, np.deg2rad(-1.0)) == 359


def test_r2_sign_follows_membership_of_heading_change() -> None:
    s = _scan(range(20, 40))          # open sector 20°..39° to the left
    d = 0.04
    inside = r2_exploration(s, np.deg2rad(30.0), d, tau=0.5)
    outside = r2_exploration(s, np.deg2rad(-30.0), d, tau=0.5)
    assert inside == pytest.approx(0.02)
    assert outside == pytest.approx(-0.02)
    # tolerance widens the test
    assert r2_exploration(s, np.deg2rad(17.0), d, tau=0.5) < 0
    assert r2_exploration(s, np.deg2rad(17.0), d, tau=0.5, tolerance_beams=3) > 0
    # no motion: no reward either way
    assert r2_exploration(s, 0.0, 0.0, tau=0.5) == 0.0


# --- r3 (Eq. 18, Algorithm 2) ----------------------------------------------------------------
def test_r3_rewards_new_ground_and_penalises_revisits() -> None:
    path = np.array([[0.0, 0.0], [1.0, 0.0]])
    assert r3_exploitation(np.array([0.0, 2.0]), path, 0.05, rho=0.4, dis_min_m=0.3) == (
        pytest.approx(0.02)
    )
    assert r3_exploitation(np.array([1.1, 0.1]), path, 0.05, rho=0.4, dis_min_m=0.3) == (
        pytest.approx(-0.02)
    )
    # an empty path memory is never a revisit
    assert r3_exploitation(np.zeros(2), np.zeros((0, 2)), 0.05, 0.4, 0.3) > 0


def test_phase_boundary() -> None:
    assert phase_of(0.9499, 0.95) == "explore"
    assert phase_of(0.95, 0.95) == "exploit"


# --- the combined RewardFn -------------------------------------------------------------------
def test_bee_reward_combines_terms_and_keeps_path_memory() -> None:
    fn = BeeReward(alpha=10.0, beta=1.0, gamma=2.0, tau=0.5, rho=0.5, dis_min_m=0.3,
                   exclude_recent_steps=0, w_max_rad_s=2.84)
    assert isinstance(fn, RewardFn)
    s = _scan([0])                                  # straight ahead is open
    r, terms = fn(_ctx(Pose2D(0, 0, 0), Pose2D(0.04, 0, 0), s, w=0.0, m0=0.10, m1=0.12))
    assert terms["r1"] == pytest.approx(0.02)
    assert terms["r2"] == pytest.approx(0.02)       # heading 0° is in N
    assert terms["r3"] == pytest.approx(-0.02)      # p_0 = (0, 0) is 4 cm away: a revisit
    assert r == pytest.approx(10 * terms["r1"] + terms["r2"] + 2 * terms["r3"])
    assert fn.path_xy.shape == (2, 2)
    fn.reset()
    assert fn.path_xy.shape == (0, 2)


def test_bee_reward_revisit_and_exclusion_window() -> None:
    s = _scan([])
    fn = BeeReward(exclude_recent_steps=0, dis_min_m=0.3)
    _, t = fn(_ctx(Pose2D(0, 0, 0), Pose2D(0.04, 0, 0), s))
    assert t["r3"] < 0                               # p_0 lies 4 cm away: a revisit
    assert t["r2"] < 0                               # heading 0° reads 1 m, not inf
    fn2 = BeeReward(exclude_recent_steps=1, dis_min_m=0.3)
    _, t2 = fn2(_ctx(Pose2D(0, 0, 0), Pose2D(0.04, 0, 0), s))
    assert t2["r3"] > 0                              # the point just left does not count


def test_bee_reward_map_done_paid_once_and_shaping_stops() -> None:
    s = _scan([0])
    fn = BeeReward(r_mapdone=5.0, map_done_threshold=0.95, shaping_until=0.96,
                   explore_threshold=0.95, alpha=1.0, beta_exploit=0.0)
    _, t = fn(_ctx(Pose2D(0, 0, 0), Pose2D(0.04, 0, 0), s, m0=0.94, m1=0.955))
    assert t["r1"] == 5.0 and t["exploit"] == 0.0
    _, t = fn(_ctx(Pose2D(0.04, 0, 0), Pose2D(0.08, 0, 0), s, m0=0.955, m1=0.958, step=2))
    assert t["r1"] == pytest.approx(0.003) and t["exploit"] == 1.0
    r, t = fn(_ctx(Pose2D(0.08, 0, 0), Pose2D(0.12, 0, 0), s, m0=0.97, m1=0.975, step=3))
    assert t["r2"] == 0.0 and t["r3"] == 0.0 and r == pytest.approx(0.005)


def test_bee_reward_crash_and_pose_heading() -> None:
    s = _scan(range(10, 20))
    fn = BeeReward(heading_source="pose", alpha=1.0, beta=1.0, gamma=0.0, r_crash=-7.0)
    r, t = fn(_ctx(Pose2D(0, 0, 0), Pose2D(0.03, 0.0, np.deg2rad(15)), s, collided=True))
    assert t["r1"] == -7.0 and t["r2"] > 0 and r == pytest.approx(-7.0 + t["r2"])
    with pytest.raises(ValueError):
        BeeReward(heading_source="compass")


def test_a_too_close_beam_is_blocked_not_open() -> None:
    """Between the footprint (0.105 m) and the lidar minimum (0.12 m) a wall reads +inf; driving
    into it must not count as driving towards open space (and the observation reads 0)."""
    from eeslam.env.observation import scan_observation

    s = _scan([0, 1, 359])
    close = np.zeros(360, dtype=bool)
    close[[0, 1, 359]] = True
    blocked = Scan(s.ranges_m, 0.0, s.angle_increment_rad, 0.12, 3.5, too_close=close)
    assert not inf_beam_set(blocked).any()
    assert inf_beam_set(blocked, too_close_open=True)[[0, 1, 359]].all()
    assert r2_exploration(blocked, 0.0, 0.04, tau=0.5) == pytest.approx(-0.02)
    assert r2_exploration(s, 0.0, 0.04, tau=0.5) == pytest.approx(0.02)   # no mask: as before
    obs = scan_observation(blocked.ranges_m, 3.5, 180, close)
    assert obs[0] == 0.0 and obs[1] == pytest.approx(1.0 / 3.5)
    assert scan_observation(blocked.ranges_m, 3.5, 180)[0] == 1.0
