"""The training loop both agents share: collect, store, update, validate, checkpoint.

One obvious loop over a SAME_STEP vector env: the algorithm acts (warm-up actions before
``learning_starts``), transitions ``(s, a, r, s', terminated)`` are stored with ``s'`` =
``info["final_obs"]`` for finished episodes (truncation bootstraps), and gradient updates run at
``updates_per_env_step`` per env step (a fractional credit carries over between vector steps).

**Exact resume without pickles.** At every ``checkpoint_every_steps`` boundary the running
episodes are cut (logged as ``"cut"``, stored as truncations) and every env is reset with seeds
drawn from ``SeedSequence([seed, global_step])``; then ``checkpoint.pt`` (algorithm state and
loop counters, tensors and plain values only) is written. A resumed run rebuilds the envs from
the config, resets them with the same seeds and continues bit for bit; an interruption between
boundaries loses only the steps since the last one, which the resumed run redoes identically.
Nothing environment-side is pickled.

**Throughput.** The summary's ``env_steps_per_s`` is over the call's whole wall time;
``loop_env_steps_per_s`` leaves out the time spent at checkpoint boundaries and in validation
(acting, stepping, storing and updates only: the rate between checkpoints of a long run).

**Validation.** Every ``eval_every_steps`` the deterministic policy runs on the validation
worlds (:mod:`eeslam.training.evaluate`); the best score's policy is kept as
``policy_best.pt``. ``policy.pt`` is the best by validation (the last one when no validation
ran).
"""

from __future__ import annotations

import logging
import math
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.training.algorithm import Algorithm
from eeslam.training.evaluate import evaluate
from eeslam.training.knobs import TrainKnobs
from eeslam.training.logger import RunLogger
from eeslam.training.numerics import flushing_subnormals
from eeslam.training.safe_io import load_safe, save_safe

log = logging.getLogger(__name__)

CHECKPOINT = "checkpoint.pt"
STATE_FORMAT = "eeslam-train-state-v1"


def boundary_seeds(seed: int, global_step: int, n: int) -> list[int]:
    """Reset seeds of the ``n`` envs at a checkpoint boundary (and at the start)."""
    ss = np.random.SeedSequence([int(seed), int(global_step)])
    return [int(s) for s in ss.generate_state(n, dtype=np.uint32)]


def _row(container: Any, i: int) -> Any:
    if isinstance(container, dict):
        return {k: _row(v, i) for k, v in container.items() if not str(k).startswith("_")}
    return container[i]


def _episode_end(infos: dict[str, Any], i: int, terminated: bool) -> tuple[str, bool, float]:
    src = infos.get("final_info") or infos
    row = _row(src, i)
    term = str(row.get("termination") or ("collision" if terminated else "step_limit"))
    return term, bool(row.get("collided", term == "collision")), float(
        row.get("completeness", math.nan))


def _completeness_now(infos: dict[str, Any], done: np.ndarray) -> np.ndarray:
    """Each env's completeness after this step (a finished episode's from its final info)."""
    n = done.shape[0]
    comp = np.asarray(infos.get("completeness", np.full(n, np.nan)), dtype=np.float64).copy()
    for i in np.flatnonzero(done):
        comp[i] = _episode_end(infos, int(i), False)[2]
    return comp


def _real_next(next_obs: dict[str, np.ndarray], infos: dict[str, Any], done: np.ndarray
               ) -> dict[str, np.ndarray]:
    real = {k: np.array(v, copy=True) for k, v in next_obs.items()}
    for i in np.flatnonzero(done):
        fin = _row(infos["final_obs"], int(i))
        for k in real:
            real[k][i] = fin[k]
    return real


class _Loop:
    """Counters of one run (what the checkpoint holds besides the algorithm)."""

    def __init__(self, n_env: int) -> None:
        self.global_step = 0
        self.credit = 0.0
        self.elapsed_base = 0.0
        self.t0 = time.perf_counter()
        self.paused_s = 0.0          # wall seconds of this call in checkpoints and validation
        self.last_eval_step = -1
        self.best_score = -math.inf
        self.best_step = -1
        self.ep_return = np.zeros(n_env)
        self.ep_len = np.zeros(n_env, dtype=np.int64)
        self.steps_to_target = np.full(n_env, -1, dtype=np.int64)   # -1: not reached yet

    def elapsed(self) -> float:
        """Wall seconds of the run so far (earlier calls included)."""
        return self.elapsed_base + time.perf_counter() - self.t0

    def state(self, logger: RunLogger) -> dict[str, Any]:
        return {"global_step": self.global_step, "credit": self.credit,
                "elapsed_s": self.elapsed(), "best_score": self.best_score,
                "best_step": self.best_step, "last_eval_step": self.last_eval_step,
                "n_rows": logger.n_rows, "n_eval_rows": logger.n_eval_rows}


def train_run(envs: Any, algo: Algorithm, knobs: TrainKnobs, out_dir: Path, seed: int,
              eval_envs: list[tuple[str, Any]] | None = None,
              stop_at_step: int | None = None) -> dict[str, Any]:
    """Train ``algo`` on ``envs`` in ``out_dir`` (resuming from its checkpoint when allowed).

    ``stop_at_step`` ends this call once that many env steps are done without a checkpoint
    (an interruption, for tests). Subnormal floats are flushed meanwhile
    (:func:`~eeslam.training.numerics.flushing_subnormals`). Returns a summary dict.
    """
    with flushing_subnormals():
        return _train_run(envs, algo, knobs, out_dir, seed, eval_envs, stop_at_step)


def _train_run(envs: Any, algo: Algorithm, knobs: TrainKnobs, out_dir: Path, seed: int,
               eval_envs: list[tuple[str, Any]] | None, stop_at_step: int | None
               ) -> dict[str, Any]:
    out_dir.mkdir(parents=True, exist_ok=True)
    n_env = int(envs.num_envs)
    lp = _Loop(n_env)
    ckpt = out_dir / CHECKPOINT
    keep = (0, 0)
    purge: int | None = None
    if knobs.resume and ckpt.is_file():
        saved = load_safe(ckpt)
        if saved.get("format") != STATE_FORMAT:
            from eeslam.errors import EeslamInputError

            raise EeslamInputError(ckpt, "format", f"expected {STATE_FORMAT!r}")
        algo.load_state_dict(saved["algorithm"])
        loop = saved["loop"]
        lp.global_step, lp.credit = int(loop["global_step"]), float(loop["credit"])
        lp.elapsed_base, lp.best_score = float(loop["elapsed_s"]), float(loop["best_score"])
        lp.best_step, lp.last_eval_step = int(loop["best_step"]), int(loop["last_eval_step"])
        keep = (int(loop["n_rows"]), int(loop["n_eval_rows"]))
        purge = lp.global_step
        log.info("resuming %s at env step %d", ckpt, lp.global_step)
    end = knobs.total_env_steps if stop_at_step is None else min(stop_at_step,
                                                                 knobs.total_env_steps)
    logger = RunLogger(out_dir, knobs.collision_window, keep[0], keep[1], knobs.total_env_steps,
                       lp.global_step, knobs.progress, purge)
    obs, _ = envs.reset(seed=boundary_seeds(seed, lp.global_step, n_env))
    every = knobs.checkpoint_every_steps
    next_ckpt = (lp.global_step // every + 1) * every
    ev = knobs.eval_every_steps if eval_envs else 0
    next_eval = (lp.global_step // ev + 1) * ev if ev else math.inf
    lp.t0 = t0 = time.perf_counter()
    step0 = lp.global_step
    losses: dict[str, float] = {}
    stopped = False
    overlap = hasattr(envs, "step_async")
    while lp.global_step < end:
        if knobs.wall_time_s is not None and time.perf_counter() - t0 >= knobs.wall_time_s:
            stopped = True
            break
        if lp.global_step < knobs.learning_starts:
            actions = algo.warmup_act(n_env)
        else:
            actions = algo.act(obs, True, lp.global_step)
        if overlap:        # the worker steps the envs while the learner updates
            envs.step_async(actions)
            if lp.global_step > 0:
                losses = _updates(algo, knobs, lp, logger, lp.global_step + n_env, n_env) or losses
            next_obs, rewards, term, trunc, infos = envs.step_wait()
        else:
            next_obs, rewards, term, trunc, infos = envs.step(actions)
        term, trunc = np.asarray(term, bool), np.asarray(trunc, bool)
        done = term | trunc
        algo.observe(obs, _real_next(next_obs, infos, done) if done.any() else next_obs,
                     actions, np.asarray(rewards, np.float32), term, done)
        lp.ep_return += np.asarray(rewards, np.float64)
        lp.ep_len += 1
        lp.global_step += n_env
        reached = (lp.steps_to_target < 0) & (_completeness_now(infos, done)
                                              >= knobs.eval_done_threshold)
        lp.steps_to_target[reached] = lp.ep_len[reached]
        wall = lp.elapsed()
        for i in np.flatnonzero(done):
            termination, collided, comp = _episode_end(infos, int(i), bool(term[i]))
            logger.episode(lp.global_step, int(i), float(lp.ep_return[i]), int(lp.ep_len[i]),
                           termination, collided, comp, wall, int(lp.steps_to_target[i]))
        lp.ep_return[done], lp.ep_len[done], lp.steps_to_target[done] = 0.0, 0, -1
        obs = next_obs
        if not overlap:
            losses = _updates(algo, knobs, lp, logger, lp.global_step, n_env) or losses
        logger.bar.update(n_env)
        if lp.global_step >= next_eval:
            next_eval += ev
            pause = time.perf_counter()
            _validate(algo, eval_envs or [], knobs, logger, lp, out_dir)
            lp.paused_s += time.perf_counter() - pause
        if lp.global_step >= next_ckpt or lp.global_step >= knobs.total_env_steps:
            next_ckpt = (lp.global_step // every + 1) * every
            pause = time.perf_counter()
            obs = _boundary(envs, algo, logger, lp, out_dir, seed, wall)
            lp.paused_s += time.perf_counter() - pause
    wall = time.perf_counter() - t0
    finished = lp.global_step >= knobs.total_env_steps
    if finished:
        if ev and lp.last_eval_step != lp.global_step:
            _validate(algo, eval_envs or [], knobs, logger, lp, out_dir)
            _save_checkpoint(algo, logger, lp, out_dir)
        chosen = out_dir / ("policy_best.pt" if lp.best_step >= 0 else "policy_last.pt")
        shutil.copy2(chosen, out_dir / "policy.pt")
    logger.close()
    return {"global_step": lp.global_step, "episodes": logger.n_rows, "finished": finished,
            "stopped_by_time_box": stopped, "wall_s": round(wall, 3),
            "env_steps_per_s": (lp.global_step - step0) / max(wall, 1e-9),
            "loop_env_steps_per_s": (lp.global_step - step0) / max(wall - lp.paused_s, 1e-9),
            "best_score": lp.best_score, "best_step": lp.best_step, "last_losses": losses,
            "updates": int(getattr(algo, "n_updates", 0)),
            "out_dir": str(out_dir)}


def _updates(algo: Algorithm, knobs: TrainKnobs, lp: _Loop, logger: RunLogger, global_step: int,
             n_env: int) -> dict[str, float]:
    """The gradient updates this vector step earns (``updates_per_env_step`` credit)."""
    losses: dict[str, float] = {}
    if global_step < knobs.learning_starts:
        return losses
    lp.credit += n_env * knobs.updates_per_env_step
    while lp.credit >= 1.0:
        lp.credit -= 1.0
        losses = algo.update(global_step)
        if getattr(algo, "n_updates", 1) % knobs.log_every_updates == 0:
            logger.scalars(losses, global_step)
    return losses


def _validate(algo: Algorithm, eval_envs: list[tuple[str, Any]], knobs: TrainKnobs,
              logger: RunLogger, lp: _Loop, out_dir: Path) -> None:
    rows = evaluate(algo, eval_envs, knobs.eval_collision_penalty)
    lp.last_eval_step = lp.global_step
    logger.evaluation(rows, lp.global_step)
    score = float(rows[-1]["score"])
    log.info("validation at %d: %s", lp.global_step, rows[-1])
    if score > lp.best_score:
        lp.best_score, lp.best_step = score, lp.global_step
        algo.save_policy(out_dir / "policy_best.pt", {"global_step": lp.global_step,
                                                      "validation_score": score})


def _boundary(envs: Any, algo: Algorithm, logger: RunLogger, lp: _Loop, out_dir: Path,
              seed: int, wall: float) -> dict[str, np.ndarray]:
    """Cut the running episodes, reseed every env, write the checkpoint; returns the obs."""
    for i in np.flatnonzero(lp.ep_len > 0):
        logger.episode(lp.global_step, int(i), float(lp.ep_return[i]), int(lp.ep_len[i]),
                       "cut", False, math.nan, wall)
    lp.ep_return[:], lp.ep_len[:], lp.steps_to_target[:] = 0.0, 0, -1
    obs, _ = envs.reset(seed=boundary_seeds(seed, lp.global_step, int(envs.num_envs)))
    _save_checkpoint(algo, logger, lp, out_dir)
    return obs  # type: ignore[no-any-return]


def _save_checkpoint(algo: Algorithm, logger: RunLogger, lp: _Loop, out_dir: Path) -> None:
    algo.save_policy(out_dir / "policy_last.pt", {"global_step": lp.global_step})
    save_safe(out_dir / CHECKPOINT, {"format": STATE_FORMAT, "algorithm": algo.state_dict(),
                                     "loop": lp.state(logger)})
