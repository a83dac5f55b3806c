"""The knobs every training run reads, whatever the algorithm (``agent.train.*``)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field, fields
from typing import Any

from eeslam.errors import EeslamInputError

#: Settings that may change when a run is resumed: the step budget and time box of this call,
#: how progress is shown, where the result is shipped. Any other difference is refused.
RESUMABLE_KEYS: tuple[str, ...] = (
    "agent.train.total_env_steps", "agent.train.wall_time_s", "agent.train.progress",
    "agent.train.ship_dir", "agent.train.resume",
)


@dataclass(frozen=True)
class TrainKnobs:
    """Run settings shared by both agents (``agent.train`` minus the algorithm's own node)."""

    total_env_steps: int = 1_000_000
    """stop after this many environment steps (Table 2: T = 6·10⁶ for DDPG)"""
    num_envs: int = 8
    """environments stepped together (one batched ray cast)"""
    updates_per_env_step: float = 0.125
    """update-to-data ratio: gradient updates per environment step"""
    learning_starts: int = 2000
    """env steps of the algorithm's warm-up actions before learning"""
    checkpoint_every_steps: int = 100_000
    """env steps between exact-resume checkpoints (all episodes are cut and reseeded there)"""
    eval_every_steps: int = 100_000
    """env steps between deterministic validation runs (0: never)"""
    wall_time_s: float | None = None
    """time box of one call (a checkpoint is written when it ends); None: none"""
    collision_window: int = 100
    """episodes per moving collision-rate window (Fig. 7)"""
    max_episode_steps: int = 1000
    """§4.1.2: an episode ends on collision or after C = 1000 steps"""
    random_start_clearance_m: float | None = 0.3
    """every training episode starts at a random explorable pose this far from obstacles"""
    map_done_threshold: float | None = None
    """stop rule: end an episode at this completeness (None: never)"""
    plateau_steps: int | None = None
    """stop rule: end an episode when completeness rose less than plateau_min_gain in this
    many steps (None: never)"""
    plateau_min_gain: float = 0.01
    """completeness gain that resets the plateau clock"""
    log_every_updates: int = 500
    """TensorBoard loss logging period"""
    progress: bool = True
    """show a tqdm bar (return, collision rate, completeness in its postfix)"""
    resume: bool = True
    """continue from the run folder's checkpoint when one exists"""
    ship_dir: str | None = None
    """copy the chosen policy, config, logs and curves here at the end"""
    collector: str = "inline"
    """inline: the learner's process steps the envs; worker: a forked process steps them while
    the learner updates (both cores; a different, also deterministic, run)"""
    device: str = "auto"
    """torch device of the learner: auto (CUDA when available), cpu or cuda"""
    validation: list[dict[str, Any]] = field(default_factory=list)
    """world config nodes (``env`` groups: imported maps, generated plans) to validate on"""
    eval_max_steps: int = 3000
    """step bound of one validation episode"""
    eval_done_threshold: float = 0.95
    """a validation episode ends at this completeness (also the time-to-X target)"""
    eval_collision_penalty: float = 0.5
    """validation score = mean completeness - this × collision rate"""


def knobs_from(node: dict[str, Any]) -> tuple[TrainKnobs, dict[str, Any]]:
    """Split ``agent.train`` into the shared knobs and the algorithm's own settings (the rest)."""
    from eeslam.config_rules import TRAIN_RULES, check_rules

    check_rules(node, TRAIN_RULES, prefix="agent.train.")  # type and range of every knob
    names = {f.name for f in fields(TrainKnobs)}
    shared = {k: v for k, v in node.items() if k in names}
    rest = {k: v for k, v in node.items() if k not in names}
    try:
        knobs = TrainKnobs(**shared)
    except TypeError as exc:
        raise EeslamInputError(None, "agent.train", str(exc)) from exc
    if knobs.num_envs < 1 or knobs.total_env_steps < 0 or knobs.checkpoint_every_steps < 1:
        raise EeslamInputError(None, "agent.train", "num_envs and checkpoint_every_steps must "
                               "be >= 1 and total_env_steps >= 0")
    if knobs.collector not in ("inline", "worker"):
        raise EeslamInputError(None, "agent.train.collector", "must be 'inline' or 'worker'")
    if not re.fullmatch(r"auto|cpu|cuda(:\d+)?", str(knobs.device)):
        raise EeslamInputError(None, "agent.train.device", f"got {knobs.device!r}; allowed: "
                               "auto, cpu, cuda or cuda:N")
    if knobs.updates_per_env_step < 0:
        raise EeslamInputError(None, "agent.train.updates_per_env_step", "must be >= 0")
    return knobs, rest
