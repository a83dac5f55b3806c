"""The shared training harness: exact resume, refusal of changed settings, safe loaders."""

from __future__ import annotations

import json
import logging
import math
import pickle
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf

from baselines.d3qn.algorithm import D3qn, D3qnConfig
from baselines.d3qn.checkpoint import load_qnet
from baselines.d3qn.networks import D3QNModelConfig
from eeslam.agents.checkpoint import load_policy
from eeslam.agents.ddpg import DdpgConfig
from eeslam.agents.ddpg_algorithm import DdpgAlgorithm
from eeslam.agents.networks import NetConfig
from eeslam.agents.toy_env import ToyVecEnv
from eeslam.errors import EeslamInputError
from eeslam.training.harness import CHECKPOINT, boundary_seeds, train_run
from eeslam.training.knobs import TrainKnobs
from eeslam.training.numerics import flushing_subnormals, subnormals_flushed
from eeslam.training.run import build_eval_envs, check_resume
from eeslam.training.safe_io import load_safe, save_safe

torch.set_num_threads(1)
SMALL = DdpgConfig(net=NetConfig(hidden=32, map_features=16, conv_channels=(4, 8)),
                   tau=0.02, actor_lr=1e-3, critic_lr=1e-3)
SMALL_TD3 = replace(SMALL, twin_critic=True, policy_delay=2, target_noise_std=0.2)


def _knobs(**kw: Any) -> TrainKnobs:
    base: dict[str, Any] = dict(total_env_steps=240, num_envs=2, learning_starts=60,
                                updates_per_env_step=0.5, checkpoint_every_steps=80,
                                collision_window=5, progress=False)
    base.update(kw)
    return TrainKnobs(**base)


def _ddpg(cfg: DdpgConfig = SMALL, n_env: int = 2) -> DdpgAlgorithm:
    return DdpgAlgorithm(cfg, n_env, seed=3, buffer_size=2000)


def _d3qn(n_env: int = 2) -> D3qn:
    cfg = D3qnConfig(buffer_size=500, batch_size=8, target_update_interval=10,
                     epsilon_decay_steps=100, per_beta_steps=200)
    return D3qn(cfg, D3QNModelConfig(hidden=(16,)), 0.5, 2.0, seed=3)


def _log(path: Path) -> pd.DataFrame:
    return pd.read_csv(path / "train_log.csv").drop(columns="wall_s")


@pytest.mark.parametrize("make", [_ddpg, lambda: _ddpg(SMALL_TD3), _d3qn],
                         ids=["ddpg", "td3", "d3qn"])
@pytest.mark.parametrize("stop", [80, 130])   # at a boundary / between two
def test_interrupted_run_ends_with_the_uninterrupted_result(tmp_path: Path, make: Any,
                                                            stop: int) -> None:
    full = train_run(ToyVecEnv(2, room_m=3.0), make(), _knobs(), tmp_path / "a", seed=1)
    part = train_run(ToyVecEnv(2, room_m=3.0), make(), _knobs(), tmp_path / "b", seed=1,
                     stop_at_step=stop)
    assert part["global_step"] == stop and not part["finished"]
    rest = train_run(ToyVecEnv(2, room_m=3.0), make(), _knobs(), tmp_path / "b", seed=1)
    assert rest["finished"] and rest["global_step"] == full["global_step"] == 240
    a, b = _log(tmp_path / "a"), _log(tmp_path / "b")
    assert len(a) > 5 and (a["termination"] == "cut").any()
    pd.testing.assert_frame_equal(a, b)
    sa, sb = (load_safe(p / CHECKPOINT)["algorithm"] for p in (tmp_path / "a", tmp_path / "b"))
    net = "agent" if "agent" in sa else "q"
    inner_a = sa[net]["actor"] if net == "agent" else sa[net]
    inner_b = sb[net]["actor"] if net == "agent" else sb[net]
    for k, v in inner_a.items():
        assert torch.equal(v, inner_b[k]), k


def test_truncation_is_stored_as_non_terminal_with_the_final_obs(tmp_path: Path) -> None:
    algo = _ddpg()
    s = train_run(ToyVecEnv(2, room_m=50.0, max_episode_steps=5), algo,
                  _knobs(total_env_steps=20, learning_starts=1000, checkpoint_every_steps=1000),
                  tmp_path / "r", seed=0)
    assert s["episodes"] == 4
    rb = algo.rb
    assert rb.size == 20 and not rb.terminated[:20].any()       # truncation != termination
    stored = rb.next_obs["prev_action"][:20].astype(np.float32)  # s' = obs after the action
    assert np.allclose(stored, rb.actions[:20], atol=1e-3) and np.abs(stored).min() > 0.0


def test_short_training_improves_the_return(tmp_path: Path) -> None:
    env = ToyVecEnv(4, room_m=20.0, max_episode_steps=20)
    train_run(env, _ddpg(n_env=4), _knobs(total_env_steps=1600, num_envs=4, learning_starts=160,
                                          updates_per_env_step=0.25,
                                          checkpoint_every_steps=10_000), tmp_path / "r", seed=0)
    df = pd.read_csv(tmp_path / "r" / "train_log.csv")
    df = df[df["termination"] != "cut"]
    first, last = df["return"][:8].mean(), df["return"][-12:].mean()
    assert last > first + 0.3, (first, last)      # optimum 2.0, uniform random ~0.5


def test_resume_with_other_algorithm_settings_is_refused(tmp_path: Path) -> None:
    train_run(ToyVecEnv(2, room_m=3.0), _ddpg(), _knobs(), tmp_path / "a", seed=1,
              stop_at_step=80)
    with pytest.raises(EeslamInputError, match="other DDPG settings"):
        train_run(ToyVecEnv(2, room_m=3.0), _ddpg(SMALL_TD3), _knobs(), tmp_path / "a", seed=1)


def _cfg(run_dir: Path, **train: Any) -> Any:
    base = {"total_env_steps": 100, "num_envs": 2}
    base.update(train)
    return OmegaConf.create({"seed": 0, "run_dir": str(run_dir), "env": {"name": "env2"},
                             "agent": {"name": "x", "train": base}})


def test_check_resume_refuses_changed_settings_and_names_the_keys(tmp_path: Path) -> None:
    cfg = _cfg(tmp_path, actor_lr=1e-4)
    (tmp_path / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    (tmp_path / CHECKPOINT).write_bytes(b"")
    knobs = TrainKnobs()
    assert check_resume(cfg, tmp_path, knobs)
    # the step budget and the time box may change on resume
    assert check_resume(_cfg(tmp_path, actor_lr=1e-4, total_env_steps=500, wall_time_s=9.0),
                        tmp_path, knobs)
    with pytest.raises(EeslamInputError, match=r"agent\.train\.actor_lr.*resume refused"):
        check_resume(_cfg(tmp_path, actor_lr=0.5), tmp_path, knobs)
    other_env = _cfg(tmp_path, actor_lr=1e-4)
    other_env.env.name = "env1"
    with pytest.raises(EeslamInputError, match=r"env\.name") as err:
        check_resume(other_env, tmp_path, knobs)
    assert "\n" not in str(err.value)
    with pytest.raises(EeslamInputError, match="resume"):
        check_resume(cfg, tmp_path, TrainKnobs(resume=False))


class _Payload:
    """Unpickling this runs ``Path.touch`` on the marker: what a planted checkpoint does."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        return (Path.touch, (str(self.marker),))  # type: ignore[return-value]


def _plant(path: Path, marker: Path) -> None:
    torch.save({"format": "eeslam-d3qn-v1", "evil": _Payload(marker)}, path)
    assert pickle.loads(pickle.dumps(_Payload(marker))) is None or True


@pytest.mark.parametrize("loader", ["safe", "d3qn", "ddpg", "harness"])
def test_a_planted_malicious_checkpoint_does_not_execute(tmp_path: Path, loader: str) -> None:
    marker = tmp_path / "pwned"
    bad = tmp_path / ("checkpoint.pt" if loader == "harness" else "policy.pt")
    torch.save({"format": "eeslam-d3qn-v1", "evil": _Payload(marker)}, bad)
    assert not marker.exists()
    with pytest.raises(EeslamInputError):
        if loader == "safe":
            load_safe(bad)
        elif loader == "d3qn":
            load_qnet(bad)
        elif loader == "ddpg":
            load_policy(bad)
        else:
            train_run(ToyVecEnv(2, room_m=3.0), _ddpg(), _knobs(), tmp_path, seed=1)
    assert not marker.exists()


def test_safe_io_round_trips_arrays_and_rng_states(tmp_path: Path) -> None:
    g = np.random.default_rng(7)
    g.random(3)
    obj = {"a": np.arange(6, dtype=np.float16).reshape(2, 3), "rng": g.bit_generator.state,
           "x": np.float32(2.5), "l": [np.zeros(2, np.int64), "s"], "inf": -math.inf}
    save_safe(tmp_path / "s.pt", obj)
    back = load_safe(tmp_path / "s.pt")
    assert back["a"].dtype == np.float16 and np.array_equal(back["a"], obj["a"])
    h = np.random.default_rng(0)
    h.bit_generator.state = back["rng"]
    assert h.random() == g.random()
    assert back["x"] == 2.5 and back["l"][1] == "s" and back["inf"] == -math.inf


def test_boundary_seeds_are_a_function_of_seed_and_step() -> None:
    assert boundary_seeds(1, 80, 3) == boundary_seeds(1, 80, 3)
    assert boundary_seeds(1, 80, 3) != boundary_seeds(1, 160, 3)
    assert len(set(boundary_seeds(0, 0, 8))) == 8


@pytest.mark.parametrize("name,plan", [("env3", "env3"), ("mine", "env1_v2"), ("env1_v1", "x")])
def test_validation_refuses_the_test_worlds(name: str, plan: str) -> None:
    cfg = OmegaConf.create({})
    knobs = TrainKnobs(validation=[{"_target_": "eeslam.world.load.plan_world", "name": name,
                                    "plan": plan}])
    with pytest.raises(EeslamInputError, match="test worlds"):
        build_eval_envs(cfg, knobs)


def test_flushing_subnormals_restores_the_setting() -> None:
    before = subnormals_flushed()
    with flushing_subnormals():
        assert subnormals_flushed()
    assert subnormals_flushed() == before


def test_worker_collector_is_deterministic_and_resumes_exactly(tmp_path: Path) -> None:
    from eeslam.training.collector import WorkerEnvs

    knobs = _knobs(collector="worker")
    runs = []
    for name, stop in (("a", None), ("b", 130)):
        envs = WorkerEnvs(ToyVecEnv(2, room_m=3.0))
        train_run(envs, _ddpg(), knobs, tmp_path / name, seed=1, stop_at_step=stop)
        envs.close()
        if stop is not None:
            envs = WorkerEnvs(ToyVecEnv(2, room_m=3.0))
            train_run(envs, _ddpg(), knobs, tmp_path / name, seed=1)
            envs.close()
        runs.append(_log(tmp_path / name))
    pd.testing.assert_frame_equal(runs[0], runs[1])
    assert len(runs[0]) > 5


def test_the_log_records_when_each_episode_reached_the_target(tmp_path: Path) -> None:
    """``steps_to_target``: the toy env's completeness is a clock that reaches 95 % at step 48."""
    envs = ToyVecEnv(num_envs=2, max_episode_steps=60)
    train_run(envs, _d3qn(), _knobs(total_env_steps=400, checkpoint_every_steps=10**6),
              tmp_path, seed=0)
    log = pd.read_csv(tmp_path / "train_log.csv")
    long_enough = log["length"] >= 48
    assert long_enough.any() and (~long_enough).any()
    assert (log.loc[long_enough, "steps_to_target"] == 48).all()
    assert log.loc[~long_enough, "steps_to_target"].isna().all()


def test_the_learner_device_is_checked_where_the_knobs_enter() -> None:
    from eeslam.training.knobs import knobs_from

    with pytest.raises(EeslamInputError, match="agent.train.device"):
        knobs_from({"device": "bogus"})
    for ok in ("auto", "cpu", "cuda", "cuda:1"):
        assert knobs_from({"device": ok})[0].device == ok


def test_d3qn_training_envs_compute_no_map_and_ddpg_keeps_it() -> None:
    """D3QN reads ``obs["scan"]`` only (``OBS_KEYS``): its training envs leave the map crop out,
    with the config (the run's identity) untouched; DDPG's keep the map its network reads."""
    from hydra import compose, initialize_config_dir

    from eeslam.paths import CONF_DIR
    from eeslam.training.run import training_obs_config

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        d3qn = compose("train", overrides=["agent=d3qn_dopt"])
        ddpg = compose("train", overrides=["agent=ddpg_bee"])
    assert d3qn.agent.get("obs") is None
    assert training_obs_config(d3qn).map_crop_cells == 0
    assert training_obs_config(ddpg).map_crop_cells == 64


def test_worker_runs_are_the_same_through_shared_memory_and_the_pipe(tmp_path: Path) -> None:
    """The toy env given an observation space goes through :class:`SharedObs`; the run (log and
    weights) is the pipe's, bit for bit."""
    from gymnasium import spaces

    from eeslam.training.collector import WorkerEnvs

    knobs = _knobs(collector="worker")
    space = spaces.Dict({"scan": spaces.Box(0.0, 1.0, (180,), np.float32),
                         "prev_action": spaces.Box(-1.0, 1.0, (2,), np.float32),
                         "map": spaces.Box(0.0, 1.0, (1, 64, 64), np.float32)})
    logs, weights = [], []
    for shared in (True, False):
        toy = ToyVecEnv(2, room_m=3.0)
        toy.single_observation_space = space  # type: ignore[attr-defined]
        envs = WorkerEnvs(toy, shared_obs=shared)
        assert envs.uses_shared_memory is shared
        algo = _ddpg()
        train_run(envs, algo, knobs, tmp_path / str(shared), seed=1)
        envs.close()
        logs.append(_log(tmp_path / str(shared)))
        weights.append(torch.cat([p.detach().flatten() for p in algo.agent.actor.parameters()]))
    pd.testing.assert_frame_equal(logs[0], logs[1])
    assert torch.equal(weights[0], weights[1])


def test_a_resume_under_other_code_is_logged_and_recorded(tmp_path: Path, monkeypatch: Any,
                                                           caplog: Any) -> None:
    from eeslam.training import run as training_run

    def code(sha: str) -> None:
        monkeypatch.setattr(training_run, "run_meta",
                            lambda o: {"git_sha": sha, "started_unix_s": 1.0, "overrides": o})

    code("aaa")
    assert training_run.record_provenance(tmp_path, False, []) == ["aaa"]
    with caplog.at_level(logging.WARNING, logger="eeslam.training.run"):
        assert training_run.record_provenance(tmp_path, True, []) == ["aaa", "aaa"]
        assert not caplog.records                      # same code: nothing to say
        code("bbb")
        assert training_run.record_provenance(tmp_path, True, ["seed=1"]) == ["aaa", "aaa", "bbb"]
    assert "aaa" in caplog.text and "bbb" in caplog.text
    stored = json.loads((tmp_path / training_run.PROVENANCE).read_text())
    assert stored["git_sha"] == "bbb" and stored["overrides"] == ["seed=1"]
    assert training_run.record_provenance(tmp_path, False, []) == ["bbb"]  # a fresh start
    (tmp_path / training_run.PROVENANCE).unlink()      # a run from before the record
    assert training_run.record_provenance(tmp_path, True, []) == ["unknown", "bbb"]


def test_a_run_refused_while_building_leaves_its_folder_as_it_was(tmp_path: Path) -> None:
    from eeslam.factory import compose_config
    from eeslam.training.run import train

    run_dir = tmp_path / "run"
    cfg = compose_config([
        "agent=d3qn_dopt", f"run_dir={run_dir}", "agent.train.num_envs=1",
        "agent.train.collector=worker", "agent.train.progress=false", "validation_worlds=[]",
        "agent.train.d3qn.model.n_scan=7"], "train")           # 7 does not divide 180 beams
    with pytest.raises(EeslamInputError, match="n_scan"):
        train(cfg)
    assert not run_dir.exists()
