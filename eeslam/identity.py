"""A run's identity is its resolved settings.

A run folder (``eeslam-run``) or a training folder (``eeslam-train``) stores the resolved config
that made it (``config.yaml``). Two requests are the *same run* iff their **settings** — the
resolved config less the keys that cannot change a result (where the output goes, progress bars,
figures) — are equal. :func:`settings_of` extracts them, :func:`settings_key` hashes them (a short
stable hex key used in folder names), :func:`settings_diff` names the dotted keys in which two
differ (for the one-line refusal of a resume with other settings).

Pure functions over plain containers; no I/O beyond reading a stored ``config.yaml``.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf

#: Top-level keys of ``conf/config.yaml`` / ``conf/train.yaml`` that never change a result:
#: where results go, how progress is shown, whether a figure is drawn, re-run switches.
PRESENTATION_KEYS: frozenset[str] = frozenset({
    "hydra", "results_root", "experiment_name", "experiment", "run_dir", "progress", "figure",
    "force", "video", "video_every_steps", "video_fps", "video_format",
})
#: Length of the hex key (40 bits: collisions are negligible among one folder's runs).
KEY_LENGTH = 10


def _plain(value: Any) -> Any:
    """Plain-JSON form of a resolved config value (floats kept exactly, non-finite as text)."""
    if OmegaConf.is_config(value):
        value = OmegaConf.to_container(value, resolve=True)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    return value


def settings_of(cfg: DictConfig | Mapping[str, Any],
                ignore: Iterable[str] = PRESENTATION_KEYS) -> dict[str, Any]:
    """The result-relevant settings of a config: resolved, plain, without ``ignore`` keys
    (top-level names, or dotted paths such as ``agent.train.total_env_steps``)."""
    if isinstance(cfg, DictConfig):
        container = OmegaConf.to_container(cfg, resolve=True)
    else:
        container = dict(cfg)
    assert isinstance(container, dict)
    out = _plain(container)
    for key in ignore:
        _drop(out, key.split("."))
    return out


def _drop(node: Any, parts: list[str]) -> None:
    if not isinstance(node, dict):
        return
    if len(parts) == 1:
        node.pop(parts[0], None)
    elif parts[0] in node:
        _drop(node[parts[0]], parts[1:])


def settings_key(settings: Mapping[str, Any]) -> str:
    """A stable short hex key of ``settings`` (SHA-256 of the canonical JSON)."""
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:KEY_LENGTH]


def settings_diff(stored: Any, requested: Any, prefix: str = "") -> list[str]:
    """Dotted keys whose values differ between two settings trees (sorted; a key present in one
    only counts as different)."""
    if isinstance(stored, Mapping) and isinstance(requested, Mapping):
        keys = sorted(set(stored) | set(requested), key=str)
        out: list[str] = []
        for k in keys:
            path = f"{prefix}.{k}" if prefix else str(k)
            if k not in stored or k not in requested:
                out.append(path)
            else:
                out.extend(settings_diff(stored[k], requested[k], path))
        return out
    return [] if stored == requested else [prefix or "<root>"]


def stored_settings(config_yaml: Path, ignore: Iterable[str] = PRESENTATION_KEYS
                    ) -> dict[str, Any] | None:
    """The settings of a stored ``config.yaml`` (plain YAML, no tags executed); ``None`` when
    the file is missing or unreadable (a folder of unknown settings is never reused)."""
    try:
        doc = yaml.safe_load(config_yaml.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None
    if not isinstance(doc, dict):
        return None
    return settings_of(doc, ignore)


def describe_diff(keys: list[str], limit: int = 6) -> str:
    """``"a.b, c (and 3 more)"`` for a one-line message."""
    head = ", ".join(keys[:limit])
    return head + (f" (and {len(keys) - limit} more)" if len(keys) > limit else "")


# ----------------------------------------------------------------------------- run folders
#: Overrides that name a run's place rather than a variant (the env/method/seed levels of the
#: folder, the experiment) and so stay out of the readable variant name.
PLACE_KEYS: frozenset[str] = frozenset({"env", "method", "seed", "experiment", "+experiment",
                                        "experiment_name", "results_root"})
#: Longest readable part of a variant folder name (the key after it keeps it unique).
LABEL_MAX_CHARS = 64
_UNSAFE = str.maketrans({"/": "_", "\\": "_", " ": "", "'": "", '"': "", "\n": ""})


def variant_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The settings that name a *variant*: everything but the seed (seeds of one variant are
    the samples of one table row)."""
    return {k: v for k, v in settings.items() if k != "seed"}


def row_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    """The settings that make a *table row*: everything but the seed and the world (the same
    method with the same settings in Env-1 and Env-2 is one row of the tables)."""
    return {k: v for k, v in settings.items() if k not in ("seed", "env")}


def variant_label(overrides: Iterable[str]) -> str:
    """A readable name from command-line overrides (Hydra's ``override_dirname`` idea): the
    overrides that are neither a place key nor presentation, sorted, joined by ``,``."""
    keep = []
    for ov in overrides:
        key = ov.split("=", 1)[0].lstrip("+~")
        if key in PLACE_KEYS or ov.split("=", 1)[0] in PLACE_KEYS or key in PRESENTATION_KEYS \
                or key.split(".", 1)[0] in PRESENTATION_KEYS:
            continue
        keep.append(ov)
    return ",".join(sorted(keep))


def variant_name(settings: Mapping[str, Any], label: str = "") -> str:
    """The variant folder name: ``<label>,<key>`` (``<key>`` alone without a label), where
    ``key`` is :func:`settings_key` of :func:`variant_settings`."""
    key = settings_key(variant_settings(settings))
    safe = label.translate(_UNSAFE)[:LABEL_MAX_CHARS]
    return f"{safe},{key}" if safe else key


def _variant_resolver(label: str = "", *, _root_: DictConfig) -> str:
    """``${eeslam_variant:${hydra:job.override_dirname}}`` in ``hydra.run.dir`` / ``sweep.subdir``:
    the variant folder name of the job's own config (the ``hydra`` node left out)."""
    plain = {}
    for key in _root_:
        if str(key) in PRESENTATION_KEYS:
            continue
        node = _root_[key]
        plain[str(key)] = (OmegaConf.to_container(node, resolve=True)
                           if OmegaConf.is_config(node) else node)
    overrides = [o for o in str(label or "").split(",") if o]
    return variant_name(settings_of(plain), variant_label(overrides))


OmegaConf.register_new_resolver("eeslam_variant", _variant_resolver, replace=True)
