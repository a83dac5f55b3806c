"""MC — the scripted tele-operation that produces the paper's reference maps (Table 3) and MC row.

The paper drove the robot by hand "at a low and constant speed, ensuring repeated traversals to
enhance the mapping accuracy through closed-loop detection". We script that operator: at
:meth:`ManualControlPolicy.reset` it plans a coverage route from the ground-truth floor plan
(:func:`baselines.mc.coverage.plan_route`: every explorable cell within ``view_range_m`` of a
viewpoint, viewpoints in a 2-opt tour, joined by A* on the inflated map), then drives the route
``n_laps`` times at a constant ``speed_m_s`` (defaults: one closed lap at 0.09 m/s, the paper's
operator's mean speed; docs/ASSUMPTIONS.md "MC: speed and laps") with pure pursuit, and stops
with ``stop_reason="route_done"``. A view range, coverage target or lap closure left ``None``
comes from the world's :attr:`~eeslam.world.base.World.calibration` (``mc_view_range_m``,
``mc_target_coverage``, ``mc_return_to_start``: ``conf/env/envK.yaml``, declared calibration to
Table 4), else from :class:`CoverageConfig`.
No route is hand-written: any :class:`~eeslam.world.base.World` works. The phase stays
``"explore"`` throughout.

The operator steers by where the robot really is in the building, not by the SLAM estimate
(``localisation="known_map"``, :mod:`baselines.mc.localiser`); ``localisation="slam"`` follows
``PolicyInput.pose_est`` instead.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

import numpy as np

from baselines.mc.coverage import CoverageConfig, plan_route
from baselines.mc.localiser import KnownMapLocaliser, LocaliserConfig
from baselines.planning.costmap import CostmapConfig, cost_grid, nearest_cell
from baselines.planning.follower import FollowerConfig, normalise, pure_pursuit
from eeslam.errors import EeslamInputError
from eeslam.geometry import in_bounds, world_to_cell
from eeslam.policy import Decision, PolicyInput
from eeslam.world.base import World
from eeslam.world.coverage import explorable_mask

log = logging.getLogger(__name__)

#: Coverage settings that a world's calibration block may set: setting -> calibration key.
WORLD_CALIBRATED = {"view_range_m": "mc_view_range_m", "target_coverage": "mc_target_coverage",
                    "return_to_start": "mc_return_to_start"}
_MC_FOLLOWER = {"slow_down": False, "lookahead_m": 0.25, "max_yaw_rate_rad_s": 1.0}


class ManualControlPolicy:
    """Scripted manual control (a :class:`~eeslam.policy.Policy`).

    Parameters
    ----------
    speed_m_s
        Constant forward speed (m/s), clipped to the platform limit.
    n_laps
        How many times the route is driven.
    costmap, coverage, follower
        Overrides of :class:`CostmapConfig`, :class:`CoverageConfig`, :class:`FollowerConfig`.
    """

    name = "mc"

    def __init__(
        self,
        speed_m_s: float = 0.09,
        n_laps: int = 1,
        costmap: dict[str, Any] | None = None,
        coverage: dict[str, Any] | None = None,
        follower: dict[str, Any] | None = None,
        localisation: str = "known_map",
        localiser: dict[str, Any] | None = None,
    ) -> None:
        if speed_m_s <= 0.0 or n_laps < 1:
            raise EeslamInputError(None, "agent.speed_m_s/n_laps", "must be > 0 and >= 1")
        if localisation not in ("known_map", "slam"):
            raise EeslamInputError(None, "agent.localisation", "must be 'known_map' or 'slam'")
        self.localisation = localisation
        self.localiser_cfg = LocaliserConfig(**dict(localiser or {}))
        self._localiser: KnownMapLocaliser | None = None
        self.n_laps = int(n_laps)
        self.costmap_cfg = CostmapConfig(**dict(costmap or {}))
        self._coverage = dict(coverage or {})
        self.coverage_cfg = self._coverage_for({})
        fol = {**_MC_FOLLOWER, **dict(follower or {}), "speed_m_s": float(speed_m_s)}
        self.follower_cfg = FollowerConfig(**fol)
        self.route_xy_m = np.zeros((0, 2))
        self.viewpoints_xy_m = np.zeros((0, 2))
        self.planned_coverage = 0.0
        self.progress = 0

    def _coverage_for(self, calibration: Mapping[str, float | bool]) -> CoverageConfig:
        """The coverage settings: each value given, else the world's calibration, else the
        default."""
        given = {k: v for k, v in self._coverage.items() if v is not None}
        for key, calib_key in WORLD_CALIBRATED.items():
            if key not in given and calib_key in calibration:
                given[key] = calibration[calib_key]
        cfg = CoverageConfig(**given)
        if self.n_laps > 1 and not cfg.return_to_start:
            raise EeslamInputError(None, "agent.coverage.return_to_start",
                                   "must be true when n_laps > 1 (a lap must end at the start; "
                                   "the world's calibration may make it open)")
        return cfg

    def reset(self, world: World, rng: np.random.Generator) -> None:
        """Plan the route on ``world``'s ground truth (deterministic; ``rng`` is unused)."""
        del rng
        self.coverage_cfg = self._coverage_for(world.calibration)
        spec = world.spec
        r, c = world_to_cell(spec, np.array([world.start.x_m]), np.array([world.start.y_m]))
        if not bool(in_bounds(spec, r, c)[0]) or world.occupied[r[0], c[0]]:
            raise EeslamInputError(world.source or world.name, "start", "start pose is not free")
        cost = cost_grid(world.occupied, spec.resolution_m, self.costmap_cfg)
        start = nearest_cell(np.isfinite(cost), int(r[0]), int(c[0]))
        if start is None:
            raise EeslamInputError(
                world.source or world.name, "start", "no traversable cell (map too narrow)"
            )
        lap, vps, covered = plan_route(
            cost, world.occupied, explorable_mask(world), spec, start, self.coverage_cfg
        )
        here = np.array([[world.start.x_m, world.start.y_m]])
        self.route_xy_m = np.vstack([here] + [lap] * self.n_laps)
        self.viewpoints_xy_m = vps
        self.planned_coverage = covered
        self.progress = 0
        self._localiser = (
            KnownMapLocaliser(world, self.localiser_cfg)
            if self.localisation == "known_map"
            else None
        )
        log.info(
            "MC route on %s: %d viewpoints, %.1f m per lap, planned coverage %.3f",
            world.name,
            vps.shape[0],
            float(np.hypot(*np.diff(lap, axis=0).T).sum()),
            covered,
        )

    def act(self, inp: PolicyInput) -> Decision:
        """Follow the route at constant speed; stop with ``"route_done"`` at its end."""
        if self.route_xy_m.shape[0] < 2:
            return Decision(np.zeros(2, dtype=np.float32), stop_reason="route_done")
        pose = inp.pose_est
        if self._localiser is not None:
            prev = np.asarray(inp.prev_action, dtype=np.float64)
            pose = self._localiser.update(
                float(prev[0]) * inp.v_max_m_s, float(prev[1]) * inp.w_max_rad_s, inp.dt_s, inp.scan
            )
        cmd = pure_pursuit(
            self.route_xy_m,
            pose,
            self.progress,
            self.follower_cfg,
            inp.v_max_m_s,
            inp.w_max_rad_s,
        )
        self.progress = cmd.progress
        if cmd.arrived:
            return Decision(np.zeros(2, dtype=np.float32), stop_reason="route_done")
        return Decision(normalise(cmd.v_m_s, cmd.w_rad_s, inp.v_max_m_s, inp.w_max_rad_s))
