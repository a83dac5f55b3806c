"""One source of defaults: ``conf/slam/*.yaml`` equals what the code (and so the tests) build,
and the graph backend's options records behave (nested YAML, named errors, motion-scaled
windows, time-weighted priors)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hydra import compose, initialize_config_dir

from eeslam.errors import EeslamInputError
from eeslam.factory import build_slam
from eeslam.paths import REPO_ROOT
from eeslam.slam.graph import GraphSlam
from eeslam.slam.graph_options import (
    GraphSlamOptions,
    RealTimeCsmOptions,
    RefinementOptions,
    options_from_mapping,
    options_to_dict,
    with_overrides,
)
from eeslam.slam.local_slam import delta_cost_weights, prior_weights, search_window
from eeslam.slam.rbpf import RbpfSlam
from eeslam.slam.rbpf_options import RbpfOptions, rbpf_options_from_mapping, rbpf_options_to_dict

CONF = REPO_ROOT / "eeslam" / "conf"


def _yaml(name: str) -> dict:
    data = yaml.safe_load((CONF / "slam" / f"{name}.yaml").read_text())
    for k in ("_target_", "name", "method"):
        data.pop(k, None)
    return data


def test_graph_yaml_equals_the_options_defaults() -> None:
    data = _yaml("graph")
    assert options_from_mapping(data) == GraphSlamOptions()
    # ... and holds every option (no default lives only in the code)
    assert data == options_to_dict(GraphSlamOptions())


def test_rbpf_yaml_equals_the_options_defaults() -> None:
    data = _yaml("rbpf")
    assert rbpf_options_from_mapping(data) == RbpfOptions()
    assert data == rbpf_options_to_dict(RbpfOptions())
    assert RbpfSlam().opts == RbpfOptions()
    assert RbpfSlam(particles={"n_particles": 4}).n == 4
    with pytest.raises(EeslamInputError, match=r"slam\.particles\.n_particle\b"):
        RbpfSlam(particles={"n_particle": 4})


def test_the_factory_builds_the_default_backend() -> None:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=["slam=graph", "slam.loop_search.min_score=0.6"])
    slam = build_slam(cfg)
    assert isinstance(slam, GraphSlam)
    assert slam.opts == with_overrides(GraphSlamOptions(), {"loop_search.min_score": 0.6})
    assert slam.opts.solver.local_sigmas == (0.02, 0.02, 0.01)


def test_unknown_options_name_their_field() -> None:
    with pytest.raises(EeslamInputError, match=r"slam\.loop_search\.min_scroe"):
        options_from_mapping({"loop_search": {"min_scroe": 0.5}})
    with pytest.raises(EeslamInputError, match=r"slam\.csm"):
        options_from_mapping({"csm": {}})
    with pytest.raises(EeslamInputError, match="3 values"):
        options_from_mapping({"solver": {"loop_sigmas": [0.1, 0.1]}})
    with pytest.raises(EeslamInputError, match="SECTION.KEY"):
        with_overrides(GraphSlamOptions(), {"min_score": 0.5})


def test_search_window_grows_with_motion_and_is_clipped() -> None:
    o = RealTimeCsmOptions()
    rest = search_window(o, np.zeros(3))
    assert rest == pytest.approx((o.linear_search_window_m,
                                  math.radians(o.angular_search_window_deg)))
    lin, ang = search_window(o, np.array([1.0, 0.0, 0.3]))
    assert lin == pytest.approx(o.linear_search_window_m + o.linear_window_per_m)
    assert ang == pytest.approx(math.radians(o.angular_search_window_deg
                                             + o.angular_window_deg_per_m) + 0.3 * 0.2)
    far = search_window(o, np.array([50.0, 0.0, 3.0]))
    assert far == pytest.approx((o.max_linear_search_window_m,
                                 math.radians(o.max_angular_search_window_deg)))


def test_prior_weights_fall_with_elapsed_time_and_distance() -> None:
    o = RefinementOptions(prior_reference_period_s=0.1, prior_reference_distance_m=0.2)
    assert prior_weights(o, 0.05, 0.0) == (o.translation_weight, o.rotation_weight)
    w_t, w_r = prior_weights(o, 0.4, 0.0)  # 4x the reference period: half the weight
    assert (w_t, w_r) == pytest.approx((o.translation_weight / 2, o.rotation_weight / 2))
    assert prior_weights(o, 0.1, 0.8)[0] == pytest.approx(o.translation_weight / 2)
    off = RefinementOptions(prior_reference_period_s=0.0, prior_reference_distance_m=0.0)
    assert prior_weights(off, 100.0, 100.0) == (off.translation_weight, off.rotation_weight)


def test_rotation_prior_weight_follows_the_increments_expected_heading_error() -> None:
    o = RealTimeCsmOptions()
    step = np.array([0.02, 0.0, 0.0])  # 5 Hz at 0.1 m/s: the floor decides
    w_t, w_r = delta_cost_weights(o, step)
    assert w_t == o.translation_delta_cost_weight
    assert w_r == pytest.approx(1.0 / (o.rotation_sigma_scale
                                       * math.radians(o.min_rotation_sigma_deg)))
    big = np.array([0.6, 0.2, 0.4])  # an Intel-like increment: a weak prior
    sigma = o.rotation_sigma_per_rad * 0.4 + o.rotation_sigma_per_m * math.hypot(0.6, 0.2)
    assert delta_cost_weights(o, big)[1] == pytest.approx(1.0 / (o.rotation_sigma_scale * sigma))
    weights = [delta_cost_weights(o, np.array([d, 0.0, d]))[1] for d in (0.1, 0.5, 2.0, 50.0)]
    assert weights == sorted(weights, reverse=True)  # more motion, weaker prior ...
    assert weights[-1] == o.rotation_delta_cost_weight  # ... never below Cartographer's
    off = RealTimeCsmOptions(rotation_sigma_scale=0.0)
    assert delta_cost_weights(off, step) == (off.translation_delta_cost_weight,
                                             off.rotation_delta_cost_weight)


def test_keyword_sections_override_key_by_key() -> None:
    base = with_overrides(GraphSlamOptions(), {"loop_search.every_n_nodes": 3})
    slam = GraphSlam(base, loop_search={"min_score": 2.0})
    assert slam.opts.loop_search.every_n_nodes == 3 and slam.opts.loop_search.min_score == 2.0
    assert GraphSlam(submaps={"scans_per_submap": 10}).opts == with_overrides(
        GraphSlamOptions(), {"submaps.scans_per_submap": 10})
