"""The bad inputs of issue #20, one :class:`Case` each, and how to try one (``try_case``).

Every case is tried the way a user meets it: the config entry of ``eeslam-run`` /
``eeslam-train`` (:func:`eeslam.cli.compose_check.first_error`, what both run before Hydra
starts), a CLI's ``main(argv)``, or the loader a command calls. A *bad* case is handled when it
is refused with exit code 2 and one line naming the problem (``needle``), no traceback, and for
planted pickles nothing ran; a *legitimate* case is handled when it works. ``test_hardening.py``
runs each as a test and ``tests/hardening_count.py`` prints the table and the count of
docs/HARDENING.md.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import pickle
import shutil
import traceback
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.paths import CONF_DIR

ROOT = Path(__file__).resolve().parents[2]
CODE, SILENT, TRACE, CONC, LEGIT = ("code execution", "silent acceptance", "traceback",
                                    "concurrency", "legitimate")


@dataclass(frozen=True)
class Case:
    """One input: ``kind`` its class, ``how`` the entry point, ``needle`` a part of the
    expected one-line message (``None``: the input is legitimate and must work)."""

    id: str
    kind: str
    how: str
    what: str
    needle: str | None
    run: Callable[[Path], tuple[int, str]]


@dataclass(frozen=True)
class Outcome:
    handled: bool
    rc: int
    text: str


def try_case(case: Case, tmp: Path) -> Outcome:
    """Run ``case`` in the folder ``tmp``; a Python exception is an unhandled traceback."""
    marker = tmp / "PWNED"
    try:
        rc, text = case.run(tmp)
    except EeslamInputError as exc:
        rc, text = 2, str(exc)
    except SystemExit as exc:  # an argparse refusal inside a main()
        rc, text = int(exc.code or 0), ""
    except Exception:  # noqa: BLE001 - the thing under test
        rc, text = 1, traceback.format_exc(limit=3)
    text = text.strip()
    if marker.exists():
        return Outcome(False, rc, f"CODE RAN ({text.splitlines()[-1] if text else ''})")
    if rc == 1 and "Traceback" in text:
        return Outcome(False, 1, text)
    if case.needle is None:
        return Outcome(rc == 0, rc, text.splitlines()[-1] if text else "ok")
    ok = (rc == 2 and case.needle in text and "\n" not in text and "Traceback" not in text)
    return Outcome(ok, rc, text)


# ----------------------------------------------------------------------------- helpers
def _main(fn: Callable[[list[str]], int], argv: list[str]) -> tuple[int, str]:
    """``fn(argv)`` with stdout/stderr captured; ``(exit code, stderr)``."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            rc = fn(argv)
        except SystemExit as exc:
            rc = int(exc.code or 0)
    lines = [ln for ln in err.getvalue().splitlines()
             if ln.strip() and not ln.startswith(("WARNING ", "score:"))]  # logging, bars
    return rc, "\n".join(lines)


def entry(config: str, *overrides: str) -> Callable[[Path], tuple[int, str]]:
    """The config entry of ``eeslam-run`` (``config``) or ``eeslam-train`` (``train``)."""
    def run(tmp: Path) -> tuple[int, str]:
        from eeslam.cli.compose_check import first_error
        from eeslam.run_settings import check_run_settings

        found = first_error(CONF_DIR, config, [*overrides, f"results_root={tmp}"]
                            if config == "config" else list(overrides), check_run_settings)
        return (0, "") if found is None else (2, found[1])
    return run


class _Evil:
    """A pickle that runs ``touch <marker>`` when it is loaded."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, ...]:
        return (os.system, (f"touch {self.marker}",))


def _evil_pt(path: Path, marker: Path, **extra: Any) -> Path:
    import torch

    torch.save({"format": extra.pop("format", "x"), "payload": _Evil(marker), **extra}, path)
    return path


def _yaml_exec(marker: Path) -> str:
    return f"!!python/object/apply:os.system ['touch {marker}']"


# ----------------------------------------------------------------------------- worlds
def _room_pgm(path: Path, n: int = 60, fill: int = 254) -> None:
    a = np.full((n, n), fill, np.uint8)
    a[0, :] = a[-1, :] = a[:, 0] = a[:, -1] = 0
    path.write_bytes(f"P5\n{n} {n}\n255\n".encode() + a.tobytes())


def map_world(yaml_text: str | bytes, n: int = 60, fill: int = 254
              ) -> Callable[[Path], tuple[int, str]]:
    """``eeslam-run env=map env.path=<a map_server YAML>`` up to the world it builds."""
    def run(tmp: Path) -> tuple[int, str]:
        from hydra import compose, initialize_config_dir

        from eeslam import factory

        _room_pgm(tmp / "room.pgm", n, fill)
        text = yaml_text if isinstance(yaml_text, bytes) else yaml_text.replace(
            "MARKER", str(tmp / "PWNED")).encode()
        (tmp / "m.yaml").write_bytes(text)
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=["env=map", f"env.path={tmp / 'm.yaml'}"])
        factory.build_world(cfg.env)
        return 0, ""
    return run


def build(*overrides: str) -> Callable[[Path], tuple[int, str]]:
    """What ``eeslam-run`` builds (world, env, policy), and its first step."""
    def run(tmp: Path) -> tuple[int, str]:
        from hydra import compose, initialize_config_dir

        from eeslam import factory

        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=list(overrides))
        from eeslam.rollout import run_episode

        env = factory.build_env(cfg)
        run_episode(env, factory.build_policy(cfg, env), np.random.default_rng(0), 1)
        return 0, ""
    return run


def _map_yaml(resolution: str = "0.05", extra: str = "") -> str:
    return (f"image: room.pgm\nresolution: {resolution}\norigin: [0, 0, 0]\n"
            f"occupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}")


# ----------------------------------------------------------------------------- laser logs
def _flaser_lines(n_scans: int = 12, n_beams: int = 90) -> list[str]:
    out = []
    for i in range(n_scans):
        x, t = 0.1 * i, 100.0 + 0.5 * i
        pose = f"{x:.3f} 0.000 0.000"
        out.append(f"FLASER {n_beams} {' '.join(['2.000'] * n_beams)} {pose} {pose} "
                   f"{t:.6f} host {t:.6f}")
    return out


def _relations(n_scans: int = 12) -> str:
    return "".join(f"{100 + 0.5 * i:.6f} {100 + 0.5 * (i + 4):.6f} 0.4 0 0 0 0 0\n"
                   for i in range(n_scans - 4))


def bench(lines: Callable[[list[str]], list[str]] | None = None, *args: str,
          raw: bytes | None = None, backend: str = "graph", suffix: str = ".log"
          ) -> Callable[[Path], tuple[int, str]]:
    """``eeslam-slam-bench`` on a small synthetic log edited by ``lines`` (or ``raw`` bytes)."""
    def run(tmp: Path) -> tuple[int, str]:
        from eeslam.cli.slam_bench import main

        log = tmp / f"scans{suffix}"
        if raw is not None:
            log.write_bytes(raw)
        else:
            body = _flaser_lines()
            log.write_text("\n".join(lines(body) if lines else body) + "\n")
        (tmp / "rel.txt").write_text(_relations())
        argv = ["--log", str(log), "--relations", str(tmp / "rel.txt"), "--backend", backend,
                "--margin-m", "3", *[a.replace("MARKER", str(tmp / "PWNED")) for a in args]]
        rc, err = _main(main, argv)
        return rc, err
    return run


def bench_skips(lines: Callable[[list[str]], list[str]], n_skipped: int
                ) -> Callable[[Path], tuple[int, str]]:
    """``--skip-bad-lines`` runs and skips exactly ``n_skipped`` lines."""
    def run(tmp: Path) -> tuple[int, str]:
        from eeslam.cli.slam_bench import main

        log = tmp / "scans.log"
        log.write_text("\n".join(lines(_flaser_lines())) + "\n")
        (tmp / "rel.txt").write_text(_relations())
        out = io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            rc = main(["--log", str(log), "--relations", str(tmp / "rel.txt"), "--backend",
                       "graph", "--margin-m", "3", "--skip-bad-lines"])
        got = json.loads(out.getvalue())["skipped_lines"] if rc == 0 else None
        return (0 if got == n_skipped else 1), f"skipped_lines={got}"
    return run


def _edit(i: int, field: int, value: str) -> Callable[[list[str]], list[str]]:
    def f(lines: list[str]) -> list[str]:
        tok = lines[i].split()
        tok[field] = value
        return [*lines[:i], " ".join(tok), *lines[i + 1:]]
    return f


def reader(fn: Callable[[Path], Any], content: bytes, name: str
           ) -> Callable[[Path], tuple[int, str]]:
    def run(tmp: Path) -> tuple[int, str]:
        (tmp / name).write_bytes(content)
        fn(tmp / name)
        return 0, ""
    return run


def _json_scans(ranges: str = "[1.0, 2.0, 3.0]", x: str = "0.0") -> bytes:
    return (f'{{"map": {{"1.0": {{"range": {ranges}, "x": {x}, "y": 0, "theta": 0}}, '
            f'"2.0": {{"range": [1.0, 2.0, 3.0], "x": 0.1, "y": 0, "theta": 0}}}}}}').encode()


def _laser(path: Path) -> Any:
    from eeslam.datasets.carmen import read_laser_log

    return read_laser_log(path)


def _tum(path: Path) -> Any:
    from eeslam.metrics.tum import read_tum

    return read_tum(path)


def _relations_reader(path: Path) -> Any:
    from eeslam.datasets.relations import read_relations

    return read_relations(path)


# ----------------------------------------------------------------------------- results
@cache
def _finished_run(root: str) -> Path:
    """One finished run folder (env1, FD, oracle, 5 steps), made once per session."""
    from hydra import compose, initialize_config_dir

    from eeslam.runner import run_dir_of, run_one

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=[f"results_root={root}", "max_steps=5",
                                           "progress=false", "figure=false"])
    run_one(cfg)
    return run_dir_of(cfg)


def results(cli: str, content: bytes | Callable[[dict], dict]
            ) -> Callable[[Path], tuple[int, str]]:
    """``eeslam-<cli>`` on a results folder whose one finished run has ``metrics.json``
    replaced by ``content`` (bytes, or a function of the parsed metrics)."""
    def run(tmp: Path) -> tuple[int, str]:
        src = _finished_run(str(tmp.parent / "shared_results"))
        exp = tmp / "adhoc"
        shutil.copytree(src.parents[3], exp)
        metrics = exp / src.relative_to(src.parents[3]) / "metrics.json"
        if callable(content):
            metrics.write_text(json.dumps(content(json.loads(metrics.read_text()))))
        else:
            metrics.write_bytes(content)
        if cli == "check":
            from eeslam.cli.check import main
        elif cli == "score":
            from eeslam.cli.score import main
        else:
            from eeslam.cli.tables import main
        extra = ["--no-progress"] if cli == "score" else ["--out", str(tmp / "t")] \
            if cli == "tables" else []
        return _main(main, [str(exp), *extra])
    return run


def _set(path: str, value: Any) -> Callable[[dict], dict]:
    def f(doc: dict) -> dict:
        node = doc
        *head, last = path.split(".")
        for k in head:
            node = node[k]
        node[last] = value
        return doc
    return f


# ----------------------------------------------------------------------------- checkpoints
def _policy_with(key: str, src: str, value: float) -> Callable[[Path], tuple[int, str]]:
    """``eeslam-run agent=<a>`` with the shipped checkpoint's first ``key`` tensor set to
    ``value`` (NaN, inf), up to the policy it builds."""
    def run(tmp: Path) -> tuple[int, str]:
        import torch
        from hydra import compose, initialize_config_dir

        from eeslam import factory

        blob = torch.load(ROOT / src, weights_only=True)
        first = next(iter(blob[key]))
        blob[key][first] = blob[key][first].clone().fill_(value)
        torch.save(blob, tmp / "policy.pt")
        agent = "ddpg_bee" if "ddpg" in src else "d3qn_dopt"
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=[f"agent={agent}",
                                               f"agent.checkpoint={tmp / 'policy.pt'}"])
        factory.build_policy(cfg)
        return 0, ""
    return run


def _load(fn: str) -> Callable[[Path], Any]:
    def call(path: Path) -> Any:
        if fn == "ddpg":
            from eeslam.agents.checkpoint import load_policy
            return load_policy(path)
        if fn == "d3qn":
            from baselines.d3qn.checkpoint import load_qnet
            return load_qnet(path)
        from eeslam.training.safe_io import load_safe
        return load_safe(path)
    return call


def planted_pt(fn: str, fmt: str) -> Callable[[Path], tuple[int, str]]:
    def run(tmp: Path) -> tuple[int, str]:
        _load(fn)(_evil_pt(tmp / "planted.pt", tmp / "PWNED", format=fmt))
        return 0, ""
    return run


@cache
def _sb3_model(root: str) -> Path:
    """A tiny PPO model zip on the registered env (made once per session)."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    import eeslam.env  # noqa: F401 - registers the ids

    env = gym.make("eeslam/ActiveSlam-v0", max_episode_steps=16)
    model = PPO("MultiInputPolicy", env, n_steps=16, batch_size=16, n_epochs=1, seed=0)
    Path(root).mkdir(parents=True, exist_ok=True)
    model.save(Path(root) / "ppo.zip")
    return Path(root) / "ppo.zip"


def planted_sb3(entry_name: str, algo: str = "auto") -> Callable[[Path], tuple[int, str]]:
    """An SB3 zip whose ``data`` entry (or ``policy.pth``) holds a pickle that runs code."""
    def run(tmp: Path) -> tuple[int, str]:
        from eeslam.sb3.policy import load_model

        src = _sb3_model(str(tmp.parent / "shared_sb3"))
        dst = tmp / "planted.zip"
        evil = pickle.dumps(_Evil(tmp / "PWNED"))
        with zipfile.ZipFile(src) as zi, zipfile.ZipFile(dst, "w") as zo:
            for item in zi.infolist():
                data = zi.read(item.filename)
                if item.filename == "data" and entry_name != "policy.pth":
                    doc = json.loads(data)
                    doc[entry_name] = {":type:": "x",
                                       ":serialized:": base64.b64encode(evil).decode()}
                    data = json.dumps(doc).encode()
                if item.filename == entry_name:
                    buf = io.BytesIO()
                    _evil_pt(tmp / "p.pt", tmp / "PWNED")
                    buf.write((tmp / "p.pt").read_bytes())
                    data = buf.getvalue()
                zo.writestr(item, data)
        load_model(dst, algo)
        return 0, ""
    return run


def sb3_legit(tmp: Path) -> tuple[int, str]:
    """The model loads through the safe path and acts exactly as SB3's own load makes it."""
    from stable_baselines3 import PPO

    from eeslam.sb3.policy import load_model

    src = _sb3_model(str(tmp.parent / "shared_sb3"))
    ours, theirs = load_model(src), PPO.load(str(src), device="cpu")
    obs = theirs.observation_space.sample()
    same = np.allclose(ours.predict(obs, deterministic=True)[0],
                       theirs.predict(obs, deterministic=True)[0])
    return (0 if same else 1), f"same action: {same}"


def stored_config(tmp: Path) -> tuple[int, str]:
    """A run folder's ``config.yaml`` with a python tag is never executed (unknown settings)."""
    from eeslam.identity import stored_settings

    (tmp / "config.yaml").write_text(f"seed: {_yaml_exec(tmp / 'PWNED')}\n")
    if stored_settings(tmp / "config.yaml") is None:
        raise EeslamInputError(tmp / "config.yaml", "file", "unreadable settings")
    return 0, ""


def thresholds_tag(tmp: Path) -> tuple[int, str]:
    from eeslam.cli.check import load_thresholds

    (tmp / "t.yaml").write_text(f"experiments: {_yaml_exec(tmp / 'PWNED')}\n")
    load_thresholds(tmp / "t.yaml")
    return 0, ""


# ----------------------------------------------------------------------------- concurrency
def second_writer(tmp: Path) -> tuple[int, str]:
    """A run folder held by another process is refused at once (``RunBusy``), untouched."""
    import multiprocessing as mp

    from eeslam.recording import RunBusy, run_lock

    ctx = mp.get_context("fork")
    ready, release = ctx.Event(), ctx.Event()

    def hold() -> None:
        with run_lock(tmp / "run"):
            ready.set()
            release.wait(30)

    holder = ctx.Process(target=hold)
    holder.start()
    try:
        ready.wait(30)
        with run_lock(tmp / "run"):
            return 0, "second writer got the lock"
    except RunBusy as exc:
        return 2, str(exc)
    finally:
        release.set()
        holder.join(30)


def temp_names(tmp: Path) -> tuple[int, str]:
    """Two writers of one file get distinct temporary names (no interleaving)."""
    from eeslam.atomic import atomic_write_via

    seen: list[str] = []

    def outer(p: Path) -> None:
        seen.append(p.name)
        atomic_write_via(tmp / "f.png", lambda q: (seen.append(q.name), q.write_text("b")))
        p.write_text("a")

    atomic_write_via(tmp / "f.png", outer)
    distinct = len(set(seen)) == 2 and (tmp / "f.png").read_text() == "a"
    return (0 if distinct else 1), f"{len(set(seen))} distinct temporary names, whole file kept"


# ----------------------------------------------------------------------------- the table
R, T = "eeslam-run", "eeslam-train"
SB = "eeslam-slam-bench"
DDPG_PT = "eeslam/checkpoints/ddpg_bee/policy.pt"
D3QN_PT = "eeslam/checkpoints/d3qn_dopt/policy.pt"
NAN, INF = float("nan"), float("inf")


#: ``add(id, kind, how, what, needle, run)`` of :func:`_cases`.
Add = Callable[[str, str, str, str, Any, Callable[[Path], tuple[int, str]]], None]


def _config_top(add: Add) -> None:
    # --- config entry: top-level settings (issue's examples first)
    for ov, needle, kind in [
        ("seed=abc", "seed: got 'abc'", TRACE), ("seed=-1", "seed: got -1", TRACE),
        ("seed=1.5", "seed: got 1.5", SILENT), ("max_steps=-5", "max_steps: got -5", SILENT),
        ("torch_threads=0", "torch_threads: got 0", TRACE),
        ("method=ours", "Could not find 'method/ours'", SILENT),
        ("map_done_threshold=2", "map_done_threshold: got 2", SILENT),
        ("seed=true", "seed: got True", SILENT), ("max_steps=abc", "max_steps", TRACE),
        ("max_steps=nan", "max_steps", TRACE), ("map_done_threshold=0", "(0, 1]", SILENT),
        ("map_done_threshold=nan", "map_done_threshold", SILENT),
        ("torch_threads=1.5", "torch_threads", SILENT), ("progress=maybe", "true or false",
                                                         SILENT),
        ("experiment_name=../x", "experiment_name", SILENT),
        ("env=nope", "Could not find 'env/nope'", TRACE),
        ("nosuchkey=3", "Could not override 'nosuchkey'", TRACE),
        ("slam.resolution_m=1e-6", "Could not override 'slam.resolution_m'", TRACE),
        ("video_every_steps=0", "video_every_steps: got 0", TRACE),
        ("video_fps=0", "video_fps: got 0", SILENT),
        ("video_format=avi", "video_format: got 'avi'; allowed: one of mp4, gif", SILENT),
        ("max_steps=99999999999", "max_steps", SILENT),
        ("env.start=[1,2,nan]", "env.start[2]: got nan", SILENT),
    ]:
        add(f"run:{ov}", kind, R, ov, needle, entry("config", ov))


def _config_groups(add: Add) -> None:
    # --- config entry: group values
    for ovs, needle, kind in [
        (("slam=rbpf", "slam.particles.n_particles=0"), "slam.particles.n_particles: got 0",
         TRACE),
        (("slam=graph", "slam.submaps.resolution_m=1e-6"), "slam.submaps.resolution_m", TRACE),
        (("env.resolution_m=1e6",), "env.resolution_m: got 1000000.0", SILENT),
        (("env.resolution_m=0",), "env.resolution_m", TRACE),
        (("env.margin_m=-1",), "env.margin_m", SILENT),
        (("env.start_clearance_m=nan",), "env.start_clearance_m", SILENT),
        (("agent=ddpg_bee", "agent.train.num_envs=0"), "agent.train.num_envs: got 0", TRACE),
        (("slam=rbpf", "slam.map.hit_probability=1.0"), "slam.map.hit_probability", TRACE),
        (("slam=rbpf", "slam.likelihood.sigma_score_m=nan"),
         "slam.likelihood.sigma_score_m: got nan", SILENT),
        (("slam=rbpf", "slam.particles.n_particles=2.5"), "slam.particles.n_particles",
         SILENT),
        (("slam.mapping.p_hit=2",), "slam.mapping.p_hit", TRACE),
        (("sim.dt_s=inf",), "sim.dt_s: got inf", SILENT), (("sim.dt_s=0",), "sim.dt_s", TRACE),
        (("sim.n_beams=0",), "sim.n_beams", TRACE),
        (("sim.range_noise_std_m=-0.1",), "sim.range_noise_std_m", SILENT),
        (("agent=ddpg_bee", "agent.explore_threshold=1.5"), "agent.explore_threshold", SILENT),
        (("reward=bee", "reward.tau=1"), "reward.tau", SILENT),
        (("agent=d3qn_dopt", "agent.epsilon=-0.1"), "agent.epsilon", SILENT),
        (("agent=mc", "agent.speed_m_s=0"), "agent.speed_m_s", SILENT),
        (("agent=mc", "agent.n_laps=0"), "agent.n_laps", SILENT),
        (("-m", "seed=0,abc"), "seed: got 'abc'", TRACE),
        (("-m", "slam=rbpf", "slam.particles.n_particles=30,0"),
         "slam.particles.n_particles: got 0", TRACE),
    ]:
        add(f"run:{' '.join(ovs)}", kind, R, " ".join(ovs), needle, entry("config", *ovs))
    for ovs, needle in [
        (("agent.train.total_env_steps=-1",), "agent.train.total_env_steps: got -1"),
        (("agent.train.total_env_steps=0",), "agent.train.total_env_steps: got 0"),
        (("agent.train.num_envs=0",), "agent.train.num_envs: got 0"),
        (("agent.train.updates_per_env_step=-1",), "agent.train.updates_per_env_step"),
        (("agent.train.learning_starts=-5",), "agent.train.learning_starts"),
        (("agent.train.ddpg.gamma=2",), "agent.train.ddpg.gamma"),
        (("agent.train.wall_time_s=0",), "agent.train.wall_time_s"),
        (("agent.train.map_done_threshold=1.5",), "agent.train.map_done_threshold"),
        (("agent=d3qn_dopt", "agent.train.checkpoint_every_steps=0"),
         "agent.train.checkpoint_every_steps"),
        (("seed=abc",), "seed: got 'abc'"), (("agent=nope",), "Could not find 'agent/nope'"),
    ]:
        add(f"train:{' '.join(ovs)}", SILENT, T, " ".join(ovs), needle, entry("train", *ovs))
    for ovs in [(), ("seed=7",), ("max_steps=1",), ("map_done_threshold=1.0",),
                ("seed=4294967295",), ("slam=rbpf", "slam.particles.n_particles=1"),
                ("env.resolution_m=0.025",), ("slam=graph", "slam.submaps.resolution_m=0.1"),
                ("-m", "env=env1,env2", "method=FD,MC"), ("agent=ddpg_bee",), ("method=Ours",),
                ("video=true", "video_format=gif", "video_fps=5")]:
        add(f"run-ok:{' '.join(ovs)}", LEGIT, R, " ".join(ovs) or "(defaults)", None,
            entry("config", *ovs))
    for ovs in [(), ("agent=d3qn_dopt",), ("agent.train.total_env_steps=1",)]:
        add(f"train-ok:{' '.join(ovs)}", LEGIT, T, " ".join(ovs) or "(defaults)", None,
            entry("train", *ovs))


def experiment_sweep(values: str) -> Callable[[Path], tuple[int, str]]:
    """``eeslam-run -m +experiment=mine`` where ``mine`` sweeps ``seed: <values>``."""
    def run(tmp: Path) -> tuple[int, str]:
        (tmp / "experiment").mkdir()
        (tmp / "experiment" / "mine.yaml").write_text(
            f"# @package _global_\nexperiment_name: mine\nhydra:\n  sweeper:\n    params:\n"
            f"      seed: {values}\n      env: env1\n")
        return entry("config", "-m", f"hydra.searchpath=[file://{tmp}]", "+experiment=mine")(tmp)
    return run


def _built(add: Add) -> None:
    # --- an experiment file's own sweep (hydra.sweeper.params), checked before Hydra starts
    add("run:experiment sweeps seed 0,1.5", SILENT, f"{R} -m +experiment=FILE",
        "an experiment file sweeping seed: 0,1.5", "seed: got 1.5", experiment_sweep("0,1.5"))
    add("run-ok:experiment sweeps seed 0,1", LEGIT, f"{R} -m +experiment=FILE",
        "an experiment file sweeping seed: 0,1", None, experiment_sweep("0,1"))

    # --- values only the component can judge (checked when it is built)
    for ovs, needle, kind in [
        (("env=generated", "env.area_m2=1e9"), "env.area_m2: must lie in [20.0, 150.0]", SILENT),
        (("env.start=abc",), "start: expected a list of numbers", TRACE),
        (("env.start=[2,1,0]",), "inside a wall", SILENT),
        (("sim.collision_rule=nope",), "sim.collision_rule", SILENT),
        (("env_class=os.system",), "env_class: cannot import os.system", CODE),
        (("agent=ddpg_bee", "agent.obs.n_scan=7"), "net.n_scan: trained on 180", TRACE),
        (("reward=bee", "reward.heading_source=x"), "heading_source must be", SILENT),
    ]:
        add(f"build:{' '.join(ovs)}", kind, R, " ".join(ovs), needle, build(*ovs))
    add("build:defaults", LEGIT, R, "(defaults: env1, FD, oracle)", None, build())


def _worlds(add: Add) -> None:
    # --- worlds (env=map env.path=FILE)
    w = f"{R} env=map"
    add("map:1x1", SILENT, w, "a 1 x 1 map", "dimensions: 1 x 1 cells",
        map_world(_map_yaml(), n=1))
    add("map:res 1e6", SILENT, w, "resolution: 1e6 (YAML 1.2 float)", "resolution: got 1e+06",
        map_world(_map_yaml("1e6")))
    add("map:res 1000000.0", SILENT, w, "resolution: 1000000.0", "resolution: got 1e+06",
        map_world(_map_yaml("1000000.0")))
    add("map:res 5e-2", LEGIT, w, "resolution: 5e-2 (a valid map_server file)", None,
        map_world(_map_yaml("5e-2")))
    add("map:res 0.05", LEGIT, w, "resolution: 0.05", None, map_world(_map_yaml()))
    add("map:res .nan", SILENT, w, "resolution: .nan", "resolution: must be finite",
        map_world(_map_yaml(".nan")))
    add("map:res -0.05", SILENT, w, "resolution: -0.05", "resolution: must be > 0",
        map_world(_map_yaml("-0.05")))
    add("map:res 1e-4", SILENT, w, "resolution: 1e-4 (60 x 60 cells = 6 mm)",
        "resolution: got 0.0001", map_world(_map_yaml("1e-4")))
    add("map:not utf-8", TRACE, w, "YAML with a latin-1 byte", "cannot read YAML",
        map_world(b"image: r\xe9om.pgm\nresolution: 0.05\n"))
    add("map:all walls", SILENT, w, "a map with no free cell", "m.yaml",
        map_world(_map_yaml(), fill=0))
    add("map:python tag", CODE, w, "YAML with !!python/object/apply", "cannot read YAML",
        map_world(_map_yaml(extra=f"mode: {_yaml_exec(Path('MARKER'))}\n")))


def _logs(add: Add) -> None:
    # --- laser logs and eeslam-slam-bench
    add("bench:nan beam count", TRACE, SB, "CARMEN line with beam count nan", "line 1: bad beam",
        bench(_edit(0, 1, "nan")))
    add("bench:inf beam count", TRACE, SB, "beam count inf", "line 1: bad beam",
        bench(_edit(0, 1, "inf")))
    add("bench:2.5 beam count", SILENT, SB, "beam count 2.5", "line 3: bad beam",
        bench(_edit(2, 1, "2.5")))
    add("bench:nan range", SILENT, SB, "a NaN range", "line 2: non-finite",
        bench(_edit(1, 5, "nan")))
    add("bench:nan odometry", SILENT, SB, "odometry x = nan", "line 4: non-finite",
        bench(_edit(3, 95, "nan")))
    add("bench:single scan", TRACE, SB, "a single-scan log", "a run needs at least 2",
        bench(lambda ls: ls[:1]))
    add("bench:odometry 1e7", TRACE, SB, "odometry x of 1e7 (a PiB map)", "exceeds the limit",
        bench(lambda ls: _edit(11, 95, "1e7")(_edit(11, 92, "1e7")(ls))))
    add("bench:non-utf8", SILENT, SB, "a latin-1 byte in a number", "line 1: non-numeric",
        bench(None, raw=("\n".join(_flaser_lines())).encode().replace(b" 2.000", b" \xe9", 1)))
    add("bench:field count", SILENT, SB, "a line one field short", "line 5: FLASER with 90",
        bench(lambda ls: [*ls[:4], ls[4].rsplit(" ", 1)[0], *ls[5:]]))
    add("bench:beam mismatch", SILENT, SB, "a line of 45 beams among 90",
        "differs from the first scan's 90", bench(lambda ls: [*ls[:6], _flaser_lines(1, 45)[0]
                                                              .replace("100.000000", "103.2"),
                                                              *ls[6:]]))
    for args, needle in [
        (("--max-scans", "0"), "--max-scans: got '0'"), (("--max-scans", "-3"), "--max-scans"),
        (("--every", "0"), "--every: got '0'"), (("--resolution-m", "0"), "--resolution-m"),
        (("--margin-m", "nan"), "--margin-m: got 'nan'"), (("--margin-m", "-1"), "--margin-m"),
        (("--match-tolerance-s", "nan"), "--match-tolerance-s"),
        (("--seed", "1.5"), "--seed"), (("--param", "nope=1"), "nope: no such option"),
        (("--param", "submaps.resolution_m=1e-6"), "slam.submaps.resolution_m"),
        (("--param", "submaps.hit_probability=nan"), "slam.submaps.hit_probability"),
    ]:
        add(f"bench:{' '.join(args)}", TRACE if "resolution" in args[1] else SILENT, SB,
            " ".join(args), needle, bench(None, *args))
    add("bench:rbpf n_particles=0", TRACE, SB, "--backend rbpf --param particles.n_particles=0",
        "slam.particles.n_particles: got 0",
        bench(None, "--param", "particles.n_particles=0", backend="rbpf"))
    add("bench:--param python tag", CODE, SB, "--param with a !!python tag", "--param",
        bench(None, "--param", "loop_search.min_score=!!python/object/apply:os.system "
              "['touch MARKER']"))
    add("bench:skip bad first line", SILENT, f"{SB} --skip-bad-lines",
        "a bad first line (3 beams) must not set the beam count", None,
        bench_skips(lambda ls: ["FLASER 3 1 1 1 0 0 0 0 0 0 99.0 host 99.0", *ls], 1))
    add("bench:skip nan first line", SILENT, f"{SB} --skip-bad-lines",
        "a NaN first line is skipped alone", None, bench_skips(_edit(0, 5, "nan"), 1))
    add("bench:skip two bad lines", SILENT, f"{SB} --skip-bad-lines",
        "exactly the 2 bad lines are skipped", None,
        bench_skips(lambda ls: _edit(5, 1, "nan")(_edit(2, 7, "inf")(ls)), 2))
    add("bench:legit", LEGIT, SB, "the synthetic log as it is", None, bench(None))
    rd = "laser log reader"
    add("json:nan range", SILENT, rd, "JSON scan dump with a NaN literal", "entry 1.0",
        reader(_laser, _json_scans("[NaN, 2.0, 3.0]"), "s.json"))
    add("json:infinity x", SILENT, rd, "JSON x = Infinity", "entry 1.0",
        reader(_laser, _json_scans(x="Infinity"), "s.json"))
    add("json:not utf-8", TRACE, rd, "JSON scans with a 0xff byte", "not UTF-8",
        reader(_laser, b'\xff{"map": {}}', "s.json"))
    add("json:bad entry", TRACE, rd, "a scan entry that is a list", "entry 1.0",
        reader(_laser, b'{"map": {"1.0": [1, 2]}}', "s.json"))
    add("json:empty range", SILENT, rd, "range: []", "entry 1.0",
        reader(_laser, _json_scans("[]"), "s.json"))
    add("tum:nan", SILENT, "TUM reader", "a NaN x", "line 2: non-finite",
        reader(_tum, b"0 1 2 0 0 0 0 1\n1 nan 2 0 0 0 0 1\n", "t.tum"))
    add("tum:not utf-8", TRACE, "TUM reader", "a 0xff byte", "line 2: not UTF-8",
        reader(_tum, b"0 1 2 0 0 0 0 1\n1 \xff 2 0 0 0 0 1\n", "t.tum"))
    add("tum:columns", TRACE, "TUM reader", "7 columns", "line 1: expected 8",
        reader(_tum, b"0 1 2 0 0 0 1\n", "t.tum"))
    add("relations:nan", SILENT, "relations reader", "a NaN delta", "line 1: non-finite",
        reader(_relations_reader, b"1 2 nan 0 0 0 0 0\n", "r.txt"))


def _results(add: Add) -> None:
    # --- a finished folder with a bad metrics.json (check, score, tables)
    bad_metrics: list[tuple[str, bytes | Callable[[dict], dict], str]] = [
        ("not utf-8", b"\xff\xfe{", "metrics.json"), ("corrupt", b'{"run": {', "metrics.json"),
        ("not an object", b"[1, 2]", "metrics.json"),
        ("NaN", _set("run.final_completeness", NAN), "final_completeness"),
        ("Infinity", _set("completeness", INF), "completeness"),
    ]
    for cli in ("check", "score", "tables"):
        for name, content, needle in bad_metrics:
            if cli == "score" and name in ("NaN", "Infinity"):
                continue  # map scores do not read those numbers
            add(f"{cli}:metrics {name}", TRACE if "utf" in name or "corrupt" in name else
                SILENT, f"eeslam-{cli}", f"metrics.json {name} in a finished folder", needle,
                results(cli, content))
    add("score:legit", LEGIT, "eeslam-score", "a finished folder as written", None,
        results("score", lambda d: d))


def _checkpoints(add: Add) -> None:
    # --- checkpoints: non-finite weights, malformed files, planted pickles
    add("policy:ddpg nan", TRACE, f"{R} agent=ddpg_bee", "policy.pt with NaN actor weights",
        "non-finite", _policy_with("actor", DDPG_PT, NAN))
    add("policy:ddpg inf", SILENT, f"{R} agent=ddpg_bee", "policy.pt with inf actor weights",
        "non-finite", _policy_with("actor", DDPG_PT, INF))
    add("policy:d3qn nan", SILENT, f"{R} agent=d3qn_dopt", "policy.pt with NaN Q weights",
        "non-finite", _policy_with("q_net", D3QN_PT, NAN))
    add("policy:ddpg shipped", LEGIT, f"{R} agent=ddpg_bee", "the shipped policy.pt", None,
        _policy_with("actor", DDPG_PT, 0.0))
    for fn, fmt, label in [("ddpg", "eeslam-ddpg-policy", "DDPG policy.pt"),
                           ("d3qn", "eeslam-d3qn-v1", "D3QN policy.pt"),
                           ("state", "eeslam-train-state-v1", "resume checkpoint.pt")]:
        add(f"pickle:{fn}", CODE, label, f"{label} holding a __reduce__ payload",
            "planted.pt", planted_pt(fn, fmt))
        add(f"garbage:{fn}", TRACE, label, f"{label} of random bytes", "planted.pt",
            reader(_load(fn), bytes(range(256)) * 4, "planted.pt"))
    for entry_name in ("observation_space", "policy_class", "lr_schedule", "policy.pth"):
        add(f"pickle:sb3 {entry_name}", CODE, f"{R} agent=sb3",
            f"SB3 zip with a payload in {entry_name}",
            None if entry_name == "lr_schedule" else "planted.zip",
            planted_sb3(entry_name))
    add("pickle:sb3 policy_class algo=ppo", CODE, f"{R} agent=sb3 agent.algo=ppo",
        "SB3 zip with a payload in policy_class, algorithm given", "data.policy_class",
        planted_sb3("policy_class", "ppo"))
    add("sb3:legit", LEGIT, f"{R} agent=sb3", "an SB3 PPO zip acts as SB3's own load", None,
        sb3_legit)
    add("pickle:thresholds", CODE, "eeslam-check --thresholds",
        "thresholds YAML with a !!python tag", "cannot read", thresholds_tag)
    add("pickle:config.yaml", CODE, "run folder reuse", "config.yaml with a !!python tag",
        "unreadable settings", stored_config)


def _other_clis(add: Add) -> None:
    # --- other CLIs' arguments and files
    def cli(mod: str, *argv: str) -> Callable[[Path], tuple[int, str]]:
        def run(tmp: Path) -> tuple[int, str]:
            import importlib

            main = importlib.import_module(mod).main
            return _main(main, [a.replace("TMP", str(tmp)) for a in argv])
        return run

    add("tables:--convention nope", TRACE, "eeslam-tables", "an unknown --convention",
        "argument --convention", cli("eeslam.cli.tables", "TMP", "--convention", "nope"))
    add("check:no folder", TRACE, "eeslam-check", "a results folder that does not exist",
        "no such folder", cli("eeslam.cli.check", "TMP/nope"))
    add("make_tables:--seeds 0", SILENT, "make tables", "SEEDS=0", "--seeds: got '0'",
        cli("eeslam.make_tables", "--seeds", "0"))
    add("make_tables:--workers -1", SILENT, "make tables", "WORKERS=-1", "--workers",
        cli("eeslam.make_tables", "--workers", "-1"))

    def thresholds(text: str) -> Callable[[Path], tuple[int, str]]:
        def run(tmp: Path) -> tuple[int, str]:
            from eeslam.cli.check import load_thresholds

            (tmp / "t.yaml").write_text(text)
            load_thresholds(tmp / "t.yaml")
            return 0, ""
        return run

    add("thresholds:1e-3", LEGIT, "eeslam-check --thresholds", "a bound written max: 1e-3",
        None, thresholds("experiments: {ci: {'*': {'*': {ate_rmse_m: {max: 1e-3}}}}}\n"))
    add("thresholds:.inf", SILENT, "eeslam-check --thresholds", "a bound of .inf",
        "not a finite number", thresholds("experiments: {ci: {'*': {'*': {x: {max: .inf}}}}}\n"))

    def train_log(tmp: Path) -> tuple[int, str]:
        from eeslam.training.logger import LOG_FIELDS, _truncate

        (tmp / "train_log.csv").write_bytes(b"global_step,episode\n1,\xff\xfe\n")
        _truncate(tmp / "train_log.csv", LOG_FIELDS, 5)
        return 0, ""

    add("train_log:not utf-8", TRACE, "eeslam-train (resume)",
        "a train_log.csv with non-UTF-8 bytes", "not a readable CSV log", train_log)


def _concurrency(add: Add) -> None:
    # --- concurrency
    add("lock:second writer", CONC, R, "a second writer of a running run folder",
        "another process is running this run", second_writer)
    add("temp:unique names", CONC, "figures / TUM writers",
        "two writers of one file at once", None, temp_names)


def _cases() -> list[Case]:
    c: list[Case] = []

    def add(id_: str, kind: str, how: str, what: str, needle: str | None,
            run: Callable[[Path], tuple[int, str]]) -> None:
        c.append(Case(id_, kind, how, what, needle, run))

    for section in (_config_top, _config_groups, _built, _worlds, _logs, _results,
                    _checkpoints, _other_clis, _concurrency):
        section(add)
    return c


CASES: list[Case] = _cases()
