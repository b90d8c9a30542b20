"""Searches run side by side: the same outcomes as alone, one evaluation per round, errors that stop the run."""
import threading

import numpy as np
import pytest
import scipy.optimize

from frictionlib.lockstep import run_lockstep


def _scalar_search(centre):
    def task(ask):
        res = scipy.optimize.minimize_scalar(lambda x: ask(("quad", centre, float(x))), bounds=(-5, 5),
                                             method="bounded", options=dict(xatol=1e-6))
        return res.x, res.nfev
    return task


def _simplex_search(centre):
    def task(ask):
        res = scipy.optimize.minimize(lambda x: ask(("bowl", centre, tuple(x))), [0.0, 0.0], method="Nelder-Mead",
                                      options=dict(xatol=1e-6, fatol=1e-12))
        return tuple(res.x), res.nfev
    return task


def _value(request):
    kind, centre, x = request
    if kind == "quad":
        return (x - centre) ** 2
    return (x[0] - centre) ** 2 + 3 * (x[1] + centre) ** 2


def test_outcomes_equal_the_searches_run_alone_and_rounds_are_the_longest_search():
    tasks = {"a": _scalar_search(1.3), "b": _scalar_search(-2.2), "c": _simplex_search(0.7)}
    calls, sizes = [], []

    def evaluate(batch):
        calls.append(threading.current_thread().name)
        sizes.append(len(batch))
        return {name: _value(request) for name, request in batch.items()}

    together = run_lockstep(tasks, evaluate)
    alone = {name: task(_value) for name, task in tasks.items()}
    assert together == alone                                   # bit for bit: each search saw its own values
    assert len(calls) == max(n for _, n in alone.values())     # one evaluation per round of the longest search
    assert sizes[0] == 3 and sizes[-1] == 1                   # all three at first, the long one alone at the end
    assert set(calls) == {threading.main_thread().name}        # evaluate runs in the caller's thread
    np.testing.assert_allclose(together["a"][0], 1.3, atol=1e-5)


def test_a_task_that_never_asks_and_one_that_asks_once():
    out = run_lockstep({"none": lambda ask: "done", "once": lambda ask: ask(5) + 1},
                       lambda batch: {n: 2 * r for n, r in batch.items()})
    assert out == {"none": "done", "once": 11}


def test_an_error_in_a_task_stops_the_run_and_is_raised():
    def failing(ask):
        ask(1)
        raise ArithmeticError("search failed")

    def endless(ask):
        while True:
            ask(0)

    with pytest.raises(ArithmeticError, match="search failed"):
        run_lockstep({"bad": failing, "long": endless}, lambda batch: {n: 0 for n in batch})


def test_an_error_in_evaluate_is_raised_and_releases_every_search():
    def evaluate(batch):
        raise RuntimeError("simulation failed")

    with pytest.raises(RuntimeError, match="simulation failed"):
        run_lockstep({"a": _scalar_search(0.0), "b": _simplex_search(0.0)}, evaluate)
    with pytest.raises(KeyError, match="no result"):
        run_lockstep({"a": _scalar_search(0.0)}, lambda batch: {})


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="tasks"):
        run_lockstep({}, lambda b: b)
    with pytest.raises(TypeError, match=r"tasks\['x'\]"):
        run_lockstep({"x": 3}, lambda b: b)
    with pytest.raises(TypeError, match="evaluate"):
        run_lockstep({"x": lambda ask: 1}, None)
