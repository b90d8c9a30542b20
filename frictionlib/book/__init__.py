"""The book's machinery: everything that knows about the chapters, built on the library :mod:`frictionlib`.

The library (friction models, plant, loop, controllers, estimators, references, metrics, identification,
datasets) never imports from here. This package holds:

- :mod:`.config` (:class:`~frictionlib.book.config.BookConfig`, the explicit configuration read from
  ``data/``), :mod:`.results` (the derived results), :mod:`.pipeline` (the steps that produce them);
- :mod:`.plants` (the plant table: which friction model the book's mass slides on) and :mod:`.schemes`
  (the compared controllers, one vocabulary), :mod:`.loop` (the book's one closed loop);
- :mod:`.scorecard`, :mod:`.display`, :mod:`.plotting`, :mod:`.style` (what the reader sees);
- one package per chapter, named after its notebook: ``chapters/03_smc_tuning.ipynb`` ->
  :mod:`frictionlib.book.ch03_smc_tuning` (its experiments, its pipeline steps, its figures);
  chapter 10's study is :mod:`frictionlib.book.ch10_study` (``python -m frictionlib.book.ch10_study``).
"""

__all__ = []
