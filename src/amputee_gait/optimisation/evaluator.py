"""The objective the optimisers see: cache lookup, then the parallel map, then the durable log.

Differential evolution hands it a whole generation at a time (through its
``workers`` hook); the local refinement calls it one point at a time. Either
way a parameter vector already in the log is answered from it without running
anything, which is what makes ``--resume`` replay a killed job exactly.

A batch smaller than the map's workers (the local refinement's single points)
of a problem whose evaluation is several independent walks (``parts``) is run
walk by walk, side by side, then combined: the same evaluation, sooner. Why:
the prosthesis jobs' Nelder-Mead walks ran one at a time, two thirds of each
job; one walking hydraulic design is its walk (0.28 s), four pushed walks
(1.13 s) and an RK4 walk (2.65 s). Run together they end with the RK4 walk; a
design that falls unpushed then waits for walks it does not need.
"""

from __future__ import annotations

import math
from contextlib import closing
from functools import partial

import numpy as np

from .evaluation_log import EvaluationLog, vector_key
from .parallel import EvaluationMap, SchedulerLostError
from .problem import Evaluation, Problem, evaluate_part_timed, evaluate_timed


class EvaluationError(RuntimeError):
    """An evaluation failed (its cost raised, or was not finite); the job stops, its log intact.

    A RuntimeError on purpose: SciPy's differential evolution re-raises a
    ValueError or TypeError from its map as an unrelated complaint about the map.
    """


class Progress:
    """A tqdm bar over evaluations (quiet off a terminal) showing the phase and best cost."""

    def __init__(self, total: int, enabled: bool):
        from tqdm import tqdm

        self.bar = tqdm(total=total, unit="eval", disable=None if enabled else True, dynamic_ncols=True)
        self.phase = ""
        self.best = math.inf

    def advance(self, n: int, costs) -> None:
        self.best = min([self.best, *costs])
        self.bar.set_postfix_str(f"{self.phase}, best {self.best:.4g}", refresh=False)
        self.bar.update(n)

    def close(self) -> None:
        self.bar.close()


class CachedEvaluator:
    """Evaluate parameter vectors of ``problem`` through ``evaluation_map``, logging each as it finishes.

    Attributes:
        calls: evaluations the optimisers asked for (cached or not).
        n_run: evaluations actually run by this process's job (not answered by the log).
    """

    def __init__(self, problem: Problem, evaluation_map: EvaluationMap, log: EvaluationLog, progress: Progress):
        self.problem = problem
        self.evaluation_map = evaluation_map
        self.log = log
        self.progress = progress
        self.calls = 0
        self.n_run = 0

    def __call__(self, x) -> float:
        """The scalar objective (used by ``scipy.optimize.minimize``)."""
        return self.evaluate_batch([x])[0]

    def map(self, func, candidates) -> list[float]:
        """Differential evolution's ``workers`` hook: ``workers(func, candidates)``.

        ``func`` is SciPy's wrapper around this very evaluator; the whole batch is
        evaluated here instead, so the cache, the log and the parallel map see
        the generation at once.
        """
        return self.evaluate_batch(list(candidates))

    def evaluate_batch(self, candidates: list) -> list[float]:
        xs = [np.array(x, dtype=np.float64) for x in candidates]
        keys = [vector_key(x) for x in xs]
        self.calls += len(xs)
        cached = [self.log.get(k).cost for k in keys if self.log.get(k) is not None]
        self.progress.advance(len(cached), cached)
        # Each distinct vector not in the log is run once, even if a batch repeats it.
        todo = {}
        for key, x in zip(keys, xs):
            if self.log.get(key) is None:
                todo.setdefault(key, x)
        if todo and len(todo) < getattr(self.evaluation_map, "workers", 1) and hasattr(self.problem, "parts"):
            finished = self._by_parts(list(todo.values()))
        else:
            finished = self._whole(list(todo.values()))
        with closing(finished):  # on an error, the walks not started are cancelled
            for x, evaluation in finished:
                if not math.isfinite(evaluation.cost):
                    raise EvaluationError(f"the cost at x = {x.tolist()} is {evaluation.cost}: a problem's cost "
                                          "must be finite (penalise a failed evaluation instead)")
                self.log.append(x, evaluation)
                self.n_run += 1
                self.progress.advance(1, [evaluation.cost])
        self.progress.advance(len(xs) - len(cached) - len(todo), [])  # repeats within the batch
        return [self.log.get(k).cost for k in keys]

    def _whole(self, xs: list):
        """Yield (x, evaluation) of each of ``xs``, one task each, as they finish."""
        for i, evaluation in self._run(partial(evaluate_timed, self.problem), xs):
            yield xs[i], evaluation

    def _by_parts(self, xs: list):
        """Yield (x, evaluation) of each of ``xs``, its walks run side by side, as each one's last walk finishes."""
        items, owner = [], []  # (x, walk name) of every walk, and the index of its x
        for i, x in enumerate(xs):
            for name in self.problem.parts(x):
                items.append((x, name))
                owner.append(i)
        results: list[dict] = [{} for _ in xs]
        times = [0.0] * len(xs)  # the evaluation's compute time: its walks' sum
        remaining = [owner.count(i) for i in range(len(xs))]
        for i, x in enumerate(xs):
            if remaining[i] == 0:  # a design the problem refuses has no walk to run
                yield x, self.problem.combine(x, {})
        for k, (result, seconds) in self._run(partial(evaluate_part_timed, self.problem), items):
            i = owner[k]
            results[i][items[k][1]] = result
            times[i] += seconds
            remaining[i] -= 1
            if remaining[i] == 0:
                evaluation = self.problem.combine(xs[i], results[i])
                yield xs[i], Evaluation(evaluation.cost, evaluation.metrics, wall_time_s=times[i])

    def _run(self, task, items: list):
        """The map's ``(i, task(items[i]))`` as they finish; an item's error stops the batch, the log intact."""
        results = self.evaluation_map.imap_unordered(task, items)
        with closing(results):  # on an error, closing the generator cancels the evaluations not started
            while True:
                try:
                    yield next(results)
                except StopIteration:
                    return
                except SchedulerLostError:
                    raise  # not the evaluation's fault: the command reports it with how to resume
                except Exception as exc:
                    raise EvaluationError(f"an evaluation failed: {exc!r}; the finished ones are in {self.log.path}, "
                                          "so --resume continues once the cause is fixed") from exc

    def evaluation(self, x) -> Evaluation:
        """The logged evaluation of ``x`` (which must have been evaluated)."""
        return self.log.get(vector_key(x))

