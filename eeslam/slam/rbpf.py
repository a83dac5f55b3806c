"""GMapping-style Rao–Blackwellized particle filter SLAM (Grisetti, Stachniss, Burgard,
"Improved Techniques for Grid Mapping with Rao-Blackwellized Particle Filters", IEEE T-RO 2007).

Per update: a lattice search on the best particle's map, over a window scaled to the odometry
motion since the last processed scan, corrects the odometry increment (ours, for sparse scans:
:class:`~eeslam.slam.rbpf_options.SearchWindowOptions`). Then per particle: predict with the
corrected increment; scan-match (hill climbing on the particle's own map) from the prediction
to the mode of the observation likelihood; if the match succeeds, draw
the new pose from the Gaussian approximation of the improved proposal around the mode
(Eqs. 18-21) and multiply the weight by its normaliser ``η``; otherwise sample the odometry
motion model and weight by the scan likelihood. Resample (systematic) only when
``N_eff = 1 / Σ w² < resample_threshold · N``. Per-particle maps are copy-on-write tiled int16
log-odds maps (:mod:`eeslam.slam.tiled_map`). The reported pose and map are the best
particle's; the covariance is the weighted spread of the particle poses.

As GMapping's ``processScan``, a scan is processed only after ``linear_update_m`` of travel or
``angular_update_deg`` of rotation (summed odometry), or ``temporal_update_s`` (if ≥ 0) since the
last processed scan; in between the particles only follow the odometry and the maps (hence the
cached :meth:`RbpfSlam.occupancy`) do not change.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from eeslam.geometry import se2_between, se2_compose, wrap_angle
from eeslam.slam.base import SlamInput
from eeslam.slam.grid_update import logit
from eeslam.slam.options import merge_sections
from eeslam.slam.rbpf_kernels import free_back_points, lattice_search, propagate_particles
from eeslam.slam.rbpf_options import RbpfOptions
from eeslam.slam.scan_points import scan_to_points, voxel_filter
from eeslam.slam.tiled_map import LOGODDS_SCALE, UNKNOWN, TiledMaps
from eeslam.types import GridSpec, OccupancyGrid, Pose2D


def systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Low-variance resampling: indices ``(N,)`` drawn with one uniform offset."""
    n = weights.size
    pos = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(weights), pos), n - 1)


class RbpfSlam:
    """GMapping-style RBPF. Configured by one :class:`RbpfOptions` (or its nested sections as
    keyword mappings, as ``conf/slam/rbpf.yaml`` holds them; keyword sections override
    ``options`` key by key)."""

    name = "rbpf"

    def __init__(self, options: RbpfOptions | None = None, **sections: Any) -> None:
        self.opts = o = merge_sections(RbpfOptions, options, sections)
        self.n = o.particles.n_particles
        self.max_range_m = o.range.max_range_m
        self.missing_ray_m = o.range.missing_ray_length_m
        self.voxel_m = o.range.voxel_filter_m
        s, mp = LOGODDS_SCALE, o.map
        self.l_params = (int(round(logit(mp.hit_probability) * s)),
                         int(round(logit(mp.miss_probability) * s)),
                         int(round(logit(mp.min_probability) * s)),
                         int(round(logit(mp.max_probability) * s)))
        self.tile = mp.tile_cells
        self.alphas = np.asarray(o.motion_model.odom_alphas, dtype=np.float64)
        lk = o.likelihood
        self.kernel = lk.kernel_cells
        self.sig = (lk.sigma_score_m, lk.sigma_likelihood_m)
        # log-weight increments are divided by obsSigmaGain (GMapping's normalize() also divides
        # by N; see docs/ASSUMPTIONS.md)
        self.temperature = lk.obs_sigma_gain
        sm = o.scan_matcher
        self.step = (sm.step_m, math.radians(sm.step_deg), sm.refinements)
        # initial hill-climbing steps grow with the odometry travel (sparse scans; 0: fixed)
        self.step_growth = (sm.step_per_m, math.radians(sm.step_deg_per_m))
        self.min_score_frac = sm.min_score_fraction
        self.resample_threshold = o.particles.resample_threshold
        up = o.update
        self.update_thresholds = (up.linear_update_m, math.radians(up.angular_update_deg))
        self.temporal_update_s = up.temporal_update_s  # < 0: no time-based updates
        self.thresholds = (mp.occupied_threshold, mp.free_threshold)
        self.n_resamples = 0
        self.poses = np.zeros((self.n, 3))
        self.log_w = np.zeros(self.n)

    def reset(self, spec: GridSpec, initial_pose: Pose2D, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        self.maps = TiledMaps(self.n, spec.ny, spec.nx, self.tile)
        self.poses = np.tile(initial_pose.as_array(), (self.n, 1))
        self.log_w = np.zeros(self.n)
        self.hist: list[np.ndarray] = []
        self.hist_t: list[float] = []
        self.parents: list[np.ndarray] = []
        self.started = False
        self.moved = np.zeros(2)
        self.travel_m = 0.0
        self.n_resamples = 0
        self.n_seed_searches = 0
        self.n_match_failures = 0  # particle steps whose scan match fell below the minimum
        self.turn_rad = 0.0
        self.n_processed = 0
        self.last_update_t_s = 0.0
        self.map_version = 0
        self._occ: tuple[int, int, OccupancyGrid] | None = None

    # ---- helpers --------------------------------------------------------------------------
    def _motion_var(self, delta: np.ndarray) -> np.ndarray:
        a1, a2, a3, a4 = self.alphas
        d = math.hypot(delta[0], delta[1])
        th = abs(float(wrap_angle(delta[2])))
        vl = (a1 * d + a2 * th) ** 2 + 1e-6
        return np.array([vl, vl, (a3 * d + a4 * th) ** 2 + 1e-6])

    def _cells(self, xy: np.ndarray) -> np.ndarray:
        s = self.spec
        return np.stack([(xy[..., 1] - s.origin_y_m) / s.resolution_m,
                         (xy[..., 0] - s.origin_x_m) / s.resolution_m], axis=-1)

    def _insert_all(self, hits: np.ndarray, misses: np.ndarray, only: int | None = None) -> None:
        rays = np.vstack([hits, misses])
        is_hit = np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)]
        s = self.spec
        poses = self.poses if only is None else self.poses[only:only + 1]
        twins = self._twins() if only is None else None
        self.maps.insert_all(poses, rays, is_hit, (s.origin_x_m, s.origin_y_m), s.resolution_m,
                             *self.l_params, first=0 if only is None else only, twins=twins)

    def _twins(self) -> np.ndarray:
        """``(n,)``: for particle ``k``, the first ``j < k`` with the same pose (bit for bit)
        and the same map table (copies made by resampling), else ``-1``. A twin's match,
        proposal and map update are the same numbers as its original's, so they are done once
        (:func:`propagate_particles`, :meth:`TiledMaps.insert_all`)."""
        twins = np.full(self.n, -1, dtype=np.int64)
        seen: dict[bytes, int] = {}
        tables = self.maps.tables
        for k in range(self.n):
            j = seen.setdefault(self.poses[k].tobytes(), k)
            if j != k and np.array_equal(tables[j], tables[k]):
                twins[k] = j
        return twins

    def _kernel_args(self) -> tuple[float, float, float, int, float, int, float, float]:
        s = self.spec
        return (s.origin_x_m, s.origin_y_m, s.resolution_m, self.kernel, s.resolution_m * 1.42,
                0, self.sig[0], self.sig[1])

    # ---- the filter -----------------------------------------------------------------------
    def search_window(self) -> tuple[float, float]:
        """Linear (m) and angular (rad) half-windows of the seeding search for the odometry
        motion since the last processed scan (travel ``travel_m``, rotation ``turn_rad``)."""
        o = self.opts.search_window
        d, dth = self.travel_m, self.turn_rad
        lin = min(o.linear_window_m + o.linear_window_per_m * d, o.max_linear_window_m)
        ang_deg = (o.angular_window_deg + math.degrees(o.angular_window_per_rad * dth)
                   + o.angular_window_deg_per_m * d)
        return lin, math.radians(min(ang_deg, o.max_angular_window_deg))

    def _seed_correction(self, delta: np.ndarray, pts: np.ndarray, var: np.ndarray
                         ) -> np.ndarray:
        """``delta ⊕ c``: ``c`` the correction of the best particle's prediction found by the
        lattice search (:class:`SearchWindowOptions`); ``delta`` itself when the search is off
        or finds nothing better."""
        lin_w, ang_w = self.search_window()
        o = self.opts.search_window
        if lin_w <= 0.0 and ang_w <= 0.0:
            return delta
        self.n_seed_searches += 1
        k = self.best
        pred = se2_compose(self.poses[k], delta)
        kx = self._kernel_args()
        pts = np.ascontiguousarray(pts, dtype=np.float64)
        back = free_back_points(pts, kx[4])  # type: ignore[call-arg]
        match, _ = lattice_search(  # type: ignore[call-arg]
            self.maps.tables[k], self.maps.pool, pred, var, pts, back, kx[0], kx[1], kx[2],
            kx[3], kx[5], kx[6], kx[7], lin_w, o.linear_step_m, ang_w,
            math.radians(o.angular_step_deg))
        if np.array_equal(match, pred):
            return delta
        return np.asarray(se2_compose(delta, se2_between(pred, match)), dtype=np.float64)

    def _propagate_all(self, delta: np.ndarray, var: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """Move every particle (:func:`propagate_particles`); their log-weight increments,
        divided by the temperature (``obsSigmaGain``)."""
        lin, ang, nref = self.step
        d = self.travel_m
        grow = max(1.0, self.step_growth[0] * d / lin, self.step_growth[1] * d / ang)
        if grow > 1.0:  # start coarser, end at the same finest step
            extra = math.ceil(math.log2(grow))
            lin, ang, nref = lin * 2**extra, ang * 2**extra, nref + extra
        z_prop = self.rng.standard_normal((self.n, 3))
        z_motion = self.rng.standard_normal((self.n, 3))
        inc, n_failed = propagate_particles(  # type: ignore[call-arg]
            self.maps.tables, self.maps.pool, self.poses, np.asarray(delta, dtype=np.float64),
            var, np.ascontiguousarray(pts, dtype=np.float64), *self._kernel_args(), lin, ang,
            nref, self.min_score_frac * pts.shape[0], self.spec.resolution_m, math.radians(0.5),
            z_prop, z_motion, self._twins())
        self.n_match_failures += int(n_failed)
        return np.asarray(inc) / self.temperature

    def _resample_if_needed(self) -> None:
        w = np.exp(self.log_w - self.log_w.max())
        w /= w.sum()
        n_eff = 1.0 / float(np.sum(w * w))
        if n_eff < self.resample_threshold * self.n:
            idx = systematic_resample(w, self.rng)
            self.poses = self.poses[idx].copy()
            self.maps.resample(idx)
            self.log_w = np.zeros(self.n)
            self.parents.append(idx)
            self.n_resamples += 1
        else:
            self.parents.append(np.arange(self.n))

    def update(self, inp: SlamInput) -> None:
        delta = inp.odom_delta.as_array()
        hits, misses = scan_to_points(inp.scan, self.max_range_m, self.missing_ray_m)
        if not self.started:
            self.poses = se2_compose(self.poses, np.broadcast_to(delta, self.poses.shape))
            self._insert_all(hits, misses, only=0)
            self.maps.share_from(0)
            self.started = True
            self._processed(inp.t_s)
            self._record(inp.t_s)
            return
        self.moved += [math.hypot(delta[0], delta[1]), abs(float(wrap_angle(delta[2])))]
        pts = voxel_filter(hits, self.voxel_m)
        if not self._due(float(inp.t_s)) or pts.shape[0] < 3:
            # GMapping: between updates the particles only follow the odometry
            self.poses = se2_compose(self.poses, np.broadcast_to(delta, self.poses.shape))
            self._record(inp.t_s)
            return
        self.travel_m = float(self.moved[0])  # odometry travel since the last processed scan
        self.turn_rad = float(self.moved[1])
        self.moved[:] = 0.0
        var = self._motion_var(delta)
        delta = self._seed_correction(delta, pts, var)
        self.log_w += self._propagate_all(delta, var, pts)
        self._resample_if_needed()
        self._insert_all(hits, misses)
        self._processed(inp.t_s)
        self._record(inp.t_s, resampled=True)

    def _due(self, t_s: float) -> bool:
        """GMapping's ``processScan`` test: travelled ``linearUpdate`` or turned
        ``angularUpdate`` since the last processed scan, or ``temporalUpdate`` elapsed."""
        lin_u, ang_u = self.update_thresholds
        return bool(self.moved[0] >= lin_u or self.moved[1] >= ang_u
                    or (self.temporal_update_s >= 0.0
                        and t_s - self.last_update_t_s > self.temporal_update_s))

    def _processed(self, t_s: float) -> None:
        self.n_processed += 1
        self.last_update_t_s = float(t_s)
        self.map_version += 1

    def _record(self, t_s: float, resampled: bool = False) -> None:
        if not resampled:
            self.parents.append(np.arange(self.n))
        self.hist.append(self.poses.copy())
        self.hist_t.append(float(t_s))

    # ---- outputs --------------------------------------------------------------------------
    @property
    def best(self) -> int:
        return int(np.argmax(self.log_w))

    @property
    def pose(self) -> Pose2D:
        return Pose2D.from_array(self.poses[self.best])

    @property
    def covariance(self) -> np.ndarray:
        """Weighted sample covariance of the particle poses (yaw residuals wrapped), 3×3."""
        w = np.exp(self.log_w - self.log_w.max())
        w /= w.sum()
        mean_th = math.atan2(float(w @ np.sin(self.poses[:, 2])),
                             float(w @ np.cos(self.poses[:, 2])))
        d = self.poses - np.r_[w @ self.poses[:, :2], mean_th]
        d[:, 2] = wrap_angle(d[:, 2])
        return np.asarray((w[:, None] * d).T @ d, dtype=np.float64)

    def trajectory(self) -> np.ndarray:
        """The best particle's path, traced back through the resampling ancestry."""
        if not self.hist:
            return np.zeros((0, 4))
        k = self.best
        out = np.empty((len(self.hist), 4))
        for i in range(len(self.hist) - 1, -1, -1):
            out[i, 0] = self.hist_t[i]
            out[i, 1:] = self.hist[i][k]
            k = int(self.parents[i][k])
        return out

    def occupancy(self) -> OccupancyGrid:
        """The best particle's map; cached until a scan is processed (maps change only then)."""
        k = self.best
        if self._occ is not None and self._occ[:2] == (self.map_version, k):
            return self._occ[2]
        lo = self.maps.dense(k)
        occ_t, free_t = self.thresholds
        l_occ = logit(occ_t) * LOGODDS_SCALE  # compare in int16 log-odds units: no exp
        l_free = logit(free_t) * LOGODDS_SCALE
        known = lo != UNKNOWN
        data = np.full(lo.shape, -1, dtype=np.int8)
        data[known & (lo > l_occ)] = 100
        data[known & (lo < l_free)] = 0
        data.flags.writeable = False  # shared by every caller until the map changes
        occ = OccupancyGrid(data, self.spec)
        self._occ = (self.map_version, k, occ)
        return occ
