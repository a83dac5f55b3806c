"""The Gymnasium environment ``eeslam/ActiveSlam-v0`` and its variants (see
:mod:`eeslam.env.registration`), with plug-in mapping, reward and rendering."""

from eeslam.env.registration import ENV_ID, register_all

register_all()

__all__ = ["ENV_ID"]
