"""Reading a Stable-Baselines3 zip without running code from it.

``BaseAlgorithm.load`` unpickles (cloudpickle) every ``":serialized:"`` entry of the zip's
``data`` JSON, so a planted model file runs arbitrary code when it is loaded. We pass SB3 those
entries ourselves (its ``custom_objects``), so SB3 never unpickles anything:

* learning-rate and clip schedules (``lr_schedule``, ``clip_range``, ...) are closures, which
  only a code-building pickle can carry; an evaluated model never uses them, so they are
  replaced by constants;
* every other entry (``policy_class``, ``observation_space``, ``action_space``,
  ``policy_kwargs`` with its features extractor, ...) is unpickled by :class:`_Unpickler`,
  which resolves only an allow-list of classes (SB3 policies, layers and buffers, Gymnasium
  spaces, torch activations, ``eeslam.sb3``, NumPy's array and RNG reconstructors, plain
  builtin types); anything else — a function such as ``os.system``, a class pickled by value —
  is refused with :class:`~eeslam.errors.EeslamInputError` naming the file and the entry.

The weights themselves (``policy.pth``) SB3 reads with ``torch.load(weights_only=True)``.
"""

from __future__ import annotations

import base64
import binascii
import io
import json
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError

#: Entries that hold schedules (callables built from code): replaced by constants.
SCHEDULE_KEYS = ("lr_schedule", "learning_rate", "clip_range", "clip_range_vf",
                 "exploration_schedule", "ent_coef_schedule")

#: Modules whose *classes* a model file may name (by reference, never by value).
CLASS_MODULES = ("stable_baselines3.common.policies", "stable_baselines3.common.torch_layers",
                 "stable_baselines3.common.buffers", "stable_baselines3.common.distributions",
                 "stable_baselines3.common.type_aliases", "stable_baselines3.common.noise",
                 "gymnasium.spaces",
                 "torch.nn.modules.activation", "eeslam.sb3")
#: ``stable_baselines3.<algo>.policies`` of every algorithm.
ALGO_POLICY_MODULES = tuple(f"stable_baselines3.{a}.policies"
                            for a in ("ppo", "a2c", "sac", "td3", "ddpg", "dqn"))
#: Functions a NumPy array, dtype or random generator is rebuilt with.
NUMPY_CALLABLES = {
    ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
    ("numpy.core.numeric", "_frombuffer"), ("numpy._core.numeric", "_frombuffer"),
    ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy.random._pickle", "__generator_ctor"), ("numpy.random._pickle", "__bit_generator_ctor"),
    ("numpy.random._pickle", "__randomstate_ctor"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    ("numpy.random.bit_generator", "SeedSequence"),
}
BIT_GENERATORS = {"PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64", "Generator",
                  "RandomState"}
BUILTIN_TYPES = {"dict", "list", "tuple", "set", "frozenset", "int", "float", "complex", "bool",
                 "str", "bytes", "bytearray", "slice", "range", "NoneType"}


class _Refused(Exception):
    """A pickle names something outside the allow-list."""


def _allowed_module(module: str) -> bool:
    return any(module == m or module.startswith(m + ".")
               for m in CLASS_MODULES + ALGO_POLICY_MODULES)


class _Unpickler(pickle.Unpickler):
    """Resolves only the allow-listed names (module docstring)."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in NUMPY_CALLABLES or (module == "builtins" and name in BUILTIN_TYPES):
            return super().find_class(module, name)
        if module == "collections" and name in ("OrderedDict", "deque"):
            return super().find_class(module, name)
        if module.startswith("numpy") and name.endswith("DType"):  # numpy.dtypes.Float32DType
            return super().find_class(module, name)
        if module.startswith("numpy.random.") and name in BIT_GENERATORS:
            return super().find_class(module, name)
        if module == "numpy":  # scalar types (numpy.float32)
            obj = super().find_class(module, name)
            if isinstance(obj, type) and issubclass(obj, np.generic):
                return obj
        if _allowed_module(module):
            obj = super().find_class(module, name)
            if isinstance(obj, type):  # classes only: no function is callable from a file
                return obj
        raise _Refused(f"{module}.{name}")


class _Constant:
    """A schedule that returns ``value`` whatever the progress (evaluation needs none)."""

    def __init__(self, value: float) -> None:
        self.value = value

    def __call__(self, progress_remaining: float) -> float:
        del progress_remaining
        return self.value


def _restricted_loads(blob: bytes) -> Any:
    return _Unpickler(io.BytesIO(blob)).load()


def safe_custom_objects(path: Path) -> dict[str, Any]:
    """SB3 ``custom_objects`` that replace every pickled entry of ``path``'s ``data``.

    Raises
    ------
    EeslamInputError
        The zip has no readable ``data`` JSON, or an entry names anything outside the
        allow-list (field ``data.<entry>``).
    """
    try:
        with zipfile.ZipFile(path) as zf:
            doc = json.loads(zf.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise EeslamInputError(path, "data", f"not a Stable-Baselines3 model zip ({exc})") from None
    if not isinstance(doc, dict):
        raise EeslamInputError(path, "data", "not a JSON object")
    out: dict[str, Any] = {}
    for key, item in doc.items():
        if not (isinstance(item, dict) and ":serialized:" in item):
            continue
        if key in SCHEDULE_KEYS:
            out[key] = 0.0 if key == "learning_rate" else _Constant(0.0)
            continue
        try:
            out[key] = _restricted_loads(base64.b64decode(str(item[":serialized:"]).encode()))
        except _Refused as exc:
            raise EeslamInputError(path, f"data.{key}", f"refers to {exc}, which a model file "
                                   "may not name (it could run code)") from None
        except (pickle.UnpicklingError, binascii.Error, EOFError, ValueError, TypeError,
                AttributeError, ImportError, IndexError) as exc:
            raise EeslamInputError(path, f"data.{key}", f"unreadable ({exc})"[:200]) from None
    return out
