"""The objective the optimisers see: cache lookup, then the parallel map, then the durable log.

Differential evolution hands it a whole generation at a time (through its
``workers`` hook); the local refinement calls it one point at a time. Either
way a parameter vector already in the log is answered from it without running
anything, which is what makes ``--resume`` replay a killed job exactly.
"""

from __future__ import annotations

import math
from contextlib import closing
from functools import partial

import numpy as np

from .evaluation_log import EvaluationLog, vector_key
from .parallel import EvaluationMap, SchedulerLostError
from .problem import Evaluation, Problem, evaluate_timed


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
        todo_keys = list(todo)
        task = partial(evaluate_timed, self.problem)
        results = self.evaluation_map.imap_unordered(task, list(todo.values()))
        with closing(results):  # on an error, closing the generator cancels the evaluations not started
            while True:
                try:
                    i, evaluation = next(results)
                except StopIteration:
                    break
                except SchedulerLostError:
                    raise  # not the evaluation's fault: the command reports it with how to resume
                except Exception as exc:
                    raise EvaluationError(f"an evaluation failed: {exc!r}; the finished ones are in {self.log.path}, "
                                          "so --resume continues once the cause is fixed") from exc
                x = todo[todo_keys[i]]
                if not math.isfinite(evaluation.cost):
                    raise EvaluationError(f"the cost at x = {x.tolist()} is {evaluation.cost}: a problem's cost "
                                          "must be finite (penalise a failed evaluation instead)")
                self.log.append(x, evaluation)
                self.n_run += 1
                self.progress.advance(1, [evaluation.cost])
        self.progress.advance(len(xs) - len(cached) - len(todo), [])  # repeats within the batch
        return [self.log.get(k).cost for k in keys]

    def evaluation(self, x) -> Evaluation:
        """The logged evaluation of ``x`` (which must have been evaluated)."""
        return self.log.get(vector_key(x))

