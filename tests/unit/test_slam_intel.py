"""The real Intel Research Lab log through both backends (slow tier: minutes)."""

from __future__ import annotations

import numpy as np
import pytest

from eeslam.cli.slam_bench import build_backend
from eeslam.datasets.carmen import read_laser_log
from eeslam.datasets.relations import read_relations
from eeslam.paths import shared_data_path
from eeslam.slam.log_runner import (
    ape_vs_reference,
    odometry_run,
    run_on_log,
    score_relations,
    spec_for_log,
)

INTEL = shared_data_path("intel_lab")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not (INTEL / "intel.relations").is_file(), reason="shared data missing"),
]


def _odometry_error() -> float:
    lg = read_laser_log(INTEL / "intel_scans_odom_abs_ts.json")
    from eeslam.datasets.relations import relation_errors

    t = np.array([r.t_s for r in lg.records])
    rel = read_relations(INTEL / "intel.relations")
    return float(relation_errors(rel, t, lg.odom_array(), 0.01).trans_error_m.mean())


@pytest.mark.parametrize("backend, bound_m", [("graph", 0.07), ("rbpf", 0.1)])
def test_intel_relations_error(backend: str, bound_m: float) -> None:
    lg = read_laser_log(INTEL / "intel_scans_odom_abs_ts.json")
    slam = build_backend(backend)
    run = run_on_log(slam, lg, spec_for_log(lg, 0.05, 35.0))
    out = score_relations(run, read_relations(INTEL / "intel.relations"),
                          str(INTEL / "intel.relations"), 0.01)
    assert out["relations_used"] == 117 and out["scans"] == 910
    # far better than raw odometry (about 5.6 m on the same relations)
    assert out["trans_error_mean_m"] < bound_m < 0.1 * _odometry_error()
    occ = slam.occupancy()
    assert (occ.data == 100).sum() > 5000 and (occ.data == 0).sum() > 50000


@pytest.mark.parametrize("every", [2, 3])
@pytest.mark.parametrize("backend", ["graph", "rbpf"])
def test_intel_sparse_scans_within_1m_ape(backend: str, every: int) -> None:
    """Every 2nd scan (≈ 6.5 s and 1.05 m apart) and every 3rd (≈ 1.6 m): both backends
    within 1 m APE of the corrected poses, far better than raw odometry on the same scans
    (about 24 m)."""
    lg = read_laser_log(INTEL / "intel_scans_odom_abs_ts.json")
    ref = read_laser_log(INTEL / "intel_scans_corrected_abs_ts.json")
    t_ref, p_ref = np.array([r.t_s for r in ref.records]), ref.odom_array()
    run = run_on_log(build_backend(backend), lg, spec_for_log(lg, 0.05, 35.0), every=every)
    assert run.scans == len(range(0, 910, every))
    ape = ape_vs_reference(run, t_ref, p_ref)["ape_rmse_m"]
    odo = ape_vs_reference(odometry_run(lg, every=every), t_ref, p_ref)["ape_rmse_m"]
    assert ape < 1.0 < 0.1 * odo
