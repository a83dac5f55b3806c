"""The library paths (gtsam.readG2o, OpenCV's PGM decoder, scipy.stats) give the numbers the
hand-written readers and formulas gave, on the shared real data, and keep the project's messages.

The reference numbers were computed with the hand-written code these replaced (eeslam at
a2ebc1b: its own g2o parser, PGM decoder, t-interval formula and bootstrap loop).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eeslam.datasets.g2o import read_g2o
from eeslam.datasets.relations import read_relations
from eeslam.errors import EeslamInputError
from eeslam.paths import shared_data_path
from eeslam.report.stats import bootstrap_ci95, mean_ci95, welch_diff_ci95
from eeslam.world.pgm import parse_pgm, read_pgm

DATA = shared_data_path()
needs_data = pytest.mark.skipif(not (DATA / "intel_lab" / "intel.g2o").is_file(),
                                reason="shared data not available")

# file: (vertices, edges, last pose, column sums of the measurements, sum of the information)
G2O = {
    "intel_lab/intel.g2o": (1728, 2512, [-0.690612, -0.0438735, -0.0291614],
                            [482.81016699999884, 49.347866000000074, -132.25039300000023],
                            1347292.527142),
    "pose_graphs_2d/manhattan.g2o": (3500, 5453,  # no VERTEX_SE2 lines: the odometry chain
                                     [-25.07643336504534, -70.25357150704822, 1.7248755358979277],
                                     [2519.8726559999923, 1.999946999999978, -9.373648999999746],
                                     2401223200.650862),
    "pose_graphs_2d/city10000.g2o": (10000, 20687, [53.8848, 5.45893, 2.41888],
                                     [9611.854275381149, -359.81582468493974, 247.4847798752443],
                                     4137400.0),
}

# file: (shape, maxval, sum of the samples)
PGM = {
    "turtlebot3_maps/turtlebot3_world_nav2/map.pgm": ((384, 384), 255, 30454516),
    "turtlebot3_maps/robotis_office_rplidar/map_office.pgm": ((1337, 1202), 255, 340118989),
    "turtlebot3_maps/robotis_office_rplidar/map_office_raw.pgm": ((384, 384), 255, 32097773),
    "nav2_maps/depot.pgm": ((307, 604), 255, 45152368),
    "nav2_maps/tb3_sandbox.pgm": ((384, 384), 255, 30437377),
}


@needs_data
@pytest.mark.parametrize("name", sorted(G2O))
def test_gtsam_reads_the_real_graphs_as_before(name: str) -> None:
    n_v, n_e, last, meas_sum, info_sum = G2O[name]
    g = read_g2o(DATA / name)
    assert g.ids.size == n_v and g.edges.shape == (n_e, 2)
    np.testing.assert_array_equal(g.ids, np.arange(n_v))
    np.testing.assert_allclose(g.poses[-1], last, rtol=0, atol=1e-9)
    np.testing.assert_allclose(g.measurements.sum(axis=0), meas_sum, rtol=1e-12, atol=1e-9)
    assert g.information.sum() == pytest.approx(info_sum, rel=1e-12)
    np.testing.assert_allclose(g.information, np.swapaxes(g.information, 1, 2), rtol=1e-12)
    assert (g.edges[:, 1] != g.edges[:, 0]).all()


def test_g2o_messages_name_the_line(tmp_path: Path) -> None:
    p = tmp_path / "g.g2o"
    good = "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
    for text, field, what in [
        (good + "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 1 7\n", "line 2", "wrong field count 13"),
        (good + "VERTEX_SE2 0 1 2\n", "line 2", "wrong field count 4"),  # gtsam: no line number
        ("# c\n" + good.replace(" 1 0 0 1", " 1 x 0 1", 1), "line 2", "non-numeric"),
        ("EDGE_SE2 0.5 1 1 0 0 1 0 0 1 0 1\n", "line 1", "non-numeric"),
        ("VERTEX_SE2 0 0 0 0\n", "file", "no EDGE_SE2 lines"),
    ]:
        p.write_text(text)
        with pytest.raises(EeslamInputError, match=what) as err:
            read_g2o(p)
        assert err.value.field == field and err.value.path == str(p)
    with pytest.raises(EeslamInputError, match="cannot open") as err:
        read_g2o(tmp_path / "missing.g2o")
    assert err.value.field == "file"


def test_g2o_vertices_and_information(tmp_path: Path) -> None:
    p = tmp_path / "g.g2o"
    p.write_text("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 5 6 0.5\n"
                 "EDGE_SE2 0 1 1 2 0.25 10 1 2 20 3 30\n")
    g = read_g2o(p)
    np.testing.assert_array_equal(g.poses, [[0, 0, 0], [5, 6, 0.5]])  # the file's, not chained
    np.testing.assert_array_equal(g.measurements, [[1, 2, 0.25]])
    # gtsam keeps the square root of the information: R^T R is exact to rounding
    np.testing.assert_allclose(g.information[0], [[10, 1, 2], [1, 20, 3], [2, 3, 30]], rtol=1e-12)


@needs_data
@pytest.mark.parametrize("name", sorted(PGM))
def test_opencv_decodes_the_real_maps_as_before(name: str) -> None:
    shape, maxval, total = PGM[name]
    image, mv = read_pgm(DATA / name)
    assert image.dtype == np.uint16 and image.shape == shape and mv == maxval
    assert int(image.astype(np.int64).sum()) == total


def test_pgm_samples_are_returned_as_stored() -> None:
    # OpenCV rescales 8-bit ASCII samples of maxval != 255 and clips those above maxval
    image, maxval = parse_pgm(b"P2\n3 1\n100\n0 50 100\n")
    assert maxval == 100 and image.tolist() == [[0, 50, 100]]
    image, _ = parse_pgm(b"P5 3 1 1000 " + np.array([0, 500, 1000], ">u2").tobytes())
    assert image.tolist() == [[0, 500, 1000]]
    for data in (b"P2\n2 1\n255\n1 300\n", b"P2\n2 1\n100\n1 200\n", b"P5 2 1 100 \x01\xc8"):
        with pytest.raises(EeslamInputError, match="> maxval") as err:
            parse_pgm(data)
        assert err.value.field == "pixels"


@needs_data
def test_scipy_intervals_match_the_formulas_on_real_samples() -> None:
    """Intervals of the x-translations of Intel relations, as the hand-written code gave them."""
    x = read_relations(DATA / "intel_lab" / "intel.relations").delta[:, 0]
    reduction = lambda m: 100 * (1 - m[0] / ((m[1] + m[2]) / 2))  # noqa: E731
    expected = {
        3: ((0.04088666666666668, 0.6392107426307748),
            (-0.9810033333333332, -1.6101495086953952, -0.35185715797127126),
            (94.02777236785728, 51.77230754518372, 122.1459756310049)),
        10: ((0.254043, 0.13647394926934503),
             (-0.7895909999999999, -0.9269408149784625, -0.6522411850215374),
             (63.230347486770945, 49.87091376208523, 81.8590403401596)),
    }
    for n, (ci, welch, boot) in expected.items():
        g = [x[:n], 3 * x[n:2 * n], x[2 * n:3 * n]]
        np.testing.assert_allclose(mean_ci95(g[0]), ci, rtol=1e-12)
        np.testing.assert_allclose(welch_diff_ci95(g[0], g[1]), welch, rtol=1e-12)
        # scipy.stats.bootstrap draws the same resamples from the same generator
        np.testing.assert_allclose(bootstrap_ci95(reduction, g, np.random.default_rng(7)), boot,
                                   rtol=1e-12)


def test_degenerate_samples_keep_the_harness_policy() -> None:
    assert mean_ci95([1.0, 1.0, 1.0]) == (1.0, 0.0)
    assert welch_diff_ci95(np.ones(3), np.ones(3)) == (0.0, 0.0, 0.0)
    assert bootstrap_ci95(lambda m: m[0] - m[1], [np.ones(3), np.ones(4)],
                          np.random.default_rng(0)) == (0.0, 0.0, 0.0)
    assert np.isnan(bootstrap_ci95(lambda m: m[0] - m[1], [np.ones(1), np.ones(4)],
                                   np.random.default_rng(0))[1])
    m, h = mean_ci95([1.0, np.inf])
    assert m == np.inf and np.isnan(h)
