"""``ActiveSlamEnv``: the Gymnasium environment of the active-SLAM task (paper §3.3, §4.1).

One step: the normalised action ``(v in [0, 1], omega in [-1, 1])`` drives the simulated
TurtleBot3 for ``dt_s``; the SLAM backend integrates the odometry increment and the scan; grid
completeness is computed on the backend's map over the world's explorable set
(:mod:`eeslam.world.coverage`); the reward plug-in scores the transition. The episode ends with
``terminated`` on collision (``"collision"``) or, when ``map_done_threshold`` is set, once
completeness reaches it (``"map_done"``), and with ``truncated`` after ``max_episode_steps``
(``"step_limit"``). ``reset`` draws only from ``self.np_random``; the start pose is the world's,
optionally perturbed by Gaussian noise (standard deviations, default none).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from eeslam.env.map_layers import LayerBits, mark_visited
from eeslam.env.observation import ObsConfig, build_observation, observation_space
from eeslam.env.reward_base import CompletenessGainReward, RewardContext, RewardFn
from eeslam.errors import EeslamInputError
from eeslam.policy import PolicyInput
from eeslam.sim.lidar import CastGrid
from eeslam.sim.simulator import SimConfig, SimStep, Simulator
from eeslam.slam.base import SlamBackend, SlamInput
from eeslam.slam.oracle import OracleSlam, SupportsKnownCount
from eeslam.types import Pose2D, Scan
from eeslam.world.base import World
from eeslam.world.coverage import completeness, explorable_mask
from eeslam.world.start import draw_start, start_cells

_SEED_HIGH = 2**63 - 1


def _action_space() -> spaces.Box:
    """``[v_norm, omega_norm]`` in ``[0, 1] × [-1, 1]``, float32."""
    low = np.array([0.0, -1.0], dtype=np.float32)
    high = np.array([1.0, 1.0], dtype=np.float32)
    return spaces.Box(low=low, high=high, dtype=np.float32)  # type: ignore[call-overload,no-any-return]


def _min_valid_range(scan: Scan) -> float:
    return float(scan.ranges_m.min()) if scan.ranges_m.size else math.inf  # invalid are +inf


class ActiveSlamEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """Active SLAM in one world.

    Parameters
    ----------
    world
        Ground truth.
    sim_cfg
        Robot and sensor parameters (default TurtleBot3 Burger).
    slam
        The mapping backend (default :class:`~eeslam.slam.oracle.OracleSlam`).
    reward
        The reward plug-in (default :class:`~eeslam.env.reward_base.CompletenessGainReward`).
    obs_cfg
        Observation layout.
    max_episode_steps
        Truncation after this many steps.
    map_done_threshold
        Terminate (``"map_done"``) once completeness ≥ this (``None``: never).
    start_pose_noise_std_m, start_yaw_noise_std_rad
        Gaussian perturbation of the world's start pose at reset (0: none).
    random_start_clearance_m
        ``None`` (default): every episode starts at the world's start pose. A value: every reset
        draws the start uniformly from the explorable cells at least this far from an obstacle,
        with a uniform yaw (a training option; the noise above is then not used).
    plateau_steps, plateau_min_gain
        Stop rule on a completeness plateau: terminate (``"plateau"``) once completeness has
        not risen by ``plateau_min_gain`` within ``plateau_steps`` steps (``None``: never).
    completeness_count
        ``"explorable"`` or ``"all"`` (see :func:`eeslam.world.coverage.completeness`).
    cast_grid, explorable
        Precomputed ray-casting grid and :func:`~eeslam.world.coverage.explorable_mask` of
        ``world`` (let a vector env share them).
    render_mode
        ``None``, ``"rgb_array"`` (:meth:`render` returns the frame of
        :func:`eeslam.env.render.render_frame`) or ``"human"`` (a matplotlib window, updated
        every step).
    world_sampler
        ``None`` (default): every episode in ``world``. An object with ``draw(rng) -> World``
        (:class:`~eeslam.world.sampler.PlanSampler`): each reset draws the episode's world with
        the env's generator first (a training option).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 5}

    def __init__(
        self,
        world: World,
        sim_cfg: SimConfig | None = None,
        slam: SlamBackend | None = None,
        reward: RewardFn | None = None,
        obs_cfg: ObsConfig | None = None,
        max_episode_steps: int = 2000,
        map_done_threshold: float | None = None,
        start_pose_noise_std_m: float = 0.0,
        start_yaw_noise_std_rad: float = 0.0,
        random_start_clearance_m: float | None = None,
        plateau_steps: int | None = None,
        plateau_min_gain: float = 0.01,
        completeness_count: Literal["explorable", "all"] = "explorable",
        cast_grid: CastGrid | None = None,
        explorable: np.ndarray | None = None,
        render_mode: str | None = None,
        world_sampler: Any = None,
    ) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise EeslamInputError(None, "render_mode", f"must be one of "
                                   f"{self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._path_xy: list[tuple[float, float]] = []
        self._viewer: Any = None
        self.world = world
        self.sim_cfg = sim_cfg if sim_cfg is not None else SimConfig()
        self.slam: SlamBackend = slam if slam is not None else OracleSlam()
        self.reward_fn: RewardFn = reward if reward is not None else CompletenessGainReward()
        self.obs_cfg = obs_cfg if obs_cfg is not None else ObsConfig()
        self.max_episode_steps = int(max_episode_steps)
        self.map_done_threshold = map_done_threshold
        self.start_pose_noise_std_m = float(start_pose_noise_std_m)
        self.start_yaw_noise_std_rad = float(start_yaw_noise_std_rad)
        self.completeness_count = completeness_count
        self.plateau_steps = None if plateau_steps is None else int(plateau_steps)
        self.plateau_min_gain = float(plateau_min_gain)
        self._plateau_ref = (0.0, 0)
        self.random_start_clearance_m = random_start_clearance_m
        self.world_sampler = world_sampler
        self._fast_count = completeness_count == "explorable" and isinstance(
            self.slam, SupportsKnownCount)
        self._set_world(world, cast_grid, explorable)
        self.observation_space: spaces.Dict = observation_space(self.obs_cfg)  # type: ignore[assignment]
        self.action_space: spaces.Box = _action_space()  # type: ignore[assignment]
        self._zero = Pose2D(0.0, 0.0, 0.0)
        self._steps = 0
        self._prev_action = np.zeros(2, dtype=np.float32)
        self._last: SimStep | None = None
        self._obs: dict[str, np.ndarray] = {}
        self._completeness = 0.0
        self._visited: np.ndarray | None = None     # the "visited" map layer (world grid)
        self._layers = LayerBits()                  # the map layers, updated where they change
        self._phase_exploit = False                 # the "phase" extra (sticky per episode)

    # -- helpers -----------------------------------------------------------------------------
    def _set_world(self, world: World, cast_grid: CastGrid | None = None,
                   explorable: np.ndarray | None = None) -> None:
        """Everything that depends on the world: simulator, explorable set, start cells."""
        self.world = world
        self.sim = Simulator(world, self.sim_cfg, cast_grid=cast_grid)
        self.mask = explorable if explorable is not None else explorable_mask(world)
        self._mask_size = max(int(self.mask.sum()), 1)
        self._start_cells: tuple[np.ndarray, np.ndarray] | None = None
        if self.random_start_clearance_m is not None:
            clear = float(self.random_start_clearance_m)
            self._start_cells = start_cells(world.occupied, world.spec, clear, within=self.mask)
            if self._start_cells[0].size == 0:
                raise EeslamInputError(
                    None, "random_start_clearance_m", f"no explorable cell of world "
                    f"{world.name} is {clear:.3f} m from obstacles")
        if self._fast_count:
            self.slam.set_count_mask(self.mask)  # type: ignore[attr-defined]

    def _completeness_now(self) -> float:
        if self._fast_count:
            return self.slam.known_count / self._mask_size  # type: ignore[attr-defined,no-any-return]
        return completeness(self.slam.occupancy(), self.mask, self.completeness_count)

    def _track(self) -> None:
        """What the state remembers every step, observed or not: the path, the phase."""
        cfg = self.obs_cfg
        if "visited" in cfg.map_channels:           # the path so far, at the pose estimate
            spec = self.world.spec
            if self._visited is None or self._visited.shape != spec.shape:
                self._visited = np.zeros(spec.shape, dtype=bool)
            mark_visited(self._visited, spec, self.slam.pose)
        if self._completeness >= cfg.phase_threshold:
            self._phase_exploit = True

    def _observe(self, scan: Scan) -> dict[str, np.ndarray]:
        cfg = self.obs_cfg
        visited = self._visited if "visited" in cfg.map_channels else None
        occupancy = self.slam.occupancy() if cfg.map_crop_cells else None  # (a copy)
        self._obs = build_observation(scan.ranges_m, self.sim_cfg.range_max_m, self._prev_action,
                                      occupancy, self.slam.pose, cfg,
                                      scan.too_close, visited, self._completeness,
                                      float(self._phase_exploit), self._layers)
        return self._obs

    def observe_now(self) -> dict[str, np.ndarray]:
        """The observation of the current state (after steps taken with ``observe=False``)."""
        if self._last is None:
            raise RuntimeError("ActiveSlamEnv.observe_now called before reset")
        return self._observe(self._last.scan)

    def _info(self, st: SimStep, terms: dict[str, float]) -> dict[str, Any]:
        return {"t_s": st.t_s, "pose_true": st.pose_true, "pose_est": self.slam.pose,
                "collided": st.collided, "completeness": self._completeness,
                "reward_terms": terms}

    def _start_pose(self) -> Pose2D:
        if self._start_cells is not None:
            return draw_start(self.world.spec, *self._start_cells, self.np_random)
        s = self.world.start
        if self.start_pose_noise_std_m <= 0.0 and self.start_yaw_noise_std_rad <= 0.0:
            return s
        n = self.np_random.standard_normal(3)
        return Pose2D(s.x_m + self.start_pose_noise_std_m * n[0],
                      s.y_m + self.start_pose_noise_std_m * n[1],
                      float(np.mod(s.yaw_rad + self.start_yaw_noise_std_rad * n[2] + np.pi,
                                   2 * np.pi) - np.pi))

    # -- gymnasium API -----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        if self.world_sampler is not None:          # a new training world every episode
            world = self.world_sampler.draw(self.np_random)
            if world is not self.world:
                self._set_world(world)
        start = self._start_pose()
        sim_seed, slam_seed = self.np_random.integers(0, _SEED_HIGH, size=2)
        st = self.sim.reset(start, np.random.default_rng(int(sim_seed)))
        return self.begin(st, np.random.default_rng(int(slam_seed)))

    def begin(self, st: SimStep, slam_rng: np.random.Generator) -> tuple[dict[str, np.ndarray],
                                                                         dict[str, Any]]:
        """Start the episode from the simulator's reset state (used by the vector env too)."""
        self.slam.reset(self.world.spec, st.pose_true, slam_rng)
        self.slam.update(SlamInput(odom_delta=self._zero, scan=st.scan, t_s=st.t_s,
                                   pose_true=st.pose_true))
        self.reward_fn.reset()
        self._steps = 0
        self._prev_action = np.zeros(2, dtype=np.float32)
        self._last = st
        self._completeness = self._completeness_now()
        self._plateau_ref = (self._completeness, 0)
        self._phase_exploit = False
        if self._visited is not None:
            self._visited[:] = False
        self._layers.reset()
        self._path_xy = [(st.pose_true.x_m, st.pose_true.y_m)]
        if self.render_mode == "human":
            self.render()
        self._track()
        return self._observe(st.scan), self._info(st, {})

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float32).reshape(2),
                    self.action_space.low, self.action_space.high)
        return self.consume(self.sim.step(a), a)

    def consume(
        self, st: SimStep, action: np.ndarray, observe: bool = True
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Finish a step from the simulator's result (used by the vector env too).

        ``observe=False`` skips building the observation (the previous one is returned): a
        caller that looks only every few steps (:mod:`eeslam.agents.goal.env`) asks for it with
        :meth:`observe_now`; the path and phase that the state holds are tracked either way."""
        if self._last is None:
            raise RuntimeError("ActiveSlamEnv.step called before reset")
        prev, pose_prev, m_prev = self._last, self.slam.pose, self._completeness
        self.slam.update(SlamInput(odom_delta=st.odom_delta, scan=st.scan, t_s=st.t_s,
                                   pose_true=st.pose_true))
        self._steps += 1
        self._completeness = self._completeness_now()
        ctx = RewardContext(
            scan_prev=prev.scan, scan=st.scan, pose_prev=pose_prev, pose=self.slam.pose,
            action_prev=action, dt_s=self.sim_cfg.dt_s, completeness_prev=m_prev,
            completeness=self._completeness, collided=st.collided,
            min_obstacle_m=_min_valid_range(st.scan), pose_cov=self.slam.covariance,
            step=self._steps)
        reward, terms = self.reward_fn(ctx)
        self._prev_action = np.asarray(action, dtype=np.float32).copy()
        self._last = st
        self._path_xy.append((st.pose_true.x_m, st.pose_true.y_m))
        if self.render_mode == "human":
            self.render()
        map_done = (self.map_done_threshold is not None
                    and self._completeness >= self.map_done_threshold)
        terminated = bool(st.collided or map_done or self._on_plateau())
        truncated = (not terminated) and self._steps >= self.max_episode_steps
        info = self._info(st, terms)
        if terminated:
            info["termination"] = ("collision" if st.collided else
                                   "map_done" if map_done else "plateau")
        elif truncated:
            info["termination"] = "step_limit"
        self._track()
        obs = self._observe(st.scan) if observe else self._obs
        return obs, float(reward), terminated, bool(truncated), info

    def _on_plateau(self) -> bool:
        """Advance the plateau reference; ``True`` when the stop rule fires."""
        if self.plateau_steps is None:
            return False
        ref, since = self._plateau_ref
        if self._completeness - ref >= self.plateau_min_gain:
            self._plateau_ref = (self._completeness, self._steps)
            return False
        return self._steps - since >= self.plateau_steps

    def policy_input(self) -> PolicyInput:
        """What a :class:`~eeslam.policy.Policy` may look at now (after reset or a step)."""
        if self._last is None:
            raise RuntimeError("ActiveSlamEnv.policy_input called before reset")
        return PolicyInput(
            obs=self._obs, scan=self._last.scan, occupancy=self.slam.occupancy(),
            pose_est=self.slam.pose, pose_cov=self.slam.covariance, t_s=self._last.t_s,
            completeness=self._completeness, prev_action=self._prev_action.copy(),
            dt_s=self.sim_cfg.dt_s, v_max_m_s=self.sim_cfg.v_max_m_s,
            w_max_rad_s=self.sim_cfg.w_max_rad_s)

    def render_rgb(self) -> np.ndarray:
        """The current frame ``(H, W, 3)`` uint8, whatever ``render_mode`` is (used by videos)."""
        if self._last is None:
            raise RuntimeError("ActiveSlamEnv.render called before reset")
        from eeslam.env.render import FrameInput, render_frame

        return render_frame(FrameInput(
            occupancy=self.slam.occupancy(), pose_true=self._last.pose_true,
            pose_est=self.slam.pose, scan=self._last.scan,
            path_xy_m=np.asarray(self._path_xy, dtype=np.float64).reshape(-1, 2),
            robot_radius_m=self.sim_cfg.robot_radius_m, t_s=self._last.t_s,
            completeness=self._completeness))

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """``rgb_array``: the frame; ``human``: draw it in a matplotlib window; else nothing."""
        if self.render_mode is None:
            return None
        frame = self.render_rgb()
        if self.render_mode == "rgb_array":
            return frame
        import matplotlib.pyplot as plt

        if self._viewer is None:
            plt.ion()
            fig, ax = plt.subplots(num=f"eeslam {self.world.name}")
            ax.set_axis_off()
            self._viewer = ax.imshow(frame)
        else:
            self._viewer.set_data(frame)
        plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._viewer is not None:
            import matplotlib.pyplot as plt

            plt.close(self._viewer.figure)
            self._viewer = None
        super().close()

    @property
    def steps(self) -> int:
        """Steps taken in the current episode."""
        return self._steps

    @property
    def completeness_now(self) -> float:
        """Grid completeness after the last reset/step."""
        return self._completeness


def default_world() -> World:
    """Env-1 from the world package (falls back to a 5.5 m × 4 m box if it cannot be loaded)."""
    try:
        from eeslam.world.load import plan_world

        return plan_world(plan="env1")
    except (ImportError, OSError, ValueError):  # world package unavailable or broken
        from eeslam.sim.testing import box_room_world

        return box_room_world(5.5, 4.0)


def make_env(world: World | None = None, **kwargs: Any) -> ActiveSlamEnv:
    """Entry point of ``eeslam/ActiveSlam-v0``: an :class:`ActiveSlamEnv` (default world Env-1)."""
    return ActiveSlamEnv(world if world is not None else default_world(), **kwargs)
