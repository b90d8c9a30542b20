"""Independent sequential searches run side by side, their evaluations batched together.

An optimiser such as ``scipy.optimize.minimize`` asks for one objective value
at a time, and each value here is a closed-loop simulation. Several
*independent* optimisations (the tuning of P, P+FF, PD and PD+FF; one search
per setup of a study) can still share their simulations: :func:`run_lockstep`
runs each search in its own thread, and whenever every unfinished search is
waiting for a value it hands all their requests to one ``evaluate`` call (one
batched simulation), then gives each search its own result back.

A search sees exactly the values it would see alone, so its path and outcome
do not depend on the others; only the number of ``evaluate`` calls changes
(the longest search's count instead of the sum), and each call is a larger
batch. Between two evaluations the searches' own work (the optimiser's
arithmetic) runs in their threads, so the searches must not share mutable
state; ``evaluate`` runs alone, while every search waits.
"""
from __future__ import annotations

import threading
from collections.abc import Callable, Mapping

__all__ = ["run_lockstep", "LockstepAborted"]


class LockstepAborted(RuntimeError):
    """Raised inside a waiting search when another part of the lockstep run failed."""


def run_lockstep(tasks: Mapping[str, Callable], evaluate: Callable[[dict], Mapping]) -> dict:
    """Run ``tasks`` side by side; returns ``{name: what the task returned}``.

    An error in a task or in ``evaluate`` stops the run: the other searches are
    released with :class:`LockstepAborted` and the first error is raised here.

    Parameters
    ----------
    tasks
        ``{name: task}``; a task is a function ``task(ask)`` that calls
        ``ask(request)`` for every evaluation it needs and gets the result back
    evaluate
        ``evaluate({name: request, ...}) -> {name: result, ...}``, called
        with the requests of every search that is waiting (one batched evaluation)
    """
    if not isinstance(tasks, Mapping) or not tasks:
        raise ValueError("tasks must be a non-empty mapping of name -> task(ask)")
    for name, task in tasks.items():
        if not callable(task):
            raise TypeError(f"tasks[{name!r}] must be callable as task(ask), got {type(task).__name__}")
    if not callable(evaluate):
        raise TypeError(f"evaluate must be callable, got {type(evaluate).__name__}")

    cond = threading.Condition()
    pending: dict = {}
    results: dict = {}
    alive = set(tasks)
    outcomes: dict = {}
    errors: list = []
    aborted = threading.Event()

    def asker(name):
        def ask(request):
            with cond:
                if aborted.is_set():
                    raise LockstepAborted("the lockstep run was stopped by an error elsewhere")
                pending[name] = request
                cond.notify_all()
                cond.wait_for(lambda: name in results or aborted.is_set())
                if name not in results:
                    raise LockstepAborted("the lockstep run was stopped by an error elsewhere")
                return results.pop(name)
        return ask

    def worker(name, task):
        try:
            outcomes[name] = task(asker(name))
        except LockstepAborted:
            pass
        except BaseException as exc:  # noqa: BLE001 - re-raised in the caller's thread
            with cond:
                errors.append(exc)
                aborted.set()
        finally:
            with cond:
                alive.discard(name)
                cond.notify_all()

    threads = [threading.Thread(target=worker, args=(name, task), name=f"lockstep-{name}", daemon=True)
               for name, task in tasks.items()]
    for t in threads:
        t.start()
    with cond:
        while True:
            cond.wait_for(lambda: aborted.is_set() or all(n in pending for n in alive))
            if aborted.is_set() or not alive:
                break
            batch = {n: pending.pop(n) for n in sorted(alive)}
            try:
                answered = evaluate(batch)
                missing = [n for n in batch if n not in answered]
                if missing:
                    raise KeyError(f"evaluate returned no result for {missing}")
            except BaseException as exc:  # noqa: BLE001
                errors.append(exc)
                aborted.set()
                cond.notify_all()
                break
            results.update({n: answered[n] for n in batch})
            cond.notify_all()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return {name: outcomes[name] for name in tasks}
