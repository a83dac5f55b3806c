"""eeslam: an open, Python-only harness for the Active SLAM results of Zhao & Hwang (2024).

Data flows one way::

    world -> sim -> slam -> env -> agents | baselines -> rollout -> recording -> metrics -> tables
"""

__version__ = "0.1.0"

# Importing eeslam registers the Gymnasium ids (eeslam/ActiveSlam-v0 and its variants).
import eeslam.env  # noqa: E402,F401
