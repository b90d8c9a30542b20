"""Speed of the compiled closed loop against its floor, the friction model stepped alone.

For GMS (4 and 10 elements) and the asperity plant (300 junctions), batch 1
and 32: a 10 s closed-loop run (1 kHz control, 10 plant sub-steps,
switching SMC, true state) through :func:`frictionlib.simulate.simulate`
(compiled engine, every array recorded, one thread), next to the "floor": the same
friction model stepped alone under prescribed motion (``model.drive``, the
reference upsampled to the plant rate) for the same number of plant steps, in
the same process. Single-threaded (the optional 2-thread lines after the
targets are marked). Each time is the best of ``--repeats``.
Prints one line per case:

    closed loop <model> batch <B>: <seconds> s, <ratio>x the floor

then the numba compile time of the loop (fresh cache, in a subprocess) and
the time to load it from the cache (a second fresh process).

    .venv/bin/python bench/bench_loop.py [--repeats 3]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

from bench_friction import best_time, gms_model   # the same GMS and timing as the friction benchmark
from frictionlib.controllers import SlidingMode, SlidingModeParams, hermite_upsample
from frictionlib.friction import AsperityModel
from frictionlib.references import filtered_random
from frictionlib.simulate import Plant, simulate
from frictionlib.book.config import BookConfig

DURATION = 10.0
SUBSTEPS = 10
TARGETS = {1: 3.0, 32: 1.5}   # GMS: closed loop at most this many times its floor


MODELS = {"GMS-4": lambda: gms_model(4), "GMS-10": lambda: gms_model(10),
          "asperity-300": lambda: AsperityModel(BookConfig.load().plant)}


def controller() -> SlidingMode:
    return SlidingMode(SlidingModeParams(mass=1.0, bandwidth=200.0, reaching_rate=0.1, static_friction=1.1,
                                         presliding_uncertainty=1.6, sliding_uncertainty=0.3,
                                         presliding_velocity=1e-3))


def reference(batch: int):
    params = BookConfig.load().reference
    seeds = [params.seeds[i % len(params.seeds)] + 1000 * (i // len(params.seeds)) for i in range(batch)]
    return filtered_random(params, seeds=seeds, duration=DURATION, period=1e-3)


def case(name: str, batch: int, repeats: int, threads: int = 1) -> tuple[float, float]:
    model = MODELS[name]()
    ref = reference(batch)
    plant = Plant(1.0, model)
    motion = hermite_upsample(ref.position, ref.velocity, ref.period, SUBSTEPS)   # (B, 10*n - 9) plant steps
    h = ref.period / SUBSTEPS
    simulate(plant, controller(), ref.take(0), engine="compiled")            # compile / load once
    model.drive(motion[:1, :3], h)
    loop = best_time(lambda: simulate(plant, controller(), ref, substeps=SUBSTEPS, engine="compiled",
                                      threads=threads), repeats)
    floor = best_time(lambda: model.drive(motion, h), repeats)
    return loop, floor


_PROBE = ("import time; t0 = time.perf_counter(); import numpy as np; "
          "from frictionlib.controllers import SlidingMode, SlidingModeParams; "
          "from frictionlib.friction import GMS, GMSParams; from frictionlib.references import sinusoid; "
          "from frictionlib.simulate import Plant, simulate; t1 = time.perf_counter(); "
          "p = Plant(1.0, GMS(GMSParams(k=[5e4, 5e4], alpha=[0.5, 0.5], Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0, C=50.0))); "
          "c = SlidingMode(SlidingModeParams(1.0, 200.0, 0.1, 1.1, 1.6, 0.3, 1e-3)); "
          "simulate(p, c, sinusoid(1e-3, 1.0, duration=0.01), engine='compiled'); "
          "print(time.perf_counter() - t1)")


def first_call_times() -> tuple[float, float]:
    """Seconds of the first closed-loop call in a fresh process: with an empty numba cache, then with it filled."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        run = lambda: float(subprocess.run([sys.executable, "-c", _PROBE], env=env, check=True,  # noqa: E731
                                           capture_output=True, text=True).stdout.split()[-1])
        return run(), run()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    met = True
    for name in MODELS:
        for batch in (1, 32):
            repeats = args.repeats if not name.startswith("asperity") else max(1, args.repeats - 2)
            loop, floor = case(name, batch, repeats)
            ratio = loop / floor
            print(f"closed loop {name} batch {batch}: {loop:.3g} s, {ratio:.2f}x the floor", flush=True)
            if name.startswith("GMS"):
                met &= ratio <= TARGETS[batch]
    print(f"(single-threaded; floor = the same model under prescribed motion, {int(DURATION / 1e-4)} steps at "
          f"10 kHz; best of {args.repeats}, asperity of {max(1, args.repeats - 2)})")
    print("targets (GMS batch 1 <= 3x, batch 32 <= 1.5x the floor): " + ("met" if met else "NOT met"))
    for name in ("GMS-10", "asperity-300"):
        loop, floor = case(name, 32, 1, threads=2)
        print(f"optional: 2 threads (simulate(..., threads=2)), {name} batch 32: {loop:.3g} s, "
              f"{loop / floor:.2f}x the single-threaded floor")
    compile_s, cached_s = first_call_times()
    print(f"first closed-loop call in a fresh process: {compile_s:.2f} s with an empty numba cache (compile), "
          f"{cached_s:.2f} s from the cache")


if __name__ == "__main__":
    main()
