"""Collection in a worker process beside the learner (``agent.train.collector: worker``).

:class:`WorkerEnvs` moves a vector env into a forked child process (the env object is inherited
by ``fork``, never pickled) and exposes ``step_async`` / ``step_wait``: the harness sends the
actions of step *t*, runs its gradient updates while the child steps the envs, then collects the
results — the two cores work at once. Per vector step the learner's updates then read the replay
as it was before step *t*'s transitions (the inline collector adds first, then updates), so the
two collectors give different but each deterministic runs.

**Transfer.** When the env has a ``single_observation_space`` (a ``gymnasium`` ``Dict`` of boxes,
as :class:`~eeslam.env.vector.BatchActiveSlamEnv`), the batched observation travels through
:class:`SharedObs`, arrays in an anonymous shared memory mapping made before the fork: the child
writes each step's observation there and the parent copies it out, so the bulk of a step (16
envs: 277 kB, mostly map crops) is neither pickled nor pushed through the pipe. Only actions,
rewards, flags and plain info values cross the pipe (and ``info["final_obs"]``, when an episode
ended). The observation the parent returns is a fresh array, bit for bit the child's.
"""

from __future__ import annotations

import mmap
import multiprocessing as mp
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

_IN_SHARED = "shared"   # marks a reply whose observation is in the shared arrays


class SharedObs:
    """Batched observation arrays ``{key: (n, *shape)}`` in one anonymous ``MAP_SHARED`` mapping
    (inherited by a forked child; no named segment to clean up).

    Parameters
    ----------
    layout
        ``{key: (shape, dtype)}`` of the *batched* arrays.
    """

    def __init__(self, layout: dict[str, tuple[tuple[int, ...], np.dtype[Any]]]) -> None:
        sizes = {k: int(np.prod(s)) * np.dtype(d).itemsize for k, (s, d) in layout.items()}
        offsets, total = {}, 0
        for k, n in sizes.items():
            offsets[k] = total
            total += -(-n // 64) * 64                     # 64-byte aligned blocks
        self._buf = mmap.mmap(-1, max(total, 1))
        self.arrays = {k: np.ndarray(s, dtype=d, buffer=self._buf, offset=offsets[k])
                       for k, (s, d) in layout.items()}

    @classmethod
    def for_space(cls, space: Any, n: int) -> SharedObs | None:
        """The arrays of ``n`` stacked observations of a ``Dict`` of boxes; ``None`` otherwise."""
        spaces = getattr(space, "spaces", None)
        if not isinstance(spaces, dict) or not spaces:
            return None
        layout = {}
        for k, sub in spaces.items():
            shape, dtype = getattr(sub, "shape", None), getattr(sub, "dtype", None)
            if shape is None or dtype is None or np.dtype(dtype).hasobject:
                return None
            layout[str(k)] = ((n, *shape), np.dtype(dtype))
        return cls(layout)

    def fits(self, obs: Any) -> bool:
        """Whether ``obs`` is a dict with exactly these keys, shapes and dtypes."""
        return (isinstance(obs, dict) and obs.keys() == self.arrays.keys()
                and all(np.shape(obs[k]) == a.shape and np.asarray(obs[k]).dtype == a.dtype
                        for k, a in self.arrays.items()))

    def write(self, obs: dict[str, np.ndarray]) -> None:
        for k, a in self.arrays.items():
            np.copyto(a, obs[k])

    def read(self) -> dict[str, np.ndarray]:
        """A copy (the next step overwrites the shared arrays)."""
        return {k: a.copy() for k, a in self.arrays.items()}


def _reply(out: tuple[Any, ...], shared: SharedObs | None) -> tuple[Any, ...]:
    """The message for ``(obs, *rest)``: the observation put in ``shared`` when it fits."""
    if shared is not None and shared.fits(out[0]):
        shared.write(out[0])
        return (_IN_SHARED, *out[1:])
    return out


def _serve(conn: Connection, envs: Any, shared: SharedObs | None) -> None:
    import torch

    torch.set_num_threads(1)
    try:
        while True:
            cmd, arg = conn.recv()
            if cmd == "step":
                conn.send(_reply(envs.step(arg), shared))
            elif cmd == "reset":
                conn.send(_reply(envs.reset(seed=arg), shared))
            elif cmd == "close":
                envs.close()
                break
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        conn.close()


class WorkerEnvs:
    """``envs`` stepped in a child process (POSIX ``fork``).

    ``shared_obs=False`` sends the observations through the pipe (pickled) instead of
    :class:`SharedObs` (the same values; kept for comparison and for envs without a space).
    """

    def __init__(self, envs: Any, shared_obs: bool = True) -> None:
        self.num_envs = int(envs.num_envs)
        self.single_observation_space = getattr(envs, "single_observation_space", None)
        self.sim_cfg = getattr(envs, "sim_cfg", None)
        self._shared = (SharedObs.for_space(self.single_observation_space, self.num_envs)
                        if shared_obs else None)
        ctx = mp.get_context("fork")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, envs, self._shared), daemon=True)
        self._proc.start()
        child.close()
        self._pending = False

    @property
    def uses_shared_memory(self) -> bool:
        """Whether observations travel through shared memory (else through the pipe)."""
        return self._shared is not None

    def _receive(self) -> tuple[Any, ...]:
        out = self._conn.recv()
        if isinstance(out[0], str) and out[0] == _IN_SHARED:   # an observation is never a str
            assert self._shared is not None
            return (self._shared.read(), *out[1:])
        return out  # type: ignore[no-any-return]

    def reset(self, *, seed: Any = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        self._conn.send(("reset", seed))
        return self._receive()  # type: ignore[return-value]

    def step_async(self, actions: np.ndarray) -> None:
        self._conn.send(("step", np.asarray(actions)))
        self._pending = True

    def step_wait(self) -> tuple[Any, ...]:
        self._pending = False
        return self._receive()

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
