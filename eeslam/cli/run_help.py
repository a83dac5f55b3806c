"""``eeslam-run --help``: a short, described help read from the config tree alone (no Hydra, no
torch), so that it prints at once. ``--hydra-help`` and ``--cfg job`` still reach Hydra.
"""

from __future__ import annotations

import re
from pathlib import Path

_KEY = re.compile(r"^([a-z_]+):\s*([^#]*?)\s*(?:#\s*(.*))?$")

USAGE = """\
usage: eeslam-run [-m] [key=value ...] [group=option ...]

One episode of Active SLAM (or, with -m, a Hydra multirun of them) written to a run folder
results/<experiment>/<env>/<method>/<variant>/seed=<k> (config, trajectories in TUM, map PGM,
steps.csv, metrics.json, a figure; episode.mp4 with video=true).

examples:
  eeslam-run env=env2 method=FD                    the paper's FD baseline in Env-2
  eeslam-run method=Ours slam=oracle video=true    ground-truth mapping, with a video
  eeslam-run agent=sb3 agent.path=model.zip        a Stable-Baselines3 model (examples/train_sb3.py)
  eeslam-run -m +experiment=paper seed=0,1,2       the paper's protocol, scored at the end
"""


def groups(conf_dir: Path) -> dict[str, list[str]]:
    """Config group -> its option names (YAML stems), for the groups that have options."""
    out = {}
    for d in sorted(p for p in conf_dir.iterdir() if p.is_dir() and p.name != "hydra"):
        names = sorted(p.stem for p in d.glob("*.yaml"))
        if names:
            out[d.name] = names
    return out


def top_level_keys(config_yaml: Path) -> list[tuple[str, str, str]]:
    """``(key, default, comment)`` of the top-level scalar keys of ``config.yaml``."""
    out = []
    for line in config_yaml.read_text(encoding="utf-8").splitlines():
        if line.startswith("hydra:"):
            break
        m = _KEY.match(line)
        if m and m.group(2):
            out.append((m.group(1), m.group(2), m.group(3) or ""))
    return out


def help_text(conf_dir: Path) -> str:
    """The whole help text."""
    lines = [USAGE, "config groups (group=option):"]
    lines += [f"  {g:<11} {', '.join(names)}" for g, names in groups(conf_dir).items()]
    lines += ["", "settings (key=value; default, meaning):"]
    for key, default, comment in top_level_keys(conf_dir / "config.yaml"):
        lines.append(f"  {key + '=' + default:<28} {comment}")
    lines += ["", "Every group's own keys are described in conf/<group>/<option>.yaml;",
              "`eeslam-run [overrides] --cfg job` prints the composed config, `--hydra-help`",
              "Hydra's options. Bad input exits 2 with a one-line message."]
    return "\n".join(lines) + "\n"
