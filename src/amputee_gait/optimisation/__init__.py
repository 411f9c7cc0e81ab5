"""Scripted, resumable, parallel optimisation jobs (normal-gait gains, prosthesis designs).

A job file (TOML, :mod:`.jobs`) names a problem ``kind``; the kind's module
(:mod:`.normal`, :mod:`.prosthesis`, the test problem :mod:`.analytic`) turns its
sections into a :class:`~.problem.Problem`: the free parameters with their
bounds and a picklable cost. :mod:`.search` runs
SciPy's differential evolution and then a local refinement over it, evaluating
through one map interface (:mod:`.parallel`: serial, process pool, Dask) behind a
durable, replayable log (:mod:`.evaluation_log`, :mod:`.evaluator`).

This ``__init__`` imports nothing on purpose: worker processes unpickle a
problem by importing only its own module.
"""
