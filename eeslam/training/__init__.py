"""One training harness for the learned agents (DDPG + BEE and DDS's D3QN).

The way Stable-Baselines3 shares ``common/``: :mod:`~eeslam.training.harness` owns the run
folder, the config check on resume, the logger, atomic checkpoints with exact resume, periodic
deterministic validation and shipping; an algorithm (:class:`~eeslam.training.algorithm.Algorithm`)
supplies only how it acts, what it stores and its update step. Both agents read the same knobs
(:class:`~eeslam.training.knobs.TrainKnobs`). Every file the harness writes or reads holds
tensors and plain values only and is loaded with ``torch.load(weights_only=True)``.
"""
