"""``BatchActiveSlamEnv``: many :class:`ActiveSlamEnv` copies stepped with one batched ray cast.

A ``gymnasium.vector.VectorEnv`` with autoreset mode ``SAME_STEP``: when a sub-environment
terminates or truncates, the observation returned for it is already the first observation of
its next episode, and ``info["final_obs"]`` / ``info["final_info"]`` (masked by
``info["_final_obs"]``) hold the terminal observation and info. Sub-environment ``i`` is seeded
with ``seed + i`` (or ``seed[i]``), so the batch is deterministic under a seed.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array

from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.observation import ObsConfig
from eeslam.env.reward_base import RewardFn
from eeslam.sim.lidar import build_cast_grid
from eeslam.sim.simulator import SimConfig, step_batch
from eeslam.slam.base import SlamBackend
from eeslam.slam.oracle import OracleSlam
from eeslam.world.base import World
from eeslam.world.coverage import explorable_mask


def stack_infos(infos: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Batch per-env info dicts the way ``VectorEnv._add_info`` does, in one pass per key.

    Every key gets an array over envs plus a ``"_key"`` bool mask of the envs that have it;
    dict values are batched recursively; ``"final_obs"`` becomes an object array.
    """
    n = len(infos)
    out: dict[str, Any] = {}
    for key in dict.fromkeys(k for info in infos for k in info):
        idx = [i for i, info in enumerate(infos) if key in info]
        first = infos[idx[0]][key]
        array: Any
        if key == "final_obs":
            array = np.full(n, fill_value=None, dtype=object)
        elif isinstance(first, dict):
            array = stack_infos([info.get(key, {}) for info in infos])
            idx = []
        elif type(first) in (int, float, bool) or isinstance(first, np.number):
            array = np.zeros(n, dtype=type(first))
        elif isinstance(first, np.ndarray):
            array = np.zeros((n, *first.shape), dtype=first.dtype)
        else:
            array = np.full(n, fill_value=None, dtype=object)
        for i in idx:
            array[i] = infos[i][key]
        mask = np.zeros(n, dtype=np.bool_)
        mask[[i for i, info in enumerate(infos) if key in info]] = True
        out[key], out[f"_{key}"] = array, mask
    return out


class SameStepBatch(VectorEnv):  # type: ignore[type-arg]
    """What the batch envs share: the spaces of ``envs[0]``, stacking, a seeded reset and the
    same-step autoreset of :meth:`finish` (subclasses say how ``envs`` are stepped)."""

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

    def _adopt(self, envs: list[Any], world: World) -> None:
        first = envs[0]
        self.envs = envs
        self.num_envs = len(envs)
        self.world = world
        self.sim_cfg = first.sim_cfg
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self._obs = create_empty_array(self.single_observation_space, n=self.num_envs)

    def _stack(self, obs: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        self._obs = concatenate(self.single_observation_space, obs, self._obs)  # type: ignore[arg-type]
        return copy.deepcopy(self._obs)  # type: ignore[arg-type,return-value]

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        if seed is None or isinstance(seed, int):
            seeds: list[int | None] = [None if seed is None else seed + i
                                       for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"need {self.num_envs} seeds, got {len(seeds)}")
        obs: list[dict[str, np.ndarray]] = []
        infos: dict[str, Any] = {}
        for i, (env, s) in enumerate(zip(self.envs, seeds, strict=True)):
            o, info = env.reset(seed=s, options=options)
            obs.append(o)
            infos = self._add_info(infos, info, i)
        return self._stack(obs), infos

    def finish(self, results: Sequence[tuple[Any, ...]]) -> tuple[
            dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Batch the per-env ``(obs, reward, terminated, truncated, info)`` of one step; an env
        whose episode ended is reset, its terminal obs and info kept in ``final_obs`` /
        ``final_info``."""
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terms = np.zeros(self.num_envs, dtype=np.bool_)
        truncs = np.zeros(self.num_envs, dtype=np.bool_)
        obs: list[dict[str, np.ndarray]] = []
        infos: list[dict[str, Any]] = []
        for i, (env, (o, r, te, tr, info)) in enumerate(zip(self.envs, results, strict=True)):
            rewards[i], terms[i], truncs[i] = r, te, tr
            if te or tr:
                final = {"final_obs": o, "final_info": info}
                o, info = env.reset()
                info = {**final, **info}
            obs.append(o)
            infos.append(info)
        return self._stack(obs), rewards, terms, truncs, stack_infos(infos)


class BatchActiveSlamEnv(SameStepBatch):
    """``num_envs`` robots in ``world`` (each with its own SLAM and reward copy; with a
    ``world_sampler`` each env draws its own world per episode and is scanned in it).

    Parameters are those of :class:`ActiveSlamEnv`; ``slam`` and ``reward`` are prototypes that
    are deep-copied for every sub-environment.
    """

    def __init__(
        self,
        num_envs: int,
        world: World,
        sim_cfg: SimConfig | None = None,
        slam: SlamBackend | None = None,
        reward: RewardFn | None = None,
        obs_cfg: ObsConfig | None = None,
        max_episode_steps: int = 2000,
        map_done_threshold: float | None = None,
        **env_kwargs: Any,
    ) -> None:
        if int(num_envs) < 1:
            raise ValueError("num_envs must be >= 1")
        grid = build_cast_grid(world.occupied, world.spec)
        mask = explorable_mask(world)
        proto_slam = slam if slam is not None else OracleSlam()
        self._adopt([
            ActiveSlamEnv(world, sim_cfg, copy.deepcopy(proto_slam),
                          copy.deepcopy(reward) if reward is not None else None, obs_cfg,
                          max_episode_steps, map_done_threshold, cast_grid=grid, explorable=mask,
                          **env_kwargs)
            for _ in range(int(num_envs))
        ], world)

    def step(
        self, actions: np.ndarray
    ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        low, high = self.single_action_space.low, self.single_action_space.high  # type: ignore[attr-defined]
        acts = np.clip(np.asarray(actions, dtype=np.float32).reshape(self.num_envs, 2), low, high)
        sim_steps = step_batch([e.sim for e in self.envs], acts)
        return self.finish([env.consume(st, acts[i])
                            for i, (env, st) in enumerate(zip(self.envs, sim_steps, strict=True))])
