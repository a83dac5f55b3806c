"""Train a Stable-Baselines3 agent (TD3, SAC or PPO) on ``eeslam/ActiveSlam-*``.

    pip install 'eeslam[sb3]'
    python examples/train_sb3.py --algo td3 --steps 50000 --out results/sb3/td3.zip
    eeslam-run agent=sb3 agent.path=results/sb3/td3.zip env=env1 slam=oracle

The map crop goes through :class:`eeslam.sb3.extractor.MapScanExtractor` (a small CNN), not SB3's
flattening default. ``--env-id`` picks a registered variant (default: Env-1, ground-truth-pose
mapping, BEE reward, C = 1000 steps); ``--reward`` another reward config by name.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.noise import NormalActionNoise

import eeslam  # noqa: F401  (registers the eeslam/ ids)
from eeslam.sb3.extractor import MapScanExtractor

ALGOS = {"td3": TD3, "sac": SAC, "ppo": PPO}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", choices=sorted(ALGOS), default="td3")
    p.add_argument("--steps", type=int, default=50_000, help="environment steps")
    p.add_argument("--env-id", default="eeslam/ActiveSlam-Env1-Oracle-v0")
    p.add_argument("--reward", default="bee", help="a conf/reward/ name")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("results/sb3/model.zip"))
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads (more: slower here)")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)

    env = gym.make(args.env_id, reward=args.reward)
    kwargs: dict = {"policy_kwargs": {"features_extractor_class": MapScanExtractor},
                    "seed": args.seed, "device": "cpu", "verbose": 0}
    if args.algo == "ppo":
        kwargs.update(n_steps=min(2048, max(64, args.steps // 4)), batch_size=64, n_epochs=4)
    else:
        kwargs.update(buffer_size=min(200_000, args.steps), batch_size=64,
                      learning_starts=min(1000, args.steps // 4))
        if args.algo == "td3":
            kwargs["action_noise"] = NormalActionNoise(np.zeros(2), 0.2 * np.ones(2))
    model = ALGOS[args.algo]("MultiInputPolicy", env, **kwargs)
    model.learn(total_timesteps=args.steps)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    part = args.out.with_name(f".{args.out.stem}.part.zip")
    model.save(part)  # written under a temporary name, then moved: never a half-written zip
    os.replace(part, args.out)
    print(f"saved {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
