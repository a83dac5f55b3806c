"""Collection in a worker process beside the learner (``agent.train.collector: worker``).

:class:`WorkerEnvs` moves a vector env into a forked child process (the env object is inherited
by ``fork``, never pickled) and exposes ``step_async`` / ``step_wait``: the harness sends the
actions of step *t*, runs its gradient updates while the child steps the envs, then collects the
results — the two cores work at once. Per vector step the learner's updates then read the replay
as it was before step *t*'s transitions (the inline collector adds first, then updates), so the
two collectors give different but each deterministic runs. Only actions, observations and plain
info values cross the pipe.
"""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing.connection import Connection
from typing import Any

import numpy as np


def _serve(conn: Connection, envs: Any) -> None:
    import torch

    torch.set_num_threads(1)
    try:
        while True:
            cmd, arg = conn.recv()
            if cmd == "step":
                conn.send(envs.step(arg))
            elif cmd == "reset":
                conn.send(envs.reset(seed=arg))
            elif cmd == "close":
                envs.close()
                break
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        conn.close()


class WorkerEnvs:
    """``envs`` stepped in a child process (POSIX ``fork``)."""

    def __init__(self, envs: Any) -> None:
        self.num_envs = int(envs.num_envs)
        self.single_observation_space = getattr(envs, "single_observation_space", None)
        self.sim_cfg = getattr(envs, "sim_cfg", None)
        ctx = mp.get_context("fork")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, envs), daemon=True)
        self._proc.start()
        child.close()
        self._pending = False

    def reset(self, *, seed: Any = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        self._conn.send(("reset", seed))
        return self._conn.recv()  # type: ignore[no-any-return]

    def step_async(self, actions: np.ndarray) -> None:
        self._conn.send(("step", np.asarray(actions)))
        self._pending = True

    def step_wait(self) -> tuple[Any, ...]:
        self._pending = False
        return self._conn.recv()  # type: ignore[no-any-return]

    def step(self, actions: np.ndarray) -> tuple[Any, ...]:
        self.step_async(actions)
        return self.step_wait()

    def close(self) -> None:
        if self._proc.is_alive():
            if self._pending:
                self._conn.recv()
            self._conn.send(("close", None))
            self._proc.join(timeout=10)
        self._conn.close()
