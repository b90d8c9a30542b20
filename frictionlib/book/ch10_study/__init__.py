"""The study of plausible setups (issue 15, chapter 10): the paper's verdicts across the setups it leaves open.

Modules: :mod:`.space` (the setup space of ``data/study_space.json``: load,
validate, Sobol sample), :mod:`.evaluate` (one chunk of setups = one batched
tuning and one batched evaluation), :mod:`.claims` (each scorecard claim as
holds / does not per setup, by :mod:`frictionlib.book.scorecard`'s rules),
:mod:`.store` (records keyed by a hash of the setup and the code version;
resume), :mod:`.engine` (dask.distributed: a LocalCluster by default, or a
scheduler address), :mod:`.analysis` (shares with intervals, variance-based
sensitivity, the inverse search). ``python -m frictionlib.book.ch10_study`` (``make
study``) runs the full study into ``data/study/``.
"""

__all__ = ["CODE_VERSION"]
#: bump when the evaluation's code changes what a record holds: every stored record is then recomputed
CODE_VERSION = "study-2"
