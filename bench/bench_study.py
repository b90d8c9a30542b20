"""Setups per second of the study (frictionlib.book.ch10_study): serial against a LocalCluster of 1 and 2 workers.

The first ``--setups`` setups of the study's Saltelli design (the full evaluation of each: the batched gain
tuning and the comparisons of the paper's Tables 2 and 3 and the boundary layer), each engine into a
fresh temporary store (nothing is reused). Workers warm up (numba cache load) before the clock starts.
Prints one line per engine:

    study <engine>: <n> setups in <seconds> s, <rate> setups/s

    .venv/bin/python bench/bench_study.py [--setups 48]
"""
from __future__ import annotations

import argparse
import tempfile
import time

from frictionlib.book.config import BookConfig
from frictionlib.book.ch10_study import engine
from frictionlib.book.ch10_study.evaluate import base_from_config, evaluate_chunk
from frictionlib.book.ch10_study.space import design, space_from_config
from frictionlib.book.ch10_study.store import StudyStore


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--setups", type=int, default=48)
    args = parser.parse_args()
    config = BookConfig.load()
    space = space_from_config(config)
    base = base_from_config(config, space)
    setups = design(space).setups[:args.setups]
    warm = [dict(space.book_setup(), control_period=setups[0]["control_period"])]
    evaluate_chunk(warm, base)                       # numba cache load, outside the clock
    for name, workers in (("serial", 0), ("LocalCluster(1)", 1), ("LocalCluster(2)", 2)):
        with tempfile.TemporaryDirectory() as folder:
            store = StudyStore(folder)
            if workers == 0:
                start = time.perf_counter()
                engine.run_setups(setups, base, store, scheduler=engine.SERIAL)
            else:
                with engine.client_for(None, workers) as client:
                    client.run(evaluate_chunk, warm, base)
                    start = time.perf_counter()
                    engine.run_setups(setups, base, store, client=client)
            seconds = time.perf_counter() - start
        print(f"study {name}: {len(setups)} setups in {seconds:.1f} s, {len(setups) / seconds:.3g} setups/s",
              flush=True)


if __name__ == "__main__":
    main()
