"""Experiment and launcher configs compose; run folders are named by their settings."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir

from eeslam.identity import settings_of, variant_label, variant_name

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "eeslam" / "conf"
SEARCH = f"hydra.searchpath=[file://{ROOT / 'tests' / 'integration' / 'conf'}]"


def _hydra_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=True)


@pytest.mark.parametrize("choice,target", [
    ("basic", "hydra._internal.core_plugins.basic_launcher.BasicLauncher"),
    ("joblib", "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"),
    ("local", "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"),
    ("submitit_local", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher"),
    ("slurm", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"),
])
def test_launcher_composition(choice: str, target: str) -> None:
    cfg = _hydra_cfg(f"hydra/launcher={choice}")
    assert cfg.hydra.launcher._target_ == target


def test_local_launcher_is_one_job_per_core_one_run_per_task() -> None:
    launcher = _hydra_cfg("hydra/launcher=local").hydra.launcher
    assert launcher.n_jobs == -1 and str(launcher.batch_size) == "1"


def test_slurm_launcher_values() -> None:
    launcher = _hydra_cfg("hydra/launcher=slurm", "hydra.launcher.partition=cpu").hydra.launcher
    assert launcher.partition == "cpu" and launcher.cpus_per_task == 1


def test_ray_launcher_composition() -> None:
    if importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is None:
        pytest.skip("the ray extra is not installed (pip install -e '.[ray]')")
    cfg = _hydra_cfg("hydra/launcher=ray_cluster", "hydra.launcher.ray.init.address=null")
    assert cfg.hydra.launcher._target_.endswith("RayLauncher")


def test_paper_experiment_defaults_to_joblib_and_pairs_backends() -> None:
    cfg = _hydra_cfg("+experiment=paper")
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")
    assert cfg.experiment_name == "paper"
    params = cfg.hydra.sweeper.params
    assert set(str(params.method).split(",")) == {"MC", "FD", "DDS", "Ours", "OursGoal"}
    assert set(str(params.env).split(",")) == {"env1", "env2", "env3"}
    pairs = {m: yaml.safe_load((CONF / "method" / f"{m}.yaml").read_text())["defaults"]
             for m in ("MC", "FD", "DDS", "Ours", "OursGoal")}
    slam = {m: next(d["override /slam"] for d in ds if "override /slam" in d)
            for m, ds in pairs.items()}
    assert slam == {"MC": "graph", "FD": "rbpf", "DDS": "rbpf", "Ours": "graph",
                    "OursGoal": "graph"}


def test_method_choice_sets_agent_and_slam_and_cli_wins() -> None:
    cfg = _hydra_cfg("method=FD")
    assert cfg.agent.method == "FD" and "rbpf" in cfg.slam._target_.lower()
    crossed = _hydra_cfg("method=FD", "slam=graph")
    assert crossed.agent.method == "FD" and "graph" in crossed.slam._target_.lower()


def test_hydra_dirs_name_the_variant_by_settings() -> None:
    cfg = _hydra_cfg("+experiment=paper", "method=FD", "env=env2", "seed=1")
    subdir = str(cfg.hydra.sweep._get_node("subdir")._value())
    assert subdir.startswith("${env.name}/${method}/${eeslam_variant:") and \
        subdir.endswith("/seed=${seed}")
    plain = {k: v for k, v in cfg.items() if k != "hydra"}
    key = variant_name(settings_of(plain))
    assert len(key) == 10 and all(c in "0123456789abcdef" for c in key)


def test_variant_label_keeps_only_what_varies() -> None:
    assert variant_label(["+experiment=paper", "method=FD", "env=env1", "seed=2",
                          "progress=false", "agent.potential_scale=5", "slam=oracle"]) == \
        "agent.potential_scale=5,slam=oracle"
    assert variant_label(["hydra.run.dir=/x", "results_root=/r"]) == ""


def test_paper_experiment_is_one_multirun_over_methods_envs_seeds() -> None:
    cfg = _hydra_cfg("+experiment=paper")
    params = cfg.hydra.sweeper.params
    assert "reference_method" not in cfg  # scoring is a later stage, not a run setting
    assert set(params) == {"method", "env", "seed"}


def test_paper_oracle_crosses_every_method_with_oracle_mapping() -> None:
    cfg = _hydra_cfg("+experiment=paper_oracle")
    assert cfg.experiment_name == "paper_oracle"
    assert str(cfg.hydra.sweeper.params.slam) == "oracle"
