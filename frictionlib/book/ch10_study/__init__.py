"""The study of plausible setups (issue 15, chapter 10): the paper's verdicts across the setups it leaves open.

Modules: :mod:`.space` (the setup space of ``data/study_space.json``: load,
validate, the Saltelli design on a Sobol sequence), :mod:`.evaluate` (one chunk
of setups = one batched tuning over the admissible gains and one batched
evaluation, every force saturated at the actuator's limit), :mod:`.claims` (each
scorecard claim's three-valued verdict per setup, by
:mod:`frictionlib.book.scorecard`'s rules), :mod:`.store` (records keyed by a
hash of the setup and the code version; resume), :mod:`.engine`
(dask.distributed: a LocalCluster by default, or a scheduler address),
:mod:`.analysis` (shares with intervals, Sobol indices, where a claim holds),
:mod:`.inverse` (the inverse search and its candidates re-evaluated on the
book's protocol), :mod:`.validation` (the shortcuts checked on a subset),
:mod:`.report` (the products), :mod:`.numbers` (what the chapter quotes). ``python -m frictionlib.book.ch10_study`` (``make
study``) runs the full study into ``data/study/``.
"""

__all__ = ["CODE_VERSION"]
#: bump when the evaluation's code changes what a record holds: every stored record is then recomputed
CODE_VERSION = "study-2"
