"""Stable-Baselines3 interop: a features extractor for the map + scan observation
(:mod:`eeslam.sb3.extractor`) and an SB3 model as a harness :class:`~eeslam.policy.Policy`
(:mod:`eeslam.sb3.policy`, ``eeslam-run agent=sb3 agent.path=model.zip``). Needs the ``sb3``
extra (``pip install eeslam[sb3]``)."""
