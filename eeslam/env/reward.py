"""The paper's exploration- and exploitation-driven (BEE) reward, Zhao & Hwang (2024) §3.2.

``R(s_t) = α r1(s_t) + β r2(s_t) + γ r3(s_t)`` (Eq. 19) with

* ``r1`` grid completeness (Eq. 16): ``r_mapdone`` once ``M ≥ threshold``, ``r_crash`` on
  collision, ``M_t − M_{t−1}`` otherwise;
* ``r2`` exploration (Eq. 17, Algorithm 1): ``+τ·|p_t − p_{t−1}|`` when the heading change
  ``ϑ = ω_{t−1}·Δt`` points along a beam that read ``inf`` at ``t − 1`` (the set ``N``),
  ``−τ·|p_t − p_{t−1}|`` otherwise;
* ``r3`` exploitation (Eq. 18, Algorithm 2): ``+ρ·|p_t − p_{t−1}|`` when the new position is at
  least ``dis_min`` from every earlier path point, ``−ρ·|p_t − p_{t−1}|`` on a revisit.

The three terms are pure functions; :class:`BeeReward` is the thin stateful shell that keeps the
scan memory ``L_scan`` (the previous scan arrives in the :class:`RewardContext`), the path memory
``Path`` and the phase. Every choice where the paper is silent or inconsistent is a constructor
argument (``conf/reward/bee.yaml``) and is listed in ``docs/ASSUMPTIONS.md`` ("DDPG agent and
BEE reward").
"""

from __future__ import annotations

import numpy as np

from eeslam.env.reward_base import RewardContext
from eeslam.geometry import wrap_angle
from eeslam.types import Scan

EXPLORE = "explore"
EXPLOIT = "exploit"


def r1_completeness(
    completeness: float,
    completeness_prev: float,
    collided: bool,
    map_done: bool,
    r_mapdone: float,
    r_crash: float,
) -> float:
    """Eq. 16: the grid-completeness term.

    Parameters
    ----------
    completeness, completeness_prev
        ``M_t`` and ``M_{t−1}`` in [0, 1].
    collided
        The collision state (the simulator's rule implements the paper's ``dis ≤ L_min``).
    map_done
        ``True`` on the step that the map reaches its completion threshold (given once per
        episode by :class:`BeeReward`).
    r_mapdone, r_crash
        The two scalars (``r_crash < 0``). A collision takes precedence over map completion.
    """
    if collided:
        return float(r_crash)
    if map_done:
        return float(r_mapdone)
    return float(completeness - completeness_prev)


def inf_beam_set(scan_prev: Scan, too_close_open: bool = False) -> np.ndarray:
    """Algorithm 1, lines 7–11: the set ``N`` as a bool mask over the beams of ``scan_prev``
    (``True`` where the beam read ``inf``, i.e. no return within ``range_max``), shape
    ``(n_beams,)``. A beam whose return was nearer than the minimum range (``Scan.too_close``;
    the sensor reports ``+inf`` for it too) is not in ``N`` unless ``too_close_open``: the
    LDS-01's ROS driver reports such a beam as 0, not ``inf``, so the paper's ``N`` left it out."""
    mask = ~np.isfinite(scan_prev.ranges_m)
    if not too_close_open and scan_prev.too_close is not None:
        mask &= ~np.asarray(scan_prev.too_close, dtype=bool)
    return np.asarray(mask)


def heading_beam_index(scan_prev: Scan, dtheta_rad: float) -> int:
    """Index of the beam of ``scan_prev`` nearest to direction ``0 + ϑ`` in the sensor frame of
    ``t − 1`` (the robot's heading at ``p_{t−1}`` is ``0``, Algorithm 1 line 13)."""
    n = scan_prev.ranges_m.shape[0]
    rel = float(wrap_angle(dtheta_rad - scan_prev.angle_min_rad))
    return int(np.rint(rel / scan_prev.angle_increment_rad)) % n


def r2_exploration(
    scan_prev: Scan,
    dtheta_rad: float,
    distance_m: float,
    tau: float,
    tolerance_beams: int = 0,
    too_close_open: bool = False,
) -> float:
    """Eq. 17 / Algorithm 1: ``±τ·|p_t − p_{t−1}|``.

    Parameters
    ----------
    scan_prev
        The scan at ``t − 1`` (``+inf`` = no return).
    dtheta_rad
        Heading change ``ϑ = ω_{t−1}·Δt`` (rad, counter-clockwise positive).
    distance_m
        ``|p_t − p_{t−1}|_2`` in metres.
    tau
        The factor ``τ ∈ (0, 1)``.
    tolerance_beams
        ``0`` (the paper): only the beam nearest ``ϑ`` counts; ``k > 0``: ``ϑ ∈ N`` when any
        beam within ``±k`` of it read ``inf``.
    too_close_open
        See :func:`inf_beam_set` (``False``: driving into a wall nearer than the lidar's
        minimum range is not "towards open space").

    Returns
    -------
    float
        ``+τ·d`` when ``(0° + ϑ) ∈ N``, ``−τ·d`` otherwise.
    """
    mask = inf_beam_set(scan_prev, too_close_open)
    i = heading_beam_index(scan_prev, dtheta_rad)
    n = mask.shape[0]
    window = (i + np.arange(-tolerance_beams, tolerance_beams + 1)) % n
    sign = 1.0 if bool(mask[window].any()) else -1.0
    return sign * float(tau) * float(distance_m)


def min_distance_to_path(position_xy: np.ndarray, path_xy: np.ndarray) -> float:
    """Smallest Euclidean distance (m) from ``position_xy`` (2,) to the rows of ``path_xy``
    (K, 2); ``+inf`` when ``K == 0``."""
    if path_xy.shape[0] == 0:
        return float("inf")
    d = np.hypot(path_xy[:, 0] - position_xy[0], path_xy[:, 1] - position_xy[1])
    return float(d.min())


def r3_exploitation(
    position_xy: np.ndarray,
    earlier_path_xy: np.ndarray,
    distance_m: float,
    rho: float,
    dis_min_m: float,
) -> float:
    """Eq. 18 / Algorithm 2: ``±ρ·|p_t − p_{t−1}|``.

    ``+ρ·d`` when ``p_t`` is at least ``dis_min_m`` from every earlier path point (moving away
    from the original path, as §3.2.3 says to reward), ``−ρ·d`` when some earlier point lies
    within ``dis_min_m`` (a revisit, penalised). ``earlier_path_xy`` (K, 2) excludes the most
    recent points, see :class:`BeeReward`.
    """
    revisit = min_distance_to_path(position_xy, earlier_path_xy) < dis_min_m
    return (-1.0 if revisit else 1.0) * float(rho) * float(distance_m)


def phase_of(completeness: float, explore_threshold: float) -> str:
    """The phase at completeness ``M``: ``"explore"`` while ``M < explore_threshold``,
    ``"exploit"`` afterwards (docs/ASSUMPTIONS.md, "two phases")."""
    return EXPLORE if completeness < explore_threshold else EXPLOIT


class BeeReward:
    """The BEE reward as a :class:`~eeslam.env.reward_base.RewardFn`.

    Holds the path memory of Algorithm 2 and whether ``r_mapdone`` was already paid; the scan
    memory of Algorithm 1 is the ``scan_prev`` of each :class:`RewardContext`.

    Parameters
    ----------
    alpha, beta, gamma
        Weights of r1, r2, r3 in the exploration phase.
    alpha_exploit, beta_exploit, gamma_exploit
        Weights in the exploitation phase (``None``: same as the exploration phase).
    r_mapdone, r_crash
        Scalars of r1.
    map_done_threshold
        ``M`` at which ``r_mapdone`` is paid (once per episode); the paper's 95 %.
    explore_threshold
        ``M`` at which exploration ends and exploitation begins.
    shaping_until
        r2 and r3 are computed while ``M ≤ shaping_until`` (Algorithms 1–2, "while M_c ≤ 96 %")
        and are 0 afterwards.
    tau, rho
        Factors of r2 and r3.
    dis_min_m
        Revisit radius of Algorithm 2.
    exclude_recent_steps
        The last ``k`` path points before ``p_t`` are not "earlier" path points (otherwise the
        point just left, a few centimetres away, would always count as a revisit).
    heading_source
        ``"action"``: ``ϑ = ω_{t−1}·Δt`` with ``ω = action[1]·w_max_rad_s`` (Algorithm 1 line 14);
        ``"pose"``: the wrapped change of the estimated yaw.
    w_max_rad_s
        Angular speed limit that scales the normalised ω.
    tolerance_beams
        See :func:`r2_exploration`.
    too_close
        ``"blocked"`` (default): a beam nearer than the lidar's minimum range is not in ``N``;
        ``"open"``: it is (the sensor's ``+inf``, what the shipped v10 policy trained with).
    """

    def __init__(
        self,
        alpha: float = 100.0,
        beta: float = 1.0,
        gamma: float = 1.0,
        alpha_exploit: float | None = None,
        beta_exploit: float | None = None,
        gamma_exploit: float | None = None,
        r_mapdone: float = 0.1,
        r_crash: float = -0.1,
        map_done_threshold: float = 0.95,
        explore_threshold: float = 0.95,
        shaping_until: float = 0.96,
        tau: float = 0.5,
        rho: float = 0.5,
        dis_min_m: float = 0.3,
        exclude_recent_steps: int = 10,
        heading_source: str = "action",
        w_max_rad_s: float = 2.84,
        tolerance_beams: int = 0,
        too_close: str = "blocked",
    ) -> None:
        if too_close not in ("open", "blocked"):
            raise ValueError(f"too_close must be 'open' or 'blocked', got {too_close!r}")
        if heading_source not in ("action", "pose"):
            raise ValueError(f"heading_source must be 'action' or 'pose', got {heading_source!r}")
        self.weights = {
            EXPLORE: (float(alpha), float(beta), float(gamma)),
            EXPLOIT: (
                float(alpha if alpha_exploit is None else alpha_exploit),
                float(beta if beta_exploit is None else beta_exploit),
                float(gamma if gamma_exploit is None else gamma_exploit),
            ),
        }
        self.r_mapdone, self.r_crash = float(r_mapdone), float(r_crash)
        self.map_done_threshold = float(map_done_threshold)
        self.explore_threshold = float(explore_threshold)
        self.shaping_until = float(shaping_until)
        self.tau, self.rho, self.dis_min_m = float(tau), float(rho), float(dis_min_m)
        self.exclude_recent_steps = int(exclude_recent_steps)
        self.heading_source = heading_source
        self.w_max_rad_s = float(w_max_rad_s)
        self.tolerance_beams = int(tolerance_beams)
        self.too_close_open = too_close == "open"
        self._path = np.zeros((0, 2), dtype=np.float64)
        self._n = 0
        self._map_done_paid = False

    def reset(self) -> None:
        """Forget the path memory and the map-done flag."""
        self._n = 0
        self._map_done_paid = False

    def _append(self, xy: np.ndarray) -> None:
        if self._n == self._path.shape[0]:
            grown = np.zeros((max(256, 2 * self._n), 2), dtype=np.float64)
            grown[: self._n] = self._path[: self._n]
            self._path = grown
        self._path[self._n] = xy
        self._n += 1

    @property
    def path_xy(self) -> np.ndarray:
        """The path memory ``{p_0, …, p_t}`` (K, 2) in metres (map frame), a copy."""
        return self._path[: self._n].copy()

    def __call__(self, ctx: RewardContext) -> tuple[float, dict[str, float]]:
        p_prev = np.array([ctx.pose_prev.x_m, ctx.pose_prev.y_m])
        p_now = np.array([ctx.pose.x_m, ctx.pose.y_m])
        if self._n == 0:
            self._append(p_prev)
        distance_m = float(np.hypot(*(p_now - p_prev)))

        map_done = (not self._map_done_paid) and ctx.completeness >= self.map_done_threshold
        r1 = r1_completeness(
            ctx.completeness, ctx.completeness_prev, ctx.collided, map_done,
            self.r_mapdone, self.r_crash,
        )
        self._map_done_paid = self._map_done_paid or (map_done and not ctx.collided)

        r2 = r3 = 0.0
        if ctx.completeness_prev <= self.shaping_until:
            if self.heading_source == "action":
                dtheta = float(ctx.action_prev[1]) * self.w_max_rad_s * float(ctx.dt_s)
            else:
                dtheta = float(wrap_angle(ctx.pose.yaw_rad - ctx.pose_prev.yaw_rad))
            r2 = r2_exploration(ctx.scan_prev, dtheta, distance_m, self.tau, self.tolerance_beams,
                                self.too_close_open)
            earlier = self._path[: max(self._n - self.exclude_recent_steps, 0)]
            r3 = r3_exploitation(p_now, earlier, distance_m, self.rho, self.dis_min_m)
        self._append(p_now)

        phase = phase_of(ctx.completeness_prev, self.explore_threshold)
        a, b, g = self.weights[phase]
        total = a * r1 + b * r2 + g * r3
        terms = {"r1": r1, "r2": r2, "r3": r3, "exploit": float(phase == EXPLOIT)}
        return float(total), terms
