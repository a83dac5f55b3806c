"""``GoalDdpgPolicy``: the hierarchical variant at evaluation time (``agent=ddpg_bee_goal``).

The trained actor picks a goal whenever the :class:`~eeslam.agents.goal.driver.GoalDriver` asks
for one (every ``decision_steps`` control steps, or when the goal was reached, aborted or found
unreachable); the driver turns it into the control command of every step. Phases and the stop
rule are those of the paper's agent (:class:`~eeslam.agents.policy.DdpgPolicy`). Not the
paper's method: its own table row (docs/ASSUMPTIONS.md, "Hierarchical variant").
"""

from __future__ import annotations

from typing import Any

import numpy as np

from eeslam.agents.goal.driver import GoalDriver, goal_config_of
from eeslam.agents.policy import DdpgPolicy
from eeslam.policy import Decision, PolicyInput
from eeslam.world.base import World


class GoalDdpgPolicy(DdpgPolicy):
    """DDPG goal selection + A* and move_base (see module docstring).

    Parameters are :class:`DdpgPolicy`'s and ``goal``, the ``agent.goal`` mapping
    (:func:`~eeslam.agents.goal.driver.goal_config_of`).
    """

    name = "ddpg_bee_goal"

    def __init__(self, checkpoint: str = "pkg://eeslam/checkpoints/ddpg_bee_goal/policy.pt",
                 goal: dict[str, Any] | None = None, **phases: Any) -> None:
        super().__init__(checkpoint, **phases)
        self.driver = GoalDriver(goal_config_of(goal))

    def reset(self, world: World, rng: np.random.Generator) -> None:
        super().reset(world, rng)
        self.driver.reset()

    def act(self, inp: PolicyInput) -> Decision:
        """A new goal when the driver needs one, then the driver's command."""
        stop = self.phase_step(inp.completeness)
        if self.driver.needs_goal():
            self.driver.set_goal(self.actor_action(inp.obs), inp)
        return Decision(action=self.driver.command(inp), phase=self._phase, stop_reason=stop)
